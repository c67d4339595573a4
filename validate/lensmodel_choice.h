// The default lens model for mrcal's fit of the same corners:
//   LENSMODEL_SPLINED_STEREOGRAPHIC_order=3_Nx=16_Ny=12_fov_x_deg=F
// with F chosen so that the spline's domain covers the whole imager as seen through the
// model being checked.
//
// mrcal's splined model indexes its spline by the normalized stereographic coordinates of
// the ray, u = 2 tan(theta/2) (cos phi, sin phi) = 2 (vx, vy) / (1 + vz) for a unit v; the
// knots are evenly spaced with spacing k, the domain covering |ux| <= (Nx-order) k / 2 =
// 2 tan(fov_x/4) and |uy| <= (Ny-order) k / 2 (checked against mrcal 2.2's
// knots_for_splined_models). So F = 4 atan(u_needed / 2) with
//   u_needed = max( max|ux|, max|uy| (Nx-order)/(Ny-order) )  over the imager's border,
// rounded up to whole degrees plus a 2 degree margin.
#pragma once
#include <string>

#include "validate/projector.h"

namespace decal::validate {

struct SplinedConfig {
  int order = 3, nx = 16, ny = 12;
};

// Throws NumericalError when the model cannot unproject the imager's border (more than
// one in ten of 404 border samples fail).
double splined_fov_x_deg_covering(const Projector& model, const SplinedConfig& config = {});
std::string default_mrcal_lensmodel(const Projector& model, const SplinedConfig& config = {});

}  // namespace decal::validate

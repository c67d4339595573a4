// mrcal's LENSMODEL_SPLINED_STEREOGRAPHIC fitted to decal's native model, for the
// .cameramodel export of lenses LENSMODEL_OPENCV8 cannot hold (core/calibrate/cameramodel_export.h).
//
// The splined model (mrcal 2.2): u = 2 (X, Y) / (|X| + Z), the stereographic projection of
// the ray; q = f * (u + du(u)) + c, du a cubic (order=3) B-spline surface on an Nx x Ny grid
// of knots, spaced 2 u_edge / (Nx - 3) in both axes, u_edge = 2 tan(fov_x_deg / 4), centred
// on u = 0; the knots' values are the intrinsics after fx fy cx cy (interleaved x, y).
// Past the outer knot rows the spline is extrapolated, so the grid is chosen to hold the
// observed region: fov_x_deg the smallest whole degree whose u_edge >= max |u_x| of the
// samples (+2 %), Ny the smallest with (Ny - 3) / 2 spacings >= max |u_y| (+2 %), at most
// 2 Nx (a region taller than that widens the grid instead). Nx = 12, the width past which a
// finer grid barely lowers the fit's error and its cost keeps growing with Nx Ny
// (docs/results.md).
//
// Samples: the observed region of opencv_fit.h (a 41x41 grid over the bounding box of the
// detected corners, inside their convex hull, plus the hull's vertices), each pixel q with
// its ray Calibration::unproject_ray(q) (past 90 degrees too), kept when the ray projects
// back to q within 1e-3 px. fx fy cx cy are the linear least-squares fit of the pure
// stereographic law q = f u + c; then the knots minimise sum |splined(ray) - q|^2 over every
// 2nd grid line and the hull, plus a small bending penalty (splined/splined_fit.cc). A cubic
// spline holds constants and slopes exactly, so refitting f and c with the knots would only
// add a gauge freedom: the knots carry every correction. The figures are the RMS and max of
// |splined(ray) - q| over all samples (every grid line).
//
// The fit itself needs libmrcal (mrcal_project and its gradient): it runs in
// libdecal_splined.so (splined/), loaded only when a spline is written (core/os/plugin.h), so that no
// other run of decal loads mrcal.
#pragma once
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/camera/calibration.h"
#include "core/observations.h"

namespace decal {

struct RaySample {
  cv::Point2d pixel;  // q
  cv::Vec3d ray;      // unit ray, unproject_ray(q)
};

constexpr int kSplinedNx = 12;

struct SplinedConfig {
  int order = 3, nx = kSplinedNx, ny = 0, fov_x_deg = 0;
  // "LENSMODEL_SPLINED_STEREOGRAPHIC_order=3_Nx=10_Ny=8_fov_x_deg=200"
  std::string lensmodel() const;
};

struct SplinedFit {
  SplinedConfig config;
  std::vector<double> intrinsics;  // fx fy cx cy, then 2 Nx Ny knot values
  double rms_px = 0, max_px = 0;   // over all samples of the observed region
  int samples = 0;
  int iterations = 0;
};

// The problem handed to the fitting module.
struct SplinedFitProblem {
  SplinedConfig config;
  std::vector<RaySample> fit, check;  // fitted on `fit`, figures over `check`
  cv::Matx33d K;                      // decal's K: the start of fx fy cx cy
};

// The observed region's samples (see above); `stride` > 1 takes every stride-th grid line.
std::vector<RaySample> observed_ray_samples(const Calibration& cal, const Observations& obs, int stride = 1);

// The knot grid that holds `samples` (see above). Throws NumericalError when they reach
// past 180 degrees of field (fov_x_deg > 359) or are empty.
SplinedConfig splined_config_for(const std::vector<RaySample>& samples, int nx = kSplinedNx);

// When the .cameramodel is splined rather than LENSMODEL_OPENCV8: the native model sees
// past 90 degrees and the corners reach at least kSplinedIncidenceDeg off the axis (where
// OPENCV8's tan(theta) runs away), or the OPENCV8 fit's max error over the observed region
// exceeds kSplinedNoiseFactor x the calibration's RMS (and 0.05 px). In the second case the
// spline is written only when its own max error is below OPENCV8's (core/calibrate/cameramodel_export.h).
constexpr double kSplinedIncidenceDeg = 80;
constexpr double kSplinedNoiseFactor = 2;
struct SplinedReason {
  enum class Kind { None, Incidence, OpenCVError } kind = Kind::None;
  std::string text;  // for the file's comment
};
SplinedReason splined_export_reason(const Calibration& cal);

// Samples, grid and the fit (in libdecal_splined.so). Throws NumericalError when there is
// no usable sample or the fit fails; InputError when the module cannot be loaded.
SplinedFit fit_splined_stereographic(const Calibration& cal, const Observations& obs);

}  // namespace decal

// cv::fisheye's K and D (k1 k2 k3 k4) of a calibration, so that an OpenCV program on a fisheye
// can use cv::fisheye::undistortImage / initUndistortRectifyMap / projectPoints with the YAML's
// fisheye_camera_matrix and fisheye_distortion_coefficients.
//
// Exact when the native model is cv::fisheye's law (kannala-brandt: its K and k1..k4). Otherwise
// fitted, for lenses whose used corners reach kFisheyeFitDeg off the axis: over the samples of
// the observed region of core/calibrate/opencv_fit.h (pixel q, its ray x = X/Z through the
// native model; rays at or past 90 degrees, which cv::fisheye cannot take, are left out) the fit
// minimises sum |K_f * kb(x; D) - q|^2 over fx fy cx cy (no skew: cv::fisheye's undistortion
// ignores it) and D by Levenberg-Marquardt (core/solve/block_arrow_lm.h), started from the
// native K and the linear least-squares D (the residual is linear in D for a fixed K).
// Reported: RMS and max of |K_f * kb(x; D) - q| over every sample, as for the OpenCV-8 fit.
#pragma once
#include <optional>

#include "core/camera/calibration.h"
#include "core/observations.h"

namespace decal {

constexpr double kFisheyeFitDeg = 60.0;

// nullopt when the lens is no fisheye (the used corners stay within kFisheyeFitDeg, and the
// native model is not cv::fisheye's) or when no sample is usable. Needs cal.incidence_range_deg
// (core/calibrate/coverage.h) for the fitted case.
std::optional<Calibration::FisheyeFit> fit_fisheye(const Calibration& cal, const Observations& obs);

}  // namespace decal

// The JSON report of "decal calibrate --report OUT.json": every number of the YAML plus
// per-view RMS, outliers, iterations and time (one object). The figures are the JSON report
// rows of core/camera/figures.h (null when not computed, a group as one object), each
// section at its place among the camera's keys and the structured blocks:
//
//   {"command": "calibrate", "decal_version", "method", "calibration_time",
//    "image_width", "image_height", "board_width", "board_height", "square_size",
//    "length_unit", "nr_of_frames",
//    "camera_matrix": [9 numbers, row-major], "fx", "fy", "cx", "cy", "skew",
//    "distortion_model", "distortion_domain", "distortion_params": [...],
//    "distortion_center": [x, y] | null,
//    "distortion_coefficients": [k1 k2 p1 p2 k3 k4 k5 k6], opencv_fit figures,
//    "fisheye_camera_matrix", "fisheye_distortion_coefficients", "fisheye_fit_rms_px",
//    "fisheye_fit_max_px" (when the lens has a cv::fisheye form),
//    reprojection figures ("avg_reprojection_error", "used_points"), held_out figures
//    ("test_reprojection_error", ..., "cross_validation": {...}), board figures ("board_warp"),
//    "model_selection": {...} (--model auto), uncertainty figures ("sigma_fx_fy_cx_cy",
//    "projection_uncertainty_px"),
//    "uncertainty_map": {"nx", "ny", "noise_px", "sigma_px": [ny rows of nx], "valid_intrinsics_region":
//                        [[x, y], ...]} | null (core/calibrate/uncertainty.h),
//    coverage figures ("imager_coverage", "incidence_range_deg"),
//    "views": [{"image", "rms_px", "outliers", "rvec": [3], "tvec": [3]}, ...],
//    "correction": {"kind", "cai_radius_px", "cai_points", "moved_points", "objective_before",
//                   "objective_after", "iterations"} | null,
//    solver figures ("iterations", "seconds")}
// Numbers round-trip exactly (nlohmann-json's shortest form); a non-finite one is null.
#pragma once
#include <string>

#include <nlohmann/json.hpp>

#include "core/camera/calibration.h"

namespace decal::tool {

std::string format_calibrate_report_json(const Calibration& cal);

// calibrate's stdout lines after the camera line, with the figures the quality gates judge
// (core/calibrate/gates.h):
//   projection uncertainty: median M px (centre C, max X) over the observed region;
//     valid-intrinsics region P % of the image (1-sigma < noise N px)[; no projection at K of G grid points]
//   coverage: imager F of the cells with a projection, incidence A to B deg
//   cross-validation failed: REASON (when a half could not hold the model)
// ("... not computed" when the figure is absent), each one line.
std::string format_gate_figures(const Calibration& cal);
// The area of the valid-intrinsics region over the image's, 0 when there is none.
double valid_region_fraction(const Calibration& cal);
// The figures of `section` (core/camera/figures.h) the report carries, into `o`: null when
// not computed, a group as one object. For other reports that hold a calibration's figures,
// such as a rig's per-camera objects.
void put_figures_json(nlohmann::ordered_json& o, const CalibrationFigures& figures, FigureSection section);

}  // namespace decal::tool

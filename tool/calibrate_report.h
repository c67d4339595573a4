// The JSON report of "decal calibrate --report OUT.json": every number of the YAML plus
// per-view RMS, outliers, iterations and time (one object).
//
//   {"command": "calibrate", "decal_version", "method", "calibration_time",
//    "image_width", "image_height", "board_width", "board_height", "square_size",
//    "length_unit", "nr_of_frames",
//    "camera_matrix": [9 numbers, row-major], "fx", "fy", "cx", "cy", "skew",
//    "distortion_model", "distortion_domain", "distortion_params": [...],
//    "distortion_center": [x, y] | null,
//    "distortion_coefficients": [k1 k2 p1 p2 k3 k4 k5 k6], "opencv_fit_rms_px", "opencv_fit_max_px",
//    "avg_reprojection_error", "used_points", "test_reprojection_error": x | null,
//    "test_reprojection_error_all": x | null, "test_outliers": n | null,
//    "cross_validation": {"halves_diff_rms_px", "halves_diff_max_px", "heldout_rms_px"} | null,
//    "board_warp": [kx, ky] | null, "sigma_fx_fy_cx_cy": [4] | null,
//    "projection_uncertainty_px": [centre, median, max] | null,
//    "uncertainty_map": {"nx", "ny", "noise_px", "sigma_px": [ny rows of nx], "valid_intrinsics_region":
//                        [[x, y], ...]} | null (core/calibrate/uncertainty.h),
//    "imager_coverage" | null, "incidence_range_deg": [min, max] | null,
//    "views": [{"image", "rms_px", "outliers", "rvec": [3], "tvec": [3]}, ...],
//    "correction": {"kind", "cai_radius_px", "cai_points", "moved_points", "objective_before",
//                   "objective_after", "iterations"} | null,
//    "iterations", "seconds"}
// Numbers round-trip exactly (nlohmann-json's shortest form); a non-finite one is null.
#pragma once
#include <string>

#include "core/camera/calibration.h"

namespace decal::tool {

std::string format_calibrate_report_json(const Calibration& cal);

}  // namespace decal::tool

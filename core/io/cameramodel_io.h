// decal's Calibration as an mrcal .cameramodel file (mrcal 2.2 text format: a Python
// dict literal after '#' comment lines), so that mrcal's tools (mrcal-show-projection-diff,
// mrcal-to-cahvor, mrcal.cameramodel() in Python, mrcal_read_cameramodel_file in C) load it.
//
// The formats only: which lens model a calibration is exported with, and the splined fit,
// are decided by core/calibrate/cameramodel_export.h. Both formats carry the same
// valid_intrinsics_region, extrinsics and imagersize.
//
// OPENCV8 lens model: LENSMODEL_OPENCV8, intrinsics = fx fy cx cy k1 k2 p1 p2 k3 k4 k5 k6
// (mrcal's order = OpenCV's), i.e. K and Calibration::opencv8 — the OpenCV
// approximation of decal's native model, the one the YAML's distortion_coefficients carry.
// Numbers are written with %.17g (mrcal's C writer prints only 6 decimals).
// Extrinsics: rt_cam_ref = (rotation vector, translation) mapping reference-frame points into
// the camera, x_cam = R(r) x_ref + t (mrcal's convention; t in the calibration's length_unit).
// The identity (rt_cam_ref = 0) unless a rig camera's pose is given: the camera is the
// reference frame.
// A comment line "# reprojection RMS of the calibration (native model): X px" carries the
// calibration's RMS (decal validate reads it back as decal_rms_px).
//
// What is lost, stated in the file's comment:
//   - the OpenCV fit of the native model (opencv_fit_rms_px / opencv_fit_max_px);
//   - the skew K(0,1): OPENCV8 has none. When it is non-zero it is dropped, which moves a
//     pixel by skew * y_normalized, at most |skew| * max(cy, H-1-cy) / fy px on the imager.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "core/camera/calibration.h"
#include "core/types.h"

namespace decal {

// `cam_from_ref` (optional everywhere below): the camera's pose in a rig, written as the
// extrinsics rt_cam_ref; without it the extrinsics are the identity.

// The text of the .cameramodel file.
std::string format_cameramodel_opencv8(const Calibration& cal, const std::optional<Pose>& cam_from_ref = std::nullopt);

// format + write_file_atomic. Throws InputError naming `path` when it cannot be written.
void write_cameramodel_opencv8(const std::string& path, const Calibration& cal);

// A LENSMODEL_SPLINED_STEREOGRAPHIC lens as the file holds it, and its fit's figures
// (written as the comments "# cameramodel_fit_rms_px: X" and "# cameramodel_fit_max_px: Y").
struct SplinedLens {
  std::string lensmodel;           // "LENSMODEL_SPLINED_STEREOGRAPHIC_order=3_Nx=12_Ny=8_fov_x_deg=200"
  int nx = 0;                      // knots per row: the intrinsics are written a row per line
  std::vector<double> intrinsics;  // fx fy cx cy, then 2 Nx Ny knot values
  double rms_px = 0, max_px = 0;   // the fit's, over the observed region
  int samples = 0;                 // rays of the observed region the figures are over
};

// The text of the splined .cameramodel; `reason` (why OPENCV8 does not serve) goes into a comment.
std::string format_cameramodel_splined(const Calibration& cal, const SplinedLens& lens, const std::string& reason,
                                       const std::optional<Pose>& cam_from_ref = std::nullopt);

// Checks a .cameramodel's text before it is handed to libmrcal's parser
// (mrcal_read_cameramodel_string), which reads past the end of a text whose last comment
// or string is not terminated and overflows the stack on a huge number or lensmodel name.
// The text must be at most kMaxCameramodelBytes without NUL bytes, '#' comment lines each
// ended by a newline, then one Python-dict-like '{ KEY: VALUE, ... }' whose keys and string
// values are quoted, numbers at most 40 characters, lists nested at most 64 deep, the
// lensmodel name at most 200; nothing but comments after it. (Which keys are required, and
// their values, libmrcal checks itself.) Throws InputError "NAME:LINE: problem".
constexpr size_t kMaxCameramodelBytes = 64u << 20;
void check_cameramodel_text(const std::string& text, const std::string& name);

// The largest pixel shift caused by dropping the skew (see above); 0 without skew.
double dropped_skew_max_px(const Calibration& cal);

}  // namespace decal

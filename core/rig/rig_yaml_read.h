// Reads the rig YAML that "decal calibrate" writes for several cameras (cv::FileStorage):
//   rig_cameras: N, reference: INDEX, length_unit: mm|cm|m|in, board_width, board_height,
//   cam0, cam1, ...: maps with
//     name, image_width, image_height, camera_matrix (3x3),
//     distortion_coefficients (OpenCV's k1 k2 p1 p2 k3 [k4 k5 k6]),
//     distortion_model, and when present distortion_params / distortion_center /
//     distortion_domain (decal's native model, as the single-camera YAML has them),
//     R (3x3), T (3x1): X_cam = R X_ref + T, board unit (the reference camera: I, 0).
// Without distortion_params the native model is taken from the camera's own calibration YAML
// beside the rig file (RIG-camN.yaml, as decal calibrate writes it) when that holds the same
// distortion_model, image size and camera_matrix; else the camera's model is OpenCV's 8
// coefficients (opencv8), with a warning when distortion_model names another.
// Other keys (the pair's M1 D1 R T E F R1 R2 P1 P2 Q, figures) are ignored: they follow from these.
#pragma once
#include <functional>
#include <string>
#include <vector>

#include "core/rig/rig.h"

namespace decal {

// Throws InputError "FILE: key camN.KEY: problem" for a missing or malformed key; `warnings`
// receives what the file lacks (nullptr: ignored).
Rig read_rig_yaml(const std::string& path, std::vector<std::string>* warnings = nullptr);
// `sibling_of(N)`: the path of camera N's own calibration YAML (empty function: none).
Rig parse_rig_yaml(const std::string& text, const std::string& path, std::vector<std::string>* warnings = nullptr,
                   const std::function<std::string(int)>& sibling_of = {});

}  // namespace decal

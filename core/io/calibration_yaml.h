// Calibration <-> YAML via cv::FileStorage (docs/formats.md, "Calibration YAML"), written atomically.
// Keys shared with OpenCV's calibration sample (camera_matrix, distortion_coefficients
// 1x8, nr_of_frames and nframes, ...) plus decal's own (distortion_model,
// distortion_params, distortion_center, distortion_domain, correction, ...).
#pragma once
#include <string>

#include "core/camera/calibration.h"

namespace decal {

std::string format_calibration_yaml(const Calibration& cal);
// The figures of `section` (core/camera/figures.h) that `figures` has, as this file's keys
// (a group as one map): for other files that hold a calibration's figures, such as a rig's
// per-camera blocks.
void write_figures_yaml(cv::FileStorage& fs, const CalibrationFigures& figures, FigureSection section);
void write_calibration_yaml(const std::string& path, const Calibration& cal);
// Throws InputError("FILE: problem") for a missing file or missing/malformed keys.
Calibration read_calibration_yaml(const std::string& path);
// The same from the file's text; `path` names it in messages. A text nested deeper than
// core/io/nesting_depth.h's bound is refused before it reaches cv::FileStorage.
Calibration parse_calibration_yaml(const std::string& text, const std::string& path);

// Opens the YAML/XML `text` (named `path` in errors) in `fs` for reading, first refusing what
// cv::FileStorage's parser crashes or recurses on; `kind` names the file in the messages
// ("calibration file", "rig file").
void open_yaml_text(cv::FileStorage& fs, const std::string& text, const std::string& path, const std::string& kind);

}  // namespace decal

// The one list of decal's distortion models and what the pipeline needs to know about each,
// so that no code outside core/camera/ names a model (compare mrcal's MRCAL_LENSMODEL_LIST and
// COLMAP's CAMERA_MODEL_CASES). The list is explicit (registry.cc), not filled by static
// initialisers, so it is complete in any link.
#pragma once
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/camera/model.h"

namespace decal {

struct ModelInfo {
  std::string name;          // as in --model and the YAML's distortion_model
  std::string summary;       // one line for help texts
  std::string valid_domain;  // for help texts and error messages
  std::function<std::unique_ptr<DistortionModel>()> make;
};
// What a model is beyond its name (whether it has a centre, sees past 90 degrees, its
// parameters and domain) the model itself says (core/camera/model.h); how the calibration
// methods use it is core/calibrate/method_policy.h.

// Every model, in a fixed order.
const std::vector<ModelInfo>& model_registry();
// The entry of `name`; throws InputError naming the known models.
const ModelInfo& model_info(const std::string& name);
std::vector<std::string> distortion_model_names();            // sorted
// The model OpenCV's 8 coefficients are read as (plain OpenCV calibration files).
std::string opencv_coefficients_model();
// The projective correction's own family: a closed-form undistortion about a centre.
std::string projective_correction_model();

// Builds a model. Throws InputError for an unknown name or a wrong number of parameters
// (an empty `params` gives the model's identity parameters).
std::unique_ptr<DistortionModel> make_distortion_model(
    const std::string& name, const std::vector<double>& params = {},
    DistortionModel::Domain domain = DistortionModel::Domain::Normalized,
    const cv::Point2d& centre = {0.0, 0.0});

}  // namespace decal

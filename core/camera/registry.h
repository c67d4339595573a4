// The one list of decal's distortion models and what the pipeline needs to know about each,
// so that no code outside core/camera/ names a model (compare mrcal's MRCAL_LENSMODEL_LIST and
// COLMAP's CAMERA_MODEL_CASES). The list is explicit (registry.cc), not filled by static
// initialisers, so it is complete in any link.
#pragma once
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "core/camera/model.h"

namespace decal {

enum class Method { Decoupled, Zhang };

struct ModelInfo {
  std::string name;                        // as in --model and the YAML's distortion_model
  std::string summary;                     // one line for help texts
  std::vector<Method> methods;             // which methods may use it
  // Decoupled method: the fit moves the distortion centre (radial families). For a map whose
  // centre is a gauge (rational) the centre stays where the correction put it.
  bool fit_centre = true;
  // Decoupled method: the joint refinement may move its parameters. A map whose parameters
  // alias with K and a common rotation of the poses (rational) is held as fitted there.
  bool refine_jointly = true;
  // Zhang's method: how many leading parameters the linear guess estimates (the rest start at
  // 0: opencv8's k4 k5 k6 would duplicate k1 k2 k3 at zero distortion); -1 = all.
  int linear_guess_params = -1;
  // Valid domain, for help texts and error messages.
  std::string valid_domain;
  std::function<std::unique_ptr<DistortionModel>()> make;
  // Zhang's method: start from the equidistant law (core/pinhole/equidistant_start.h) instead
  // of the pin-hole closed form; for fisheye models whose zero-parameter law is equidistant.
  bool equidistant_start = false;
  // Zhang's method: skew held at 0 (cv::fisheye's undistortion functions ignore K(0,1), so a
  // fisheye K with skew would not undistort exactly there).
  bool zero_skew = false;
  // Projective correction with this family: parameters held at their identity value, the
  // part of the map the per-view homographies would otherwise absorb.
  std::vector<int> correction_gauge;
};

// Every model, in a fixed order.
const std::vector<ModelInfo>& model_registry();
// The entry of `name`; throws InputError naming the known models.
const ModelInfo& model_info(const std::string& name);
std::vector<std::string> distortion_model_names();            // sorted
std::vector<std::string> model_names_for(Method method);      // registry order
// The (method, model) pairs --model auto chooses among, in registry order.
std::vector<std::pair<Method, std::string>> auto_candidates();
// The model a method uses when --model is not given.
std::string default_model(Method method);
bool model_allows(const ModelInfo& info, Method method);
// The domain a method fits its models in: decoupled in pixels (about a centre), Zhang in
// normalized coordinates.
DistortionModel::Domain method_domain(Method method);
// The model OpenCV's 8 coefficients are read as (plain OpenCV calibration files).
std::string opencv_coefficients_model();

std::string to_string(Method m);                  // "decoupled" | "zhang"
Method method_from_string(const std::string& s);  // throws InputError

// Builds a model. Throws InputError for an unknown name or a wrong number of parameters
// (an empty `params` gives the model's identity parameters).
std::unique_ptr<DistortionModel> make_distortion_model(
    const std::string& name, const std::vector<double>& params = {},
    DistortionModel::Domain domain = DistortionModel::Domain::Normalized,
    const cv::Point2d& centre = {0.0, 0.0});

}  // namespace decal

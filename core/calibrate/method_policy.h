// How decal's calibration methods use each distortion model: which methods may, how a method
// starts it, what it holds fixed. What a lens is (its parameters, whether it has a centre or
// sees past 90 degrees, its domain) is the model's and the registry's (core/camera/registry.h);
// this table is the methods' choice, keyed by the registry's model names.
#pragma once
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/camera/model.h"

namespace decal {

enum class Method { Decoupled, Zhang };

struct MethodPolicy {
  std::vector<Method> methods;  // which methods may use the model
  // Decoupled method: the fit moves the distortion centre (radial families). For a map whose
  // centre is a gauge (rational) the centre stays where the correction put it.
  bool fit_centre = true;
  // Decoupled method: the joint refinement may move its parameters. A map whose parameters
  // alias with K and a common rotation of the poses (rational) is held as fitted there.
  bool refine_jointly = true;
  // Projective correction with this family: parameters held at their identity value, the
  // part of the map the per-view homographies would otherwise absorb.
  std::vector<int> correction_gauge;
  // Zhang's method: how many leading parameters the linear guess estimates (the rest start at
  // 0: opencv8's k4 k5 k6 would duplicate k1 k2 k3 at zero distortion); -1 = all.
  int linear_guess_params = -1;
  // Zhang's method: start from the equidistant law (core/pinhole/equidistant_start.h) instead
  // of the pin-hole closed form; for fisheye models whose zero-parameter law is equidistant.
  bool equidistant_start = false;
  // Zhang's method: skew held at 0 (cv::fisheye's undistortion functions ignore K(0,1), so a
  // fisheye K with skew would not undistort exactly there).
  bool zero_skew = false;
};

// The policy of a registered model; throws InputError naming the known models.
const MethodPolicy& method_policy(const std::string& model);
bool model_allows(const std::string& model, Method method);
std::vector<std::string> model_names_for(Method method);      // registry order
// The (method, model) pairs --model auto chooses among, in registry order.
std::vector<std::pair<Method, std::string>> auto_candidates();
// --model auto's refinement of a winning candidate: the finer family scored after the screening
// only when (method, model) has won it (kannala-brandt -> kannala-brandt-prism); nullopt for none.
std::optional<std::string> auto_refinement(Method method, const std::string& model);
// The model a method uses when --model is not given.
std::string default_model(Method method);
// The domain a method fits its models in: decoupled in pixels (about a centre), Zhang in
// normalized coordinates.
DistortionModel::Domain method_domain(Method method);

std::string to_string(Method m);                  // "decoupled" | "zhang"
Method method_from_string(const std::string& s);  // throws InputError

}  // namespace decal

#include "core/calibrate/method_policy.h"

#include <algorithm>
#include <map>

#include "core/camera/registry.h"
#include "core/error.h"

namespace decal {

namespace {

std::map<std::string, MethodPolicy> build_policies() {
  const std::vector<Method> decoupled{Method::Decoupled}, zhang{Method::Zhang}, both{Method::Decoupled, Method::Zhang};
  std::map<std::string, MethodPolicy> t;
  t["division"] = [&] {
    MethodPolicy p;
    p.methods = decoupled;
    return p;
  }();
  // rational: its centre is a gauge of the map, its linear and projective parts are absorbed by K
  // and a common rotation of the poses, and its quadratic terms alias with that rotation at
  // second order, so a joint refinement lets the principal point drift by pixels: held as fitted.
  // Its gauge in the correction: A's linear, translation and projective columns.
  t["rational"] = [&] {
    MethodPolicy p;
    p.methods = decoupled;
    p.fit_centre = false;
    p.refine_jointly = false;
    p.correction_gauge = {3, 4, 5, 9, 10, 11, 15, 16, 17};
    return p;
  }();
  for (const char* radial : {"poly-r2", "poly-r2-r4", "poly-r-r2"}) {
    MethodPolicy p;
    p.methods = both;
    t[radial] = p;
  }
  t["opencv8"] = [&] {
    MethodPolicy p;
    p.methods = zhang;
    p.fit_centre = false;
    p.linear_guess_params = 5;
    return p;
  }();
  // kannala-brandt: from the equidistant start (its law at k = 0), skew 0 as cv::fisheye needs.
  // double-sphere, eucm: fisheye laws on rays, from the equidistant start (their parameters
  // fitted to its law), skew 0 as kannala-brandt. kannala-brandt-prism: kannala-brandt's start,
  // its non-radial terms from 0.
  for (const char* fisheye : {"kannala-brandt", "kannala-brandt-prism", "double-sphere", "eucm"}) {
    MethodPolicy p;
    p.methods = zhang;
    p.fit_centre = false;
    p.linear_guess_params = 0;
    p.equidistant_start = true;
    p.zero_skew = true;
    t[fisheye] = p;
  }
  return t;
}

const std::map<std::string, MethodPolicy>& policies() {
  static const std::map<std::string, MethodPolicy> t = build_policies();
  return t;
}

}  // namespace

const MethodPolicy& method_policy(const std::string& model) {
  const auto it = policies().find(model);
  if (it != policies().end()) return it->second;
  model_info(model);  // throws for an unknown name, naming the known ones
  throw InputError("distortion model '" + model + "' has no method policy");
}

bool model_allows(const std::string& model, Method method) {
  const auto& m = method_policy(model).methods;
  return std::find(m.begin(), m.end(), method) != m.end();
}

std::vector<std::string> model_names_for(Method method) {
  std::vector<std::string> names;
  for (const auto& m : model_registry())
    if (model_allows(m.name, method)) names.push_back(m.name);
  return names;
}

std::vector<std::pair<Method, std::string>> auto_candidates() {
  // The decoupled method's best family, OpenCV's rational model, and the fisheye family on rays
  // (the only one that holds corners at and past 90 degrees).
  return {{Method::Decoupled, "division"}, {Method::Zhang, "opencv8"}, {Method::Zhang, "kannala-brandt"}};
}

std::optional<std::string> auto_refinement(Method method, const std::string& model) {
  // The fisheye law with non-radial terms costs a candidate's folds: tried only where the radial
  // fisheye law has already won, so the screening of every other lens stays as fast.
  if (method == Method::Zhang && model == "kannala-brandt") return std::string("kannala-brandt-prism");
  return std::nullopt;
}

std::string default_model(Method method) {
  // Decoupled: the most accurate family on every simulated case and on the real fisheye
  // sample (README, "Accuracy"). Zhang: the model of Zhang's paper.
  return method == Method::Decoupled ? "division" : "poly-r2-r4";
}

DistortionModel::Domain method_domain(Method method) {
  return method == Method::Decoupled ? DistortionModel::Domain::Pixel : DistortionModel::Domain::Normalized;
}

std::string to_string(Method m) { return m == Method::Zhang ? "zhang" : "decoupled"; }

Method method_from_string(const std::string& s) {
  if (s == "decoupled") return Method::Decoupled;
  if (s == "zhang") return Method::Zhang;
  throw InputError("--method: '" + s + "' is not decoupled or zhang");
}

}  // namespace decal

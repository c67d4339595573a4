#include "core/camera/registry.h"

#include <algorithm>

#include "core/camera/division.h"
#include "core/camera/double_sphere.h"
#include "core/camera/eucm.h"
#include "core/camera/kannala_brandt.h"
#include "core/camera/opencv8.h"
#include "core/camera/radial_poly.h"
#include "core/camera/rational.h"
#include "core/error.h"

namespace decal {

namespace {

template <class T>
std::function<std::unique_ptr<DistortionModel>()> factory() {
  return [] { return std::unique_ptr<DistortionModel>(new T()); };
}

std::vector<ModelInfo> build_registry() {
  const std::vector<Method> decoupled{Method::Decoupled}, zhang{Method::Zhang}, both{Method::Decoupled, Method::Zhang};
  const std::string monotonic = "the radii where r f(r) increases";
  // Fields: name, summary, methods, fit_centre, refine_jointly, linear_guess_params,
  // valid_domain, make, equidistant_start, zero_skew, correction_gauge.
  std::vector<ModelInfo> r;
  r.push_back({"division", "Fitzgibbon's division model about a centre, 1-3 coefficients", decoupled, true, true, -1,
               "the disc about the centre where the map stays one-to-one", factory<DivisionModel>(), false, false, {}});
  // rational: its centre is a gauge of the map, its linear and projective parts are absorbed by K
  // and a common rotation of the poses, and its quadratic terms alias with that rotation at
  // second order, so a joint refinement lets the principal point drift by pixels: held as fitted.
  // Its gauge in the correction: A's linear, translation and projective columns.
  r.push_back({"rational", "Claus-Fitzgibbon rational function (3x6 lifting) about a fixed centre", decoupled, false,
               false, -1, "the disc about the centre where no ray folds", factory<RationalModel>(), false, false,
               {3, 4, 5, 9, 10, 11, 15, 16, 17}});
  r.push_back({"poly-r2", "radial polynomial 1 + k1 r^2", both, true, true, -1, monotonic, factory<PolyR2Model>(), false,
               false, {}});
  r.push_back({"poly-r2-r4", "radial polynomial 1 + k1 r^2 + k2 r^4", both, true, true, -1, monotonic,
               factory<PolyR2R4Model>(), false, false, {}});
  r.push_back({"poly-r-r2", "radial polynomial 1 + k1 r + k2 r^2 (analytic inverse)", both, true, true, -1, monotonic,
               factory<PolyRR2Model>(), false, false, {}});
  r.push_back({"opencv8", "OpenCV's rational model k1 k2 p1 p2 k3 k4 k5 k6 (normalized coordinates)", zhang, false, true,
               5, "where 1 + k4 r^2 + k5 r^4 + k6 r^6 > 0", factory<OpenCV8Model>(), false, false, {}});
  // kannala-brandt: from the equidistant start (its law at k = 0), skew 0 as cv::fisheye needs.
  r.push_back({"kannala-brandt", "Kannala-Brandt fisheye k1 k2 k3 k4 (OpenCV's cv::fisheye, normalized coordinates)",
               zhang, false, true, 0, "rays where theta_d(theta) increases, at and past 90 degrees too",
               factory<KannalaBrandtModel>(), true, true, {}});
  // double-sphere, eucm: fisheye laws on rays, from the equidistant start (their parameters fitted
  // to its law), skew 0 as kannala-brandt.
  r.push_back({"double-sphere", "Usenko-Demmel-Cremers double sphere xi alpha (normalized coordinates, on rays)",
               zhang, false, true, 0,
               "xi in [-1, 1], alpha in [0, 1]; rays with z > -w2 |X| (past 90 degrees when w2 > 0)",
               factory<DoubleSphereModel>(), true, true, {}});
  r.push_back({"eucm", "Khomenko et al. enhanced unified camera model alpha beta (normalized coordinates, on rays)",
               zhang, false, true, 0, "alpha in [0, 1], beta > 0; rays with z > -w d (past 90 degrees for alpha > 0)",
               factory<EucmModel>(), true, true, {}});
  return r;
}

std::string known_names() {
  std::string known;
  for (const auto& n : distortion_model_names()) known += (known.empty() ? "" : ", ") + n;
  return known;
}

}  // namespace

const std::vector<ModelInfo>& model_registry() {
  static const std::vector<ModelInfo> r = build_registry();
  return r;
}

const ModelInfo& model_info(const std::string& name) {
  for (const auto& m : model_registry())
    if (m.name == name) return m;
  throw InputError("unknown distortion model '" + name + "' (known: " + known_names() + ")");
}

std::vector<std::string> distortion_model_names() {
  std::vector<std::string> names;
  for (const auto& m : model_registry()) names.push_back(m.name);
  std::sort(names.begin(), names.end());
  return names;
}

bool model_allows(const ModelInfo& info, Method method) {
  return std::find(info.methods.begin(), info.methods.end(), method) != info.methods.end();
}

std::vector<std::string> model_names_for(Method method) {
  std::vector<std::string> names;
  for (const auto& m : model_registry())
    if (model_allows(m, method)) names.push_back(m.name);
  return names;
}

std::vector<std::pair<Method, std::string>> auto_candidates() {
  // The decoupled method's best family, OpenCV's rational model, and the fisheye family on rays
  // (the only one that holds corners at and past 90 degrees).
  return {{Method::Decoupled, "division"}, {Method::Zhang, "opencv8"}, {Method::Zhang, "kannala-brandt"}};
}

std::string default_model(Method method) {
  // Decoupled: the most accurate family on every simulated case and on the real fisheye
  // sample (README, "Accuracy"). Zhang: the model of Zhang's paper.
  return method == Method::Decoupled ? "division" : "poly-r2-r4";
}

DistortionModel::Domain method_domain(Method method) {
  return method == Method::Decoupled ? DistortionModel::Domain::Pixel : DistortionModel::Domain::Normalized;
}

std::string opencv_coefficients_model() { return "opencv8"; }

std::string to_string(Method m) { return m == Method::Zhang ? "zhang" : "decoupled"; }

Method method_from_string(const std::string& s) {
  if (s == "decoupled") return Method::Decoupled;
  if (s == "zhang") return Method::Zhang;
  throw InputError("--method: '" + s + "' is not decoupled or zhang");
}

std::unique_ptr<DistortionModel> make_distortion_model(const std::string& name, const std::vector<double>& params,
                                                       DistortionModel::Domain domain, const cv::Point2d& centre) {
  auto model = model_info(name).make();
  model->set_domain(domain);
  model->set_centre(centre);
  if (!params.empty()) {
    if (!model->accepts_param_count(params.size()))
      throw InputError("distortion model '" + name + "' takes " + std::to_string(model->param_names().size()) +
                       " parameters, got " + std::to_string(params.size()));
    model->set_params(params);
  }
  return model;
}

}  // namespace decal

#include "core/camera/registry.h"

#include <algorithm>

#include "core/camera/division.h"
#include "core/camera/double_sphere.h"
#include "core/camera/eucm.h"
#include "core/camera/kannala_brandt.h"
#include "core/camera/kannala_brandt_prism.h"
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

ModelInfo entry(std::string name, std::string summary, std::string valid_domain,
                std::function<std::unique_ptr<DistortionModel>()> make) {
  ModelInfo m;
  m.name = std::move(name);
  m.summary = std::move(summary);
  m.valid_domain = std::move(valid_domain);
  m.make = std::move(make);
  return m;
}

std::vector<ModelInfo> build_registry() {
  const std::string monotonic = "the radii where r f(r) increases";
  return {
      entry("division", "Fitzgibbon's division model about a centre, 1-3 coefficients",
            "the disc about the centre where the map stays one-to-one", factory<DivisionModel>()),
      entry("rational", "Claus-Fitzgibbon rational function (3x6 lifting) about a fixed centre",
            "the disc about the centre where no ray folds", factory<RationalModel>()),
      entry("poly-r2", "radial polynomial 1 + k1 r^2", monotonic, factory<PolyR2Model>()),
      entry("poly-r2-r4", "radial polynomial 1 + k1 r^2 + k2 r^4", monotonic, factory<PolyR2R4Model>()),
      entry("poly-r-r2", "radial polynomial 1 + k1 r + k2 r^2 (analytic inverse)", monotonic, factory<PolyRR2Model>()),
      entry("opencv8", "OpenCV's rational model k1 k2 p1 p2 k3 k4 k5 k6 (normalized coordinates)",
            "where 1 + k4 r^2 + k5 r^4 + k6 r^6 > 0", factory<OpenCV8Model>()),
      entry("kannala-brandt", "Kannala-Brandt fisheye k1 k2 k3 k4 (OpenCV's cv::fisheye, normalized coordinates)",
            "rays where theta_d(theta) increases, at and past 90 degrees too", factory<KannalaBrandtModel>()),
      entry("kannala-brandt-prism",
            "Kannala-Brandt on rays plus decentring p1 p2 and thin-prism s1..s4 terms in the fisheye plane "
            "(not radial about one centre)",
            "kannala-brandt's rays where the non-radial step stays near the identity (det > 1/4)",
            factory<KannalaBrandtPrismModel>()),
      entry("double-sphere", "Usenko-Demmel-Cremers double sphere xi alpha (normalized coordinates, on rays)",
            "xi in [-1, 1], alpha in [0, 1]; rays with z > -w2 |X| (past 90 degrees when w2 > 0)",
            factory<DoubleSphereModel>()),
      entry("eucm", "Khomenko et al. enhanced unified camera model alpha beta (normalized coordinates, on rays)",
            "alpha in [0, 1], beta > 0; rays with z > -w d (past 90 degrees for alpha > 0)", factory<EucmModel>()),
  };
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

std::string opencv_coefficients_model() { return "opencv8"; }

std::string projective_correction_model() { return "division"; }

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

#include "core/camera/model.h"

#include <map>

#include "core/error.h"

namespace decal {
namespace {
std::map<std::string, DistortionFactory>& registry() {
  static std::map<std::string, DistortionFactory> r;  // sorted: deterministic listing
  return r;
}
}  // namespace

std::string to_string(DistortionModel::Domain d) {
  return d == DistortionModel::Domain::Pixel ? "pixel" : "normalized";
}

DistortionModel::Domain domain_from_string(const std::string& s) {
  if (s == "pixel") return DistortionModel::Domain::Pixel;
  if (s == "normalized") return DistortionModel::Domain::Normalized;
  throw InputError("unknown distortion domain '" + s + "' (expected pixel or normalized)");
}

bool register_distortion_model(const std::string& name, DistortionFactory factory) {
  registry()[name] = std::move(factory);
  return true;
}

std::vector<std::string> distortion_model_names() {
  std::vector<std::string> names;
  for (const auto& kv : registry()) names.push_back(kv.first);
  return names;
}

std::unique_ptr<DistortionModel> make_distortion_model(const std::string& name,
                                                       const std::vector<double>& params,
                                                       DistortionModel::Domain domain,
                                                       const cv::Point2d& centre) {
  auto it = registry().find(name);
  if (it == registry().end()) {
    std::string known;
    for (const auto& n : distortion_model_names()) known += (known.empty() ? "" : ", ") + n;
    throw InputError("unknown distortion model '" + name + "' (known: " + known + ")");
  }
  auto model = it->second();
  model->set_domain(domain);
  model->set_centre(centre);
  if (!params.empty()) {
    if (!model->accepts_param_count(params.size()))
      throw InputError("distortion model '" + name + "' takes " +
                       std::to_string(model->param_names().size()) + " parameters, got " +
                       std::to_string(params.size()));
    model->set_params(params);
  }
  return model;
}

}  // namespace decal

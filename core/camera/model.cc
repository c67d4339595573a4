#include "core/camera/model.h"

#include "core/error.h"

namespace decal {

std::string to_string(DistortionModel::Domain d) {
  return d == DistortionModel::Domain::Pixel ? "pixel" : "normalized";
}

DistortionModel::Domain domain_from_string(const std::string& s) {
  if (s == "pixel") return DistortionModel::Domain::Pixel;
  if (s == "normalized") return DistortionModel::Domain::Normalized;
  throw InputError("unknown distortion domain '" + s + "' (expected pixel or normalized)");
}

}  // namespace decal

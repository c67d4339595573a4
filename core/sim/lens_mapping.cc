#include "core/sim/lens_mapping.h"

#include <cmath>

namespace decal {

namespace {
constexpr double kPi = 3.14159265358979323846;
}

std::string lens_name(Lens lens) {
  switch (lens) {
    case Lens::Rectilinear: return "rectilinear";
    case Lens::Stereographic: return "stereographic";
    case Lens::Equidistant: return "equidistant";
    case Lens::Equisolid: return "equisolid";
    case Lens::Orthographic: return "orthographic";
    case Lens::KannalaBrandt: return "kannala-brandt";
    case Lens::DoubleSphere: return "double-sphere";
    case Lens::DecentredFisheye: return "decentred-fisheye";
  }
  return "";
}

std::optional<Lens> lens_from_name(const std::string& name) {
  for (Lens l : all_lenses())
    if (lens_name(l) == name) return l;
  for (Lens l : {Lens::KannalaBrandt, Lens::DoubleSphere, Lens::DecentredFisheye})
    if (lens_name(l) == name) return l;
  return std::nullopt;
}

std::vector<Lens> all_lenses() {
  return {Lens::Rectilinear, Lens::Stereographic, Lens::Equidistant, Lens::Equisolid,
          Lens::Orthographic};
}

bool is_mapping_lens(Lens lens) {
  return lens != Lens::KannalaBrandt && lens != Lens::DoubleSphere && lens != Lens::DecentredFisheye;
}

double lens_max_angle(Lens lens) {
  return (lens == Lens::Rectilinear || lens == Lens::Orthographic) ? kPi / 2 : kPi;
}

std::optional<double> lens_radius(Lens lens, double f, double theta) {
  if (!(f > 0) || !std::isfinite(f) || !(theta >= 0)) return std::nullopt;
  switch (lens) {
    case Lens::Rectilinear:
      if (!(theta < kPi / 2)) return std::nullopt;
      return f * std::tan(theta);
    case Lens::Equidistant:
      if (!(theta <= kPi)) return std::nullopt;
      return f * theta;
    case Lens::Orthographic:
      if (!(theta <= kPi / 2)) return std::nullopt;
      return f * std::sin(theta);
    case Lens::Equisolid:
      if (!(theta <= kPi)) return std::nullopt;
      return 2 * f * std::sin(theta / 2);
    case Lens::Stereographic:
      if (!(theta < kPi)) return std::nullopt;
      return 2 * f * std::tan(theta / 2);
    default: return std::nullopt;
  }
}

std::optional<double> lens_angle(Lens lens, double f, double r) {
  if (!(f > 0) || !std::isfinite(f) || !(r >= 0) || !std::isfinite(r)) return std::nullopt;
  const double u = r / f;
  switch (lens) {
    case Lens::Rectilinear: return std::atan(u);
    case Lens::Equidistant:
      if (!(u <= kPi)) return std::nullopt;
      return u;
    case Lens::Orthographic:
      if (!(u <= 1)) return std::nullopt;
      return std::asin(u);
    case Lens::Equisolid:
      if (!(u <= 2)) return std::nullopt;
      return 2 * std::asin(u / 2);
    case Lens::Stereographic: return 2 * std::atan(u / 2);
    default: return std::nullopt;
  }
}

}  // namespace decal

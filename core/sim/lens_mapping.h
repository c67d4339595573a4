// Lens mapping functions of Ricolfe-Viala et al. 2013 (seed 1), eq. 22-26: the distance r
// on the image plane of the image of a ray with incidence angle theta from the optical axis,
// for a lens of focal length f (r and f in the same unit, pixels in decal):
//
//   rectilinear    r = f tan(theta)          eq. 22   theta in [0, pi/2)   r in [0, inf)
//   equidistant    r = f theta               eq. 23   theta in [0, pi]     r in [0, f pi]
//   orthographic   r = f sin(theta)          eq. 24   theta in [0, pi/2]   r in [0, f]
//   equisolid      r = 2 f sin(theta/2)      eq. 25   theta in [0, pi]     r in [0, 2f]
//   stereographic  r = 2 f tan(theta/2)      eq. 26   theta in [0, pi)     r in [0, inf)
//
// theta is an incidence angle, so theta > pi is meaningless for every lens. Each mapping is
// strictly increasing on its theta domain, so the inverse r -> theta is unique. All five agree
// to first order at theta = 0 (r ~ f theta), which is why f is "the" focal length of each.
#pragma once
#include <optional>
#include <string>
#include <vector>

namespace decal {

// The five mapping lenses, and three lens laws with coefficients that are not mappings of
// theta alone (core/sim/true_lens.h): lens_radius / lens_angle know only the five.
enum class Lens {
  Rectilinear, Stereographic, Equidistant, Equisolid, Orthographic, KannalaBrandt, DoubleSphere, DecentredFisheye
};

// "rectilinear" | "stereographic" | "equidistant" | "equisolid" | "orthographic" |
// "kannala-brandt" | "double-sphere" | "decentred-fisheye"
std::string lens_name(Lens lens);
// Inverse of lens_name; std::nullopt for any other text.
std::optional<Lens> lens_from_name(const std::string& name);
// The five mapping lenses (eq. 22-26).
std::vector<Lens> all_lenses();
bool is_mapping_lens(Lens lens);

// Forward mapping theta -> r (eq. 22-26 above). std::nullopt when theta is outside the
// lens's theta domain (including theta < 0, NaN), f <= 0 or the lens is not a mapping lens.
std::optional<double> lens_radius(Lens lens, double f, double theta);

// Inverse mapping r -> theta. std::nullopt when r is outside the lens's r range
// (including r < 0, NaN) or f <= 0:
//   rectilinear atan(r/f); equidistant r/f; orthographic asin(r/f);
//   equisolid 2 asin(r/2f); stereographic 2 atan(r/2f).
std::optional<double> lens_angle(Lens lens, double f, double r);

// The largest incidence angle the lens images (the supremum of its theta domain):
// pi/2 for rectilinear and orthographic, pi for the others.
double lens_max_angle(Lens lens);

}  // namespace decal

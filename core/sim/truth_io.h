// truth.yaml of `decal simulate`: everything the simulator knows, for tests and the accuracy
// benchmark. Written with cv::FileStorage (%YAML:1.0, doubles as %.16e, so values read back
// bit-exactly), atomically. Keys:
//   generator             the generating command line (without --out) and seed
//   seed                  the seed, as a string (a uint32 does not fit FileStorage's int)
//   lens                  rectilinear | stereographic | equidistant | equisolid | orthographic |
//                         kannala-brandt | double-sphere
//   image_width, image_height
//   fx, fy, cx, cy, skew  pixels; camera_matrix 3x3 = [fx skew cx; 0 fy cy; 0 0 1]
//   distortion_center     1x2 (u, v) pixels, the centre c of core/sim/lens_camera.h
//   board_width, board_height, square_size (0 for an object-points board), length_unit,
//   object_points         (W*H)x3 in length_unit, board order
//   noise_px, outlier_fraction, min_tilt_deg, max_tilt_deg, margin_px
//   only when used: board_warp [kx, ky]; kb_coefficients [k1, k2, k3, k4] (kannala-brandt,
//   decentred-fisheye); decentring [p1, p2] and thin_prism [s1, s2, s3, s4] (decentred-fisheye);
//   double_sphere [xi, alpha]; tangential [p1, p2]; max_incidence_deg; partial_fraction
//   With fx fy cx cy skew and distortion_center these give the true lens exactly:
//   Truth::sim.spec.true_lens() (core/sim/true_lens.h) projects any ray and unprojects any pixel.
//   train_views, test_views   sequences of maps, one per view:
//     name, rvec 1x3, tvec 1x3 (cam_from_board, OpenCV convention, length_unit), tilt_deg,
//     ideal_px (W*H)x2 = K x (pin-hole pixel), distorted_px (W*H)x2 = noise-free lens pixel,
//     outliers (W*H)x1 int (1 = moved as a gross outlier; all 0 in test views),
//     present (W*H)x1 int, only in a view with a missing corner (0 = missing: `- - -` in the
//     .vnl; its ideal_px is .nan behind the camera, its distorted_px .nan beyond the lens's reach)
// The observed (noisy) corners are in corners.vnl / test-corners.vnl, not here.
#pragma once
#include <string>

#include "core/sim/simulate.h"

namespace decal {

struct Truth {
  std::string generator;
  Simulation sim;  // views' `observed` is empty when read back
};

std::string format_truth_yaml(const Simulation& sim, const std::string& generator);
// format + write_file_atomic
void write_truth(const std::string& path, const Simulation& sim, const std::string& generator);
// Throws InputError("PATH: problem") for a missing file, key or a malformed matrix.
Truth read_truth(const std::string& path);

}  // namespace decal

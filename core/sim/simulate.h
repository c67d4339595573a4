// Ground-truth simulator (`decal simulate`): synthetic chessboard observations of a camera
// with a known K, lens mapping and distortion centre, set up like Ricolfe-Viala 2013 §IV-A
// (stereographic lens, f = 750 px, 640x480, 11x15 board of 19.8 mm, 15 training + 5 test views,
// principal point and distortion centre apart). The camera model is core/sim/lens_camera.h.
//
// Board poses (cam_from_board, board points on Z = 0), drawn per view by rejection until every
// condition holds (at most kMaxPoseDraws draws per view, else NumericalError):
//   - rotation R = Rot(axis (cos psi, sin psi, 0), tau) Rot_z(spin): tilt tau ~ U[min_tilt_deg,
//     max_tilt_deg] (the angle between the board normal R e_z and the optical axis, so never
//     fronto-parallel), tilt direction psi ~ U[0, 360), in-plane spin ~ U[-30, 30] deg;
//   - the board faces the camera: angle between its normal and the ray to its centroid <= 75 deg;
//   - placement: views cycle through a 3x3 grid of image regions (left/centre/right x top/middle/
//     bottom, order shuffled per block of 9 views); for an edge region the board's bounding box is
//     pushed against that edge (within 5% of the image size of the margin), so the corners of the
//     image are covered; the board's size is a fraction U[0.30, 0.55] of the image diagonal
//     (bounding-box diagonal), reached by adjusting its distance along the ray through its centroid;
//   - every noise-free corner is at least margin_px inside the image [0, W-1] x [0, H-1].
// Noise: observed = distorted + noise_px * N(0,1) per coordinate, redrawn (rarely) when it would
// leave the image. Gross outliers (training views only): round(outlier_fraction * total training
// corners) distinct corners, each moved by U[5, 50] px in a uniform random direction, redrawn
// until inside the image. Test views get the same noise and no outliers.
// Wide lenses and partial boards (only when asked; none of it draws a random number otherwise):
//   - kannala-brandt / double-sphere / decentred-fisheye lenses and tangential decentring
//     (core/sim/true_lens.h);
//     their boards may reach past 90 deg off the axis (the placement works on rays);
//   - max_incidence_deg D: the lens images rays up to D off the axis (a field stop); an edge
//     region's target is pulled in to the pixel at incidence D where that is inside the image,
//     so boards reach D; corners beyond D or beyond the law's domain are missing, and a view
//     then needs at least half its corners;
//   - partial_fraction F: round(F n) views (chosen by their own stream) are drawn partly out of
//     frame: the bounding box sticks out of its region's edge (a random edge for the centre
//     region) by U[0.15, 0.5] of its size; the corners outside the image (margin included) are
//     missing; such a view has at least one missing corner and keeps at least 30 % of them,
//     spread over >= 2 rows and >= 2 columns.
// Missing corners are written `- - -` in the .vnl files; `present` marks them.
// Randomness is core/sim/portable_random.h with separate streams for training poses, test poses,
// training noise, test noise and outliers: changing --noise or --outliers leaves the poses as they
// were, changing --images leaves the test views as they were, and the same spec gives
// bit-identical results on every platform (up to libm's last-bit rounding).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/board.h"
#include "core/camera/calibration.h"
#include "core/sim/lens_camera.h"
#include "core/sim/true_lens.h"
#include "core/observations.h"

namespace decal {

struct SimulationSpec {
  Lens lens = Lens::Stereographic;
  double fx = 750, fy = 750;          // pixels
  cv::Point2d principal_point{0, 0};  // (cx, cy), pixels
  double skew = 0;                    // K(0,1), pixels
  cv::Point2d distortion_centre{0, 0};
  int image_width = 640, image_height = 480;
  Board board;
  int n_images = 15, n_test_images = 5;
  double noise_px = 0;                // Gaussian sigma per coordinate
  double outlier_fraction = 0;        // of all training corners, in [0, 1]
  std::uint32_t seed = 1;
  double min_tilt_deg = 10, max_tilt_deg = 60;
  double margin_px = 5;               // noise-free corners this far inside the image
  cv::Vec2d board_warp{0, 0};         // the physical board's bow kx, ky (core/board_warp.h),
                                      // board units; `board` stays the nominal flat one
  cv::Vec4d kb{0, 0, 0, 0};           // kannala-brandt k1..k4
  double ds_xi = 0, ds_alpha = 0.5;   // double-sphere
  cv::Vec2d tangential{0, 0};         // p1, p2 on top of any lens
  cv::Vec2d decentring{0, 0};         // decentred-fisheye: p1, p2 on the angle plane
  cv::Vec4d thin_prism{0, 0, 0, 0};   // decentred-fisheye: s1..s4 on the angle plane
  double max_incidence_deg = 0;       // field stop; 0 = the lens law's own reach
  double partial_fraction = 0;        // of the views, drawn partly out of frame

  cv::Matx33d K() const;
  LensCamera camera() const;
  TrueLens true_lens() const;
  // None of the flags above is used: the draws and files of the five mapping lenses as before.
  bool classic() const;
};

// Spec with principal point and distortion centre at the image centre ((W-1)/2, (H-1)/2), fy = fx.
SimulationSpec default_spec(Lens lens, double fx, int width, int height, const Board& board);

struct SimulatedView {
  std::string name;                  // "train-000.png", "test-000.png", ...
  Pose cam_from_board;
  double tilt_deg = 0;               // angle between board normal and optical axis
  std::vector<cv::Point2d> ideal;    // K x (pin-hole pixel), board order
  std::vector<cv::Point2d> distorted;  // noise-free lens pixel q_d
  std::vector<cv::Point2d> observed;   // distorted + noise (+ outlier displacement)
  std::vector<unsigned char> outlier;  // 1 where the corner was moved as a gross outlier
  // 1 where the corner is imaged inside the image. Where 0: observed is meaningless, ideal is
  // NaN when the point is not in front of the camera (z <= 0), distorted NaN beyond the lens's reach.
  std::vector<unsigned char> present;
  bool complete() const;             // no missing corner
};

struct Simulation {
  SimulationSpec spec;
  std::vector<SimulatedView> train, test;
};

constexpr int kMaxPoseDraws = 2000;

// Throws InputError when the spec is invalid (non-positive focal lengths, centre or principal
// point outside the image, board with < 2x2 corners, negative noise, fraction outside [0,1],
// tilt range outside [0, 89], lens coefficients out of range); NumericalError when no valid pose is found for some view.
Simulation simulate(const SimulationSpec& spec);
// simulate()'s InputError checks of the spec alone, without drawing.
void check_simulation_spec(const SimulationSpec& spec);

// The observed corners of `views` as decal Observations (weight 1; 0 where missing).
Observations observations_of(const std::vector<SimulatedView>& views, const Board& board);

}  // namespace decal

// Ground-truth rig simulator (`decal simulate --rig-spec FILE`): one chessboard seen at
// successive frames by 2-4 cameras of known extrinsics, each with its own true lens
// (core/sim/true_lens.h: the mapping lenses, kannala-brandt, double-sphere, decentring, a
// field stop), so that a rig calibration can be measured against the truth.
//
// Frames. The rig spec lists `link`s, the sets of cameras that see a frame together (default:
// all cameras); frame k belongs to link k mod (number of links). A frame's board pose is drawn
// in one camera of its link (the link's cameras take turns): a target pixel in one of 9 image
// regions (cycled, shuffled per block of 9 per camera; any region after 200 draws that the
// link's cameras do not share), the ray through it, a distance that
// makes the board's image fill U[0.30, 0.55] of the image diagonal, a rotation that turns the
// board towards the camera then tilts it by U[min_tilt, max_tilt] in a random direction and
// spins it by U[-30, 30] deg. The draw is kept when, in every camera of the link, the board
// faces the camera (normal within 75 deg of the ray to its centroid) and every corner is
// imaged at least margin_px inside the image; a partial frame (round(F n) of them, by their
// own stream) instead aims its target at the region's image edge (a random edge for the
// centre) and needs, in every link camera, at least 30 % of the corners over >= 2 rows and
// >= 2 columns, and at least one link camera missing some. Cameras outside the link do not
// see the frame (the board is occluded for them), which makes frames seen by some cameras
// only, and a camera joined to the reference only through another (links 0,1 and 1,2).
// Noise: observed = distorted + noise_px N(0, 1) per coordinate (redrawn when it would leave
// the image). Randomness: core/sim/portable_random.h, separate streams for poses, noise and
// the partial frames.
//
// Extrinsics: cameras[c].cam_from_ref maps reference coordinates into camera c's,
// X_c = R X_ref + t (board unit); the reference is camera 0 (identity). A frame's
// ref_from_board maps board points into the reference, so camera c sees board point P as
// X_c = cam_from_ref_c (ref_from_board P), the convention of core/rig/rig.h.
//
// Rig spec file: '#' comments and blank lines; one line per camera, camera 0 first,
//   camera lens=L fx=PX image-size=WxH [fy=PX] [principal-point=U,V] [skew=PX]
//          [distortion-center=U,V] [kb=K1,K2,K3,K4] [ds=XI,ALPHA] [tangential=P1,P2]
//          [max-incidence-deg=D] [rvec-deg=RX,RY,RZ] [tvec=TX,TY,TZ]
// (the keys of the single-camera flags; rvec-deg, tvec: cam_from_ref as a rotation vector in
// degrees and a translation in the board's unit; not on camera 0), and optional lines
//   link C,C,...     cameras (0-based) that see a frame together
// Outputs (core/sim/rig_sim.cc write_rig_simulation): corners.vnl with images camC-NNNN.png
// (C the camera, NNNN the frame number from 0001, so that mrcal's frame-number rule pairs
// them) and rig-truth.yaml (cv::FileStorage, doubles %.16e):
//   generator, seed, board_width, board_height, square_size, length_unit, noise_px,
//   partial_fraction, min_tilt_deg, max_tilt_deg, margin_px,
//   cameras: per camera name (camC), lens, image_width, image_height, fx, fy, cx, cy, skew,
//     camera_matrix, distortion_center, kb_coefficients, double_sphere [xi, alpha], tangential,
//     max_incidence_deg (0: the law's own reach), rvec, tvec (cam_from_ref);
//   frames: per frame id (NNNN), rvec, tvec (ref_from_board), cameras (those that see it),
//     present (per seeing camera, its number of imaged corners).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/board.h"
#include "core/sim/simulate.h"
#include "core/types.h"

namespace decal {

struct RigSimCamera {
  // The lens, K and image size (the fields of SimulationSpec that true_lens() reads).
  SimulationSpec lens;
  Pose cam_from_ref;  // identity for camera 0
};

struct RigSimSpec {
  std::vector<RigSimCamera> cameras;
  std::vector<std::vector<int>> links;  // empty: one link of every camera
  Board board;
  int n_frames = 30;
  double noise_px = 0;
  double partial_fraction = 0;
  std::uint32_t seed = 1;
  double min_tilt_deg = 10, max_tilt_deg = 50;
  double margin_px = 5;
};

struct RigSimView {
  int camera = 0;
  std::string name;                     // camC-NNNN.png
  std::vector<cv::Point2d> distorted;   // noise-free pixels, board order
  std::vector<cv::Point2d> observed;    // with noise
  std::vector<unsigned char> present;   // imaged inside the image
};

struct RigSimFrame {
  std::string id;                       // NNNN
  Pose ref_from_board;
  std::vector<RigSimView> views;        // the cameras that see it, ascending
};

struct RigSimulation {
  RigSimSpec spec;
  std::vector<RigSimFrame> frames;
};

constexpr int kMaxRigCameras = 4;

// Reads a rig spec file (format above) onto `board`. Throws InputError "FILE:LINE: problem".
RigSimSpec read_rig_spec(const std::string& path, const Board& board);

// Throws InputError for an invalid spec (camera count outside 2..4, a lens spec that
// simulate() refuses, a link naming no camera or a camera twice, a camera in no link, a
// camera no chain of links joins to camera 0); NumericalError when no valid board pose is
// found for a frame after kMaxPoseDraws draws.
RigSimulation simulate_rig(const RigSimSpec& spec);

// The observed corners of every view, frame by frame (weight 0 where missing).
Observations rig_observations(const RigSimulation& sim);

// DIR/corners.vnl and DIR/rig-truth.yaml, all or none (core/io/atomic_file.h).
void write_rig_simulation(const std::string& dir, const RigSimulation& sim, const std::string& generator);

// What a rig calibration is measured against, read back from rig-truth.yaml.
struct RigTruth {
  std::vector<Pose> cam_from_ref;        // per camera
  std::vector<cv::Size> image_sizes;     // per camera
  std::vector<std::string> frame_ids;
  std::vector<Pose> ref_from_board;      // per frame
};
// Throws InputError("PATH: problem") for a missing file or key.
RigTruth read_rig_truth(const std::string& path);

}  // namespace decal

// The floor of bench/rig_sim.sh: decal's rig calibration with the options of
// `decal calibrate --camera 'cam0-*' --camera 'cam1-*' ...` (defaults: --model auto per camera),
// its joint least squares started at the true extrinsics and board poses instead of
// rig_start's (each camera's intrinsics from its own calibration, as by default). What that
// solve reaches is the accuracy the corners and the models allow; a default run that ends
// above it started in another basin or stopped early.
// Prints per non-reference camera: "floor camC rot_deg R trans T" (R = angle of
// R_est R_true^T, T = |t_est - t_true| in the board's unit), the joint RMS and each camera's model.
// Usage: rig_sim_eval SIM_DIR   (SIM_DIR/corners.vnl and rig-truth.yaml of decal simulate --rig-spec)
#include <cmath>
#include <cstdio>
#include <exception>
#include <string>

#include <opencv2/calib3d.hpp>
#include <opencv2/core/persistence.hpp>

#include "core/board.h"
#include "core/calibrate/options.h"
#include "core/io/corners_io.h"
#include "core/rig/calibrate_rig.h"
#include "core/rig/rig_frames.h"
#include "core/rig/rig_start.h"
#include "core/sim/rig_sim.h"

using namespace decal;

namespace {

void print_errors(const char* label, const Rig& rig, const RigTruth& truth) {
  for (size_t c = 1; c < rig.cameras.size(); ++c) {
    const Pose& e = rig.cameras[c].cam_from_ref;
    const Pose& t = truth.cam_from_ref[c];
    cv::Matx33d Re, Rt;
    cv::Rodrigues(e.rvec, Re);
    cv::Rodrigues(t.rvec, Rt);
    cv::Vec3d d;
    cv::Rodrigues(Re * Rt.t(), d);
    std::printf("%s cam%zu rot_deg %.6f trans %.6f\n", label, c, cv::norm(d) * 180 / M_PI, cv::norm(e.tvec - t.tvec));
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: rig_sim_eval SIM_DIR\n");
    return 2;
  }
  try {
    const std::string dir = argv[1];
    const RigTruth truth = read_rig_truth(dir + "/rig-truth.yaml");
    cv::FileStorage fs(dir + "/rig-truth.yaml", cv::FileStorage::READ);
    const Board board = make_uniform_board(static_cast<int>(fs["board_width"]), static_cast<int>(fs["board_height"]),
                                           static_cast<double>(fs["square_size"]), static_cast<std::string>(fs["length_unit"]));
    const size_t nc = truth.cam_from_ref.size();
    std::vector<std::string> globs;
    for (size_t c = 0; c < nc; ++c) globs.push_back("cam" + std::to_string(c) + "-*");
    CornersReadOptions ro;
    ro.warn_skipped = false;
    ro.min_corners_per_view = kMinCornersProjective;
    const Observations all = read_corners_files({dir + "/corners.vnl"}, board.width, board.height, ro);
    const RigViews rv = assign_frames(globs, split_by_globs(all, globs));

    RigCalibrateOptions o;  // as tool/calibrate_rig.cc sets them by default
    for (size_t c = 0; c < nc; ++c) {
      CalibrateOptions opt;
      opt.model = kAutoModel;
      opt.select_board_warp = true;
      validate_options(opt);
      o.cameras.push_back(opt);
    }
    o.image_sizes = truth.image_sizes;

    RigStart start;
    start.cam_from_ref = truth.cam_from_ref;
    start.parent.assign(nc, 0);
    start.parent[0] = -1;
    for (const std::string& id : rv.frame_ids) {
      size_t f = 0;
      while (f < truth.frame_ids.size() && std::stol(truth.frame_ids[f]) != std::stol(id)) ++f;
      if (f == truth.frame_ids.size()) throw std::runtime_error("frame " + id + " is not in the truth");
      start.ref_from_board.push_back(truth.ref_from_board[f]);
    }
    o.start = &start;
    const Rig floor = calibrate_rig(board, rv, o);
    print_errors("floor", floor, truth);
    std::printf("floor rms_px %.6f iterations %d\n", floor.rms, floor.iterations);
    for (size_t c = 0; c < nc; ++c) {
      const Calibration& cal = floor.cameras[c].calibration;
      std::printf("floor cam%zu model %s %s\n", c, cal.method.c_str(), cal.camera.distortion ? cal.camera.distortion->name().c_str() : "none");
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rig_sim_eval: %s\n", e.what());
    return 3;
  }
  return 0;
}

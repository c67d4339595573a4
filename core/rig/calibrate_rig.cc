#include "core/rig/calibrate_rig.h"

#include <chrono>
#include <cmath>

#include <opencv2/calib3d.hpp>

#include "core/calibrate/calibrate.h"
#include "core/calibrate/fisheye_fit.h"
#include "core/calibrate/heldout.h"
#include "core/calibrate/method_policy.h"
#include "core/calibrate/opencv_fit.h"
#include "core/camera/registry.h"
#include "core/error.h"
#include "core/rig/epipolar.h"
#include "core/rig/rig_solve.h"
#include "core/rig/rig_start.h"

namespace decal {

namespace {

std::string frame_list(const RigViews& rv, int c) {
  std::string s;
  for (int f : rv.frames_of(c)) s += (s.empty() ? "" : " ") + rv.frame_ids[f];
  return s.empty() ? "none" : s;
}

// A loaded calibration placed on the camera's views: each pose by PnP and refinement with
// the intrinsics held.
Calibration place_fixed(Calibration cal, const Board& board, const Observations& obs) {
  cal.poses.clear();
  cal.image_names.clear();
  for (const auto& v : obs.views) {
    cal.poses.push_back(fit_view_pose(cal, board, obs, v));
    cal.image_names.push_back(v.name);
  }
  cal.board_warp = BoardWarp::for_board(board);
  cal.board_warp_refined = false;
  fill_reprojection_stats(cal, board, obs);
  return cal;
}

// The decoupled method's joint refinement moves the centre of the radial families.
bool frees_centre(const Calibration& cal) {
  if (!cal.camera.distortion || cal.method == "zhang" || !cal.camera.distortion->has_centre()) return false;
  const MethodPolicy& policy = method_policy(cal.camera.distortion->name());
  return policy.refine_jointly && policy.fit_centre;
}

bool frees_distortion(const Calibration& cal) {
  if (!cal.camera.distortion) return false;
  if (cal.method == "zhang") return true;
  return method_policy(cal.camera.distortion->name()).refine_jointly;
}

}  // namespace

Rig calibrate_rig(const Board& board, const RigViews& rv, const RigCalibrateOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  const int nc = static_cast<int>(rv.cameras.size());
  if (o.reference < 0 || o.reference >= nc)
    throw InputError("--reference " + std::to_string(o.reference) + ": the rig has cameras 0.." + std::to_string(nc - 1));
  std::vector<Calibration> cals(nc);
  std::vector<bool> fixed(nc, false);
  // Every camera's input checked before the first (slow) calibration.
  for (int c = 0; c < nc; ++c) {
    const cv::Size size = o.image_sizes[c];
    fixed[c] = c < static_cast<int>(o.fixed.size()) && o.fixed[c].has_value();
    const int views = static_cast<int>(rv.cameras[c].views.size());
    if (!fixed[c] && views < kMinRigCameraViews)
      throw InputError("camera " + rv.camera_names[c] + ": " + std::to_string(views) + " view(s) (frames " +
                       frame_list(rv, c) + "); calibrating it needs at least " + std::to_string(kMinRigCameraViews) +
                       " (or --fix-intrinsics)");
    if (fixed[c] && (o.fixed[c]->camera.image_width != size.width || o.fixed[c]->camera.image_height != size.height))
      throw InputError("--fix-intrinsics: camera " + rv.camera_names[c] + ": the calibration is for " +
                       std::to_string(o.fixed[c]->camera.image_width) + "x" + std::to_string(o.fixed[c]->camera.image_height) +
                       " images, the camera's are " + std::to_string(size.width) + "x" + std::to_string(size.height));
  }
  check_rig_connected(rv, o.reference);
  for (int c = 0; c < nc; ++c)
    cals[c] = fixed[c] ? place_fixed(*o.fixed[c], board, rv.cameras[c])
                       : calibrate(board, rv.cameras[c], o.image_sizes[c], o.cameras[c]);
  const RigStart start = o.start ? *o.start : rig_start(rv, cals, o.reference);

  RigUnknowns u;
  std::vector<bool> free_distortion(nc);
  std::vector<std::vector<std::vector<double>>> weights(nc);
  u.warp = BoardWarp::for_board(board);
  for (int c = 0; c < nc; ++c) {
    u.K.push_back(cals[c].camera.K);
    u.models.push_back(cals[c].camera.distortion);
    free_distortion[c] = frees_distortion(cals[c]);
    weights[c] = cals[c].used_weights;
    // The board's bow: estimated when a camera's own calibration estimated it (the reference's first).
    if (cals[c].board_warp_refined && (!u.refine_warp || c == o.reference)) {
      u.refine_warp = true;
      u.warp = cals[c].board_warp;
    }
  }
  u.cam_from_ref = start.cam_from_ref;
  u.ref_from_board = start.ref_from_board;
  RigSolveOptions so;
  so.reference = o.reference;
  so.fix_intrinsics = fixed;
  for (int c = 0; c < nc; ++c) so.free_centre.push_back(!fixed[c] && frees_centre(cals[c]));
  so.reject_outliers = o.reject_outliers;
  const RigSolution sol = solve_rig(board, rv, u, free_distortion, so, weights);

  Rig rig;
  rig.reference = o.reference;
  rig.frame_ids = rv.frame_ids;
  rig.ref_from_board = sol.unknowns.ref_from_board;
  rig.rms = sol.rms;
  rig.frame_rms = sol.frame_rms;
  rig.iterations = sol.iterations;
  for (int c = 0; c < nc; ++c) {
    RigCamera cam;
    cam.name = rv.camera_names[c];
    cam.cam_from_ref = sol.unknowns.cam_from_ref[c];
    cam.extrinsics_sigma = sol.extrinsics_sigma[c];
    cam.frames = rv.frames_of(c);
    cam.intrinsics_fixed = fixed[c];
    cam.rms = sol.camera_rms[c];
    cam.outliers = sol.outliers[c];
    Calibration& cal = cam.calibration;
    cal = cals[c];
    cal.camera.K = sol.unknowns.K[c];
    cal.camera.distortion = sol.unknowns.models[c];
    cal.board_warp = sol.unknowns.warp;
    cal.board_warp_refined = sol.unknowns.refine_warp;
    const Observations& used = sol.used[c];
    for (size_t v = 0; v < used.views.size(); ++v)
      cal.poses[v] = c == o.reference ? rig.ref_from_board[rv.frame_of_view[c][v]]
                                      : compose(cam.cam_from_ref, rig.ref_from_board[rv.frame_of_view[c][v]]);
    cal.per_view_outliers.assign(used.views.size(), 0);
    for (size_t v = 0; v < used.views.size(); ++v)
      for (size_t j = 0; j < used.views[v].weights.size(); ++j)
        cal.per_view_outliers[v] += rv.cameras[c].views[v].present(static_cast<int>(j)) && !used.views[v].present(static_cast<int>(j));
    fill_reprojection_stats(cal, board, used);
    if (!fixed[c]) {
      // Figures of the camera's own solve that the joint one changed are not carried over.
      cal.sigma_fxfycxcy.reset();
      cal.projection_uncertainty_px.reset();
      cal.uncertainty_map.reset();
      const OpenCVFit fit = fit_opencv8(cal, used);
      cal.opencv8 = fit.coeffs;
      cal.opencv_fit_rms_px = fit.rms_px;
      cal.opencv_fit_max_px = fit.max_px;
      cal.fisheye_fit = fit_fisheye(cal, used);
    }
    cal.calibration_time = local_time_text();
    rig.cameras.push_back(std::move(cam));
  }
  rig.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return rig;
}

Rig::CrossValidation cross_validate_rig(const Board& board, const RigViews& rv, const RigCalibrateOptions& o) {
  std::vector<int> even, odd;
  for (size_t f = 0; f < rv.frame_ids.size(); ++f) (f % 2 ? odd : even).push_back(static_cast<int>(f));
  const RigViews ev = select_frames(rv, even), od = select_frames(rv, odd);
  // A half's failure names the half.
  const auto half = [&](const RigViews& h, const char* which) {
    try {
      return calibrate_rig(board, h, o);
    } catch (const InputError& e) {
      throw InputError(std::string("--cross-validate, ") + which + " frames: " + e.what());
    } catch (const NumericalError& e) {
      throw NumericalError(std::string("--cross-validate, ") + which + " frames: " + e.what());
    }
  };
  const Rig re = half(ev, "even");
  const Rig ro = half(od, "odd");
  Rig::CrossValidation x;
  x.even_on_odd_epipolar_px = epipolar_error(re, od).rms_px;
  x.odd_on_even_epipolar_px = epipolar_error(ro, ev).rms_px;
  for (size_t c = 0; c < re.cameras.size(); ++c) {
    if (static_cast<int>(c) == o.reference) continue;
    const Pose d = compose(re.cameras[c].cam_from_ref, inverse(ro.cameras[c].cam_from_ref));
    x.rotation_deg = std::max(x.rotation_deg, cv::norm(d.rvec) * 180.0 / M_PI);
    x.translation = std::max(x.translation, cv::norm(re.cameras[c].cam_from_ref.tvec - ro.cameras[c].cam_from_ref.tvec));
  }
  return x;
}

}  // namespace decal

#include "core/calibrate/heldout.h"

#include <cmath>

#include <opencv2/calib3d.hpp>

#include "core/calibrate/outliers.h"
#include "core/error.h"
#include "core/solve/refine_lm.h"

namespace decal {

namespace {

// The rotation taking unit vector m onto the optical axis (0, 0, 1).
cv::Matx33d turn_onto_axis(const cv::Vec3d& m) {
  const cv::Vec3d z(0, 0, 1);
  const cv::Vec3d axis = m.cross(z);
  const double s = cv::norm(axis), c = m.dot(z);
  if (s < 1e-12) return c > 0 ? cv::Matx33d::eye() : cv::Matx33d(1, 0, 0, 0, -1, 0, 0, 0, -1);
  cv::Matx33d R;
  cv::Rodrigues(axis * (std::atan2(s, c) / s), R);
  return R;
}

// Every view's pose with the intrinsics and the bow fixed; per-view stats and used weights filled.
Calibration fit_poses(const Calibration& cal, const Board& board, const Observations& obs) {
  Calibration out = cal;
  out.poses.clear();
  for (const View& view : obs.views) {
    out.poses.push_back(fit_view_pose(cal, board, obs, view));
  }
  out.image_names.clear();
  for (const View& view : obs.views) out.image_names.push_back(view.name);
  fill_reprojection_stats(out, board, obs);
  return out;
}

}  // namespace

Pose fit_view_pose(const Calibration& cal, const Board& board, const Observations& obs, const View& view,
                   const LmOptions& lm) {
  std::vector<Pose> pose{pnp_on_rays(cal, board, view)};
  Observations one;
  one.width = obs.width;
  one.height = obs.height;
  one.views = {view};
  cv::Matx33d K = cal.camera.K;
  std::unique_ptr<DistortionModel> model = cal.camera.distortion ? cal.camera.distortion->clone() : nullptr;
  LmOptions o = lm;
  o.fix_intrinsics = true;
  BoardWarp warp = cal.board_warp;  // the same board
  o.board_warp = &warp;
  o.refine_board_warp = false;
  refine_lm(board, one, K, model.get(), pose, o);
  return pose[0];
}

Pose pnp_on_rays(const Calibration& cal, const Board& board, const View& view) {
  std::vector<cv::Vec3d> rays;
  std::vector<cv::Point3d> P;
  cv::Vec3d sum(0, 0, 0);
  for (int j = 0; j < board.size(); ++j) {
    if (!view.present(j)) continue;
    const auto r = cal.unproject_ray(view.points[j]);
    if (!r || !std::isfinite((*r)[0] + (*r)[1] + (*r)[2])) continue;
    rays.push_back(*r);
    P.push_back(board.points[j]);
    sum += *r;
  }
  const double n = cv::norm(sum);
  if (rays.size() < 4 || !(n > 0))
    throw NumericalError("test view " + view.name + ": fewer than 4 corners can be unprojected");
  const cv::Matx33d Rc = turn_onto_axis(sum / n);
  const double min_z = std::cos(kPnpMaxAngleDeg * CV_PI / 180.0);
  std::vector<cv::Point3d> Pf;
  std::vector<cv::Point2d> x;
  for (size_t k = 0; k < rays.size(); ++k) {
    const cv::Vec3d r = Rc * rays[k];
    if (!(r[2] > min_z)) continue;
    Pf.push_back(P[k]);
    x.emplace_back(r[0] / r[2], r[1] / r[2]);
  }
  if (Pf.size() < 4) throw NumericalError("test view " + view.name + ": fewer than 4 corners near the view's mean ray");
  cv::Vec3d rvec, tvec;
  if (!cv::solvePnP(Pf, x, cv::Matx33d::eye(), cv::noArray(), rvec, tvec, false, cv::SOLVEPNP_IPPE) &&
      !cv::solvePnP(Pf, x, cv::Matx33d::eye(), cv::noArray(), rvec, tvec, false, cv::SOLVEPNP_ITERATIVE))
    throw NumericalError("test view " + view.name + ": PnP failed");
  // Back from the turned frame: X = Rc^T (R' P + t').
  cv::Matx33d Rt;
  cv::Rodrigues(rvec, Rt);
  Pose pose;
  cv::Rodrigues(Rc.t() * Rt, pose.rvec);
  pose.tvec = Rc.t() * tvec;
  return pose;
}

HeldOut heldout_reprojection(const Calibration& cal, const Board& board, const Observations& test) {
  int present = 0;
  for (const View& v : test.views) present += v.count_present();
  if (present == 0) throw InputError("test corners: no corner to evaluate");
  const Calibration fitted = solve_with_outlier_rejection(
      board, test, [&](const Observations& o) { return fit_poses(cal, board, o); });
  const Residuals res = reprojection_residuals(fitted, board, test);
  HeldOut h;
  h.poses = fitted.poses;
  double inlier_sum = 0, all_sum = 0;
  for (size_t v = 0; v < test.views.size(); ++v)
    for (int j = 0; j < board.size(); ++j) {
      if (!test.views[v].present(j)) continue;
      if (!res[v][j]) throw NumericalError("test view " + test.views[v].name + ": a corner does not project");
      const double e2 = res[v][j]->dot(*res[v][j]);
      ++h.corners;
      all_sum += e2;
      if (fitted.used_weights[v][j] > 0) inlier_sum += e2;
      else ++h.outliers;
    }
  h.rms_all_px = std::sqrt(all_sum / h.corners);
  h.rms_px = h.inliers() > 0 ? std::sqrt(inlier_sum / h.inliers()) : NAN;
  return h;
}

}  // namespace decal

// Synthetic rigs with known cameras for the rig export and rectification tests: cameras of
// given models, poses relative to camera 0, and a 9x6 board (30 mm squares) seen by all of
// them at a few frames, its corners projected exactly (no noise).
#pragma once
#include <string>
#include <vector>

#include <opencv2/calib3d.hpp>

#include "core/camera/calibration.h"
#include "core/camera/registry.h"
#include "core/observations.h"
#include "core/rig/rig.h"

namespace decal::test {

inline Calibration rig_test_camera(const std::string& model, const std::vector<double>& params, double f,
                                   cv::Size size = {640, 480},
                                   DistortionModel::Domain domain = DistortionModel::Domain::Normalized) {
  Calibration cal;
  cal.camera.image_width = size.width;
  cal.camera.image_height = size.height;
  cal.length_unit = "mm";
  cal.board_width = 9;
  cal.board_height = 6;
  cal.square_size = 30;
  cal.camera.K = cv::Matx33d(f, 0, size.width / 2.0 - 3.5, 0, f * 1.002, size.height / 2.0 + 2.25, 0, 0, 1);
  cv::Point2d centre(0, 0);
  if (domain == DistortionModel::Domain::Pixel) centre = {cal.camera.K(0, 2) + 1.5, cal.camera.K(1, 2) - 2.0};
  if (!model.empty()) cal.camera.distortion = make_distortion_model(model, params, domain, centre);
  if (cal.camera.distortion)
    if (const auto c = cal.camera.distortion->opencv8_equivalent()) cal.opencv8 = *c;
  return cal;
}

// The board's corners in its own frame (mm), row-major.
inline std::vector<cv::Point3d> rig_test_board() {
  std::vector<cv::Point3d> p;
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 9; ++c) p.emplace_back(30.0 * c, 30.0 * r, 0);
  return p;
}

// Board poses in camera 0's frame, 0.6 to 1.2 m ahead, tilted, the board centred near the axis
// at an offset `across` (mm, to the side of the cameras' mean centre).
inline std::vector<Pose> rig_test_frames(double across = 60) {
  std::vector<Pose> poses;
  const double tilt[5][3] = {{0.1, -0.2, 0.05}, {-0.3, 0.1, 0.0}, {0.2, 0.35, -0.1}, {0.0, -0.4, 0.2}, {0.35, 0.05, 0.3}};
  for (int i = 0; i < 5; ++i) {
    Pose p;
    p.rvec = cv::Vec3d(tilt[i][0], tilt[i][1], tilt[i][2]);
    cv::Matx33d R;
    cv::Rodrigues(p.rvec, R);
    const cv::Vec3d centre(across - 40.0 * (i - 2), 15.0 * (i - 2), 600.0 + 150.0 * i);
    p.tvec = centre - R * cv::Vec3d(120, 75, 0);
    poses.push_back(p);
  }
  return poses;
}

// Camera k's view of the board at each frame (corners it does not project are missing).
inline std::vector<View> rig_test_views(const Rig& rig, int k) {
  std::vector<View> views;
  const auto board = rig_test_board();
  cv::Matx33d Rc;
  cv::Rodrigues(rig.cameras[k].cam_from_ref.rvec, Rc);
  for (size_t f = 0; f < rig.ref_from_board.size(); ++f) {
    View v;
    v.name = rig.cameras[k].name + "-" + std::to_string(10 + f) + ".png";
    cv::Matx33d Rb;
    cv::Rodrigues(rig.ref_from_board[f].rvec, Rb);
    for (const auto& P : board) {
      const cv::Vec3d X = Rc * (Rb * cv::Vec3d(P.x, P.y, P.z) + rig.ref_from_board[f].tvec) + rig.cameras[k].cam_from_ref.tvec;
      const auto q = rig.cameras[k].calibration.project(cv::Point3d(X[0], X[1], X[2]));
      const bool in = q && q->x >= 0 && q->y >= 0 && q->x <= rig.cameras[k].calibration.camera.image_width - 1 &&
                      q->y <= rig.cameras[k].calibration.camera.image_height - 1;
      v.points.push_back(in ? *q : cv::Point2d(0, 0));
      v.weights.push_back(in ? 1.0 : 0.0);
    }
    views.push_back(v);
  }
  return views;
}

inline Observations rig_test_observations(const Rig& rig, int k) {
  Observations o;
  o.width = 9;
  o.height = 6;
  o.views = rig_test_views(rig, k);
  return o;
}

// A rig of `cams`: camera 0 the reference, camera i > 0 at `baseline` mm to the right of the
// previous one (X_i = R X_ref + T with T along -x), slightly rotated.
inline Rig rig_test_rig(const std::vector<Calibration>& cams, double baseline = 120) {
  Rig rig;
  for (size_t i = 0; i < cams.size(); ++i) {
    RigCamera c;
    c.name = "cam" + std::to_string(i);
    c.calibration = cams[i];
    if (i > 0) {
      c.cam_from_ref.rvec = cv::Vec3d(0.01 * i, -0.02 * i, 0.015);
      cv::Matx33d R;
      cv::Rodrigues(c.cam_from_ref.rvec, R);
      const cv::Vec3d centre(baseline * i, 3.0 * i, -2.0 * i);  // in the reference frame
      c.cam_from_ref.tvec = -(R * centre);
    }
    rig.cameras.push_back(c);
  }
  rig.ref_from_board = rig_test_frames();
  for (size_t f = 0; f < rig.ref_from_board.size(); ++f) rig.frame_ids.push_back(std::to_string(10 + f));
  return rig;
}

}  // namespace decal::test

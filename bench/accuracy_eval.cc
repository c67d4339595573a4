// accuracy_eval: one row of the accuracy table of docs/results.md for one calibrated model against the
// simulator's truth (core/sim/truth_io.h). Used by bench/accuracy.sh for every tool, so that every
// tool is scored by the same code.
//
//   accuracy_eval --truth truth.yaml --model MODEL --test-corners test-corners.vnl --label NAME
//                 [--poses POSES.txt] [--header]
// MODEL is decal's YAML (its extrinsic_parameters are the training poses unless --poses is
// given) or an mrcal .cameramodel (any lens model libmrcal projects; --poses required).
// POSES.txt: '#' comments, then "IMAGE_NAME rx ry rz tx ty tz" (cam_from_board, OpenCV
// convention, the board's length unit), one line per training view.
//
// Printed (a markdown table row):
//   |dfx| |dfy| |dcx| |dcy|   model's core fx fy cx cy minus truth (px)
//   pose t, pose R            mean over training views of |t - t_true| (length unit) and of the
//                             angle of R R_true^T (deg)
//   test vs noise-free        RMS over all test corners of |q(model, pose_pnp, P) - q_truth_noise_free|
//                             with each test pose fitted by Levenberg-Marquardt on the pixel
//                             error to the observed (noisy) test corners, intrinsics fixed
//                             (start: PnP on the model's unprojected rays)
//   test vs observed          the same fit's RMS against the observed test corners
//   train vs observed         RMS of the training corners (corners.vnl next to the truth, or
//                             --corners) against the model with the tool's own training poses
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>

#include <Eigen/Dense>
#include <opencv2/calib3d.hpp>

#include "core/io/calibration_yaml.h"
#include "core/io/corners_io.h"
#include "core/error.h"
#include "core/sim/truth_io.h"
#include "validate/projector.h"

using namespace decal;

namespace {

struct PoseFit {
  Pose pose;
  bool ok = false;
};

cv::Vec3d transform(const Pose& p, const cv::Point3d& P) {
  cv::Matx33d R;
  cv::Rodrigues(p.rvec, R);
  return R * cv::Vec3d(P.x, P.y, P.z) + p.tvec;
}

// residuals q(pose, P_i) - obs_i; false where the model cannot project
bool residuals(const Projector& m, const Pose& p, const std::vector<cv::Point3d>& P,
               const std::vector<cv::Point2d>& obs, Eigen::VectorXd& r) {
  r.resize(2 * P.size());
  for (size_t i = 0; i < P.size(); ++i) {
    const auto q = m.project(transform(p, P[i]));
    if (!q) return false;
    r[2 * i] = q->x - obs[i].x;
    r[2 * i + 1] = q->y - obs[i].y;
  }
  return true;
}

Pose with(const Pose& p, const Eigen::Matrix<double, 6, 1>& d) {
  Pose o = p;
  for (int k = 0; k < 3; ++k) o.rvec[k] += d[k], o.tvec[k] += d[3 + k];
  return o;
}

PoseFit fit_pose(const Projector& m, const std::vector<cv::Point3d>& P,
                 const std::vector<cv::Point2d>& obs) {
  PoseFit fit;
  std::vector<cv::Point3d> obj;
  std::vector<cv::Point2d> norm;
  for (size_t i = 0; i < P.size(); ++i) {
    const auto v = m.unproject(obs[i]);
    if (!v || !((*v)[2] > 1e-6)) continue;
    obj.push_back(P[i]);
    norm.emplace_back((*v)[0] / (*v)[2], (*v)[1] / (*v)[2]);
  }
  if (obj.size() < 6) return fit;
  cv::Mat rvec, tvec;
  if (!cv::solvePnP(obj, norm, cv::Mat::eye(3, 3, CV_64F), cv::Mat(), rvec, tvec)) return fit;
  Pose p;
  p.rvec = cv::Vec3d(rvec.at<double>(0), rvec.at<double>(1), rvec.at<double>(2));
  p.tvec = cv::Vec3d(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2));
  Eigen::VectorXd r;
  if (!residuals(m, p, P, obs, r)) return fit;
  double lambda = 1e-3, cost = r.squaredNorm();
  for (int it = 0; it < 100; ++it) {
    Eigen::MatrixXd J(r.size(), 6);
    for (int k = 0; k < 6; ++k) {  // central differences
      Eigen::Matrix<double, 6, 1> d = Eigen::Matrix<double, 6, 1>::Zero();
      const double h = k < 3 ? 1e-7 : 1e-7 * std::max(1.0, cv::norm(p.tvec));
      d[k] = h;
      Eigen::VectorXd rp, rm;
      if (!residuals(m, with(p, d), P, obs, rp) || !residuals(m, with(p, -d), P, obs, rm)) return fit;
      J.col(k) = (rp - rm) / (2 * h);
    }
    const Eigen::Matrix<double, 6, 6> JtJ = J.transpose() * J;
    const Eigen::Matrix<double, 6, 1> g = J.transpose() * r;
    bool improved = false;
    for (int tries = 0; tries < 20 && !improved; ++tries) {
      Eigen::Matrix<double, 6, 6> A = JtJ;
      A.diagonal() *= 1 + lambda;
      const Eigen::Matrix<double, 6, 1> step = -A.ldlt().solve(g);
      Eigen::VectorXd rn;
      const Pose pn = with(p, step);
      if (residuals(m, pn, P, obs, rn) && rn.squaredNorm() < cost) {
        const double gain = cost - rn.squaredNorm();
        p = pn, r = rn, cost = rn.squaredNorm(), lambda = std::max(lambda / 10, 1e-12);
        improved = true;
        if (gain < 1e-14 * std::max(cost, 1e-30)) it = 1000;
      } else {
        lambda *= 10;
      }
    }
    if (!improved) break;
  }
  fit.pose = p;
  fit.ok = true;
  return fit;
}

std::map<std::string, Pose> read_poses(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "cannot open");
  std::map<std::string, Pose> out;
  std::string line;
  long n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    std::string name;
    Pose p;
    if (!(ss >> name >> p.rvec[0] >> p.rvec[1] >> p.rvec[2] >> p.tvec[0] >> p.tvec[1] >> p.tvec[2]))
      throw InputError(path, n, "expected NAME rx ry rz tx ty tz");
    out[name] = p;
  }
  return out;
}

double rotation_angle_deg(const cv::Vec3d& a, const cv::Vec3d& b) {
  cv::Matx33d Ra, Rb;
  cv::Rodrigues(a, Ra);
  cv::Rodrigues(b, Rb);
  const cv::Matx33d D = Ra * Rb.t();
  const double c = std::max(-1.0, std::min(1.0, (cv::trace(D) - 1) / 2));
  return std::acos(c) * 180 / CV_PI;
}

}  // namespace

int main(int argc, char** argv) {
  std::map<std::string, std::string> a;
  bool header = false;
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    if (k == "--header") header = true;
    else if (k.rfind("--", 0) == 0 && i + 1 < argc) a[k.substr(2)] = argv[++i];
    else { std::cerr << "accuracy_eval: bad argument " << k << "\n"; return 2; }
  }
  try {
    for (const char* need : {"truth", "model", "test-corners", "label"})
      if (!a.count(need)) throw InputError(std::string("accuracy_eval: missing --") + need);
    const Truth truth = read_truth(a["truth"]);
    const SimulationSpec& s = truth.sim.spec;
    const validate::LoadedModel model = validate::load_model(a["model"]);
    std::map<std::string, Pose> poses;
    if (a.count("poses")) {
      poses = read_poses(a["poses"]);
    } else if (!model.is_cameramodel) {
      const Calibration cal = read_calibration_yaml(a["model"]);
      for (size_t k = 0; k < cal.poses.size() && k < cal.image_names.size(); ++k)
        poses[cal.image_names[k]] = cal.poses[k];
    }
    const cv::Vec4d c = model.projector->fxycxy();
    double t_sum = 0, r_sum = 0;
    int n_pose = 0;
    for (const SimulatedView& v : truth.sim.train) {
      auto it = poses.find(v.name);
      if (it == poses.end()) continue;
      t_sum += cv::norm(it->second.tvec - v.cam_from_board.tvec);
      r_sum += rotation_angle_deg(it->second.rvec, v.cam_from_board.rvec);
      ++n_pose;
    }
    CornersReadOptions opt;
    opt.min_views = 1;
    opt.warn_skipped = false;
    std::string train_path = a.count("corners") ? a["corners"] : "";
    if (train_path.empty()) {
      const std::string& tp = a["truth"];
      const size_t slash = tp.find_last_of('/');
      train_path = (slash == std::string::npos ? std::string() : tp.substr(0, slash + 1)) + "corners.vnl";
    }
    const Observations train = read_corners_vnl(train_path, s.board.width, s.board.height, opt);
    double e_train = 0;
    long n_train = 0;
    for (const View& tv : train.views) {
      auto it = poses.find(tv.name);
      if (it == poses.end()) continue;
      for (size_t i = 0; i < s.board.points.size(); ++i) {
        const auto q = model.projector->project(transform(it->second, s.board.points[i]));
        if (!q) continue;
        const cv::Point2d d = *q - tv.points[i];
        e_train += d.dot(d);
        ++n_train;
      }
    }
    const Observations test = read_corners_vnl(a["test-corners"], s.board.width, s.board.height, opt);
    double e_nf = 0, e_obs = 0;
    long n_pts = 0;
    int failed = 0;
    for (const View& tv : test.views) {
      const SimulatedView* truth_view = nullptr;
      for (const SimulatedView& v : truth.sim.test)
        if (v.name == tv.name) truth_view = &v;
      if (!truth_view) throw InputError(a["test-corners"], 0, "view " + tv.name + " not in the truth");
      const PoseFit fit = fit_pose(*model.projector, s.board.points, tv.points);
      if (!fit.ok) { ++failed; continue; }
      for (size_t i = 0; i < s.board.points.size(); ++i) {
        const auto q = model.projector->project(transform(fit.pose, s.board.points[i]));
        if (!q) { ++failed; continue; }
        const cv::Point2d dn = *q - truth_view->distorted[i], doo = *q - tv.points[i];
        e_nf += dn.dot(dn), e_obs += doo.dot(doo);
        ++n_pts;
      }
    }
    if (header) {
      std::printf("| tool | abs dfx px | abs dfy px | abs dcx px | abs dcy px | pose t %s | pose R deg | "
                  "test vs noise-free px | test vs observed px | train vs observed px |\n",
                  s.board.unit.c_str());
      std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
    }
    auto num = [](double v, bool ok) {
      char b[32];
      if (ok) std::snprintf(b, sizeof b, "%.3f", v); else std::snprintf(b, sizeof b, "n/a");
      return std::string(b);
    };
    std::printf("| %s | %.3f | %.3f | %.3f | %.3f | %s | %s | %s | %s | %s |%s\n", a["label"].c_str(),
                std::abs(c[0] - s.fx), std::abs(c[1] - s.fy), std::abs(c[2] - s.principal_point.x),
                std::abs(c[3] - s.principal_point.y), num(t_sum / std::max(n_pose, 1), n_pose > 0).c_str(),
                num(r_sum / std::max(n_pose, 1), n_pose > 0).c_str(),
                num(std::sqrt(e_nf / std::max(n_pts, 1L)), n_pts > 0).c_str(),
                num(std::sqrt(e_obs / std::max(n_pts, 1L)), n_pts > 0).c_str(),
                num(std::sqrt(e_train / std::max(n_train, 1L)), n_train > 0).c_str(),
                failed ? (" " + std::to_string(failed) + " test fits/points failed").c_str() : "");
    return 0;
  } catch (const InputError& e) {
    std::cerr << "accuracy_eval: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "accuracy_eval: " << e.what() << "\n";
    return 3;
  }
}

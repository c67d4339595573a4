#include "core/rig/rig_start.h"

#include <algorithm>

#include <Eigen/Dense>
#include <Eigen/SVD>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include "core/error.h"

namespace decal {

namespace {

Eigen::Matrix3d rotation(const cv::Vec3d& rvec) {
  cv::Matx33d R;
  cv::Rodrigues(rvec, R);
  Eigen::Matrix3d E;
  cv::cv2eigen(R, E);
  return E;
}

cv::Vec3d rvec_of(const Eigen::Matrix3d& R) {
  cv::Matx33d Rc;
  cv::eigen2cv(R, Rc);
  cv::Vec3d r;
  cv::Rodrigues(Rc, r);
  return r;
}

Eigen::Matrix3d project_to_so3(const Eigen::Matrix3d& M) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  D(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1 : 1;
  return svd.matrixU() * D * svd.matrixV().transpose();
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

Pose compose(const Pose& a, const Pose& b) {
  cv::Matx33d Ra, Rb;
  cv::Rodrigues(a.rvec, Ra);
  cv::Rodrigues(b.rvec, Rb);
  Pose out;
  cv::Rodrigues(Ra * Rb, out.rvec);
  out.tvec = Ra * b.tvec + a.tvec;
  return out;
}

Pose inverse(const Pose& a) {
  cv::Matx33d R;
  cv::Rodrigues(a.rvec, R);
  Pose out;
  out.rvec = -a.rvec;
  out.tvec = -(R.t() * a.tvec);
  return out;
}

Pose average_poses(const std::vector<Pose>& poses) {
  if (poses.empty()) throw NumericalError("average_poses: no pose");
  std::vector<Eigen::Matrix3d> Rs;
  for (const auto& p : poses) Rs.push_back(rotation(p.rvec));
  // Chordal L1 mean by Weiszfeld from the chordal L2 mean.
  Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();
  for (const auto& R : Rs) sum += R;
  Eigen::Matrix3d mean = project_to_so3(sum);
  for (int it = 0; it < 50; ++it) {
    Eigen::Matrix3d num = Eigen::Matrix3d::Zero();
    double den = 0;
    for (const auto& R : Rs) {
      const double d = std::max((R - mean).norm(), 1e-12);
      num += R / d;
      den += 1 / d;
    }
    const Eigen::Matrix3d next = project_to_so3(num / den);
    const double moved = (next - mean).norm();
    mean = next;
    if (moved < 1e-14) break;
  }
  Pose out;
  out.rvec = rvec_of(mean);
  for (int k = 0; k < 3; ++k) {
    std::vector<double> t;
    for (const auto& p : poses) t.push_back(p.tvec[k]);
    out.tvec[k] = median(t);
  }
  return out;
}

void check_rig_connected(const RigViews& rv, int reference) {
  const int nc = static_cast<int>(rv.cameras.size());
  std::vector<bool> joined(nc, false);
  joined[reference] = true;
  for (bool grew = true; grew;) {
    grew = false;
    for (int f = 0; f < static_cast<int>(rv.frame_ids.size()); ++f) {
      bool any = false;
      for (int c = 0; c < nc; ++c) any |= joined[c] && rv.view_at(c, f) >= 0;
      if (!any) continue;
      for (int c = 0; c < nc; ++c)
        if (!joined[c] && rv.view_at(c, f) >= 0) joined[c] = grew = true;
    }
  }
  for (int j = 0; j < nc; ++j) {
    if (joined[j]) continue;
    std::string frames;
    for (int f : rv.frames_of(j)) frames += (frames.empty() ? "" : " ") + rv.frame_ids[f];
    throw InputError("camera " + rv.camera_names[j] + " shares no frame with camera " + rv.camera_names[reference] +
                     " or a camera joined to it (its frames: " + frames + ")");
  }
}

RigStart rig_start(const RigViews& rv, const std::vector<Calibration>& cals, int reference) {
  const int nc = static_cast<int>(rv.cameras.size());
  const int nf = static_cast<int>(rv.frame_ids.size());
  // Shared frames of every pair.
  std::vector<std::vector<std::vector<int>>> shared(nc, std::vector<std::vector<int>>(nc));
  for (int f = 0; f < nf; ++f)
    for (int i = 0; i < nc; ++i)
      for (int j = 0; j < nc; ++j)
        if (i != j && rv.view_at(i, f) >= 0 && rv.view_at(j, f) >= 0) shared[i][j].push_back(f);
  RigStart s;
  s.cam_from_ref.assign(nc, Pose{});
  s.parent.assign(nc, -1);
  std::vector<bool> joined(nc, false);
  joined[reference] = true;
  // Prim: repeatedly join the unjoined camera with most frames shared with a joined one.
  for (int added = 1; added < nc; ++added) {
    int best_i = -1, best_j = -1;
    size_t best = 0;
    for (int i = 0; i < nc; ++i)
      for (int j = 0; j < nc; ++j)
        if (joined[i] && !joined[j] && shared[i][j].size() > best) {
          best = shared[i][j].size();
          best_i = i;
          best_j = j;
        }
    if (best_j < 0) check_rig_connected(rv, reference);
    std::vector<Pose> rel;
    for (int f : shared[best_i][best_j]) {
      const Pose& pi = cals[best_i].poses[rv.view_at(best_i, f)];
      const Pose& pj = cals[best_j].poses[rv.view_at(best_j, f)];
      rel.push_back(compose(pj, inverse(pi)));
    }
    s.cam_from_ref[best_j] = compose(average_poses(rel), s.cam_from_ref[best_i]);
    s.parent[best_j] = best_i;
    joined[best_j] = true;
  }
  s.ref_from_board.resize(nf);
  for (int f = 0; f < nf; ++f) {
    int best_c = -1, most = -1;
    for (int c = 0; c < nc; ++c) {
      const int v = rv.view_at(c, f);
      if (v >= 0 && rv.cameras[c].views[v].count_present() > most) {
        most = rv.cameras[c].views[v].count_present();
        best_c = c;
      }
    }
    s.ref_from_board[f] = compose(inverse(s.cam_from_ref[best_c]), cals[best_c].poses[rv.view_at(best_c, f)]);
  }
  return s;
}

}  // namespace decal

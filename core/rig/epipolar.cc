#include "core/rig/epipolar.h"

#include <cmath>

#include <opencv2/calib3d.hpp>

#include "core/error.h"
#include "core/rig/rig_start.h"

namespace decal {

EpipolarError epipolar_error(const Rig& rig, const RigViews& test) {
  const int nc = static_cast<int>(rig.cameras.size());
  const int nf = static_cast<int>(test.frame_ids.size());
  EpipolarError out;
  out.frame_rms_px.assign(nf, 0);
  double sse = 0;
  for (int f = 0; f < nf; ++f) {
    double fsse = 0;
    int fn = 0;
    for (int i = 0; i < nc; ++i)
      for (int j = i + 1; j < nc; ++j) {
        const int vi = test.view_at(i, f), vj = test.view_at(j, f);
        if (vi < 0 || vj < 0) continue;
        const Pose rel = compose(rig.cameras[j].cam_from_ref, inverse(rig.cameras[i].cam_from_ref));
        cv::Matx33d R;
        cv::Rodrigues(rel.rvec, R);
        const View& a = test.cameras[i].views[vi];
        const View& b = test.cameras[j].views[vj];
        const double fx = rig.cameras[j].calibration.camera.K(0, 0);
        for (size_t k = 0; k < a.weights.size() && k < b.weights.size(); ++k) {
          if (!a.present(static_cast<int>(k)) || !b.present(static_cast<int>(k))) continue;
          const auto ui = rig.cameras[i].calibration.unproject_ray(a.points[k]);
          const auto uj = rig.cameras[j].calibration.unproject_ray(b.points[k]);
          if (!ui || !uj) continue;
          const cv::Vec3d n = rel.tvec.cross(R * *ui);
          const double nn = cv::norm(n), nu = cv::norm(*uj);
          if (!(nn > 0 && nu > 0)) continue;
          const double e = fx * std::asin(std::min(1.0, std::fabs(n.dot(*uj)) / (nn * nu)));
          fsse += e * e;
          ++fn;
        }
      }
    if (fn) out.frame_rms_px[f] = std::sqrt(fsse / fn);
    sse += fsse;
    out.corners += fn;
  }
  if (out.corners == 0) throw NumericalError("epipolar error: no corner is seen by two cameras in the test frames");
  out.rms_px = std::sqrt(sse / out.corners);
  return out;
}

}  // namespace decal

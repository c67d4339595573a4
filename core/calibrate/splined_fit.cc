#include "core/calibrate/splined_fit.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "core/plugin.h"

namespace decal {

namespace {
constexpr int kGrid = 41;            // as the OpenCV-8 fit's observed region
constexpr double kRoundTripPx = 1e-3;  // a sample's ray must project back to its pixel
constexpr double kMarginU = 1.02;     // the knot grid's reach past the farthest sample
}  // namespace

std::string SplinedConfig::lensmodel() const {
  return "LENSMODEL_SPLINED_STEREOGRAPHIC_order=" + std::to_string(order) + "_Nx=" + std::to_string(nx) +
         "_Ny=" + std::to_string(ny) + "_fov_x_deg=" + std::to_string(fov_x_deg);
}

std::vector<RaySample> observed_ray_samples(const Calibration& cal, const Observations& obs, int stride) {
  std::vector<cv::Point2f> pts;
  for (const auto& v : obs.views)
    for (size_t i = 0; i < v.points.size(); ++i)
      if (v.present(static_cast<int>(i)))
        pts.emplace_back(static_cast<float>(v.points[i].x), static_cast<float>(v.points[i].y));
  std::vector<RaySample> out;
  if (pts.size() < 3) return out;
  std::vector<cv::Point2f> hull;
  cv::convexHull(pts, hull);
  const cv::Rect2f box = cv::boundingRect(hull);
  std::vector<cv::Point2d> cand;
  for (int j = 0; j < kGrid; j += stride)
    for (int i = 0; i < kGrid; i += stride) {
      const cv::Point2d q(box.x + box.width * i / (kGrid - 1.0), box.y + box.height * j / (kGrid - 1.0));
      if (cv::pointPolygonTest(hull, cv::Point2f(float(q.x), float(q.y)), false) >= 0) cand.push_back(q);
    }
  for (const auto& p : hull) cand.emplace_back(p.x, p.y);
  for (const auto& q : cand) {
    const auto ray = cal.unproject_ray(q);
    if (!ray) continue;
    const auto back = cal.project(cv::Point3d((*ray)[0], (*ray)[1], (*ray)[2]));
    if (back && cv::norm(*back - q) <= kRoundTripPx) out.push_back({q, *ray});
  }
  return out;
}

SplinedConfig splined_config_for(const std::vector<RaySample>& samples, int nx) {
  if (samples.empty()) throw NumericalError("splined fit: no usable sample in the observed region");
  double ux = 0, uy = 0;
  for (const auto& s : samples) {
    const double k = 2 / (cv::norm(s.ray) + s.ray[2]);  // stereographic: u = 2 (X, Y) / (|X| + Z)
    ux = std::max(ux, std::abs(k * s.ray[0]));
    uy = std::max(uy, std::abs(k * s.ray[1]));
  }
  if (!std::isfinite(ux) || !std::isfinite(uy))
    throw NumericalError("splined fit: a sample looks straight back (180 degrees off the axis)");
  SplinedConfig c;
  c.nx = nx;
  // At most 2 Nx rows: a region more than twice as tall as wide widens the grid instead.
  const double reach = std::max(ux, uy * (nx - 3) / (2 * nx - 3)) * kMarginU;
  const double fov = 4 * std::atan(std::max(reach, 1e-3) / 2) * 180 / M_PI;
  c.fov_x_deg = static_cast<int>(std::ceil(fov));
  if (c.fov_x_deg > 359) throw NumericalError("splined fit: the observed region spans 360 degrees");
  const double u_edge = 2 * std::tan(c.fov_x_deg * M_PI / 180 / 4);
  const double spacing = 2 * u_edge / (nx - 3);
  c.ny = std::min(2 * nx, 3 + std::max(1, static_cast<int>(std::ceil(2 * uy * kMarginU / spacing))));
  return c;
}

SplinedReason splined_export_reason(const Calibration& cal) {
  char buf[256];
  if (cal.camera.distortion && cal.camera.distortion->sees_past_90() && cal.incidence_range_deg &&
      (*cal.incidence_range_deg)[1] >= kSplinedIncidenceDeg) {
    std::snprintf(buf, sizeof buf,
                  "the corners reach %.1f degrees off the axis (>= %g) and the native model %s sees past 90",
                  (*cal.incidence_range_deg)[1], kSplinedIncidenceDeg, cal.camera.distortion->name().c_str());
    return {SplinedReason::Kind::Incidence, buf};
  }
  const double limit = std::max(kSplinedNoiseFactor * cal.rms, 0.05);
  if (cal.opencv_fit_max_px > limit) {
    std::snprintf(buf, sizeof buf,
                  "the LENSMODEL_OPENCV8 fit's max error %.3g px over the observed region exceeds %g x the "
                  "calibration's RMS %.3g px",
                  cal.opencv_fit_max_px, kSplinedNoiseFactor, cal.rms);
    return {SplinedReason::Kind::OpenCVError, buf};
  }
  return {};
}

SplinedFit fit_splined_stereographic(const Calibration& cal, const Observations& obs) {
  SplinedFitProblem p;
  p.check = observed_ray_samples(cal, obs);
  p.fit = observed_ray_samples(cal, obs, 2);
  if (p.fit.empty()) throw NumericalError("splined fit: no usable sample in the observed region");
  p.config = splined_config_for(p.check);
  p.K = cal.camera.K;
  // libdecal_validate.so (with mrcal) is loaded only here and by `decal validate`: core/plugin.h.
  const std::string file = "libdecal_validate.so";
  std::string error;
  void* handle = open_decal_module(file, error);
  using Entry = void (*)(const SplinedFitProblem*, SplinedFit*);
  const auto entry = reinterpret_cast<Entry>(decal_module_symbol(handle, file, "decal_splined_fit_entry", error));
  if (!entry) throw InputError("--cameramodel: " + error);
  SplinedFit fit;
  entry(&p, &fit);
  return fit;
}

}  // namespace decal

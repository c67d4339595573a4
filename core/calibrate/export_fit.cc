#include "core/calibrate/export_fit.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <opencv2/calib3d.hpp>

#include "core/error.h"

namespace decal {

ReadBackError ros_read_back_error(const Calibration& cal, const std::string& model, const cv::Matx33d& K,
                                  const std::vector<double>& D, const std::vector<FitSample>& samples) {
  ReadBackError out;
  if (samples.empty()) return out;
  std::vector<cv::Point3d> rays;
  std::vector<cv::Point2d> pixels;
  for (const auto& s : samples) rays.emplace_back(s.ray.x, s.ray.y, 1.0), pixels.push_back(s.pixel);
  const cv::Mat Kmat(K), Dmat(D, true);
  std::vector<cv::Point2d> projected, undistorted;
  const bool fisheye = model == "equidistant";
  if (fisheye) {
    // image_geometry's calls, with their default iteration counts
    cv::fisheye::projectPoints(rays, projected, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), Kmat, Dmat);
    cv::fisheye::undistortPoints(pixels, undistorted, Kmat, Dmat);
  } else {
    cv::projectPoints(rays, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), Kmat, Dmat, projected);
    cv::undistortPoints(pixels, undistorted, Kmat, Dmat);
  }
  double sum = 0;
  for (size_t i = 0; i < samples.size(); ++i) {
    const double forward = cv::norm(projected[i] - pixels[i]);
    const cv::Point2d& x = undistorted[i];
    const auto back = cal.project(cv::Point3d(x.x, x.y, 1.0));
    // where the native model cannot take the rectified ray: its offset on the plane, in px
    const double inverse = back && std::isfinite(back->x) && std::isfinite(back->y)
                               ? cv::norm(*back - pixels[i])
                               : K(0, 0) * cv::norm(x - samples[i].ray);
    const double e = std::isfinite(forward) && std::isfinite(inverse) ? std::max(forward, inverse) : HUGE_VAL;
    sum += e * e;
    out.max_px = std::max(out.max_px, e);
  }
  out.rms_px = std::sqrt(sum / samples.size());
  return out;
}

RosDistortion ros_distortion(const Calibration& cal, const Observations& obs) {
  const auto samples = opencv_fit_samples(cal, obs);
  RosDistortion r;
  const auto same = cal.camera.distortion ? cal.camera.distortion->fisheye_equivalent() : std::nullopt;
  if (same) {
    r.model = "equidistant";
    r.K = cal.camera.K;
    r.D = *same;
    r.exact = true;
  } else {
    r.model = "rational_polynomial";
    r.K = cal.camera.K;
    r.D = cal.opencv8;
    r.exact = cal.camera.distortion == nullptr || bool(cal.camera.distortion->opencv8_equivalent());
  }
  const ReadBackError e = ros_read_back_error(cal, r.model, r.K, r.D, samples);
  r.rms_px = e.rms_px;
  r.max_px = e.max_px;
  if (!r.exact && cal.fisheye_fit) {  // an exact law stays, whatever image_geometry's iterations do
    const ReadBackError f = ros_read_back_error(cal, "equidistant", cal.fisheye_fit->K, cal.fisheye_fit->D, samples);
    if (f.max_px < r.max_px) {
      r.model = "equidistant";
      r.K = cal.fisheye_fit->K;
      r.D = cal.fisheye_fit->D;
      r.exact = false;
      r.rms_px = f.rms_px;
      r.max_px = f.max_px;
    }
  }
  return r;
}

namespace {

std::string native_name(const Calibration& cal) {
  return cal.camera.distortion ? cal.camera.distortion->name() : std::string("none");
}

std::string px(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

// How the figures read the export back.
std::string reading(const ExportFit& fit) { return fit.consumer == Consumer::Ros ? ", as image_geometry reads it" : ""; }

}  // namespace

std::vector<ExportFit> export_fits(const Calibration& cal, const std::optional<RosDistortion>& ros,
                                   const std::optional<CameramodelExport>& cameramodel) {
  std::vector<ExportFit> fits;
  const bool opencv_exact = cal.camera.distortion == nullptr || bool(cal.camera.distortion->opencv8_equivalent());
  const auto& ff = cal.fisheye_fit;
  const bool fisheye_exact = ff && ff->exact;
  const std::string exact_kb = "--model kannala-brandt (or --for opencv-fisheye): the fisheye keys exact";
  {
    ExportFit f{Consumer::OpenCV, "camera_matrix/distortion_coefficients", "OpenCV's rational model", opencv_exact,
                cal.opencv_fit_rms_px, cal.opencv_fit_max_px, ""};
    if (fisheye_exact)
      f.alternative = "the YAML's fisheye_camera_matrix/fisheye_distortion_coefficients (cv::fisheye, exact)";
    else if (ff && ff->max_px < f.max_px)
      f.alternative = "the YAML's fisheye_camera_matrix/fisheye_distortion_coefficients (cv::fisheye, max " +
                      px(ff->max_px) + " px), or " + exact_kb;
    else
      f.alternative = "--model opencv8 (or --for opencv): camera_matrix/distortion_coefficients exact";
    fits.push_back(f);
  }
  if (ff)
    fits.push_back({Consumer::OpenCVFisheye, "fisheye_camera_matrix/fisheye_distortion_coefficients", "cv::fisheye's law",
                    ff->exact, ff->rms_px, ff->max_px, exact_kb});
  if (ros)
    fits.push_back({Consumer::Ros, "ROS camera_info", ros->model, ros->exact, ros->rms_px, ros->max_px,
                    ros->exact ? "--model kannala-brandt (ROS equidistant, exact; image_geometry undistorts "
                                 "rational_polynomial with 5 iterations of cv::undistortPoints)"
                               : "--model kannala-brandt (or --for ros): ROS equidistant, exact"});
  if (cameramodel) {
    const bool splined = cameramodel->lensmodel.find("SPLINED") != std::string::npos;
    fits.push_back({Consumer::Mrcal, ".cameramodel", cameramodel->lensmodel, !splined && opencv_exact,
                    cameramodel->rms_px, cameramodel->max_px,
                    splined ? "--model opencv8 (or --for mrcal): LENSMODEL_OPENCV8 exact, where OpenCV's law holds the lens"
                            : "--model opencv8 (or --for mrcal): LENSMODEL_OPENCV8 exact"});
  }
  return fits;
}

bool export_worth_stating(const ExportFit& fit) { return !fit.exact || fit.max_px > 1e-3; }

bool export_misleads(const ExportFit& fit, const Calibration& cal) {
  return fit.max_px > kExportNoiseFactor * cal.rms;
}

std::string export_fit_line(const ExportFit& fit) {
  char buf[96];
  std::snprintf(buf, sizeof buf, ": RMS %.4f px, max %.4f px over the observed region", fit.rms_px, fit.max_px);
  return "export " + fit.what + " (" + (fit.exact ? "exact " : "fit ") + fit.law + reading(fit) + ")" + buf;
}

std::string export_fit_warning(const ExportFit& fit, const Calibration& cal) {
  char buf[160];
  std::snprintf(buf, sizeof buf, " is off by up to %.3g px over the observed region (> %g x the RMS %.3g px); use ",
                fit.max_px, kExportNoiseFactor, cal.rms);
  return fit.what + " (" + fit.law + (fit.exact ? " copy" : " fit") + " of decal's " + native_name(cal) + " model" +
         reading(fit) + ")" + buf + fit.alternative;
}

}  // namespace decal

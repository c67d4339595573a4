#include "core/rig/rig_yaml.h"

#include <opencv2/calib3d.hpp>

#include "core/io/atomic_file.h"

namespace decal {

namespace {

cv::Matx33d opencv_K(const Calibration& cal) {
  cv::Matx33d K = cal.camera.K;
  K(0, 1) = 0;  // OpenCV reads fx fy cx cy only
  return K;
}

cv::Mat row(const std::vector<double>& v) { return cv::Mat(v, true).reshape(1, 1); }

cv::Matx33d rotation(const Pose& p) {
  cv::Matx33d R;
  cv::Rodrigues(p.rvec, R);
  return R;
}

cv::Matx33d cross_matrix(const cv::Vec3d& t) { return {0, -t[2], t[1], t[2], 0, -t[0], -t[1], t[0], 0}; }

}  // namespace

StereoRectification rectify_pair(const Rig& rig, int other) {
  const Calibration& a = rig.cameras[rig.reference].calibration;
  const Calibration& b = rig.cameras[other].calibration;
  StereoRectification s;
  cv::Mat R1, R2, P1, P2, Q;
  cv::stereoRectify(cv::Mat(opencv_K(a)), row(a.opencv8), cv::Mat(opencv_K(b)), row(b.opencv8),
                    cv::Size(a.camera.image_width, a.camera.image_height), cv::Mat(rotation(rig.cameras[other].cam_from_ref)),
                    cv::Mat(rig.cameras[other].cam_from_ref.tvec), R1, R2, P1, P2, Q);
  s.R1 = cv::Matx33d(R1);
  s.R2 = cv::Matx33d(R2);
  s.P1 = cv::Matx34d(P1);
  s.P2 = cv::Matx34d(P2);
  s.Q = cv::Matx44d(Q);
  return s;
}

std::string format_rig_yaml(const Rig& rig) {
  cv::FileStorage fs(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
  const int nc = static_cast<int>(rig.cameras.size());
  const Calibration& ref = rig.cameras[rig.reference].calibration;
  fs << "rig_cameras" << nc;
  fs << "reference" << rig.reference;
  cv::write(fs, "length_unit", ref.length_unit);
  fs << "board_width" << ref.board_width << "board_height" << ref.board_height << "square_size" << ref.square_size;
  fs << "rms" << rig.rms;
  fs << "frames" << "[";
  for (const auto& id : rig.frame_ids) fs << id;
  fs << "]";
  fs << "frame_rms" << "[";
  for (double r : rig.frame_rms) fs << r;
  fs << "]";
  for (int c = 0; c < nc; ++c) {
    const RigCamera& cam = rig.cameras[c];
    const Calibration& cal = cam.calibration;
    fs << "cam" + std::to_string(c) << "{";
    cv::write(fs, "name", cam.name);
    fs << "image_width" << cal.camera.image_width << "image_height" << cal.camera.image_height;
    fs << "camera_matrix" << cv::Mat(cal.camera.K);
    fs << "distortion_coefficients" << row(cal.opencv8);
    fs << "opencv_fit_rms_px" << cal.opencv_fit_rms_px << "opencv_fit_max_px" << cal.opencv_fit_max_px;
    cv::write(fs, "distortion_model", cal.camera.distortion ? cal.camera.distortion->name() : std::string("none"));
    fs << "R" << cv::Mat(rotation(cam.cam_from_ref));
    fs << "T" << cv::Mat(cam.cam_from_ref.tvec);
    fs << "baseline" << rig.baseline(c);
    fs << "rms" << cam.rms << "outliers" << cam.outliers << "views" << static_cast<int>(cam.frames.size());
    fs << "intrinsics_fixed" << static_cast<int>(cam.intrinsics_fixed);
    if (cam.extrinsics_sigma) fs << "extrinsics_sigma" << cv::Mat(*cam.extrinsics_sigma);
    fs << "}";
  }
  if (nc == 2) {
    const int other = 1 - rig.reference;
    const Calibration& b = rig.cameras[other].calibration;
    const cv::Matx33d R = rotation(rig.cameras[other].cam_from_ref);
    const cv::Vec3d T = rig.cameras[other].cam_from_ref.tvec;
    const cv::Matx33d E = cross_matrix(T) * R;
    const cv::Matx33d F = opencv_K(b).inv().t() * E * opencv_K(ref).inv();
    const StereoRectification s = rectify_pair(rig, other);
    fs << "M1" << cv::Mat(opencv_K(ref)) << "D1" << row(ref.opencv8);
    fs << "M2" << cv::Mat(opencv_K(b)) << "D2" << row(b.opencv8);
    fs << "R" << cv::Mat(R) << "T" << cv::Mat(T) << "E" << cv::Mat(E) << "F" << cv::Mat(F);
    fs << "R1" << cv::Mat(s.R1) << "R2" << cv::Mat(s.R2) << "P1" << cv::Mat(s.P1) << "P2" << cv::Mat(s.P2)
       << "Q" << cv::Mat(s.Q);
  }
  if (rig.test_epipolar_rms_px) fs << "test_epipolar_rms_px" << *rig.test_epipolar_rms_px;
  if (const auto& x = rig.cross_validation) {
    fs << "cross_validation" << "{";
    fs << "even_on_odd_epipolar_px" << x->even_on_odd_epipolar_px << "odd_on_even_epipolar_px" << x->odd_on_even_epipolar_px;
    fs << "rotation_deg" << x->rotation_deg << "translation" << x->translation;
    fs << "}";
  }
  return fs.releaseAndGetString();
}

void write_rig_yaml(const std::string& path, const Rig& rig) { write_file_atomic(path, format_rig_yaml(rig)); }

}  // namespace decal

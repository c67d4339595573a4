// The distortion model interface shared by every lens-distortion family of decal.
//
// A model maps between ideal (pin-hole) and distorted 2-D points in its own domain:
//   Domain::Normalized  points are normalized image coordinates x = (X/Z, Y/Z); the
//                       camera projects q = K * distort(x). Zhang's method uses these
//                       (poly-r2, poly-r2-r4, poly-r-r2, opencv8).
//   Domain::Pixel       points are pixels; the camera projects q = distort(K * x). The
//                       decoupled method uses these (rational, division, poly-* about a
//                       distortion centre): the correction maps detected pixels q_d to
//                       corrected pixels q_o = undistort(q_d).
// distort() and undistort() return std::nullopt outside the model's valid domain
// (never a sentinel value). One direction is exact, the other is either analytic or
// iterated to better than 1e-9 (in the domain's units).
//
// Rays. A Normalized-domain model is a camera model on directions: project_ray(X) maps a
// camera-frame direction X (any length) to the distorted normalized point m, q = K m, and
// unproject_ray(m) gives the unit ray back. For most models that is X/Z through distort(),
// valid for Z > 0 only; the fisheye families (sees_past_90() true) define the map on the
// angle off the axis and hold rays at and past 90 degrees where the lens sees them (Z <= 0
// included), which no pin-hole plane can represent.
//
// Jacobians. Every model gives distort() with its analytic Jacobians in its own domain
// (Normalized or Pixel coordinates), with respect to
//   d_out_d_in      2x2   the ideal point `in`
//   d_out_d_params  2xN   the parameters, in the order of params() (N = params().size())
//   d_out_d_centre  2x2   the distortion centre (zero for models without has_centre())
// and project_ray() with its Jacobians w.r.t. the direction X (2x3) and the parameters (2xN).
// Null pointers skip a Jacobian; nullopt outside the valid domain (nothing is written then).
// core/camera/camera.h composes them with K.
//
// The list of models and what the pipeline knows about each is core/camera/registry.h.
#pragma once
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace decal {

// Most parameters of any model (rational: 18). Jacobians w.r.t. the parameters are 2 x N
// with N <= this, stored inline: no heap allocation per point in the optimisers' loops.
constexpr int kMaxDistortionParams = 18;
using Matrix2Xd = Eigen::Matrix<double, 2, Eigen::Dynamic, Eigen::ColMajor, 2, kMaxDistortionParams>;

class DistortionModel {
 public:
  enum class Domain { Normalized, Pixel };

  virtual ~DistortionModel() = default;
  virtual std::string name() const = 0;              // "rational", "poly-r2", ...
  virtual std::vector<std::string> param_names() const = 0;
  virtual std::unique_ptr<DistortionModel> clone() const = 0;

  // Parameters in the order of param_names().
  virtual std::vector<double> params() const = 0;
  virtual void set_params(const std::vector<double>& p) = 0;
  // Whether set_params accepts n parameters (models with a variable number of
  // coefficients, e.g. division with 1-3, override it; param_names() then follows).
  virtual bool accepts_param_count(size_t n) const { return n == param_names().size(); }

  // Distortion centre in the domain's coordinates (Normalized: usually (0,0)).
  virtual bool has_centre() const { return true; }
  cv::Point2d centre() const { return centre_; }
  void set_centre(const cv::Point2d& c) { centre_ = c; }

  Domain domain() const { return domain_; }
  void set_domain(Domain d) { domain_ = d; }

  // ideal -> distorted
  virtual std::optional<cv::Point2d> distort(const cv::Point2d& ideal) const = 0;
  // distorted -> ideal
  virtual std::optional<cv::Point2d> undistort(const cv::Point2d& distorted) const = 0;

  // Rays (Normalized domain; see above). The defaults go through X/Z and distort().
  virtual bool sees_past_90() const { return false; }
  virtual std::optional<cv::Point2d> project_ray(const cv::Vec3d& X) const;
  virtual std::optional<cv::Vec3d> unproject_ray(const cv::Point2d& m) const;

  // distort() with its Jacobians (see above).
  virtual std::optional<cv::Point2d> distort_with_jacobians(const cv::Point2d& in, Eigen::Matrix2d* d_out_d_in,
                                                            Matrix2Xd* d_out_d_params,
                                                            Eigen::Matrix2d* d_out_d_centre = nullptr) const = 0;
  // The same, told a point `near` expected close to the result (e.g. the detected corner
  // whose predicted ideal position is `in`): a model that inverts iteratively starts there.
  // The default ignores it.
  virtual std::optional<cv::Point2d> distort_with_jacobians_near(const cv::Point2d& in, const cv::Point2d& near,
                                                                 Eigen::Matrix2d* d_out_d_in,
                                                                 Matrix2Xd* d_out_d_params,
                                                                 Eigen::Matrix2d* d_out_d_centre) const {
    (void)near;
    return distort_with_jacobians(in, d_out_d_in, d_out_d_params, d_out_d_centre);
  }
  // project_ray() with its Jacobians w.r.t. X (2x3) and the parameters (2xN). The default goes
  // through x = X/Z and distort_with_jacobians (Z > 0); models that see past 90 degrees override it.
  virtual std::optional<cv::Point2d> project_ray_with_jacobians(const Eigen::Vector3d& X,
                                                                Eigen::Matrix<double, 2, 3>* d_out_d_X,
                                                                Matrix2Xd* d_out_d_params) const;

  // OpenCV's 8 coefficients (k1 k2 p1 p2 k3 k4 k5 k6) of exactly this map, when it has them:
  // a Normalized-domain model centred at 0 whose formula is a special case of OpenCV's.
  virtual std::optional<std::vector<double>> opencv8_equivalent() const { return std::nullopt; }
  // cv::fisheye's 4 coefficients (k1 k2 k3 k4; ROS's "equidistant") of exactly this map.
  virtual std::optional<std::vector<double>> fisheye_equivalent() const { return std::nullopt; }

 protected:
  // For set_params: throws InputError "NAME: expected N parameters, got M" or "NAME: parameters
  // must be finite".
  void require_finite_params(const std::vector<double>& p, size_t n) const;

  cv::Point2d centre_{0.0, 0.0};
  Domain domain_ = Domain::Normalized;
};

std::string to_string(DistortionModel::Domain d);                 // "normalized" | "pixel"
DistortionModel::Domain domain_from_string(const std::string& s); // throws InputError

}  // namespace decal

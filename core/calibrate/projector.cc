#include "core/calibrate/projector.h"

#include <cmath>

#include "core/error.h"

namespace decal {
namespace {

class DecalProjector : public Projector {
 public:
  explicit DecalProjector(const Calibration& cal) : cal_(cal) {}

  std::optional<cv::Point2d> project(const cv::Vec3d& v) const override {
    auto q = cal_.project(cv::Point3d(v[0], v[1], v[2]));  // nullopt behind a pin-hole camera
    if (!q || !std::isfinite(q->x) || !std::isfinite(q->y)) return std::nullopt;
    return q;
  }
  std::optional<cv::Vec3d> unproject(const cv::Point2d& q) const override {
    auto v = cal_.unproject_ray(q);
    if (!v || !std::isfinite((*v)[0]) || !std::isfinite((*v)[1]) || !std::isfinite((*v)[2])) return std::nullopt;
    return v;
  }
  cv::Size imager_size() const override { return {cal_.camera.image_width, cal_.camera.image_height}; }
  std::string lensmodel() const override {
    return "decal:" + (cal_.camera.distortion ? cal_.camera.distortion->name() : std::string("pinhole"));
  }
  cv::Vec4d fxycxy() const override { return {cal_.camera.K(0, 0), cal_.camera.K(1, 1), cal_.camera.K(0, 2), cal_.camera.K(1, 2)}; }

 private:
  Calibration cal_;  // shares the (immutable here) distortion model
};

}  // namespace

std::unique_ptr<Projector> make_decal_projector(const Calibration& cal) {
  if (cal.camera.image_width <= 0 || cal.camera.image_height <= 0) throw InputError("calibration has no image size");
  return std::make_unique<DecalProjector>(cal);
}

}  // namespace decal

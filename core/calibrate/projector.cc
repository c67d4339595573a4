#include "core/calibrate/projector.h"

#include <cmath>

#include "core/error.h"

namespace decal {
namespace {

class DecalProjector : public Projector {
 public:
  explicit DecalProjector(const Camera& camera) : camera_(camera) {}

  std::optional<cv::Point2d> project(const cv::Vec3d& v) const override {
    auto q = camera_.project(cv::Point3d(v[0], v[1], v[2]));  // nullopt behind a pin-hole camera
    if (!q || !std::isfinite(q->x) || !std::isfinite(q->y)) return std::nullopt;
    return q;
  }
  std::optional<cv::Vec3d> unproject(const cv::Point2d& q) const override {
    auto v = camera_.unproject(q);
    if (!v || !std::isfinite((*v)[0]) || !std::isfinite((*v)[1]) || !std::isfinite((*v)[2])) return std::nullopt;
    return v;
  }
  cv::Size imager_size() const override { return {camera_.image_width, camera_.image_height}; }
  std::string lensmodel() const override {
    return "decal:" + (camera_.distortion ? camera_.distortion->name() : std::string("pinhole"));
  }
  cv::Vec4d fxycxy() const override { return {camera_.K(0, 0), camera_.K(1, 1), camera_.K(0, 2), camera_.K(1, 2)}; }

 private:
  Camera camera_;  // shares the (immutable here) distortion model
};

}  // namespace

std::unique_ptr<Projector> make_decal_projector(const Calibration& cal) {
  if (cal.camera.image_width <= 0 || cal.camera.image_height <= 0) throw InputError("calibration has no image size");
  return std::make_unique<DecalProjector>(cal.camera);
}

}  // namespace decal

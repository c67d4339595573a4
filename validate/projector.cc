#include "validate/projector.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include <fcntl.h>
#include <unistd.h>

#include "core/io/read_file.h"
#include "core/io/cameramodel_io.h"
#include "core/io/calibration_yaml.h"
#include "core/error.h"
#include "validate/mrcal_api.h"

namespace decal::validate {
namespace {

struct MrcalModelDeleter {
  void operator()(mrcal_cameramodel_t* m) const { mrcal_free_cameramodel(&m); }
};

class MrcalProjector : public Projector {
 public:
  explicit MrcalProjector(mrcal_cameramodel_t* m) : model_(m) {
    char buf[512];
    name_ = mrcal_lensmodel_name(buf, sizeof buf, &m->lensmodel) ? buf : "LENSMODEL_?";
    const mrcal_lensmodel_metadata_t meta = mrcal_lensmodel_metadata(&m->lensmodel);
    has_core_ = meta.has_core;
    behind_ok_ = meta.can_project_behind_camera;
  }

  std::optional<cv::Point2d> project(const cv::Vec3d& v) const override {
    if (!behind_ok_ && !(v[2] > 0)) return std::nullopt;
    const mrcal_point3_t p = {{v[0], v[1], v[2]}};
    mrcal_point2_t q;
    if (!mrcal_project(&q, nullptr, nullptr, &p, 1, &model_->lensmodel, model_->intrinsics))
      return std::nullopt;
    if (!std::isfinite(q.x) || !std::isfinite(q.y)) return std::nullopt;
    return cv::Point2d(q.x, q.y);
  }
  std::optional<cv::Vec3d> unproject(const cv::Point2d& qin) const override {
    const mrcal_point2_t q = {{qin.x, qin.y}};
    mrcal_point3_t v;
    if (!mrcal_unproject(&v, &q, 1, &model_->lensmodel, model_->intrinsics)) return std::nullopt;
    const cv::Vec3d out(v.x, v.y, v.z);
    const double n = cv::norm(out);
    if (!std::isfinite(n) || n == 0) return std::nullopt;
    return out / n;
  }
  cv::Size imager_size() const override {
    return {static_cast<int>(model_->imagersize[0]), static_cast<int>(model_->imagersize[1])};
  }
  std::string lensmodel() const override { return name_; }
  cv::Vec4d fxycxy() const override {
    if (!has_core_) return {NAN, NAN, NAN, NAN};
    return {model_->intrinsics[0], model_->intrinsics[1], model_->intrinsics[2], model_->intrinsics[3]};
  }

 private:
  std::unique_ptr<mrcal_cameramodel_t, MrcalModelDeleter> model_;
  std::string name_;
  bool has_core_ = false, behind_ok_ = false;
};

// libmrcal's parser prints its complaint on stderr; decal's contract is one error line, so
// the complaint is captured (fd 2 -> a pipe for the call) and put into the error message.
mrcal_cameramodel_t* read_cameramodel_quietly(const std::string& text, std::string* message) {
  int fds[2];
  const int saved = ::dup(2);
  if (saved < 0 || ::pipe(fds) != 0) {
    if (saved >= 0) ::close(saved);
    return mrcal_read_cameramodel_string(text.c_str(), static_cast<int>(text.size()));
  }
  std::fflush(stderr);
  ::dup2(fds[1], 2);
  ::close(fds[1]);
  mrcal_cameramodel_t* m = mrcal_read_cameramodel_string(text.c_str(), static_cast<int>(text.size()));
  std::fflush(stderr);
  ::dup2(saved, 2);
  ::close(saved);
  ::fcntl(fds[0], F_SETFL, O_NONBLOCK);
  char buf[4096];
  ssize_t n;
  std::string all;
  while ((n = ::read(fds[0], buf, sizeof buf)) > 0) all.append(buf, static_cast<size_t>(n));
  ::close(fds[0]);
  for (char& c : all)
    if (c == '\n') c = ' ';
  while (!all.empty() && all.back() == ' ') all.pop_back();
  *message = all;
  return m;
}

}  // namespace

std::unique_ptr<Projector> make_mrcal_projector(const std::string& text, const std::string& name) {
  check_cameramodel_text(text, name);  // libmrcal's parser crashes on some malformed texts
  std::string parser_message;
  mrcal_cameramodel_t* m = read_cameramodel_quietly(text, &parser_message);
  if (!m)
    throw InputError(name, 0,
                     "libmrcal cannot read this .cameramodel" +
                         (parser_message.empty() ? std::string() : ": " + parser_message));
  if (m->imagersize[0] == 0 || m->imagersize[1] == 0) {
    mrcal_free_cameramodel(&m);
    throw InputError(name, 0, "the .cameramodel has no imagersize");
  }
  return std::make_unique<MrcalProjector>(m);
}

LoadedModel load_model(const std::string& path) {
  const std::string text = read_whole_file_or_throw(path);
  const size_t first = text.find_first_not_of(" \t\r\n");
  LoadedModel out;
  out.path = path;
  if (first != std::string::npos && text.compare(first, 5, "%YAML") == 0) {
    Calibration cal = read_calibration_yaml(path);
    out.reprojection_rms_px = cal.rms;
    out.projector = make_decal_projector(cal);
  } else {
    out.projector = make_mrcal_projector(text, path);
    out.is_cameramodel = true;
    // decal's own export (core/cameramodel_io) states its calibration's RMS in a comment.
    const std::string tag = "# reprojection RMS of the calibration (native model): ";
    if (const size_t at = text.find(tag); at != std::string::npos) {
      char* end = nullptr;
      const double v = std::strtod(text.c_str() + at + tag.size(), &end);
      if (end != text.c_str() + at + tag.size() && std::isfinite(v)) out.reprojection_rms_px = v;
    }
  }
  return out;
}

}  // namespace decal::validate

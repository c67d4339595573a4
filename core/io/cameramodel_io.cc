#include "core/io/cameramodel_io.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>

#include "core/calibrate/splined_fit.h"
#include "core/io/atomic_file.h"
#include "core/error.h"

namespace decal {
namespace {

std::string g17(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// valid_intrinsics_region, extrinsics, imagersize and the closing brace.
void write_common_tail(std::ostringstream& out, const Calibration& cal) {
  if (cal.uncertainty_map) {  // empty: computed, and nowhere below the noise (as mrcal writes it)
    out << "    # where the projection 1-sigma (native model) is below the observation noise "
        << g17(cal.uncertainty_map->noise_px) << " px\n";
    out << "    'valid_intrinsics_region': [\n";
    for (const cv::Point2d& p : cal.uncertainty_map->valid_region) out << "    [ " << g17(p.x) << ", " << g17(p.y) << " ],\n";
    out << "    ],\n";
  }
  out << "    # rt_cam_ref: the camera is the reference frame\n";
  out << "    'extrinsics': [ 0, 0, 0, 0, 0, 0 ],\n";
  out << "    'imagersize': [ " << cal.camera.image_width << ", " << cal.camera.image_height << " ],\n";
  out << "}\n";
}

// The lexical and structural check of check_cameramodel_text.
class CameramodelScanner {
 public:
  CameramodelScanner(const std::string& text, const std::string& name) : t_(text), name_(name) {}

  void run() {
    if (t_.size() > kMaxCameramodelBytes)
      fail("larger than " + std::to_string(kMaxCameramodelBytes >> 20) + " MiB: not a .cameramodel");
    if (const size_t nul = t_.find('\0'); nul != std::string::npos) {
      i_ = nul;
      fail("contains a NUL byte: not a text file");
    }
    skip();
    if (!at('{')) fail("no '{': not a .cameramodel (a Python dict after '#' comment lines)");
    ++i_;
    for (;;) {
      skip();
      const std::string key = quoted("key");
      skip();
      if (!at(':')) fail("expected ':' after '" + key + "'");
      ++i_;
      skip();
      if (key == "lensmodel") {
        if (quoted("lensmodel name").size() > 200) fail("lensmodel name longer than 200 characters");
      } else if (at('\'') || at('"') || (at('b') && i_ + 1 < t_.size() && std::strchr("'\"", t_[i_ + 1]))) {
        quoted("value");
      } else if (at('[') || at('(')) {
        list();
      } else {
        number();
      }
      skip();
      if (at(',')) {
        ++i_;
        skip();
      } else if (!at('}')) {
        fail("expected ',' or '}' after the value of '" + key + "'");
      }
      if (at('}')) {
        ++i_;
        break;
      }
    }
    skip();
    if (i_ < t_.size()) fail("text after the closing '}'");
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    const long line = 1 + static_cast<long>(std::count(t_.begin(), t_.begin() + std::min(i_, t_.size()), '\n'));
    throw InputError(name_, line, what);
  }
  bool at(char c) const { return i_ < t_.size() && t_[i_] == c; }

  // Whitespace and '#' comments, each ended by a newline.
  void skip() {
    for (;;) {
      while (i_ < t_.size() && std::strchr(" \t\r\n", t_[i_]) && t_[i_] != '\0') ++i_;
      if (!at('#')) return;
      const size_t eol = t_.find('\n', i_);
      if (eol == std::string::npos) fail("the last comment has no end of line (a truncated file?)");
      i_ = eol + 1;
    }
  }

  // 'text', "text" or b'text' (mrcal's strings: no quote inside); returns the text.
  std::string quoted(const char* what) {
    if (at('b') && i_ + 1 < t_.size() && (t_[i_ + 1] == '\'' || t_[i_ + 1] == '"')) ++i_;
    if (!at('\'') && !at('"')) fail(std::string("expected a quoted ") + what);
    const size_t first = ++i_;
    while (i_ < t_.size() && t_[i_] != '\'' && t_[i_] != '"') ++i_;
    if (i_ >= t_.size()) {
      i_ = first;
      fail(std::string("unterminated ") + what + " string (a truncated file?)");
    }
    return t_.substr(first, i_++ - first);
  }

  void number() {
    const size_t first = i_;
    while (i_ < t_.size() && std::strchr("0123456789.eE+-", t_[i_]) && t_[i_] != '\0') ++i_;
    if (i_ == first) fail("expected a value (a quoted string, a number or a list)");
    if (i_ - first > 40) fail("a number of more than 40 characters");
  }

  // A balanced [..] or (..) of numbers, commas and lists.
  void list() {
    int depth = 0;
    do {
      skip();
      if (at('[') || at('(')) {
        if (++depth > 64) fail("lists nested deeper than 64 levels");
        ++i_;
      } else if (at(']') || at(')')) {
        --depth;
        ++i_;
      } else if (at(',')) {
        ++i_;
      } else if (i_ >= t_.size()) {
        fail("unterminated list (a truncated file?)");
      } else {
        number();
      }
    } while (depth > 0);
  }

  const std::string& t_;
  const std::string& name_;
  size_t i_ = 0;
};

}  // namespace

void check_cameramodel_text(const std::string& text, const std::string& name) {
  CameramodelScanner(text, name).run();
}

double dropped_skew_max_px(const Calibration& cal) {
  const double skew = cal.camera.K(0, 1);
  if (skew == 0.0) return 0.0;
  const double cy = cal.camera.K(1, 2), fy = cal.camera.K(1, 1);
  const double far_row = std::max(std::abs(cy), std::abs(cal.camera.image_height - 1 - cy));
  return std::abs(skew) * far_row / fy;
}

std::string format_cameramodel_opencv8(const Calibration& cal) {
  if (cal.opencv8.size() != 8)
    throw InputError("cameramodel export: the calibration has " + std::to_string(cal.opencv8.size()) +
                     " OpenCV coefficients, need 8");
  if (cal.camera.image_width <= 0 || cal.camera.image_height <= 0)
    throw InputError("cameramodel export: the calibration has no image size");
  for (double v : cal.opencv8)
    if (!std::isfinite(v)) throw NumericalError("cameramodel export: non-finite OpenCV coefficient");

  std::ostringstream out;
  out << "# generated by decal " << DECAL_VERSION << " (method " << (cal.method.empty() ? "?" : cal.method)
      << ", native distortion model " << (cal.camera.distortion ? cal.camera.distortion->name() : std::string("none"))
      << ")\n";
  out << "# LENSMODEL_OPENCV8 fitted to decal's native model: RMS " << g17(cal.opencv_fit_rms_px)
      << " px, max " << g17(cal.opencv_fit_max_px) << " px over the observed region (opencv_fit_rms_px / "
         "opencv_fit_max_px of the YAML)\n";
  if (cal.camera.K(0, 1) != 0.0) {
    out << "# K has skew " << g17(cal.camera.K(0, 1)) << " px, which LENSMODEL_OPENCV8 cannot hold: it is dropped "
        << "here, moving pixels by up to " << g17(dropped_skew_max_px(cal)) << " px\n";
  } else {
    out << "# K has no skew: nothing dropped\n";
  }
  out << "# reprojection RMS of the calibration (native model): " << g17(cal.rms) << " px\n";
  out << "{\n";
  out << "    'lensmodel':  'LENSMODEL_OPENCV8',\n";
  out << "    # fx fy cx cy k1 k2 p1 p2 k3 k4 k5 k6\n";
  out << "    'intrinsics': [ " << g17(cal.camera.K(0, 0)) << ", " << g17(cal.camera.K(1, 1)) << ", " << g17(cal.camera.K(0, 2))
      << ", " << g17(cal.camera.K(1, 2));
  for (double v : cal.opencv8) out << ", " << g17(v);
  out << " ],\n";
  write_common_tail(out, cal);
  return out.str();
}


void write_cameramodel_opencv8(const std::string& path, const Calibration& cal) {
  write_file_atomic(path, format_cameramodel_opencv8(cal));
}

std::string format_cameramodel_splined(const Calibration& cal, const SplinedFit& fit, const std::string& reason) {
  if (cal.camera.image_width <= 0 || cal.camera.image_height <= 0)
    throw InputError("cameramodel export: the calibration has no image size");
  for (double v : fit.intrinsics)
    if (!std::isfinite(v)) throw NumericalError("cameramodel export: non-finite splined intrinsic");
  std::ostringstream out;
  out << "# generated by decal " << DECAL_VERSION << " (method " << (cal.method.empty() ? "?" : cal.method)
      << ", native distortion model " << (cal.camera.distortion ? cal.camera.distortion->name() : std::string("none"))
      << ")\n";
  out << "# " << fit.config.lensmodel() << " fitted to decal's native model over the observed region ("
      << fit.samples << " rays), because " << reason << "\n";
  out << "# cameramodel_fit_rms_px: " << g17(fit.rms_px) << "\n";
  out << "# cameramodel_fit_max_px: " << g17(fit.max_px) << "\n";
  out << "# (LENSMODEL_OPENCV8 fit: RMS " << g17(cal.opencv_fit_rms_px) << " px, max " << g17(cal.opencv_fit_max_px)
      << " px, opencv_fit_rms_px / opencv_fit_max_px of the YAML)\n";
  if (cal.camera.K(0, 1) != 0.0)
    out << "# K has skew " << g17(cal.camera.K(0, 1)) << " px, which the splined model has not: the fit absorbs it\n";
  out << "# reprojection RMS of the calibration (native model): " << g17(cal.rms) << " px\n";
  out << "{\n";
  out << "    'lensmodel':  '" << fit.config.lensmodel() << "',\n";
  out << "    # fx fy cx cy, then the knots' (du_x, du_y), Nx per row, Ny rows\n";
  out << "    'intrinsics': [";
  for (size_t i = 0; i < fit.intrinsics.size(); ++i) {
    out << (i == 0 ? " " : ", ");
    if (i >= 4 && (i - 4) % (2 * fit.config.nx) == 0) out << "\n        ";
    out << g17(fit.intrinsics[i]);
  }
  out << " ],\n";
  write_common_tail(out, cal);
  return out.str();
}

void write_cameramodel(const std::string& path, const Calibration& cal, const Observations& obs) {
  const SplinedReason reason = splined_export_reason(cal);
  if (reason.kind == SplinedReason::Kind::None) return write_cameramodel_opencv8(path, cal);
  std::string why_not;
  try {
    const SplinedFit fit = fit_splined_stereographic(cal, obs);
    // Past 80 degrees OPENCV8's figures leave out the rays it cannot hold: the spline always.
    if (reason.kind == SplinedReason::Kind::Incidence || fit.max_px < cal.opencv_fit_max_px)
      return write_file_atomic(path, format_cameramodel_splined(cal, fit, reason.text));
    why_not = "its max error " + g17(fit.max_px) + " px is not below OPENCV8's";
  } catch (const NumericalError& e) {
    why_not = e.what();
  }
  // OPENCV8 after all, saying why (the second line of the file).
  std::string text = format_cameramodel_opencv8(cal);
  text.insert(text.find('\n') + 1, "# not LENSMODEL_SPLINED_STEREOGRAPHIC although " + reason.text + ": " + why_not + "\n");
  write_file_atomic(path, text);
}

}  // namespace decal

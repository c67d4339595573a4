#include "validate/lensmodel_choice.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace decal::validate {

double splined_fov_x_deg_covering(const Projector& model, const SplinedConfig& cfg) {
  const cv::Size s = model.imager_size();
  const int n = 100;  // samples per edge
  double ux = 0, uy = 0;
  int ok = 0;
  auto visit = [&](double x, double y) {
    const auto v = model.unproject({x, y});
    if (!v || (*v)[2] <= -1.0 + 1e-9) return;
    const double d = 1.0 + (*v)[2];
    ux = std::max(ux, std::abs(2.0 * (*v)[0] / d));
    uy = std::max(uy, std::abs(2.0 * (*v)[1] / d));
    ++ok;
  };
  for (int i = 0; i <= n; ++i) {
    const double t = static_cast<double>(i) / n;
    visit(t * (s.width - 1), 0);
    visit(t * (s.width - 1), s.height - 1);
    visit(0, t * (s.height - 1));
    visit(s.width - 1, t * (s.height - 1));
  }
  // mrcal_unproject itself fails at isolated border pixels of some splined models: accept
  // the border when nine in ten of its samples unproject.
  if (ok < 0.9 * 4 * (n + 1))
    throw NumericalError("cannot choose the splined model's field of view: " + model.lensmodel() +
                         " does not unproject the imager's border (give --lensmodel)");
  const double need = std::max(ux, uy * (cfg.nx - cfg.order) / static_cast<double>(cfg.ny - cfg.order));
  return 4.0 * std::atan(need / 2.0) * 180.0 / CV_PI;
}

std::string default_mrcal_lensmodel(const Projector& model, const SplinedConfig& cfg) {
  const int fov = static_cast<int>(std::ceil(splined_fov_x_deg_covering(model, cfg))) + 2;
  return "LENSMODEL_SPLINED_STEREOGRAPHIC_order=" + std::to_string(cfg.order) + "_Nx=" + std::to_string(cfg.nx) +
         "_Ny=" + std::to_string(cfg.ny) + "_fov_x_deg=" + std::to_string(fov);
}

}  // namespace decal::validate

#include "tool/calibrate_exports.h"

#include <algorithm>
#include <cstdio>

#include "core/calibrate/method_policy.h"
#include "core/error.h"

namespace decal::tool {

namespace {
bool judged(Consumer c, const std::vector<Consumer>& consumers) {
  return consumers.empty() || std::find(consumers.begin(), consumers.end(), c) != consumers.end();
}
}  // namespace

std::vector<Consumer> apply_for(const Args& a, CalibrateOptions& opt) {
  if (!a.has("for")) return {};
  const std::vector<Consumer> consumers = parse_consumers(a.all("for"));
  const std::vector<std::string> models = models_loaded_by_all(consumers);
  if (models.empty())
    throw InputError("--for " + consumers_text(consumers) + ": no model is loaded exactly by all of them");
  if (is_auto_model(opt)) {
    bool any = false;
    for (const auto& c : auto_candidates()) any = any || std::find(models.begin(), models.end(), c.second) != models.end();
    if (!any) throw InputError("--for " + consumers_text(consumers) + ": no candidate of --model auto is loaded exactly by all of them");
    opt.auto_models = models;
  }
  return consumers;
}

void judge_export_fits(Calibration& cal, const std::vector<ExportFit>& fits, const std::vector<Consumer>& consumers) {
  double worst = 0;
  for (const ExportFit& f : fits)
    if (judged(f.consumer, consumers)) worst = std::max(worst, f.max_px);
  cal.worst_export_fit_px = worst;
}

void warn_export_fits(const Calibration& cal, const std::vector<ExportFit>& fits, const std::vector<Consumer>& consumers) {
  for (const ExportFit& f : fits)
    if (judged(f.consumer, consumers) && export_misleads(f, cal))
      std::fprintf(stderr, "decal: warning: %s\n", export_fit_warning(f, cal).c_str());
}

void print_export_fits(const Calibration& cal, const std::vector<ExportFit>& fits) {
  for (const ExportFit& f : fits)
    if (export_worth_stating(f)) std::printf("%s\n", export_fit_line(f).c_str());
  if (cal.incidence_range_deg && (*cal.incidence_range_deg)[1] >= 90)
    std::printf("export: the corners reach %.1f deg off the axis; the OpenCV, cv::fisheye and ROS exports leave out "
                "the observed region past 90 deg (no pin-hole-plane law holds it)\n",
                (*cal.incidence_range_deg)[1]);
  if (const auto& sel = cal.model_selection; sel && !sel->for_consumers.empty())
    std::printf("--for %s: chose %s %.4f px (held-out RMS), unrestricted %s %.4f px: gave up %.4f px\n",
                sel->for_consumers.c_str(), sel->chosen.c_str(), sel->chosen_score, sel->unrestricted.c_str(),
                sel->unrestricted_score, sel->chosen_score - sel->unrestricted_score);
}

}  // namespace decal::tool

#include "core/calibrate/options.h"

#include <cmath>

#include "core/calibrate/method_policy.h"
#include "core/camera/registry.h"
#include "core/error.h"
#include "core/solve/refine_lm.h"

namespace decal {

std::string chosen_model(const CalibrateOptions& options) {
  return options.model.empty() ? default_model(method_from_string(options.method)) : options.model;
}

bool is_auto_model(const CalibrateOptions& options) { return options.model == kAutoModel; }

void loosen(LmOptions& lm) {
  lm.cost_tolerance = 1e-6;
  lm.step_tolerance = 1e-6;
  lm.max_iterations = 30;
}

void validate_options(const CalibrateOptions& o) {
  if (is_auto_model(o)) {
    // Every candidate as its own request (the decoupled-only flags go to the decoupled ones).
    for (const auto& [method, model] : auto_candidates()) {
      CalibrateOptions each = o;
      each.method = to_string(method);
      each.model = model;
      validate_options(each);
    }
    return;
  }
  const Method method = method_from_string(o.method);
  if (o.correction != "projective" && o.correction != "paper")
    throw InputError("--correction: '" + o.correction + "' is not projective or paper");
  const ModelInfo& info = model_info(chosen_model(o));
  if (!model_allows(info.name, method)) {
    std::string allowed;
    for (const auto& n : model_names_for(method)) allowed += (allowed.empty() ? "" : ", ") + n;
    std::string hint;
    if (method == Method::Decoupled && model_allows(info.name, Method::Zhang))
      hint = "; use --method zhang (the decoupled method always writes an opencv8 fit in distortion_coefficients)";
    throw InputError("--model " + info.name + " is not available with --method " + o.method + " (" + allowed + ")" +
                     hint);
  }
  if (!(o.cai_deg > 0 && o.cai_deg < 90)) throw InputError("--cai-deg: must be in (0, 90) degrees");
  if (o.focal_px && !(*o.focal_px > 0)) throw InputError("--focal: must be positive");
  if (!(std::isfinite(o.focal_weight) && o.focal_weight >= 0))
    throw InputError("--focal-weight: must be a finite number >= 0");
  if (o.focal_weight > 0 && o.correction != "projective")
    throw InputError("--focal-weight applies to --correction projective only");
  if (method == Method::Decoupled && o.board_warp && !o.refine)
    throw InputError("--board-warp is refined in the joint refinement: it cannot go with --no-refine");
}

}  // namespace decal

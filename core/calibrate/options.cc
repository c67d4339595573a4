#include "core/calibrate/options.h"

#include <cmath>

#include "core/camera/registry.h"
#include "core/error.h"

namespace decal {

std::string chosen_model(const CalibrateOptions& options) {
  return options.model.empty() ? default_model(method_from_string(options.method)) : options.model;
}

void validate_options(const CalibrateOptions& o) {
  const Method method = method_from_string(o.method);
  if (o.correction != "projective" && o.correction != "paper")
    throw InputError("--correction: '" + o.correction + "' is not projective or paper");
  const ModelInfo& info = model_info(chosen_model(o));
  if (!model_allows(info, method)) {
    std::string allowed;
    for (const auto& n : model_names_for(method)) allowed += (allowed.empty() ? "" : ", ") + n;
    std::string hint;
    if (method == Method::Decoupled && model_allows(info, Method::Zhang))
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

#include "core/calibrate/gates.h"

#include <cmath>
#include <cstdio>
#include <string>

#include "core/error.h"

namespace decal {

const char* gate_flag(Gate gate) {
  switch (gate) {
    case Gate::MaxRms: return "max-rms";
    case Gate::MaxUncertainty: return "max-uncertainty";
    case Gate::MinCoverage: return "min-coverage";
    case Gate::MaxExportError: return "max-export-error";
  }
  return "";
}

void check_gate_limit(const GateLimit& g) {
  switch (g.gate) {
    case Gate::MaxRms:
      if (!(g.limit > 0)) throw InputError("--max-rms: must be positive");
      return;
    case Gate::MaxUncertainty:
      if (!(g.limit > 0)) throw InputError("--max-uncertainty: must be positive");
      return;
    case Gate::MinCoverage:
      if (!(g.limit >= 0 && g.limit <= 1)) throw InputError("--min-coverage: must be in [0, 1]");
      return;
    case Gate::MaxExportError:
      if (!(g.limit > 0)) throw InputError("--max-export-error: must be positive");
      return;
  }
}

namespace {

// The message of the gate `cal` fails, or "" when it passes.
std::string judge(const Calibration& cal, const GateLimit& g) {
  char buf[160];
  switch (g.gate) {
    case Gate::MaxRms:
      if (cal.rms <= g.limit) return "";
      std::snprintf(buf, sizeof buf, "quality gate failed: RMS %.4f px > --max-rms %.4f px (outputs written)", cal.rms,
                    g.limit);
      break;
    case Gate::MaxUncertainty:
      if (cal.projection_uncertainty_px && (*cal.projection_uncertainty_px)[1] <= g.limit) return "";
      std::snprintf(buf, sizeof buf,
                    "quality gate failed: projection uncertainty median %.4f px > --max-uncertainty %.4f px (outputs written)",
                    cal.projection_uncertainty_px ? (*cal.projection_uncertainty_px)[1] : NAN, g.limit);
      break;
    case Gate::MinCoverage:
      if (cal.imager_coverage && *cal.imager_coverage >= g.limit) return "";
      std::snprintf(buf, sizeof buf, "quality gate failed: imager coverage %.2f < --min-coverage %.2f (outputs written)",
                    cal.imager_coverage ? *cal.imager_coverage : NAN, g.limit);
      break;
    case Gate::MaxExportError:
      if (cal.worst_export_fit_px && *cal.worst_export_fit_px <= g.limit) return "";
      std::snprintf(buf, sizeof buf,
                    "quality gate failed: export fit error %.4f px > --max-export-error %.4f px (outputs written)",
                    cal.worst_export_fit_px ? *cal.worst_export_fit_px : NAN, g.limit);
      break;
  }
  return buf;
}

}  // namespace

std::vector<std::string> failed_gates(const Calibration& cal, const std::vector<GateLimit>& limits) {
  std::vector<std::string> failed;
  for (Gate gate : kGates)
    for (const GateLimit& g : limits)
      if (g.gate == gate)
        if (std::string m = judge(cal, g); !m.empty()) failed.push_back(m);
  return failed;
}

void judge_gates(const Calibration& cal, const std::vector<GateLimit>& limits) {
  const std::vector<std::string> failed = failed_gates(cal, limits);
  if (failed.empty()) return;
  std::string lines = failed.front();
  for (size_t k = 1; k < failed.size(); ++k) lines += "\n" + failed[k];
  throw GateFailure(lines);
}

}  // namespace decal

// The quality gates (core/calibrate/gates.h): each limit's domain, and which gate a
// calibration fails, with the message decal calibrate ends on (exit 1).
#include <catch2/catch.hpp>

#include "core/calibrate/gates.h"
#include "core/error.h"

using namespace decal;

TEST_CASE("gate limits outside their domain are bad input naming the flag", "[gates]") {
  CHECK_THROWS_WITH(check_gate_limit({Gate::MaxRms, 0}), "--max-rms: must be positive");
  CHECK_THROWS_WITH(check_gate_limit({Gate::MaxUncertainty, -1}), "--max-uncertainty: must be positive");
  CHECK_THROWS_WITH(check_gate_limit({Gate::MinCoverage, 1.5}), "--min-coverage: must be in [0, 1]");
  CHECK_NOTHROW(check_gate_limit({Gate::MinCoverage, 0}));
  CHECK_NOTHROW(check_gate_limit({Gate::MaxRms, 0.25}));
  CHECK(std::string(gate_flag(Gate::MaxUncertainty)) == "max-uncertainty");
}

TEST_CASE("every gate failed is named, one line each, in the order rms, uncertainty, coverage", "[gates]") {
  Calibration cal;
  cal.rms = 0.3;
  cal.projection_uncertainty_px = cv::Vec3d(0.01, 0.05, 0.2);
  cal.imager_coverage = 0.42;
  CHECK_NOTHROW(judge_gates(cal, {{Gate::MaxRms, 0.3}, {Gate::MaxUncertainty, 0.05}, {Gate::MinCoverage, 0.42}}));
  CHECK(failed_gates(cal, {{Gate::MaxRms, 0.3}}).empty());
  const std::string rms = "quality gate failed: RMS 0.3000 px > --max-rms 0.2000 px (outputs written)";
  const std::string unc = "quality gate failed: projection uncertainty median 0.0500 px > --max-uncertainty 0.0400 px "
                          "(outputs written)";
  const std::string cov = "quality gate failed: imager coverage 0.42 < --min-coverage 0.50 (outputs written)";
  // given in another order, judged in kGates' order
  CHECK(failed_gates(cal, {{Gate::MinCoverage, 0.5}, {Gate::MaxRms, 0.2}}) == std::vector<std::string>{rms, cov});
  CHECK_THROWS_WITH(judge_gates(cal, {{Gate::MinCoverage, 0.5}, {Gate::MaxRms, 0.2}, {Gate::MaxUncertainty, 0.04}}),
                    rms + "\n" + unc + "\n" + cov);
  CHECK_THROWS_WITH(judge_gates(cal, {{Gate::MaxRms, 0.2}}), rms);
  CHECK_THROWS_AS(judge_gates(cal, {{Gate::MinCoverage, 0.5}}), GateFailure);
  // a figure not computed fails its gate
  cal.imager_coverage.reset();
  CHECK_THROWS_WITH(judge_gates(cal, {{Gate::MinCoverage, 0.1}}),
                    "quality gate failed: imager coverage nan < --min-coverage 0.10 (outputs written)");
}

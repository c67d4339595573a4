// The output figures of one camera's calibration, apart from its camera (K, distortion, image
// size) and its views, and the table that describes every scalar or vector one of them once:
// its key, unit, how it is read and set, and which outputs carry it. The YAML writer and reader
// (core/io/calibration_yaml.h), the JSON report and the batch summary (tool/) and calibrate's
// stdout summary all walk the table, so a new figure is a field and a row in this file plus the
// code that computes it. The camera (camera_matrix, distortion model), the per-view arrays and
// the structured records (fisheye fit, model selection, uncertainty map, correction) are
// written by each output itself.
//
// Placement. Each row belongs to a section, a run of related figures; an output writes a
// section's rows together, in table order, where its own layout puts that section (between the
// camera's keys and the structured blocks). The batch summary's columns are its rows in table
// order, the `batch_leading` ones before the camera's columns, so that a row added at the end
// of the table appends a column to summary.csv. Rows of one `group` are adjacent: one YAML map
// and one JSON object, there when the group's first figure is.
//
// The accessors take CalibrationFigures, which a Calibration is; a rig's per-camera records can
// hold one each and walk the same table.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/board_warp.h"
#include "core/types.h"

namespace decal {

struct CalibrationFigures {
  // Reprojection of the used corners (fill_reprojection_stats): sqrt(sum |e|^2 / N), and N.
  double rms = 0;
  int used_points = 0;
  // OpenCV's 8-coefficient model fitted to the native one (core/calibrate/opencv_fit.h), over
  // the observed region.
  double opencv_fit_rms_px = 0, opencv_fit_max_px = 0;
  // The exports' fits over the observed region (core/calibrate/export_fit.h), when written:
  // the ROS camera_info's distortion as image_geometry reads it, the .cameramodel's lens model.
  std::optional<double> ros_fit_rms_px, ros_fit_max_px;
  // The largest max error of the exports --max-export-error judges (core/calibrate/gates.h);
  // set by the caller that writes them, not an output key.
  std::optional<double> worst_export_fit_px;
  // Held-out reprojection of test corners (core/calibrate/heldout.h), when given: RMS over
  // the corners within the outlier threshold, over all of them, and how many were beyond it.
  std::optional<double> test_rms, test_rms_all;
  std::optional<int> test_outliers;
  // --cross-validate (core/calibrate/cross_validate.h): the even and odd views' models.
  struct CrossValidation {
    double halves_diff_rms_px = 0, halves_diff_max_px = 0;  // over the observed region, after the implied rotation
    double heldout_rms_px = 0;  // each half's model on the other half's corners, combined
    // Why a half could not hold the chosen model ("the odd views (5): ..."), empty when both
    // fitted; the figures above are then NaN. YAML and JSON key "failure" in the group.
    std::string failure;
  };
  std::optional<CrossValidation> cross_validation;
  // The board's bow (--board-warp; flat otherwise): Calibration::project_board applies it.
  BoardWarp board_warp;
  bool board_warp_refined = false;
  // 1-sigma uncertainty of fx, fy, cx, cy from the final least squares (px), when it ran.
  std::optional<cv::Vec4d> sigma_fxfycxcy;
  // Projection uncertainty and coverage (core/calibrate/uncertainty.h, coverage.h), when computed.
  struct UncertaintyMap {
    int nx = 0, ny = 0;                   // grid point (i, j) is pixel (i (W-1)/(nx-1), j (H-1)/(ny-1))
    std::vector<double> sigma_px;         // worst-direction 1-sigma, row-major; NaN where not projectable
    double noise_px = 0;                  // observation noise sigma (per axis) from the residuals
    std::vector<cv::Point2d> valid_region;  // closed contour (px) where sigma_px < noise_px
  };
  std::optional<cv::Vec3d> projection_uncertainty_px;  // imager centre, median, max over the observed region
  std::optional<UncertaintyMap> uncertainty_map;
  std::optional<double> imager_coverage;               // fraction of 10x10 cells with a used corner
  std::optional<cv::Vec2d> incidence_range_deg;        // min, max angle off the optical axis
  // --model auto (core/calibrate/model_select.h): what the data chose, over what, when it ran.
  struct ModelSelection {
    std::string criterion;                         // how the candidates were scored
    std::string chosen, runner_up;                 // "method/model"; runner_up empty when alone
    double chosen_score = 0, runner_up_score = 0;  // px
    bool runner_up_score_is_bound = false;         // its scoring stopped once it had lost: a lower bound
    bool board_warp_estimated = false;
    std::string board_warp_rule;                   // "held-out error" | "--board-warp" | "--flat-board"
    std::optional<double> flat_score, bowed_score; // px, when the bow was judged (bowed: may be a bound)
    std::vector<std::string> skipped;              // "method/model: reason" of the candidates that failed
    // --for (core/calibrate/consumers.h): the consumers the choice was restricted to ("ros,mrcal";
    // empty: none), and the choice without that restriction with its score (px).
    std::string for_consumers;
    std::string unrestricted;
    double unrestricted_score = 0;
  };
  std::optional<ModelSelection> model_selection;
  std::optional<CorrectionStats> correction;  // the decoupled method's point correction
  int iterations = 0;                         // of the final optimiser
  double seconds = 0;                         // wall time of the calibration
};

// ---- the table ---------------------------------------------------------------------------

// A figure's value: one number, or a vector's numbers; a count is a whole number.
using FigureValue = std::vector<double>;

enum class FigureKind { real, count, vector };

// Bits of Figure::outputs.
enum FigureOutput : unsigned {
  kYaml = 1u << 0,            // the calibration YAML, written and read back
  kJsonReport = 1u << 1,      // calibrate --report
  kBatchSummary = 1u << 2,    // batch's summary.csv and summary.json
  kStdoutSummary = 1u << 3,   // calibrate's summary on stdout (summary_phrases())
};

enum class FigureSection {
  reprojection,  // residuals of the fitted corners
  opencv_fit,    // OpenCV's 8-coefficient model fitted to the native one
  held_out,      // corners the fit did not see: --test-corners, --cross-validate
  board,         // the board's estimated shape
  uncertainty,   // propagated observation noise
  coverage,      // where the corners were
  solver,        // what the final optimiser did
};

struct Figure {
  const char* key;            // YAML and JSON report key (inside `group` when set)
  const char* unit;           // px, deg, fraction, count, s, or length_unit (the board's)
  FigureKind kind;
  FigureSection section;
  unsigned outputs;           // FigureOutput bits
  std::optional<FigureValue> (*get)(const CalibrationFigures&);  // nullopt: not computed
  void (*set)(CalibrationFigures&, const FigureValue&);
  int size = 1;                        // number of values (a vector's length)
  const char* parts = nullptr;         // a vector's value names, space-separated ("kx ky")
  const char* group = nullptr;         // YAML map / JSON object holding the figure
  bool always = false;                 // every calibration has it: written always, required in decal's YAML
  const char* yaml_comment = nullptr;  // YAML comment line before the key (a group's: its first row's)
  const char* batch_name = nullptr;    // batch summary column (kBatchSummary)
  int batch_part = -1;                 // -1: every value (CSV columns batch_name_part, a JSON array); else that one
  bool batch_leading = false;          // batch column before the camera's

  // The name in messages and in summary_phrases(): group.key inside a group.
  std::string name() const { return group ? std::string(group) + "." + key : std::string(key); }
  bool carried_by(FigureOutput o) const { return (outputs & o) != 0; }
  std::vector<std::string> part_names() const;

  // Setters of the optional fields, for the rows below.
  Figure& vector(int n, const char* names) { return kind = FigureKind::vector, size = n, parts = names, *this; }
  Figure& in(const char* g) { return group = g, *this; }
  Figure& always_there() { return always = true, *this; }
  Figure& comment(const char* text) { return yaml_comment = text, *this; }
  Figure& batch(const char* column, int part = -1) { return batch_name = column, batch_part = part, *this; }
  Figure& leading() { return batch_leading = true, *this; }
};

namespace figure_access {  // the rows' getters and setters
inline std::optional<FigureValue> of(double v) { return FigureValue{v}; }
inline std::optional<FigureValue> of(const std::optional<double>& v) { return v ? of(*v) : std::nullopt; }
inline std::optional<FigureValue> of(const std::optional<int>& v) {
  return v ? of(static_cast<double>(*v)) : std::nullopt;
}
template <int N>
std::optional<FigureValue> of(const std::optional<cv::Vec<double, N>>& v) {
  return v ? std::optional<FigureValue>(FigureValue(v->val, v->val + N)) : std::nullopt;
}
template <int N>
cv::Vec<double, N> vec(const FigureValue& v) {
  cv::Vec<double, N> out;
  for (int i = 0; i < N; ++i) out[i] = v[i];
  return out;
}
inline int count(const FigureValue& v) { return static_cast<int>(v[0]); }
inline CalibrationFigures::CrossValidation& cross_validation(CalibrationFigures& c) {
  // Assigned, not emplace()d: clang judges the nested type not default-constructible there.
  if (!c.cross_validation) c.cross_validation = CalibrationFigures::CrossValidation{};
  return *c.cross_validation;
}
}  // namespace figure_access

// The table, in batch column order (see above): new rows go at the end.
inline const std::vector<Figure>& figure_table() {
  using namespace figure_access;
  using C = CalibrationFigures;
  using V = FigureValue;
  using S = FigureSection;
  constexpr FigureKind real = FigureKind::real, count_ = FigureKind::count, vector_ = FigureKind::vector;
  constexpr unsigned Y = kYaml, J = kJsonReport, B = kBatchSummary, O = kStdoutSummary;
  static const std::vector<Figure> table = {
      Figure{"avg_reprojection_error", "px", real, S::reprojection, Y | J | B | O,
             [](const C& c) { return of(c.rms); }, [](C& c, const V& v) { c.rms = v[0]; }}
          .always_there().batch("rms_px").leading(),
      Figure{"used_points", "count", count_, S::reprojection, J | O,
             [](const C& c) { return of(static_cast<double>(c.used_points)); },
             [](C& c, const V& v) { c.used_points = count(v); }}
          .always_there(),
      Figure{"test_reprojection_error", "px", real, S::held_out, Y | J | B | O,
             [](const C& c) { return of(c.test_rms); }, [](C& c, const V& v) { c.test_rms = v[0]; }}
          .batch("test_rms_px").leading(),
      Figure{"opencv_fit_rms_px", "px", real, S::opencv_fit, Y | J | B,
             [](const C& c) { return of(c.opencv_fit_rms_px); }, [](C& c, const V& v) { c.opencv_fit_rms_px = v[0]; }}
          .always_there().batch("opencv_fit_rms_px"),
      Figure{"opencv_fit_max_px", "px", real, S::opencv_fit, Y | J,
             [](const C& c) { return of(c.opencv_fit_max_px); }, [](C& c, const V& v) { c.opencv_fit_max_px = v[0]; }}
          .always_there(),
      Figure{"board_warp", "length_unit", vector_, S::board, Y | J | B,
             [](const C& c) { return c.board_warp_refined ? std::optional<V>({c.board_warp.kx, c.board_warp.ky}) : std::nullopt; },
             // the extent the bow spreads over is the board's, not the file's
             [](C& c, const V& v) { c.board_warp.kx = v[0], c.board_warp.ky = v[1], c.board_warp_refined = true; }}
          .vector(2, "kx ky")
          .comment("board bow kx ky (length_unit): z = kx (1 - xn^2) + ky (1 - yn^2), xn yn in [-1, 1] over the corners")
          .batch("board_warp"),
      Figure{"sigma_fx_fy_cx_cy", "px", vector_, S::uncertainty, J,
             [](const C& c) { return of(c.sigma_fxfycxcy); }, [](C& c, const V& v) { c.sigma_fxfycxcy = vec<4>(v); }}
          .vector(4, "fx fy cx cy"),
      Figure{"projection_uncertainty_px", "px", vector_, S::uncertainty, Y | J | B,
             [](const C& c) { return of(c.projection_uncertainty_px); },
             [](C& c, const V& v) { c.projection_uncertainty_px = vec<3>(v); }}
          .vector(3, "centre median max")
          .comment("projection 1-sigma of rays (px): imager centre, median and max over the observed region")
          .batch("uncertainty_median_px", 1),
      Figure{"imager_coverage", "fraction", real, S::coverage, Y | J | B,
             [](const C& c) { return of(c.imager_coverage); }, [](C& c, const V& v) { c.imager_coverage = v[0]; }}
          .batch("imager_coverage"),
      Figure{"incidence_range_deg", "deg", vector_, S::coverage, Y | J,
             [](const C& c) { return of(c.incidence_range_deg); }, [](C& c, const V& v) { c.incidence_range_deg = vec<2>(v); }}
          .vector(2, "min max"),
      Figure{"test_reprojection_error_all", "px", real, S::held_out, Y | J | B | O,
             [](const C& c) { return of(c.test_rms_all); }, [](C& c, const V& v) { c.test_rms_all = v[0]; }}
          .batch("test_rms_all_px"),
      Figure{"test_outliers", "count", count_, S::held_out, Y | J | B | O,
             [](const C& c) { return of(c.test_outliers); }, [](C& c, const V& v) { c.test_outliers = count(v); }}
          .batch("test_outliers"),
      Figure{"halves_diff_rms_px", "px", real, S::held_out, Y | J | B | O,
             [](const C& c) { return c.cross_validation ? of(c.cross_validation->halves_diff_rms_px) : std::nullopt; },
             [](C& c, const V& v) { cross_validation(c).halves_diff_rms_px = v[0]; }}
          .in("cross_validation")
          .comment("the even and odd views' models: difference over the observed region (px), each on the other's corners")
          .batch("halves_diff_rms_px"),
      Figure{"halves_diff_max_px", "px", real, S::held_out, Y | J | B | O,
             [](const C& c) { return c.cross_validation ? of(c.cross_validation->halves_diff_max_px) : std::nullopt; },
             [](C& c, const V& v) { cross_validation(c).halves_diff_max_px = v[0]; }}
          .in("cross_validation").batch("halves_diff_max_px"),
      Figure{"heldout_rms_px", "px", real, S::held_out, Y | J | B | O,
             [](const C& c) { return c.cross_validation ? of(c.cross_validation->heldout_rms_px) : std::nullopt; },
             [](C& c, const V& v) { cross_validation(c).heldout_rms_px = v[0]; }}
          .in("cross_validation").batch("heldout_rms_px"),
      Figure{"iterations", "count", count_, S::solver, J,
             [](const C& c) { return of(static_cast<double>(c.iterations)); },
             [](C& c, const V& v) { c.iterations = count(v); }}
          .always_there(),
      Figure{"seconds", "s", real, S::solver, J,
             [](const C& c) { return of(c.seconds); }, [](C& c, const V& v) { c.seconds = v[0]; }}
          .always_there(),
      Figure{"ros_fit_rms_px", "px", real, S::opencv_fit, Y | J,
             [](const C& c) { return of(c.ros_fit_rms_px); }, [](C& c, const V& v) { c.ros_fit_rms_px = v[0]; }}
          .comment("--ros-camera-info's distortion as image_geometry reads it (projectPoints and undistortPoints), "
                   "RMS and max over the observed region"),
      Figure{"ros_fit_max_px", "px", real, S::opencv_fit, Y | J,
             [](const C& c) { return of(c.ros_fit_max_px); }, [](C& c, const V& v) { c.ros_fit_max_px = v[0]; }},
  };
  return table;
}

const Figure& figure_named(const std::string& name);  // throws std::logic_error for an unknown name

// One ungrouped row, or the adjacent rows of one group.
struct FigureRun {
  const char* group = nullptr;
  std::vector<const Figure*> rows;
};
// The runs of `section`'s rows carried by `output`, in table order.
std::vector<FigureRun> figure_runs(FigureSection section, FigureOutput output);

// calibrate's stdout summary after "OUT: method M, model X, N views": each phrase is printed
// when its first figure is there. {name} is a figure (a count as %d, a number as %g),
// {name:.4f} a number with that printf conversion; a later figure that is absent prints as 0
// (a count) or nan.
inline const std::vector<std::string>& summary_phrases() {
  static const std::vector<std::string> phrases = {
      ", {used_points} corners\nRMS {avg_reprojection_error:.4f} px",
      ", test RMS {test_reprojection_error:.4f} px ({test_outliers} outliers excluded; all "
      "{test_reprojection_error_all:.4f} px)",
      "\ncross-validation: halves differ by RMS {cross_validation.halves_diff_rms_px:.4f} px (max "
      "{cross_validation.halves_diff_max_px:.4f}) over the observed region, held-out RMS "
      "{cross_validation.heldout_rms_px:.4f} px",
  };
  return phrases;
}
std::string format_summary_phrases(const CalibrationFigures& figures);

// The text a group carries besides its figures, under the key "failure" of its YAML map and JSON
// object, "" when none: cross_validation's failure. And its setter for the YAML reader.
inline std::string group_failure(const CalibrationFigures& c, const std::string& group) {
  return group == "cross_validation" && c.cross_validation ? c.cross_validation->failure : std::string();
}
inline void set_group_failure(CalibrationFigures& c, const std::string& group, const std::string& text) {
  if (group == "cross_validation") figure_access::cross_validation(c).failure = text;
}

}  // namespace decal

// The figure table (core/camera/figures.h): every figure set to its own value goes through
// each output its row declares and comes back exactly (the YAML writer and reader, the JSON
// report, the batch summary read from the YAML, the stdout summary), and no output carries a
// figure its row does not declare.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "core/camera/figures.h"
#include "core/camera/registry.h"
#include "core/io/calibration_yaml.h"
#include "tool/batch_summary.h"
#include "tool/calibrate_report.h"

using namespace decal;

namespace {

// A three-view calibration without any figure set.
Calibration bare_calibration() {
  Calibration c;
  c.camera.image_width = 1280;
  c.camera.image_height = 800;
  c.board_width = 8;
  c.board_height = 6;
  c.square_size = 24.4;
  c.method = "zhang";
  c.calibration_time = "Wed Dec 23 12:00:00 2026";
  c.camera.K = cv::Matx33d(612.25, 0, 641.5, 0, 611.75, 399.25, 0, 0, 1);
  c.camera.distortion = std::shared_ptr<DistortionModel>(
      make_distortion_model("kannala-brandt", {0.0125, -0.003, 0.0007, -0.0001}, DistortionModel::Domain::Normalized, {0, 0})
          .release());
  for (int i = 0; i < 3; ++i) {
    c.poses.push_back({cv::Vec3d(0.1 * i, -0.2, 0.05), cv::Vec3d(-70, 10.0 * i, 400 + i)});
    c.per_view_rms.push_back(0.21 + i / 9.0);
    c.image_names.push_back("view" + std::to_string(i) + ".png");
  }
  return c;
}

// Row i's own value: fractions that no decimal text of fewer than 17 digits holds exactly, so
// that a figure written with fewer digits or another figure's value shows.
FigureValue own_value(const Figure& f, int i) {
  FigureValue v;
  for (int k = 0; k < f.size; ++k)
    v.push_back(f.kind == FigureKind::count ? 3.0 + 5 * i : (1 + i) / 7.0 + k / 3.0 + 0.000123456789);
  return v;
}

Calibration with_every_figure() {
  Calibration c = bare_calibration();
  int i = 0;
  for (const Figure& f : figure_table()) f.set(c, own_value(f, i++));
  return c;
}

std::string tmp_path(const std::string& leaf) {
  return "/tmp/decal_figures_test_" + std::to_string(::getpid()) + "_" + leaf;
}

std::string ten_digits(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

std::vector<std::string> split(const std::string& line, char sep) {
  std::vector<std::string> out(1);
  for (char ch : line) {
    if (ch == sep) out.emplace_back();
    else out.back().push_back(ch);
  }
  return out;
}

bool yaml_has_key(const std::string& text, const std::string& key) {
  return text.rfind(key + ":", 0) == 0 || text.find("\n" + key + ":") != std::string::npos ||
         text.find(" " + key + ":") != std::string::npos;
}

}  // namespace

TEST_CASE("the figure table is consistent", "[figures]") {
  std::set<std::string> names, batch_names;
  const std::vector<Figure>& table = figure_table();
  REQUIRE(table.size() >= 15);
  for (size_t i = 0; i < table.size(); ++i) {
    const Figure& f = table[i];
    INFO("figure " << f.name());
    CHECK(names.insert(f.name()).second);
    CHECK(f.unit != nullptr);
    CHECK(f.get != nullptr);
    CHECK(f.set != nullptr);
    CHECK(f.outputs != 0);
    CHECK((f.kind == FigureKind::vector) == (f.size > 1));
    if (f.kind == FigureKind::vector) CHECK(static_cast<int>(f.part_names().size()) == f.size);
    CHECK(f.carried_by(kBatchSummary) == (f.batch_name != nullptr));
    if (f.batch_name) CHECK(batch_names.insert(f.batch_name).second);
    CHECK(f.batch_part < f.size);
    if (f.group) {  // a group's rows are adjacent and share the section
      const bool after = i > 0 && table[i - 1].group && std::string(table[i - 1].group) == f.group;
      const bool before = i + 1 < table.size() && table[i + 1].group && std::string(table[i + 1].group) == f.group;
      CHECK((after || before));
      if (after) CHECK(table[i - 1].section == f.section);
      if (after) CHECK(f.yaml_comment == nullptr);  // the group's comment is its first row's
    }
    // a value set is the value read
    Calibration c = bare_calibration();
    const FigureValue v = own_value(f, static_cast<int>(i));
    f.set(c, v);
    REQUIRE(f.get(c));
    CHECK(*f.get(c) == v);
  }
  // figures every calibration has are there in a bare one; the others are not
  const Calibration bare = bare_calibration();
  for (const Figure& f : table) {
    INFO("figure " << f.name());
    CHECK(static_cast<bool>(f.get(bare)) == f.always);
  }
}

TEST_CASE("every YAML figure round trips through the writer and the reader", "[figures][yaml]") {
  const Calibration c = with_every_figure();
  const std::string text = format_calibration_yaml(c);
  const Calibration r = parse_calibration_yaml(text, "figures.yaml");
  for (const Figure& f : figure_table()) {
    INFO("figure " << f.name());
    if (!f.carried_by(kYaml)) {
      CHECK_FALSE(yaml_has_key(text, f.key));
      continue;
    }
    CHECK(yaml_has_key(text, f.group ? f.group : f.key));
    CHECK(yaml_has_key(text, f.key));
    const auto back = f.get(r);
    REQUIRE(back);
    CHECK(*back == *f.get(c));
  }
  // the optional ones absent: not written, read back absent
  const Calibration bare = bare_calibration();
  const std::string bare_text = format_calibration_yaml(bare);
  const Calibration rb = parse_calibration_yaml(bare_text, "bare.yaml");
  for (const Figure& f : figure_table()) {
    if (!f.carried_by(kYaml) || f.always) continue;
    INFO("figure " << f.name());
    CHECK_FALSE(yaml_has_key(bare_text, f.key));
    CHECK_FALSE(f.get(rb));
  }
  // decal's own files must have the figures every calibration has
  for (const Figure& f : figure_table()) {
    if (!f.carried_by(kYaml) || !f.always) continue;
    INFO("figure " << f.name());
    std::string cut;
    std::istringstream in(bare_text);
    for (std::string line; std::getline(in, line);)
      if (line.rfind(std::string(f.key) + ":", 0) != 0) cut += line + "\n";
    CHECK_THROWS_WITH(parse_calibration_yaml(cut, "cut.yaml"), Catch::Contains("missing key " + f.name()));
  }
}

TEST_CASE("every JSON report figure is in the report with its value", "[figures][report]") {
  const Calibration c = with_every_figure();
  const nlohmann::json j = nlohmann::json::parse(tool::format_calibrate_report_json(c));
  const nlohmann::json jb = nlohmann::json::parse(tool::format_calibrate_report_json(bare_calibration()));
  for (const Figure& f : figure_table()) {
    INFO("figure " << f.name());
    const nlohmann::json& holder = f.group ? j.value(f.group, nlohmann::json()) : j;
    if (!f.carried_by(kJsonReport)) {
      CHECK_FALSE((holder.is_object() && holder.contains(f.key)));
      continue;
    }
    REQUIRE(holder.is_object());
    REQUIRE(holder.contains(f.key));
    const FigureValue v = *f.get(c);
    const nlohmann::json& x = holder[f.key];
    if (f.kind == FigureKind::vector) {
      CHECK(x.get<std::vector<double>>() == v);
    } else if (f.kind == FigureKind::count) {
      CHECK(x.is_number_integer());
      CHECK(x.get<int>() == static_cast<int>(v[0]));
    } else {
      CHECK(x.get<double>() == v[0]);
    }
    // not computed: null
    if (!f.always) CHECK(jb.at(f.group ? f.group : f.key).is_null());
  }
}

TEST_CASE("every batch figure reaches summary.csv and summary.json from the YAML", "[figures][batch]") {
  const Calibration c = with_every_figure();
  const std::string path = tmp_path("cam.yaml");
  write_calibration_yaml(path, c);
  tool::CameraSummary s;
  s.name = "cam";
  s.status = "ok";
  s.exit_code = 0;
  tool::read_numbers_from_yaml(path, &s);
  std::remove(path.c_str());
  std::istringstream csv(tool::format_summary_csv({s}));
  std::string header_line, row_line;
  std::getline(csv, header_line);
  std::getline(csv, row_line);
  const std::vector<std::string> header = split(header_line, ','), row = split(row_line, ',');
  REQUIRE(header.size() == row.size());
  const auto column = [&](const std::string& name) -> std::string {
    for (size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return row[i];
    return "(no column " + name + ")";
  };
  const nlohmann::json cam = nlohmann::json::parse(tool::format_summary_json({s}, 1, 2.5))["cameras"][0];
  int batch_figures = 0;
  for (const Figure& f : figure_table()) {
    INFO("figure " << f.name());
    if (!f.carried_by(kBatchSummary)) continue;
    ++batch_figures;
    const FigureValue v = *f.get(c);
    const auto text = [&](double x) { return f.kind == FigureKind::count ? std::to_string(static_cast<int>(x)) : ten_digits(x); };
    if (f.batch_part >= 0 || f.size == 1) {
      const double x = v[f.batch_part >= 0 ? f.batch_part : 0];
      CHECK(column(f.batch_name) == text(x));
      CHECK(cam.at(f.batch_name).dump() == text(x));
    } else {
      const std::vector<std::string> parts = f.part_names();
      for (int k = 0; k < f.size; ++k) {
        CHECK(column(std::string(f.batch_name) + "_" + parts[k]) == text(v[k]));
        CHECK(cam.at(f.batch_name).at(k).dump() == text(v[k]));
      }
    }
  }
  CHECK(batch_figures >= 10);
  // the batch's own and the camera's columns keep their places
  CHECK(header[0] == "name");
  CHECK(column("fx") == "612.25");
  CHECK(column("model") == "kannala-brandt");
}

TEST_CASE("the stdout summary shows its figures", "[figures][stdout]") {
  std::set<std::string> in_phrases;
  for (const std::string& phrase : summary_phrases())
    for (size_t at = phrase.find('{'); at != std::string::npos; at = phrase.find('{', at + 1))
      in_phrases.insert(phrase.substr(at + 1, phrase.find_first_of(":}", at) - at - 1));
  for (const Figure& f : figure_table()) {
    INFO("figure " << f.name());
    CHECK(f.carried_by(kStdoutSummary) == (in_phrases.count(f.name()) == 1));
  }
  Calibration c = bare_calibration();
  c.rms = 0.2468;
  c.used_points = 2016;
  CHECK(format_summary_phrases(c) == ", 2016 corners\nRMS 0.2468 px");
  c.test_rms = 0.3125;
  c.test_outliers = 4;
  c.cross_validation = Calibration::CrossValidation{0.0625, 0.25, 0.375};
  CHECK(format_summary_phrases(c) ==
        ", 2016 corners\nRMS 0.2468 px, test RMS 0.3125 px (4 outliers excluded; all nan px)\n"
        "cross-validation: halves differ by RMS 0.0625 px (max 0.2500) over the observed region, held-out RMS 0.3750 px");
}

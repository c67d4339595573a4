#include "core/camera/figures.h"

#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

namespace decal {

std::vector<std::string> Figure::part_names() const {
  std::vector<std::string> names;
  std::istringstream in(parts ? parts : "");
  for (std::string n; in >> n;) names.push_back(n);
  return names;
}

const Figure& figure_named(const std::string& name) {
  for (const Figure& f : figure_table())
    if (f.name() == name) return f;
  throw std::logic_error("no figure named " + name);
}

std::vector<FigureRun> figure_runs(FigureSection section, FigureOutput output) {
  std::vector<FigureRun> runs;
  for (const Figure& f : figure_table()) {
    if (f.section != section || !f.carried_by(output)) continue;
    const bool same_group = !runs.empty() && f.group && runs.back().group &&
                            std::string(f.group) == runs.back().group;
    if (!same_group) runs.push_back({f.group, {}});
    runs.back().rows.push_back(&f);
  }
  return runs;
}

std::string format_summary_phrases(const CalibrationFigures& figures) {
  std::string out;
  for (const std::string& phrase : summary_phrases()) {
    std::string text;
    bool first = true, shown = true;
    for (size_t i = 0; i < phrase.size() && shown;) {
      if (phrase[i] != '{') {
        text += phrase[i++];
        continue;
      }
      const size_t close = phrase.find('}', i);
      const std::string field = phrase.substr(i + 1, close - i - 1);
      i = close + 1;
      const size_t colon = field.find(':');
      const Figure& f = figure_named(field.substr(0, colon));
      const std::optional<FigureValue> v = f.get(figures);
      if (first && !v) shown = false;
      first = false;
      char buf[64];
      if (f.kind == FigureKind::count)
        std::snprintf(buf, sizeof buf, "%d", v ? static_cast<int>((*v)[0]) : 0);
      else
        std::snprintf(buf, sizeof buf, colon == std::string::npos ? "%g" : ("%" + field.substr(colon + 1)).c_str(),
                      v ? (*v)[0] : NAN);
      text += buf;
    }
    if (shown) out += text;
  }
  return out;
}

}  // namespace decal

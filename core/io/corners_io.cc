// Strict reader and writer of mrcal's corners.vnl (see corners_io.h for the format).
//
// Rules beyond the header's summary, chosen so that no malformed file is read silently:
//   - vnlog comments: "##..." and "#!..." anywhere, a bare "#" line; after the legend any
//     other "#..." line is a comment too, except a repeated legend (concatenated files).
//   - whitespace-only lines are ignored; a trailing '\r' (CRLF files) and a UTF-8 BOM on
//     the first line are stripped.
//   - an image's rows are one contiguous block of exactly width*height rows; an image with
//     no detection is the single row "FILE - - -" (a full block with no present corner is
//     skipped the same way); a view with too few present corners (options), or with all of
//     them on one board row or column, is an error (the pipeline cannot use it).
//   - level: integer 0..30 -> weight 0.5^level; '-' or negative -> missing (mrcal).
//   - limits (corners_io.h): line length, views and corner rows in all, checked as they come.
#include "core/io/corners_io.h"


#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <algorithm>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <vector>

#include "core/io/atomic_file.h"
#include "core/io/bounded_line.h"
#include "core/distinct_inputs.h"
#include "core/error.h"

namespace decal {

namespace {

constexpr int kMaxLevel = 30;          // 0.5^30 ~ 1e-9: beyond that a weight means nothing

// Tokens separated by spaces or tabs (the only whitespace a line can hold: other control
// characters are refused before). Not an istringstream: that was 4 % of a calibration.
std::vector<std::string> split_ws(const std::string& line) {
  std::vector<std::string> tok;
  size_t i = 0;
  while (true) {
    i = line.find_first_not_of(" \t", i);
    if (i == std::string::npos) break;
    const size_t j = line.find_first_of(" \t", i);
    tok.push_back(line.substr(i, j == std::string::npos ? std::string::npos : j - i));
    if (j == std::string::npos) break;
    i = j;
  }
  return tok;
}

std::string quoted(const std::string& s) { return quote_input(s); }

bool is_non_finite_word(std::string s) {
  if (!s.empty() && (s[0] == '+' || s[0] == '-')) s.erase(0, 1);
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s == "nan" || s == "inf" || s == "infinity" || s.rfind("nan(", 0) == 0;
}

// A decimal floating-point number (no hex, no nan/inf), whole token.
double parse_coordinate(const std::string& tok, const std::string& file, long line,
                        const char* what) {
  if (tok.find_first_not_of("0123456789+-.eE") != std::string::npos) {
    if (is_non_finite_word(tok))
      throw InputError(file, line, std::string(what) + " " + quoted(tok) + " is not finite");
    throw InputError(file, line, std::string(what) + " " + quoted(tok) + " is not a number");
  }
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(tok.c_str(), &end);
  if (end != tok.c_str() + tok.size() || end == tok.c_str())
    throw InputError(file, line, std::string(what) + " " + quoted(tok) + " is not a number");
  if (!std::isfinite(v))
    throw InputError(file, line, std::string(what) + " " + quoted(tok) + " is out of range");
  return v;
}

// Integer level, optional sign, decimal digits only.
long parse_level(const std::string& tok, const std::string& file, long line) {
  size_t start = (tok[0] == '+' || tok[0] == '-') ? 1 : 0;
  if (start == tok.size() || tok.find_first_not_of("0123456789", start) != std::string::npos)
    throw InputError(file, line, "level " + quoted(tok) + " is not an integer or '-'");
  if (tok.size() > 12) return tok[0] == '-' ? -1 : kMaxLevel + 1;  // out of range either way
  return std::strtol(tok.c_str(), nullptr, 10);
}

// What the files of one run share: image names seen (name -> file, first line of its
// block) and the counts the limits apply to.
struct Totals {
  std::map<std::string, std::pair<std::string, long>> images;
  long rows = 0;
};

// One image's block as it is being read.
struct Block {
  std::string name;
  long first_line = 0;
  long last_line = 0;
  int rows = 0;
  bool first_row_all_dash = false;  // "FILE - - -" as the first row
  View view;
};

class Reader {
 public:
  Reader(const std::string& file, int width, int height, const CornersReadOptions& options, Totals& totals)
      : file_(file), width_(width), height_(height), n_(width * height), options_(options), totals_(totals) {
    obs_.width = width;
    obs_.height = height;
  }

  void line(std::string text, long lineno) {
    last_line_ = lineno;
    if (!text.empty() && text.back() == '\r') text.pop_back();
    if (lineno == 1 && text.rfind("\xEF\xBB\xBF", 0) == 0) text.erase(0, 3);
    for (unsigned char c : text)
      if (c < 0x20 && c != '\t')
        throw InputError(file_, lineno, "contains a control character (code " +
                                            std::to_string(static_cast<int>(c)) + ")");
    const auto first = text.find_first_not_of(" \t");
    if (first == std::string::npos) return;  // blank
    if (text[first] == '#') return hash_line(text.substr(first), lineno);
    if (!have_legend_)
      throw InputError(file_, lineno, "data before the legend line '# filename x y level'");
    data_line(split_ws(text), lineno);
  }

  // Observations so far, without the minimum-views check (read_corners_files checks the total).
  Observations finish(bool check_min_views = true) {
    if (!have_legend_) {
      if (last_line_ == 0) throw InputError(file_, 1, "empty file (expected the legend '# filename x y level')");
      throw InputError(file_, last_line_, "no legend line '# filename x y level'");
    }
    if (!block_.name.empty()) close_block(last_line_, true);
    const int usable = static_cast<int>(obs_.views.size());
    if (check_min_views && usable < options_.min_views)
      throw InputError(file_, std::max(1L, last_line_),
                       "only " + std::to_string(usable) + " usable image" + (usable == 1 ? "" : "s") +
                           " (with detected corners), at least " + std::to_string(options_.min_views) +
                           " needed");
    return std::move(obs_);
  }

 private:
  void hash_line(const std::string& text, long lineno) {
    if (text.rfind("##", 0) == 0 || text.rfind("#!", 0) == 0) return;
    const auto tok = split_ws(text.substr(1));
    if (tok.empty()) return;  // a bare '#'
    const bool is_legend = tok == std::vector<std::string>{"filename", "x", "y", "level"};
    if (have_legend_) {
      if (is_legend)
        throw InputError(file_, lineno, "second legend line (first at line " + std::to_string(legend_line_) +
                                            "; files concatenated?)");
      return;  // a comment after the legend
    }
    if (!is_legend) {
      std::string got;
      for (const auto& t : tok) got += (got.empty() ? "" : " ") + t;
      throw InputError(file_, lineno, "legend is " + quoted("# " + got) + ", expected '# filename x y level'");
    }
    have_legend_ = true;
    legend_line_ = lineno;
  }

  void data_line(const std::vector<std::string>& tok, long lineno) {
    if (tok.size() != 4)
      throw InputError(file_, lineno, "expected 4 columns 'filename x y level', got " + std::to_string(tok.size()));
    const std::string& name = tok[0];
    if (name == "-") throw InputError(file_, lineno, "filename is '-'");

    if (++totals_.rows > kMaxCornerRows)
      throw InputError(file_, lineno, "more than " + std::to_string(kMaxCornerRows) +
                                          " corner rows in all (decal's limit)");
    if (name != block_.name) {
      if (!block_.name.empty()) close_block(lineno, false);
      auto seen = totals_.images.find(name);
      if (seen != totals_.images.end()) {
        const auto& [file, first] = seen->second;
        if (file == file_)
          throw InputError(file_, lineno, "image " + quoted(name) + " appears again (its block started at line " +
                                              std::to_string(first) + ")");
        throw InputError(file_, lineno, "image " + quoted(name) + " is also in " + file + " (line " +
                                            std::to_string(first) + ")");
      }
      if (static_cast<long>(totals_.images.size()) >= kMaxViews)
        throw InputError(file_, lineno, "more than " + std::to_string(kMaxViews) + " images in all (decal's limit)");
      totals_.images[name] = {file_, lineno};
      block_ = Block{};
      block_.name = name;
      block_.first_line = lineno;
      block_.view.name = name;
      block_.view.points.reserve(n_);
      block_.view.weights.reserve(n_);
    }
    if (block_.rows == n_)
      throw InputError(file_, lineno, "image " + quoted(name) + " has more than " + std::to_string(n_) +
                                          " rows (a " + board_text() + " board has " + std::to_string(n_) +
                                          " corners per image; block started at line " +
                                          std::to_string(block_.first_line) + ")");

    const bool x_dash = tok[1] == "-", y_dash = tok[2] == "-", level_dash = tok[3] == "-";
    if (x_dash != y_dash)
      throw InputError(file_, lineno, std::string(x_dash ? "x is '-' but y is given" : "x is given but y is '-'") +
                                          " (a missing corner is '- -')");
    double weight = 0.0;  // level '-': a corner to ignore (mrcal)
    if (!level_dash) {
      const long level = parse_level(tok[3], file_, lineno);
      if (level > kMaxLevel)
        throw InputError(file_, lineno, "level " + tok[3].substr(0, 80) + " is out of range (0.." + std::to_string(kMaxLevel) +
                                            ", or negative for a missing corner)");
      weight = level < 0 ? 0.0 : std::ldexp(1.0, -static_cast<int>(level));
    }
    cv::Point2d q(0, 0);
    if (!x_dash) {
      q.x = parse_coordinate(tok[1], file_, lineno, "x");
      q.y = parse_coordinate(tok[2], file_, lineno, "y");
      if (weight > 0) check_on_imager(q, name, lineno);
    } else {
      weight = 0.0;
    }
    if (block_.rows == 0) block_.first_row_all_dash = x_dash && level_dash;
    block_.view.points.push_back(weight > 0 ? q : cv::Point2d(0, 0));
    block_.view.weights.push_back(weight);
    block_.last_line = lineno;
    ++block_.rows;
  }

  // Called when the block ends: at the first row of the next image (`lineno`) or at the
  // end of the file (at_eof).
  void close_block(long lineno, bool at_eof) {
    Block b = std::move(block_);
    block_ = Block{};
    if (b.rows == 1 && b.first_row_all_dash && n_ != 1) return skip(b.name);
    if (b.rows != n_) {
      const std::string have = "image " + quoted(b.name) + " has " + std::to_string(b.rows) + " of the " +
                               std::to_string(n_) + " rows of a " + board_text() + " board (block started at line " +
                               std::to_string(b.first_line) + ")";
      if (at_eof) throw InputError(file_, b.last_line, "file ends inside a block: " + have);
      throw InputError(file_, lineno, "image changes mid-block: " + have);
    }
    const int present = b.view.count_present();
    if (present == 0) return skip(b.name);
    if (present < options_.min_corners_per_view)
      throw InputError(file_, b.first_line, "image " + quoted(b.name) + " has only " + std::to_string(present) +
                                                " detected corner" + (present == 1 ? "" : "s") + ", at least " +
                                                std::to_string(options_.min_corners_per_view) + " needed" +
                                                (options_.min_corners_per_view > kMinCornersHomography
                                                     ? " by the projective correction"
                                                     : ""));
    std::vector<char> row_seen(height_, 0), col_seen(width_, 0);
    for (int i = 0; i < n_; ++i)
      if (b.view.present(i)) row_seen[i / width_] = col_seen[i % width_] = 1;
    if (std::count(row_seen.begin(), row_seen.end(), 1) < 2 || std::count(col_seen.begin(), col_seen.end(), 1) < 2)
      throw InputError(file_, b.first_line, "image " + quoted(b.name) + ": its detected corners lie on one board " +
                                                "row or column (a view needs corners on 2 rows and 2 columns)");
    obs_.views.push_back(std::move(b.view));
  }

  // A corner off the imager means the image size (or the file) is wrong: wrong size,
  // width and height swapped, or corners of another camera.
  void check_on_imager(const cv::Point2d& q, const std::string& name, long lineno) const {
    const cv::Size& s = options_.image_size;
    if (s.width <= 0 || s.height <= 0) return;
    const double m = 0.5 + kImageMarginPx;
    if (q.x >= -m && q.y >= -m && q.x <= s.width - 1 + m && q.y <= s.height - 1 + m) return;
    char buf[96];
    std::snprintf(buf, sizeof buf, "(%.6g, %.6g)", q.x, q.y);
    throw InputError(file_, lineno, "corner " + std::string(buf) + " of image " + quoted(name) + " is outside the " +
                                        std::to_string(s.width) + "x" + std::to_string(s.height) +
                                        " image (--image-size wrong, or width and height swapped?)");
  }

  void skip(const std::string& name) {
    obs_.skipped.push_back(name);
    if (options_.warn_skipped)
      std::cerr << "decal: warning: " << file_ << ": image " << name << " has no detection, skipped\n";
  }

  std::string board_text() const { return std::to_string(width_) + "x" + std::to_string(height_); }

  std::string file_;
  int width_, height_, n_;
  CornersReadOptions options_;
  Observations obs_;
  bool have_legend_ = false;
  long legend_line_ = 0;
  long last_line_ = 0;
  Block block_;
  Totals& totals_;
};

Observations parse_with(std::istream& in, const std::string& name, int width, int height,
                        const CornersReadOptions& options, Totals& totals, bool check_min_views) {
  if (width < 2 || height < 2)
    throw InputError("corners: board must have at least 2x2 corners, got " + std::to_string(width) + "x" +
                     std::to_string(height));
  Reader reader(name, width, height, options, totals);
  std::vector<char> buf;
  std::string text;
  long lineno = 0;
  while (read_bounded_line(in, buf, text, kMaxLineBytes, name, lineno + 1)) reader.line(text, ++lineno);
  return reader.finish(check_min_views);
}

// The same view under two names (identical corners) counts twice in the fit: refused,
// naming both blocks.
void refuse_repeated_views(const Observations& obs, const Totals& totals) {
  const auto r = first_repeated_view(obs);
  if (!r) return;
  const std::string& earlier = obs.views[r->earlier].name;
  const std::string& later = obs.views[r->later].name;
  const auto& [file, line] = totals.images.at(later);
  const auto& [first_file, first_line] = totals.images.at(earlier);
  throw InputError(file, line, "image " + quote_input(later) + " has the same corners as image " + quote_input(earlier) +
                                   " (" + first_file + ":" + std::to_string(first_line) + "): the same view given twice");
}

void open_corners(std::ifstream& in, const std::string& path) {
  in.open(path, std::ios::binary);
  if (!in) throw InputError(path, 0, "cannot open corners file");
}

}  // namespace

Observations parse_corners_vnl(std::istream& in, const std::string& name, int width, int height,
                               const CornersReadOptions& options) {
  Totals totals;
  Observations obs = parse_with(in, name, width, height, options, totals, true);
  refuse_repeated_views(obs, totals);
  return obs;
}

Observations read_corners_vnl(const std::string& path, int width, int height,
                              const CornersReadOptions& options) {
  std::ifstream in;
  open_corners(in, path);
  return parse_corners_vnl(in, path, width, height, options);
}

Observations read_corners_files(const std::vector<std::string>& paths, int width, int height,
                                const CornersReadOptions& options) {
  if (paths.empty()) throw InputError("corners: no corner file given");
  Observations all;
  all.width = width;
  all.height = height;
  Totals totals;
  DistinctFiles files("corner file");
  for (const std::string& path : paths) {
    files.add(path);
    std::ifstream in;
    open_corners(in, path);
    Observations o = parse_with(in, path, width, height, options, totals, paths.size() == 1);
    for (auto& v : o.views) all.views.push_back(std::move(v));
    for (auto& s : o.skipped) all.skipped.push_back(std::move(s));
  }
  if (paths.size() > 1 && static_cast<int>(all.views.size()) < options.min_views)
    throw InputError(paths.back() + ": " + std::to_string(all.views.size()) + " images with detections in the " +
                     std::to_string(paths.size()) + " corner files, at least " + std::to_string(options.min_views) +
                     " needed");
  refuse_repeated_views(all, totals);
  return all;
}

std::string format_corners_vnl(const Observations& obs, const std::string& comment) {
  std::string out;
  if (!comment.empty()) {
    std::istringstream ss(comment);
    for (std::string l; std::getline(ss, l);) out += "## " + l + "\n";
  }
  out += "# filename x y level\n";
  const auto check_name = [](const std::string& name) {
    if (name.empty() || name == "-" || name[0] == '#' ||
        name.find_first_of(" \t\r\n") != std::string::npos)
      throw InputError("corners: image name " + quoted(name) + " cannot be written to corners.vnl");
  };
  const size_t n = static_cast<size_t>(obs.width) * static_cast<size_t>(obs.height);
  char buf[128];
  for (const View& v : obs.views) {
    check_name(v.name);
    if (v.points.size() != n || v.weights.size() != n)
      throw InputError("corners: view " + quoted(v.name) + " has " + std::to_string(v.points.size()) +
                       " points, the board has " + std::to_string(n));
    for (size_t i = 0; i < n; ++i) {
      const double w = v.weights[i];
      if (!(w > 0)) {
        out += v.name + " - - -\n";
        continue;
      }
      const cv::Point2d& q = v.points[i];
      if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(w))
        throw InputError("corners: view " + quoted(v.name) + " point " + std::to_string(i) + " is not finite");
      // weight w -> level round(-log2 w), clamped to 0..kMaxLevel (weights >= 1 -> 0).
      // Never '-': mrcal reads a '-' level as a missing corner.
      const long level = std::min<long>(kMaxLevel, std::max(0L, std::lround(-std::log2(w))));
      std::snprintf(buf, sizeof buf, " %.17g %.17g %ld\n", q.x, q.y, level);
      out += v.name + buf;
    }
  }
  for (const std::string& name : obs.skipped) {
    check_name(name);
    out += name + " - - -\n";
  }
  return out;
}

void write_corners_vnl(const std::string& path, const Observations& obs, const std::string& comment) {
  write_file_atomic(path, format_corners_vnl(obs, comment));
}

}  // namespace decal

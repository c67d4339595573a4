#include "core/io/nesting_depth.h"

#include <vector>

#include "core/error.h"

namespace decal {
namespace {

bool xml_deeper_than(const std::string& t, int max_depth) {
  int depth = 0;
  size_t i = 0;
  const auto skip_past = [&](const char* end) {
    const size_t at = t.find(end, i);
    i = at == std::string::npos ? t.size() : at + std::char_traits<char>::length(end);
  };
  while ((i = t.find('<', i)) != std::string::npos) {
    if (t.compare(i, 4, "<!--") == 0) {
      skip_past("-->");
    } else if (t.compare(i, 9, "<![CDATA[") == 0) {
      skip_past("]]>");
    } else if (t.compare(i, 2, "<?") == 0) {
      skip_past("?>");
    } else if (t.compare(i, 2, "<!") == 0) {
      skip_past(">");
    } else if (t.compare(i, 2, "</") == 0) {
      if (depth > 0) --depth;
      skip_past(">");
    } else {
      const size_t close = t.find('>', i);
      if (close == std::string::npos) return false;
      if (t[close - 1] != '/' && ++depth > max_depth) return true;
      i = close + 1;
    }
  }
  return false;
}

bool yaml_deeper_than(const std::string& t, int max_depth) {
  int flow = 0;                // open [ and { (they may span lines)
  std::vector<size_t> block;   // the indentation columns of the open block levels
  size_t start = 0;
  while (start < t.size()) {
    size_t end = t.find('\n', start);
    if (end == std::string::npos) end = t.size();
    size_t i = start;
    if (flow == 0) {  // block context: indentation and "- " items
      while (i < end && t[i] == ' ') ++i;
      if (i < end && t[i] != '#' && t[i] != '\r') {
        const size_t col = i - start;
        while (!block.empty() && block.back() >= col) block.pop_back();
        block.push_back(col);
        while (i < end && t[i] == '-' && (i + 1 == end || t[i + 1] == ' ')) {
          ++i;
          while (i < end && t[i] == ' ') ++i;
          block.push_back(i - start);
        }
        if (static_cast<int>(block.size()) > max_depth) return true;
      }
    }
    for (; i < end; ++i) {
      const char c = t[i];
      const bool token_start = i == start || t[i - 1] == ' ' || t[i - 1] == '\t' || t[i - 1] == '[' ||
                               t[i - 1] == '{' || t[i - 1] == ',' || t[i - 1] == ':';
      if (c == '#' && (i == start || t[i - 1] == ' ' || t[i - 1] == '\t')) break;  // a comment
      if ((c == '"' || c == '\'') && token_start) {  // a quoted string, to its end or the line's
        for (++i; i < end; ++i) {
          if (c == '"' && t[i] == '\\') {
            ++i;
          } else if (t[i] == c) {
            if (c == '\'' && i + 1 < end && t[i + 1] == '\'') ++i;  // '' inside '...'
            else break;
          }
        }
      } else if (c == '[' || c == '{') {
        if (++flow + static_cast<int>(block.size()) > max_depth) return true;
      } else if ((c == ']' || c == '}') && flow > 0) {
        --flow;
      }
    }
    start = end + 1;
  }
  return false;
}

}  // namespace

bool nested_deeper_than(const std::string& text, int max_depth) {
  const size_t first = text.find_first_not_of(" \t\r\n");
  if (first == std::string::npos) return false;
  return text[first] == '<' ? xml_deeper_than(text, max_depth) : yaml_deeper_than(text, max_depth);
}

void refuse_deep_nesting(const std::string& text, const std::string& path, int max_depth) {
  if (nested_deeper_than(text, max_depth))
    throw InputError(path, 0, "nested deeper than " + std::to_string(max_depth) + " levels (not a calibration file)");
}

}  // namespace decal

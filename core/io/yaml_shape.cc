#include "core/io/yaml_shape.h"

#include "core/error.h"

namespace decal {

namespace {

bool blank_or_comment(const std::string& text, size_t from, size_t end) {
  const size_t c = text.find_first_not_of(" \t\r", from);
  return c >= end || text[c] == '#';
}

}  // namespace

void refuse_misindented_yaml(const std::string& text, const std::string& path) {
  // cv::FileStorage takes a text for YAML only when it starts with "%YAML" (after a UTF-8 mark)
  const size_t start = text.compare(0, 3, "\xEF\xBB\xBF") == 0 ? 3 : 0;
  if (text.compare(start, 5, "%YAML") != 0) return;
  const auto refuse = [&](int line, const std::string& what) {
    throw InputError(path, line, what + ": not a YAML document cv::FileStorage can read");
  };
  long first_key = -1;  // column of the top collection, as OpenCV counts it
  bool top_is_sequence = false, started = false, ended = false;
  int line_no = 0;
  for (size_t pos = 0; pos < text.size();) {
    size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    ++line_no;
    size_t content = text.find_first_not_of(" \t\r", pos);
    const size_t next = end + 1;
    if (content >= end || text[content] == '#') {
      pos = next;
      continue;
    }
    if (ended) refuse(line_no, "text after the document end '...'");
    if (!started && text[content] == '%') {  // a directive before the document
      pos = next;
      continue;
    }
    if (text.compare(content, 3, "---") == 0) {
      if (first_key >= 0 || started) refuse(line_no, "a second document '---'");
      started = true;
      content = text.find_first_not_of(" \t\r", content + 3);
      if (content >= end || text[content] == '#') {
        pos = next;
        continue;
      }
    }
    started = true;
    const long column = static_cast<long>(content - pos);
    if (text.compare(content, 3, "...") == 0 && (first_key < 0 || column <= first_key)) {
      if (!blank_or_comment(text, content + 3, end)) refuse(line_no, "text after the document end '...'");
      ended = true;
      pos = next;
      continue;
    }
    const char after = content + 1 < end ? text[content + 1] : ' ';
    const bool entry = text[content] == '-' && (after == ' ' || after == '\t' || after == '\r');
    if (first_key < 0) {
      first_key = column;
      top_is_sequence = entry;  // a top-level list: read, then refused as no map of keys
    } else if (column < first_key) {
      refuse(line_no, "indented less than the first key (column " + std::to_string(first_key + 1) + ")");
    } else if (column == first_key && entry && !top_is_sequence) {
      refuse(line_no, "a sequence entry '-' at the top level");
    }
    pos = next;
  }
}

}  // namespace decal

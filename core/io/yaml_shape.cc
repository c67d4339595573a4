#include "core/io/yaml_shape.h"

#include <algorithm>

#include "core/error.h"

namespace decal {

namespace {

bool blank_or_comment(const std::string& text, size_t from, size_t end) {
  const size_t c = text.find_first_not_of(" \t", from);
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
  for (size_t pos = start; pos < text.size();) {  // (the mark is no content of the first line)
    const size_t newline = std::min(text.find('\n', pos), text.size());
    const size_t next = newline + 1;
    // OpenCV's parser takes a '\r' it meets for the end of the line: what follows is not read
    const size_t end = static_cast<size_t>(
        std::find(text.begin() + static_cast<long>(pos), text.begin() + static_cast<long>(newline), '\r') -
        text.begin());
    ++line_no;
    size_t content = text.find_first_not_of(" \t", pos);
    if (content >= end || text[content] == '#') {
      pos = next;
      continue;
    }
    if (ended) refuse(line_no, "text after the document end '...'");
    if (!started && text[content] == '%') {  // a directive before the document
      pos = next;
      continue;
    }
    const auto marker = [&](const char* m) { return content + 3 <= end && text.compare(content, 3, m) == 0; };
    if (marker("---")) {
      if (first_key >= 0 || started) refuse(line_no, "a second document '---'");
      started = true;
      content = text.find_first_not_of(" \t", content + 3);
      if (content >= end || text[content] == '#') {
        pos = next;
        continue;
      }
    }
    started = true;
    const long column = static_cast<long>(content - pos);
    if (marker("...") && (first_key < 0 || column <= first_key)) {
      if (!blank_or_comment(text, content + 3, end)) refuse(line_no, "text after the document end '...'");
      ended = true;
      pos = next;
      continue;
    }
    const char after = content + 1 < end ? text[content + 1] : ' ';
    const bool entry = text[content] == '-' && (after == ' ' || after == '\t');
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

#include "core/io/yaml_shape.h"

#include "core/error.h"

namespace decal {

void refuse_misindented_yaml(const std::string& text, const std::string& path) {
  const size_t first = text.find_first_not_of(" \t\r\n");
  if (first == std::string::npos || text[first] == '<' || text[first] == '{') return;  // XML, JSON
  long base = -1;
  int line_no = 0;
  bool ended = false;
  bool sequence = false;  // a document end marker "..." at column 0 was seen
  for (size_t pos = 0; pos < text.size();) {
    size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    ++line_no;
    const size_t content = text.find_first_not_of(" \t\r", pos);
    if (content < end && text[content] != '#') {
      // nothing may follow the document's end: OpenCV 4.6 loops forever on "...-" or a "-" line after "..."
      const bool end_marker = content == pos && text.compare(content, 3, "...") == 0;
      const size_t rest = end_marker ? text.find_first_not_of(" \t\r", content + 3) : std::string::npos;
      if (ended || (end_marker && rest < end && text[rest] != '#'))
        throw InputError(path, line_no, "text after the document end '...': not a YAML file cv::FileStorage can read");
      ended = ended || end_marker;
    }
    if (content < end) {
      const char c = text[content];
      const bool marker = text.compare(content, 3, "---") == 0 || text.compare(content, 3, "...") == 0;
      if (c != '#' && c != '%' && !marker) {
        const long indent = static_cast<long>(content - pos);
        // a sequence entry at the column of the top mapping's keys: no YAML, and OpenCV 4.6 loops
        // forever on some such texts (found by fuzzing)
        const bool entry = c == '-' && (content + 1 >= end || text[content + 1] == ' ' || text[content + 1] == '\t' ||
                                        text[content + 1] == '\r');
        if (entry && indent == base && !sequence)
          throw InputError(path, line_no, "a sequence entry '-' at the top level: not a YAML mapping cv::FileStorage can read");
        if (base < 0) {
          base = indent;
          sequence = entry;  // a top-level list: read, then refused as no map of keys
        } else if (indent < base) {
          throw InputError(path, line_no,
                           "indented less than the first key (column " + std::to_string(base + 1) +
                               "): not a YAML mapping cv::FileStorage can read");
        }
      }
    }
    pos = end + 1;
  }
}

}  // namespace decal

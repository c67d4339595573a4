#include "core/io/xml_shape.h"

#include <algorithm>

#include "core/error.h"

namespace decal {

void refuse_truncated_xml(const std::string& text, const std::string& path) {
  const size_t start = text.compare(0, 3, "\xEF\xBB\xBF") == 0 ? 3 : 0;
  if (text.compare(start, 5, "<?xml") != 0) return;
  const size_t last = text.find_last_not_of(" \t\r\n");
  if (last == std::string::npos || text[last] != '=') return;
  const int line = 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(last), '\n'));
  throw InputError(path, line, "ends after an attribute's '=': not an XML file cv::FileStorage can read");
}

}  // namespace decal

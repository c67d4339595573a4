// A pre-check of the block structure of a YAML text before cv::FileStorage parses it.
// OpenCV 4.6's YAML parser ends the top collection at a line indented left of its first key
// (the first key's column counts after a "---" on its line) or at a "..." at that column; it then
// skips three characters and scans for the next document, and loops forever when it meets a '-'
// that does not begin "---" (found by fuzzing, e.g. "%YAML:1.0\n n: 1\nm  -\n "). decal's files
// are one document, so such texts are refused before the parser sees them: a line left of the
// first key, a second "---", anything after a "..." end, and a sequence entry "- " at the column
// of the top mapping's keys. Lines end where OpenCV ends them: at a '\n' or at a '\r'.
#pragma once
#include <string>

namespace decal {

// Throws InputError "PATH:LINE: ..." naming the first line that breaks the shape above, for a
// text cv::FileStorage reads as YAML (one starting with "%YAML", after a byte order mark);
// other texts (JSON, XML, or no format OpenCV knows) pass untouched.
void refuse_misindented_yaml(const std::string& text, const std::string& path);

}  // namespace decal

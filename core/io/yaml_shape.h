// A pre-check of the block structure of a YAML text before cv::FileStorage parses it:
// OpenCV 4.6's YAML parser loops forever on some texts whose lines are indented less than
// their first key (found by fuzzing, e.g. "%YAML:1.0\n n: 1\nm  -\n "). Such a text is not
// valid YAML either (a line left of its mapping's indentation ends no open mapping), so it is
// refused before the parser sees it. So is anything after a document end marker "..." (it loops
// forever on "%YAML:1.0\nn: 1\n...-\n", and decal's files are one document), and a sequence entry
// "- " at the column of the top mapping's keys.
#pragma once
#include <string>

namespace decal {

// Throws InputError "PATH:LINE: indented less than the first key ..." for a YAML text (one
// not starting with '<' or '{') with a content line left of its first key's column; "PATH:LINE:
// text after the document end" for content after a column-0 "..." (on its line or later ones).
void refuse_misindented_yaml(const std::string& text, const std::string& path);

}  // namespace decal

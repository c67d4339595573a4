// A pre-check of an XML text before cv::FileStorage parses it: OpenCV 4.6's XML parser
// dereferences a null pointer when the text ends after an attribute's '=' (found by fuzzing:
// "<?xml version="; blanks after the '=' too). Such a text is cut short, so it is refused first.
#pragma once
#include <string>

namespace decal {

// Throws InputError "PATH:LINE: ends after an attribute's '=' ..." for a text cv::FileStorage
// reads as XML (one starting with "<?xml", after a byte order mark) whose last character other
// than a blank is '='; other texts pass untouched.
void refuse_truncated_xml(const std::string& text, const std::string& path);

}  // namespace decal

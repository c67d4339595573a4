// A cheap pre-scan of a YAML, JSON or XML text for its nesting depth, so that a file nested
// thousands of levels deep is refused before cv::FileStorage's recursive parser overflows
// the stack on it.
//
// The depth is estimated, never underestimated for what the parsers recurse on: block YAML
// by its indentation levels and "- " items, flow YAML and JSON by their brackets, XML by its
// open tags; quoted strings and comments are passed over.
#pragma once
#include <string>

namespace decal {

// The deepest nesting no deeper than any decal, OpenCV or ROS file needs by far.
constexpr int kMaxNestingDepth = 64;

// True when `text` nests deeper than `max_depth` levels (stops scanning there).
bool nested_deeper_than(const std::string& text, int max_depth);

// Throws InputError "PATH: nested deeper than N levels" when it does.
void refuse_deep_nesting(const std::string& text, const std::string& path, int max_depth = kMaxNestingDepth);

}  // namespace decal

// Checks of image files that OpenCV does not make, done before it decodes them: a missing
// file is one line of ours (not OpenCV's WARN), PNG and JPEG headers give the size before
// anything is allocated (kMaxImagePixels), and their structure is walked to its end marker
// so that a truncated file is an error, not a grey image that "has no board".
#pragma once
#include <string>
#include <vector>

namespace decal {

// Largest image decal reads (docs/formats.md, "Limits"): 100 Mpixel, e.g. 12000x8000.
constexpr long long kMaxImagePixels = 100000000;

// Throws InputError("PATH: problem") when the file cannot be opened, is not a regular file
// or is empty, and for PNG and JPEG files when the header's size exceeds kMaxImagePixels or
// the file ends before IEND / EOI. Other formats are left to OpenCV (and its pixel limit,
// set to kMaxImagePixels by image_io.cc).
void check_image_file(const std::string& path);

// The same image twice (same name, or the same file under two names) -> InputError.
void check_distinct_images(const std::vector<std::string>& paths);

}  // namespace decal

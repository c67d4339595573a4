// Checks of image files that OpenCV does not make, done before it decodes them: a missing
// file is one line of ours (not OpenCV's WARN), PNG and JPEG headers give the size before
// anything is allocated (kMaxImagePixels), and their structure is walked to its end marker
// so that a truncated file is an error, not a grey image that "has no board". PNG chunks
// are checked against their CRC-32 (ISO/IEC 15948, 5.3) and IHDR's bit depth against its
// colour type (table 11.1), so that libpng never gets to print its own error.
#pragma once
#include <string>

namespace decal {

// Largest image decal reads (docs/formats.md, "Limits"): 100 Mpixel, e.g. 12000x8000.
constexpr long long kMaxImagePixels = 100000000;

struct ImageFileInfo {
  bool png = false, jpeg = false;
  bool png_alpha = false;               // PNG colour type 4 or 6, or a tRNS chunk
  unsigned long long content_hash = 0;  // fnv1a64 of the file's bytes (core/distinct_inputs.h)
};

// Throws InputError("PATH: problem") when the file cannot be opened, is not a regular file
// or is empty, and for PNG and JPEG files when the header's size exceeds kMaxImagePixels or
// the file ends before IEND / EOI; for PNG also on a chunk whose CRC does not match and on
// a bit depth its colour type does not allow. Other formats are left to OpenCV (and its
// pixel limit, set to kMaxImagePixels by image_io.cc) and to image_io.cc's decoder checks.
ImageFileInfo check_image_file(const std::string& path);

}  // namespace decal

// libFuzzer target: parse_calibration_yaml (core/io/calibration_yaml.h) on arbitrary bytes,
// the YAML/JSON/XML reader behind --calib (cv::FileStorage after the nesting pre-scan).
// The reader may only answer with a Calibration or InputError; anything else (another
// exception, a sanitizer report, a crash, a stack overflow) is a finding. What it accepts
// and the writer takes (a foreign file's partial per-view lists it does not) must read back.
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/error.h"
#include "core/io/calibration_yaml.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  decal::Calibration cal;
  try {
    cal = decal::parse_calibration_yaml(text, "fuzz.yaml");
  } catch (const decal::InputError&) {
    return 0;
  }
  if (cal.camera.image_width <= 0 || cal.camera.image_height <= 0 || !(cal.camera.K(0, 0) > 0) || !(cal.camera.K(1, 1) > 0)) __builtin_trap();
  std::string again;
  try {
    again = decal::format_calibration_yaml(cal);
  } catch (const decal::InputError&) {
    return 0;
  }
  decal::parse_calibration_yaml(again, "roundtrip.yaml");
  return 0;
}

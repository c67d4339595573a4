// libFuzzer target: check_cameramodel_text (core/io/cameramodel_io.h) on arbitrary bytes,
// then libmrcal's parser on whatever it lets through, as `decal validate --calib` does.
// The check may only throw InputError; a text it passes must not crash
// mrcal_read_cameramodel_string (which may still refuse it).
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/error.h"
#include "core/io/cameramodel_io.h"
extern "C" {
#include <mrcal/mrcal.h>
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    decal::check_cameramodel_text(text, "fuzz.cameramodel");
  } catch (const decal::InputError&) {
    return 0;
  }
  mrcal_cameramodel_t* model = mrcal_read_cameramodel_string(text.data(), static_cast<int>(text.size()));
  mrcal_free_cameramodel(&model);
  return 0;
}

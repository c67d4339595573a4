#include "tool/calibrate_flags.h"

namespace decal::tool {

const std::vector<FlagSpec>& calibration_flags() {
  static const std::vector<FlagSpec> flags = {
      {"board"},      {"spacing"},    {"object-points"}, {"units"}, {"image-size"}, {"method"},
      {"correction"}, {"refine", 0},  {"no-refine", 0},  {"model"}, {"cai-deg"},    {"focal"},
      {"focal-weight"}, {"max-rms"},  {"board-warp", 0}, {"flat-board", 0}, {"max-uncertainty"}, {"min-coverage"},
      {"marker"}, {"dictionary"},  // ChArUco boards
      {"cross-validate", 0},
      {"for", 1, true}, {"max-export-error"}};  // the exports' consumers and their gate
  return flags;
}

std::vector<FlagSpec> calibrate_flags() {
  std::vector<FlagSpec> flags = calibration_flags();
  for (const FlagSpec& f : std::vector<FlagSpec>{{"corners", 1, true},
                                                 {"images", 1, true},
                                                 {"test-corners"},
                                                 {"o"},
                                                 {"save-corners"},
                                                 {"cameramodel"},
                                                 {"report"},
                                                 {"plots"},
                                                 {"ros-camera-info"},
                                                 {"quiet", 0}})
    flags.push_back(f);
  return flags;
}

}  // namespace decal::tool

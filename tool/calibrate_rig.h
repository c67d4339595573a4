// decal calibrate with several cameras (--camera given): stereo pairs and multi-camera rigs.
#pragma once
#include <string>
#include <vector>

namespace decal::tool {

// The part of "decal help calibrate" on rigs.
extern const char* const kRigUsage;

// True when the arguments ask for a rig (a --camera flag).
bool wants_rig(const std::vector<std::string>& argv);

// Runs the rig calibration; returns the exit code (throws as every command does).
int run_rig(const std::vector<std::string>& argv);

}  // namespace decal::tool

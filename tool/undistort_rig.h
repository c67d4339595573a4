// decal undistort --rig: stereo rectification of a rig pair (core/rig/rectify.h).
#pragma once
#include <string>
#include <vector>

namespace decal::tool {

extern const char* kUndistortRigUsage;

// The command with `argv` as for "decal undistort" (it holds --rig); returns the exit code.
int run_undistort_rig(const std::vector<std::string>& argv);

}  // namespace decal::tool

// Which views of which cameras were taken at the same instant (a frame), by mrcal's rule:
// per camera, its image names share a prefix and a suffix, and what lies between them is
// the frame number, "xxxNNNyyy"; identical numbers across cameras are one time-synchronised
// observation (mrcal-calibrate-cameras' manual). The common prefix and suffix are taken over
// the camera's image names (without their folders) and never end or start inside the number
// (left01 ... left09 give prefix "left", not "left0"); the numbers compare as integers.
#pragma once
#include <string>
#include <vector>

#include "core/observations.h"

namespace decal {

// Every camera's views and, for each view, its frame.
struct RigViews {
  std::vector<std::string> camera_names;
  std::vector<Observations> cameras;              // per camera, its views in input order
  std::vector<std::vector<int>> frame_of_view;    // per camera and view: index into frame_ids
  std::vector<std::string> frame_ids;             // the frame numbers as text, ascending
  // The views of camera c at frame f, or -1.
  int view_at(int c, int f) const;
  // Frames seen by camera c, ascending.
  std::vector<int> frames_of(int c) const;
};

// fnmatch(3) of each glob on the views' names: camera c gets the views its glob matches.
// Throws InputError for a glob matching no view and for a view matched by two globs.
std::vector<Observations> split_by_globs(const Observations& all, const std::vector<std::string>& globs);

// The frame numbers of each camera's views (rule above) and the frames they form. Throws
// InputError, naming camera and image, for a name without a number between the camera's
// prefix and suffix, two views of one camera with one number, and when no frame is seen by
// two cameras (the numbers pair no images).
RigViews assign_frames(const std::vector<std::string>& camera_names, const std::vector<Observations>& cameras);

// The views of `rv` whose frames are listed in `keep` (indices into rv.frame_ids), as a
// RigViews of those frames only.
RigViews select_frames(const RigViews& rv, const std::vector<int>& keep);

}  // namespace decal

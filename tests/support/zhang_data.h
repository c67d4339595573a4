// Zhang's MSR data set from samples/zhang for the tests: 16x16 corners (non-uniform
// spacing, explicit object points in inches), 5 views.
#pragma once
#include <string>

#include "core/board.h"
#include "core/io/object_points.h"
#include "core/io/corners_io.h"
#include "core/observations.h"

namespace decal::test {

struct ZhangMsr {
  Board board;
  Observations obs;
};

inline ZhangMsr load_zhang_msr() {
  const std::string dir = std::string(DECAL_SOURCE_DIR) + "/samples/zhang/";
  ZhangMsr d;
  d.board = read_object_points(dir + "object-points-16x16.txt", 16, 16, "in");
  d.obs = read_corners_vnl(dir + "corners-16x16.vnl", 16, 16);
  return d;
}

}  // namespace decal::test

// Small types shared by every stage of the pipeline.
#pragma once
#include <string>

#include <opencv2/core.hpp>

namespace decal {

struct Pose {          // cam_from_board, OpenCV convention
  cv::Vec3d rvec{0, 0, 0};
  cv::Vec3d tvec{0, 0, 0};
};

struct CorrectionStats {  // the decoupled method's point correction
  std::string kind;       // "projective" | "paper"
  double cai_radius_px = 0;
  int cai_points = 0;
  int moved_points = 0;
  double objective_before = 0;
  double objective_after = 0;
  int iterations = 0;
};

// The centre of an image in pixels, with pixel (0,0) the centre of the top-left pixel.
inline cv::Point2d image_centre(cv::Size size) { return {(size.width - 1) / 2.0, (size.height - 1) / 2.0}; }

}  // namespace decal

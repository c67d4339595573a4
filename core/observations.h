// Detected corners: per image its name and W x H detected points in board order.
#pragma once
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace decal {

struct View {
  std::string name;                 // image file name as in corners.vnl
  std::vector<cv::Point2d> points;  // board order; undefined where weight == 0
  std::vector<double> weights;      // 0 = missing (level '-' or negative); else 0.5^level

  bool present(int i) const { return weights[i] > 0.0; }
  int count_present() const {
    int n = 0;
    for (double w : weights) n += w > 0.0;
    return n;
  }
};

struct Observations {
  int width = 0, height = 0;        // board size the blocks were read with
  std::vector<View> views;          // only images with a detection
  std::vector<std::string> skipped; // images listed as "FILENAME - - -"
};

}  // namespace decal

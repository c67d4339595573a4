// opencv_calibrate: cv::calibrateCamera with CALIB_RATIONAL_MODEL (k1 k2 p1 p2 k3 k4 k5 k6)
// on a corners.vnl, for bench/speed.sh -- the OpenCV baseline without any Python start-up.
//
//   opencv_calibrate --corners FILE --board WxH --spacing LEN --image-size WxH [--lu]
//                    [--repeat N]
// Prints one line: "rms_px=R fx=.. fy=.. cx=.. cy=.. seconds=S" where S is the median wall
// time of the N calibrateCamera calls (reading the file excluded; default N = 1).
// --lu adds CALIB_USE_LU (much faster than the default SVD).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/core/utility.hpp>

#include "core/board.h"
#include "core/io/corners_io.h"
#include "core/error.h"
#include "tool/args.h"

namespace {

std::string flag_value(int& i, int argc, char** argv) {
  if (i + 1 >= argc) throw decal::InputError(std::string(argv[i]) + " needs a value");
  return argv[++i];
}

}  // namespace

int main(int argc, char** argv) {
  cv::setNumThreads(1);  // the same single-threaded footing as decal
  try {
    std::string corners, board_text, spacing_text, size_text;
    bool lu = false;
    int repeat = 1;
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      if (a == "--corners") corners = flag_value(i, argc, argv);
      else if (a == "--board") board_text = flag_value(i, argc, argv);
      else if (a == "--spacing") spacing_text = flag_value(i, argc, argv);
      else if (a == "--image-size") size_text = flag_value(i, argc, argv);
      else if (a == "--repeat") repeat = std::max(1, std::stoi(flag_value(i, argc, argv)));
      else if (a == "--lu") lu = true;
      else throw decal::InputError("unknown argument " + a);
    }
    if (corners.empty() || board_text.empty() || spacing_text.empty() || size_text.empty())
      throw decal::InputError("usage: opencv_calibrate --corners FILE --board WxH --spacing LEN --image-size WxH [--lu] [--repeat N]");
    const auto [w, h] = decal::tool::parse_board_size(board_text);
    const auto [spacing, unit] = decal::tool::parse_length(spacing_text);
    const auto x = size_text.find('x');
    if (x == std::string::npos) throw decal::InputError("--image-size: '" + size_text + "' is not WxH");
    const int iw = std::stoi(size_text.substr(0, x)), ih = std::stoi(size_text.substr(x + 1));
    const decal::Board board = decal::make_uniform_board(w, h, spacing, unit);
    decal::CornersReadOptions ro;
    ro.warn_skipped = false;
    const decal::Observations obs = decal::read_corners_vnl(corners, w, h, ro);

    std::vector<std::vector<cv::Point3f>> object;
    std::vector<std::vector<cv::Point2f>> image;
    for (const auto& v : obs.views) {
      std::vector<cv::Point3f> P;
      std::vector<cv::Point2f> q;
      for (int i = 0; i < board.size(); ++i)
        if (v.present(i)) {
          P.emplace_back(board.points[i]);
          q.emplace_back(v.points[i]);
        }
      object.push_back(P);
      image.push_back(q);
    }
    const int flags = cv::CALIB_RATIONAL_MODEL | (lu ? cv::CALIB_USE_LU : 0);
    std::vector<double> times;
    double rms = 0;
    cv::Mat K, D;
    for (int r = 0; r < repeat; ++r) {
      std::vector<cv::Mat> rv, tv;
      K.release();
      D.release();
      const auto t0 = std::chrono::steady_clock::now();
      rms = cv::calibrateCamera(object, image, cv::Size(iw, ih), K, D, rv, tv, flags);
      times.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
    std::sort(times.begin(), times.end());
    std::printf("rms_px=%.6f fx=%.3f fy=%.3f cx=%.3f cy=%.3f seconds=%.6f\n", rms, K.at<double>(0, 0),
                K.at<double>(1, 1), K.at<double>(0, 2), K.at<double>(1, 2), times[times.size() / 2]);
    return 0;
  } catch (const decal::InputError& e) {
    std::cerr << "opencv_calibrate: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "opencv_calibrate: " << e.what() << "\n";
    return 3;
  }
}

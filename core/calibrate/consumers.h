// The programs that load decal's exports (--for), and which native models each loads exactly:
// the model whose export is a copy of its parameters, not a fit.
//   opencv          the YAML's camera_matrix / distortion_coefficients (cv::undistort,
//                   cv::projectPoints: OpenCV's 8-coefficient model k1 k2 p1 p2 k3 k4 k5 k6):
//                   opencv8, and poly-r2 / poly-r2-r4 (k1, k2 of the same model)
//   opencv-fisheye  the YAML's fisheye_camera_matrix / fisheye_distortion_coefficients
//                   (cv::fisheye, theta_d = theta (1 + k1 theta^2 + ... + k4 theta^8)): kannala-brandt
//   ros             --ros-camera-info (image_geometry: plumb_bob and rational_polynomial are
//                   OpenCV's model, equidistant is cv::fisheye's): opencv8, poly-r2, poly-r2-r4, kannala-brandt
//   mrcal           --cameramodel (LENSMODEL_OPENCV8 written for them): opencv8, poly-r2, poly-r2-r4
// poly-r2 / poly-r2-r4 are exact in the Normalized domain about the principal point (the zhang
// method's); the other models' exports are fits (core/calibrate/export_fit.h).
#pragma once
#include <string>
#include <vector>

namespace decal {

enum class Consumer { OpenCV, OpenCVFisheye, Ros, Mrcal };

// "opencv", "opencv-fisheye", "ros", "mrcal".
const char* consumer_name(Consumer consumer);

// The values of --for (each a name or a comma list), in order, without repeats. Throws
// InputError "--for: 'X' is not one of opencv, opencv-fisheye, ros, mrcal" for anything else.
std::vector<Consumer> parse_consumers(const std::vector<std::string>& values);

// The native models `consumer` loads exactly (above).
const std::vector<std::string>& models_loaded_exactly(Consumer consumer);

// The models every one of `consumers` loads exactly, in models_loaded_exactly's order of the
// first; empty when they share none.
std::vector<std::string> models_loaded_by_all(const std::vector<Consumer>& consumers);

// "ros,mrcal".
std::string consumers_text(const std::vector<Consumer>& consumers);

}  // namespace decal

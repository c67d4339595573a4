// decal_imageio: the only code of decal linked against OpenCV's imgcodecs. Debian's
// libopencv_imgcodecs pulls in GDAL and ~140 shared libraries, ~0.08 s of CPU at every
// process start; core/imaging/image_io.cc loads this module with dlopen only when an image is read
// or one written ("decal detect", "calibrate --images", "decal undistort", "--plots",
// validate's plot), so "decal calibrate" from corner files and every camera process of
// "decal batch" start without them.
// C linkage so that core/imaging/image_io.cc finds the entry points by plain names.
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

extern "C" {

// 8-bit grayscale image of a file; *out stays empty when the file cannot be read.
void decal_imageio_read_gray(const char* path, cv::Mat* out) {
  try {
    *out = cv::imread(path, cv::IMREAD_GRAYSCALE);
  } catch (const cv::Exception&) {
    out->release();
  }
}

// The image of a file in its own channels and depth (EXIF orientation applied, as in the
// grayscale read); *out stays empty when the file cannot be read.
void decal_imageio_read_any(const char* path, cv::Mat* out) {
  try {
    *out = cv::imread(path, cv::IMREAD_ANYCOLOR | cv::IMREAD_ANYDEPTH);
  } catch (const cv::Exception&) {
    out->release();
  }
}

// Bytes of an image encoded by the file extension `ext` (".jpg", ".png", ...); false when
// the format is unknown or encoding fails.
bool decal_imageio_encode(const char* ext, const cv::Mat* img, std::vector<unsigned char>* out) {
  try {
    return cv::imencode(ext, *img, *out);
  } catch (const cv::Exception&) {
    return false;
  }
}

// PNG bytes of an 8-bit image; false when encoding fails.
bool decal_imageio_encode_png(const cv::Mat* img, std::vector<unsigned char>* out) {
  try {
    return cv::imencode(".png", *img, *out);
  } catch (const cv::Exception&) {
    return false;
  }
}

}  // extern "C"

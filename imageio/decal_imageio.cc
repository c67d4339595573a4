// decal_imageio: the only code of decal linked against OpenCV's imgcodecs. Debian's
// libopencv_imgcodecs pulls in GDAL and ~140 shared libraries, ~0.08 s of CPU at every
// process start; core/imaging/image_io.cc loads this module with dlopen only when an image is read
// or one written ("decal detect", "calibrate --images", "decal undistort", "--plots",
// validate's plot), so "decal calibrate" from corner files and every camera process of
// "decal batch" start without them.
// C linkage so that core/imaging/image_io.cc finds the entry points by plain names.
//
// What the codecs say. libjpeg, libpng and libtiff (and OpenCV's own log) print their
// warnings and errors on the process's stderr, where they would stand before or instead of
// decal's one line, and cv::imread gives no way to install their handlers. So a decode runs
// with file descriptor 2 pointed at an anonymous in-memory file (memfd_create; tmpfile() where
// that fails) and whatever was written there is handed back to the caller, which judges it
// and names the file. A file, not a pipe: a pipe blocks the writer once its buffer is full,
// and the decoder is the writer. One decode at a time (a mutex): fd 2 belongs to the whole
// process, so two concurrent decodes would swap their messages; decal's other threads do not
// write to stderr while images are read.
#include <sys/mman.h>
#include <unistd.h>

#include <cstdio>
#include <mutex>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

namespace {

std::mutex decode_mutex;

// Runs `decode` with stderr captured into `messages`.
template <class F>
void with_stderr_captured(std::string* messages, F decode) {
  std::lock_guard<std::mutex> lock(decode_mutex);
  messages->clear();
  std::fflush(stderr);
  int sink = memfd_create("decal-imageio-stderr", MFD_CLOEXEC);
  FILE* tmp = nullptr;
  if (sink < 0 && (tmp = std::tmpfile())) sink = fileno(tmp);
  const int saved = sink >= 0 ? dup(2) : -1;
  if (saved < 0 || dup2(sink, 2) < 0) {  // cannot redirect: decode uncaptured
    decode();
    if (saved >= 0) close(saved);
    if (tmp) std::fclose(tmp); else if (sink >= 0) close(sink);
    return;
  }
  decode();
  std::fflush(stderr);
  dup2(saved, 2);
  close(saved);
  char buf[4096];
  if (lseek(sink, 0, SEEK_SET) == 0)
    for (ssize_t n; messages->size() < (1 << 16) && (n = read(sink, buf, sizeof buf)) > 0;) messages->append(buf, n);
  if (tmp) std::fclose(tmp); else close(sink);
}

}  // namespace

extern "C" {

// The image of a file decoded with cv::imread's `flags`; *out stays empty when it cannot be
// decoded. *messages receives what the codecs printed meanwhile.
void decal_imageio_read(const char* path, int flags, cv::Mat* out, std::string* messages) {
  with_stderr_captured(messages, [&] {
    try {
      *out = cv::imread(path, flags);
    } catch (const cv::Exception& e) {
      out->release();
      messages->append(e.what());
    }
  });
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

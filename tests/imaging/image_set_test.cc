// One camera's image set: directories expand to their image files by name, mixed image
// sizes and repeated images are refused naming the image.
#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "core/error.h"
#include "core/imaging/image_set.h"

using namespace decal;
namespace fs = std::filesystem;

namespace {

// A black binary PGM of w x h: readable, no board in it.
void write_pgm(const fs::path& p, int w, int h, char grey = 0) {
  std::ofstream f(p, std::ios::binary);
  f << "P5\n" << w << " " << h << "\n255\n" << std::string(static_cast<size_t>(w) * h, grey);
}

struct TempDir {
  fs::path path = fs::temp_directory_path() / ("decal_image_set_" + std::to_string(::getpid()));
  TempDir() { fs::create_directories(path); }
  ~TempDir() { fs::remove_all(path); }
};

}  // namespace

TEST_CASE("image set: a directory gives its image files sorted by name", "[image_set]") {
  TempDir t;
  for (const char* n : {"b.PNG", "a.jpg", "c.pgm", "notes.txt", "d.tiff"}) std::ofstream(t.path / n) << "x";
  fs::create_directories(t.path / "sub.jpg");  // a directory, not a file
  const auto files = expand_image_paths({(t.path).string(), "given.png"});
  REQUIRE(files.size() == 5);
  CHECK(files[0] == (t.path / "a.jpg").string());
  CHECK(files[1] == (t.path / "b.PNG").string());
  CHECK(files[2] == (t.path / "c.pgm").string());
  CHECK(files[3] == (t.path / "d.tiff").string());
  CHECK(files[4] == "given.png");  // a file is kept as given, even when it does not exist
  fs::create_directories(t.path / "empty");
  CHECK_THROWS_WITH(expand_image_paths({(t.path / "empty").string()}),
                    Catch::Contains("empty") && Catch::Contains("no image files"));
}

TEST_CASE("image set: one size for all images, each image once", "[image_set]") {
  TempDir t;
  write_pgm(t.path / "a.pgm", 64, 48);
  write_pgm(t.path / "b.pgm", 64, 48, 1);
  write_pgm(t.path / "c.pgm", 48, 64);
  const Board board = make_uniform_board(9, 6, 25, "mm");
  const std::string a = (t.path / "a.pgm").string(), b = (t.path / "b.pgm").string(), c = (t.path / "c.pgm").string();
  const ImageSet ok = detect_image_set({a, b}, board, /*quiet=*/true);
  CHECK(ok.size == cv::Size(64, 48));
  CHECK(ok.observations.views.empty());
  CHECK(ok.observations.skipped.size() == 2);
  CHECK_THROWS_WITH(detect_image_set({a, b, c}, board, true),
                    Catch::StartsWith(c + ": image is 48x64 but " + a + " is 64x48"));
  CHECK_THROWS_WITH(detect_image_set({a, b, a}, board, true), Catch::StartsWith(a + ": image given twice"));
  fs::copy_file(a, t.path / "copy.pgm");
  const std::string copy = (t.path / "copy.pgm").string();
  CHECK_THROWS_WITH(detect_image_set({a, b, copy}, board, true),
                    copy + ": has the same content as " + a + " (image given twice)");
  fs::create_symlink(b, t.path / "link.pgm");
  CHECK_THROWS_WITH(detect_image_set({a, b, (t.path / "link.pgm").string()}, board, true),
                    Catch::StartsWith((t.path / "link.pgm").string() + ": is the same file as " + b));
  // One DistinctFiles over two calls (a rig's cameras): an image of the first is refused in the second.
  DistinctFiles seen("image");
  detect_image_set({a}, board, true, &seen);
  CHECK_THROWS_WITH(detect_image_set({copy}, board, true, &seen), Catch::StartsWith(copy + ": has the same content as " + a));
  CHECK_THROWS_AS(detect_image_set({}, board, true), InputError);
}

TEST_CASE("image set: a folder's bad entry is named, the first by name, whatever the listing order", "[image_set]") {
  TempDir t;
  const fs::path d = t.path / "dir";
  fs::create_directories(d);
  for (int i = 0; i < 12; ++i) write_pgm(d / ("v" + std::to_string(10 + i) + ".pgm"), 8, 8, static_cast<char>(i));
  fs::create_symlink(d / "nowhere.pgm", d / "zz.pgm");
  fs::create_symlink(d / "m-loop.pgm", d / "m-loop.pgm");
  fs::create_symlink(d / "nowhere.txt", d / "notes.txt");  // not an image name: not looked at
  CHECK_THROWS_WITH(expand_image_paths({d.string()}),
                    Catch::StartsWith((d / "m-loop.pgm").string() + ": is a symbolic link that cannot be followed"));
  fs::remove(d / "m-loop.pgm");
  CHECK_THROWS_WITH(expand_image_paths({d.string()}),
                    (d / "zz.pgm").string() + ": is a dangling symbolic link (its target does not exist), in the image folder " +
                        d.string());
  fs::remove(d / "zz.pgm");
  fs::create_directories(d / "sub.pgm");  // a folder with an image's name: skipped
  const auto files = expand_image_paths({d.string()});
  REQUIRE(files.size() == 12);
  CHECK(std::is_sorted(files.begin(), files.end()));
}

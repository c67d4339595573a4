// render_charuco OUTDIR [DICTIONARY]: the rendered ChArUco calibration set of
// tests/support/charuco_render.h (10x8 squares of 30 mm, 22 mm markers, DICT_4X4_50 unless
// given; camera fx = fy = 520, 800x600, k1 = -0.28, k2 = 0.08) as OUTDIR/viewNN.png, for
// tests/cli/charuco.sh. Prints the true fx and how many corners lie inside each view.
#include <cstdio>
#include <string>

#include <opencv2/imgcodecs.hpp>

#include "support/charuco_render.h"

int main(int argc, char** argv) {
  if (argc < 2 || argc > 3) {
    std::fprintf(stderr, "usage: render_charuco OUTDIR [DICTIONARY]\n");
    return 2;
  }
  const std::string dir = argv[1];
  const decal::Board board = decal::make_charuco_board(10, 8, 30.0, 22.0, "mm", argc > 2 ? argv[2] : "DICT_4X4_50");
  const decal::testing::CharucoCamera camera;
  const decal::testing::CharucoRenderer renderer(board, camera);
  const auto poses = decal::testing::charuco_poses(board);
  std::printf("fx %.6f\n", camera.K(0, 0));
  for (size_t v = 0; v < poses.size(); ++v) {
    char name[32];
    std::snprintf(name, sizeof name, "view%02zu.png", v + 1);
    if (!cv::imwrite(dir + "/" + name, renderer.render(poses[v]))) {
      std::fprintf(stderr, "render_charuco: cannot write %s/%s\n", dir.c_str(), name);
      return 1;
    }
    std::vector<bool> inside;
    renderer.corners(poses[v], &inside);
    int n = 0;
    for (bool b : inside) n += b;
    std::printf("%s %d of %d corners inside\n", name, n, board.size());
  }
  return 0;
}

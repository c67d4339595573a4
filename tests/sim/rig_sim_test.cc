// The rig simulator (core/sim/rig_sim.h): views are the true lenses' images of the frames'
// board poses through the cameras' extrinsics, links decide which cameras see a frame,
// partial frames, seeded determinism, the truth file's round trip and the spec reader.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include <opencv2/calib3d.hpp>

#include "core/error.h"
#include "core/sim/rig_sim.h"

using namespace decal;

namespace {

constexpr double kPixelTol = 1e-9;  // px: two compositions of the same rigid motions

RigSimSpec chain_spec() {
  const Board board = make_uniform_board(8, 6, 30, "mm");
  RigSimSpec s;
  s.board = board;
  s.n_frames = 24;
  s.cameras.resize(3);
  s.cameras[0].lens = default_spec(Lens::Stereographic, 700, 1024, 768, board);
  s.cameras[1].lens = default_spec(Lens::Equidistant, 650, 1024, 768, board);
  s.cameras[1].cam_from_ref = {cv::Vec3d(0, -0.5, 0), cv::Vec3d(-80, 0, -40)};
  s.cameras[2].lens = default_spec(Lens::KannalaBrandt, 300, 1024, 768, board);
  s.cameras[2].lens.kb = cv::Vec4d(0.02, -0.005, 0, 0);
  s.cameras[2].lens.max_incidence_deg = 100;
  s.cameras[2].cam_from_ref = {cv::Vec3d(0, -1.0, 0), cv::Vec3d(-20, 0, -190)};
  s.links = {{0, 1}, {1, 2}, {2}};
  return s;
}

cv::Vec3d apply(const Pose& p, const cv::Vec3d& X) {
  cv::Matx33d R;
  cv::Rodrigues(p.rvec, R);
  return R * X + p.tvec;
}

}  // namespace

TEST_CASE("rig views are the true lenses' images of the board through the extrinsics", "[sim][rig]") {
  const RigSimSpec spec = chain_spec();
  const RigSimulation sim = simulate_rig(spec);
  REQUIRE(sim.frames.size() == 24u);
  for (size_t k = 0; k < sim.frames.size(); ++k) {
    const RigSimFrame& f = sim.frames[k];
    char id[8];
    std::snprintf(id, sizeof id, "%04zu", k + 1);
    CHECK(f.id == id);
    const std::vector<int>& link = spec.links[k % spec.links.size()];
    REQUIRE(f.views.size() == link.size());
    for (size_t i = 0; i < link.size(); ++i) {
      const RigSimView& v = f.views[i];
      CHECK(v.camera == link[i]);
      CHECK(v.name == "cam" + std::to_string(v.camera) + "-" + f.id + ".png");
      const SimulationSpec& s = spec.cameras[v.camera].lens;
      const TrueLens lens = s.true_lens();
      for (size_t j = 0; j < spec.board.points.size(); ++j) {
        const cv::Point3d& P = spec.board.points[j];
        const cv::Vec3d X = apply(spec.cameras[v.camera].cam_from_ref, apply(f.ref_from_board, {P.x, P.y, P.z}));
        const auto q = lens.project(X);
        CHECK(v.present[j] == (q && q->x >= spec.margin_px && q->y >= spec.margin_px &&
                               q->x <= s.image_width - 1 - spec.margin_px && q->y <= s.image_height - 1 - spec.margin_px));
        if (!v.present[j]) continue;
        CHECK(std::abs(v.distorted[j].x - q->x) < kPixelTol);
        CHECK(std::abs(v.distorted[j].y - q->y) < kPixelTol);
        CHECK(v.observed[j] == v.distorted[j]);  // noise 0
      }
      // not a partial frame: every corner in every link camera
      CHECK(std::count(v.present.begin(), v.present.end(), 1) == static_cast<long>(v.present.size()));
    }
  }
}

TEST_CASE("rig partial frames, noise and seeds", "[sim][rig]") {
  RigSimSpec spec = chain_spec();
  spec.partial_fraction = 0.5;
  spec.noise_px = 0.5;
  const RigSimulation a = simulate_rig(spec);
  const size_t n = spec.board.points.size();
  int partial = 0;
  double sse = 0;
  long count = 0;
  for (const RigSimFrame& f : a.frames) {
    bool cut = false;
    for (const RigSimView& v : f.views) {
      const size_t present = static_cast<size_t>(std::count(v.present.begin(), v.present.end(), 1));
      CHECK(present >= 0.3 * n);
      cut |= present < n;
      for (size_t j = 0; j < n; ++j)
        if (v.present[j]) sse += std::pow(cv::norm(v.observed[j] - v.distorted[j]), 2), count += 2;
    }
    partial += cut;
  }
  CHECK(partial == 12);  // round(0.5 * 24)
  // per-coordinate sigma over ~2000 draws: within 10 % (the estimate's sd is ~2 %)
  CHECK(std::sqrt(sse / count) == Approx(0.5).epsilon(0.1));

  const RigSimulation b = simulate_rig(spec);
  RigSimSpec quiet = spec;
  quiet.noise_px = 0;
  const RigSimulation c = simulate_rig(quiet);
  RigSimSpec other = spec;
  other.seed = 2;
  const RigSimulation d = simulate_rig(other);
  for (size_t k = 0; k < a.frames.size(); ++k) {
    CHECK(a.frames[k].ref_from_board.rvec == b.frames[k].ref_from_board.rvec);
    const RigSimView &va = a.frames[k].views[0], &vb = b.frames[k].views[0];
    CHECK(va.present == vb.present);
    for (size_t j = 0; j < n; ++j)
      if (va.present[j]) CHECK(va.observed[j] == vb.observed[j]);  // missing ones are NaN
    // the noise has its own stream: the poses stay
    CHECK(a.frames[k].ref_from_board.tvec == c.frames[k].ref_from_board.tvec);
  }
  CHECK(a.frames[0].ref_from_board.tvec != d.frames[0].ref_from_board.tvec);
}

TEST_CASE("rig truth file round trip and rig observations", "[sim][rig]") {
  const RigSimulation sim = simulate_rig(chain_spec());
  const std::string dir = std::filesystem::temp_directory_path() / ("decal-rigsim-" + std::to_string(::getpid()));
  write_rig_simulation(dir, sim, "test");
  const RigTruth t = read_rig_truth(dir + "/rig-truth.yaml");
  REQUIRE(t.cam_from_ref.size() == 3u);
  REQUIRE(t.frame_ids.size() == sim.frames.size());
  for (int c = 0; c < 3; ++c) {
    CHECK(t.cam_from_ref[c].rvec == sim.spec.cameras[c].cam_from_ref.rvec);  // %.16e reads back exactly
    CHECK(t.cam_from_ref[c].tvec == sim.spec.cameras[c].cam_from_ref.tvec);
    CHECK(t.image_sizes[c] == cv::Size(1024, 768));
  }
  for (size_t f = 0; f < sim.frames.size(); ++f) {
    CHECK(t.frame_ids[f] == sim.frames[f].id);
    CHECK(t.ref_from_board[f].rvec == sim.frames[f].ref_from_board.rvec);
  }
  const Observations obs = rig_observations(sim);
  size_t views = 0;
  for (const auto& f : sim.frames) views += f.views.size();
  CHECK(obs.views.size() == views);
  std::filesystem::remove_all(dir);
}

TEST_CASE("rig specs: links that leave a camera out or unjoined are refused", "[sim][rig]") {
  RigSimSpec s = chain_spec();
  s.links = {{0, 1}, {2}};  // camera 2 sees frames, but no chain joins it to camera 0
  CHECK_THROWS_WITH(simulate_rig(s), Catch::Contains("no chain of links joins camera 2"));
  s.links = {{0, 1}};
  CHECK_THROWS_WITH(simulate_rig(s), Catch::Contains("camera 2 is in no link"));
  s.links = {{0, 1, 1}, {1, 2}};
  CHECK_THROWS_AS(simulate_rig(s), InputError);
  s.links = {};  // one link of all three: seen together
  s.cameras.resize(1);
  CHECK_THROWS_AS(simulate_rig(s), InputError);
}

TEST_CASE("rig spec file reader names file and line", "[sim][rig]") {
  const std::string path = std::filesystem::temp_directory_path() / ("decal-rigspec-" + std::to_string(::getpid()));
  const Board board = make_uniform_board(8, 6, 30, "mm");
  auto write = [&](const std::string& text) { std::ofstream(path) << text; };
  write("# a pair\ncamera lens=stereographic fx=700 image-size=1024x768\n\n"
        "camera lens=kannala-brandt fx=300 image-size=1024x768 kb=0.01,0,0,0 max-incidence-deg=100 "
        "rvec-deg=0,-30,0 tvec=-100,0,-20\nlink 0,1\nlink 1\n");
  const RigSimSpec s = read_rig_spec(path, board);
  REQUIRE(s.cameras.size() == 2u);
  CHECK(s.cameras[1].lens.lens == Lens::KannalaBrandt);
  CHECK(s.cameras[1].lens.kb[0] == 0.01);
  CHECK(s.cameras[1].cam_from_ref.rvec[1] == Approx(-30 * M_PI / 180));
  CHECK(s.cameras[1].cam_from_ref.tvec == cv::Vec3d(-100, 0, -20));
  CHECK(s.links == std::vector<std::vector<int>>{{0, 1}, {1}});
  write("camera lens=stereographic fx=700 image-size=1024x768\ncamera lens=fisheye fx=300 image-size=1024x768\n");
  CHECK_THROWS_WITH(read_rig_spec(path, board), Catch::StartsWith(path + ":2: lens='fisheye'"));
  write("camera lens=stereographic fx=700 image-size=1024x768 tvec=1,2,3\n");
  CHECK_THROWS_WITH(read_rig_spec(path, board), Catch::Contains(":1: camera 0 is the reference"));
  write("camera lens=stereographic fx=700 image-size=1024x768\ncamera lens=stereographic fx=-7 image-size=1024x768\n");
  CHECK_THROWS_WITH(read_rig_spec(path, board), Catch::Contains(":2: simulate: fx must be"));
  write("camera lens=stereographic fx=700 image-size=1024x768\ncamera lens=stereographic fx=700 image-size=1024x768 tvec=1,2\n");
  CHECK_THROWS_WITH(read_rig_spec(path, board), Catch::Contains(":2: tvec='1,2': expected 3"));
  write("camera lens=stereographic fx=700 image-size=1024x768\ncamera lens=stereographic fx=700 image-size=1024x768\nlink 0,5\n");
  CHECK_THROWS_WITH(read_rig_spec(path, board), Catch::Contains(":3: link"));
  write("camera lens=stereographic fx=700 image-size=1024x768\n");
  CHECK_THROWS_WITH(read_rig_spec(path, board), Catch::Contains("2 to 4 'camera' lines"));
  std::filesystem::remove(path);
}

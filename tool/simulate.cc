// decal simulate: ground-truth synthetic corners (core/sim/simulate.h) -> corners.vnl,
// test-corners.vnl, truth.yaml.
#include <filesystem>
#include <initializer_list>
#include <iostream>

#include "core/error.h"
#include "core/io/atomic_file.h"
#include "core/sim/rig_sim.h"
#include "core/sim/simulate.h"
#include "core/sim/simulate_output.h"
#include "tool/args.h"
#include "tool/command.h"

namespace decal::tool {
namespace {

const char* kUsage =
    "usage: decal simulate --lens rectilinear|stereographic|equidistant|equisolid|orthographic|\n"
    "                             kannala-brandt|double-sphere|decentred-fisheye\n"
    "                      --fx PX --image-size WxH --board WxH (--spacing LEN | --object-points FILE\n"
    "                      [--units U]) --out DIR\n"
    "                      [--fy PX] [--principal-point U,V] [--skew PX] [--distortion-center U,V]\n"
    "                      [--images N] [--test-images N] [--noise PX] [--outliers FRACTION]\n"
    "                      [--seed N] [--tilt-range MIN,MAX] [--board-warp KX,KY]\n"
    "                      [--kb K1,K2,K3,K4] [--ds XI,ALPHA] [--tangential P1,P2]\n"
    "                      [--max-incidence-deg D] [--partial FRACTION]\n"
    "                      [--decentring P1,P2] [--thin-prism S1,S2,S3,S4]\n"
    "\n"
    "Simulates chessboard corners seen by a pin-hole camera K = [fx skew cx; 0 fy cy; 0 0 1]\n"
    "followed by a lens mapping (Ricolfe-Viala 2013 eq. 22-26: rectilinear f tan(t),\n"
    "stereographic 2f tan(t/2), equidistant f t, equisolid 2f sin(t/2), orthographic f sin(t))\n"
    "applied radially about the distortion centre, t the incidence angle. Board poses are\n"
    "random but seeded: tilt in --tilt-range (default 10,60 degrees) in varied directions,\n"
    "boards over the whole image including its corners, every corner inside the image;\n"
    "--board-warp KX,KY bows the physical board (board units, mrcal's calobject_warp form).\n"
    "Writes DIR/corners.vnl (--images training views, default 15; Gaussian noise of --noise px\n"
    "per coordinate, default 0; a fraction --outliers of the corners moved by 5-50 px),\n"
    "DIR/test-corners.vnl (--test-images views, default 5, noise only; not written for 0) and\n"
    "DIR/truth.yaml (K, lens, centre, per-view poses, ideal pin-hole and noise-free distorted\n"
    "position of every corner, outlier mask). Defaults: fy = fx, skew 0, principal point at the\n"
    "image centre ((W-1)/2, (H-1)/2), distortion centre at the principal point, seed 1. The same\n"
    "flags give byte-identical files. Exit 2 on a bad value, 3 when no valid pose can be drawn\n"
    "(the lens cannot image the board inside the image).\n"
    "\n"
    "Lens laws beyond the mappings, about the principal point, valid past 90 degrees:\n"
    "kannala-brandt (OpenCV's fisheye law) r = f t_d, t_d = t (1 + K1 t^2 + K2 t^4 + K3 t^6 +\n"
    "K4 t^8), --kb (default 0,0,0,0); double-sphere (Usenko et al. 2018) --ds XI,ALPHA\n"
    "(required). --tangential P1,P2 adds OpenCV's decentring on top of any lens.\n"
    "decentred-fisheye: a lens no radial family holds; OpenCV's decentring --decentring P1,P2\n"
    "and thin prism --thin-prism S1,S2,S3,S4 (default 0) act on the angle plane t (x, y) / |(x, y)|\n"
    "first, then the kannala-brandt law --kb maps that plane's radius.\n"
    "--max-incidence-deg D: the lens sees rays up to D degrees off the axis; boards near the\n"
    "image edges reach D where the image extends that far; corners beyond are missing.\n"
    "--partial F: a fraction F of the views is drawn partly out of frame. Missing corners are\n"
    "written '- - -' in the .vnl files and marked in truth.yaml's `present`.\n"
    "\n"
    "Rigs: decal simulate --rig-spec FILE --board WxH --spacing LEN --out DIR\n"
    "                      [--images N] [--noise PX] [--seed N] [--partial FRACTION]\n"
    "                      [--tilt-range MIN,MAX]\n"
    "FILE: '#' comments; one line per camera (2 to 4), camera 0 (the reference) first:\n"
    "  camera lens=L fx=PX image-size=WxH [fy= principal-point=U,V skew= distortion-center=U,V\n"
    "         kb=K1,K2,K3,K4 ds=XI,ALPHA tangential=P1,P2 max-incidence-deg=D]\n"
    "         [rvec-deg=RX,RY,RZ tvec=TX,TY,TZ]\n"
    "(the lens flags above; rvec-deg, tvec: cam_from_ref, X_cam = R X_cam0 + t, a rotation vector\n"
    "in degrees and a translation in the board's unit), and optional lines 'link C,C,...': the\n"
    "cameras that see a frame together (default: all); frames take the links in turn, the board\n"
    "drawn in one of the link's cameras (taking turns) and seen whole by all of them (a fraction\n"
    "--partial of the frames: cut by the image edge in some, >= 30 % of the corners in each).\n"
    "Cameras outside a frame's link do not see it: 'link 0,1' 'link 1,2' joins camera 2 to the\n"
    "reference only through camera 1; 'link 2' gives frames of camera 2 alone. --images N: the\n"
    "frames (default 30). Writes DIR/corners.vnl, images camC-NNNN.png (camera C, frame NNNN from\n"
    "0001: mrcal's frame-number rule and decal calibrate --camera 'cam0-*' --camera 'cam1-*'\n"
    "pair them) and DIR/rig-truth.yaml (per camera lens, K, image size, rvec/tvec cam_from_ref;\n"
    "per frame id, rvec/tvec ref_from_board, the cameras that see it).\n";

cv::Point2d parse_point(const Args& a, const std::string& flag, const cv::Point2d& fallback) {
  if (!a.has(flag)) return fallback;
  const auto v = parse_list(a.get(flag), 2, "--" + flag);
  return {v[0], v[1]};
}

// The generating command, without --out so that two runs into different directories
// produce byte-identical files.
std::string generator_of(const std::vector<std::string>& argv, std::uint32_t seed) {
  std::string generator = "decal simulate";
  for (size_t i = 0; i < argv.size(); ++i) {
    if (argv[i] == "--out") {
      ++i;
      continue;
    }
    generator += " " + argv[i];
  }
  return generator + " (seed " + std::to_string(seed) + ")";
}

std::uint32_t seed_of(const Args& a) {
  const long seed = a.get_int_or("seed", 1);
  if (seed < 0 || seed > 4294967295L)
    throw InputError("--seed: '" + a.get("seed") + "' must be an integer in 0..4294967295");
  return static_cast<std::uint32_t>(seed);
}

// The files of `out` (a folder simulate creates) declared and checked.
void plan_outputs(OutputTransaction& outputs, const std::string& out, std::initializer_list<const char*> names) {
  outputs.folder(out, "--out");
  for (const char* name : names) outputs.output((std::filesystem::path(out) / name).string(), "");
  outputs.check();
}

// --rig-spec FILE: a rig of 2-4 cameras (core/sim/rig_sim.h).
int run_rig(const Args& a, const std::vector<std::string>& argv) {
  for (const char* f : {"lens", "fx", "fy", "image-size", "principal-point", "skew", "distortion-center",
                        "test-images", "outliers", "board-warp", "kb", "ds", "tangential", "max-incidence-deg",
                        "decentring", "thin-prism"})
    if (a.has(f))
      throw InputError(std::string("--") + f + ": with --rig-spec the cameras' lenses are in the spec file");
  a.require("out");
  RigSimSpec s = read_rig_spec(a.get("rig-spec"), board_from_args(a));
  s.n_frames = static_cast<int>(std::max(-1L, std::min(a.get_int_or("images", 30), 1000000L)));
  s.noise_px = a.get_double_or("noise", 0.0);
  s.partial_fraction = a.get_double_or("partial", 0.0);
  s.seed = seed_of(a);
  if (a.has("tilt-range")) {
    const auto t = parse_list(a.get("tilt-range"), 2, "--tilt-range");
    s.min_tilt_deg = t[0];
    s.max_tilt_deg = t[1];
  }
  OutputTransaction outputs;  // checked before the simulation; all written or none
  outputs.input(a.get("rig-spec"), "--rig-spec");
  if (a.has("object-points")) outputs.input(a.get("object-points"), "--object-points");
  plan_outputs(outputs, a.get("out"), {"corners.vnl", "rig-truth.yaml"});
  const RigSimulation sim = simulate_rig(s);
  write_rig_simulation(a.get("out"), sim, generator_of(argv, s.seed));
  outputs.commit();
  return kExitOk;
}

int run(const std::vector<std::string>& argv) {
  auto flags = board_flag_specs();
  for (const char* f : {"rig-spec", "lens", "fx", "fy", "image-size", "principal-point", "skew",
                        "distortion-center", "images", "test-images", "noise", "outliers", "seed",
                        "tilt-range", "board-warp", "kb", "ds", "tangential", "max-incidence-deg",
                        "partial", "decentring", "thin-prism", "out"})
    flags.push_back({f});
  const Args a("simulate", argv, flags);
  if (a.has("rig-spec")) return run_rig(a, argv);
  a.require("lens");
  a.require("fx");
  a.require("image-size");
  a.require("out");
  const std::string lens_text = a.get("lens");
  const auto lens = lens_from_name(lens_text);
  if (!lens)
    throw InputError("--lens: '" + lens_text +
                     "' is not one of rectilinear, stereographic, equidistant, equisolid, orthographic, "
                     "kannala-brandt, double-sphere, decentred-fisheye");
  if (a.has("kb") && *lens != Lens::KannalaBrandt && *lens != Lens::DecentredFisheye)
    throw InputError("--kb: only with --lens kannala-brandt or decentred-fisheye");
  for (const char* f : {"decentring", "thin-prism"})
    if (a.has(f) && *lens != Lens::DecentredFisheye)
      throw InputError(std::string("--") + f + ": only with --lens decentred-fisheye");
  if (a.has("ds") != (*lens == Lens::DoubleSphere))
    throw InputError(a.has("ds") ? "--ds: only with --lens double-sphere" : "--lens double-sphere needs --ds XI,ALPHA");
  if (a.has("distortion-center") && !is_mapping_lens(*lens))
    throw InputError("--distortion-center: a " + lens_text + " lens is centred on the principal point");
  const auto [w, h] = parse_size(a.get("image-size"), "--image-size");
  SimulationSpec s = default_spec(*lens, a.get_double("fx"), w, h, board_from_args(a));
  s.fy = a.get_double_or("fy", s.fx);
  s.principal_point = parse_point(a, "principal-point", s.principal_point);
  s.distortion_centre = parse_point(a, "distortion-center", s.principal_point);  // a centred lens unless told
  s.skew = a.get_double_or("skew", 0.0);
  s.n_images = static_cast<int>(std::max(-1L, std::min(a.get_int_or("images", 15), 1000000L)));
  s.n_test_images = static_cast<int>(std::max(-1L, std::min(a.get_int_or("test-images", 5), 1000000L)));
  s.noise_px = a.get_double_or("noise", 0.0);
  s.outlier_fraction = a.get_double_or("outliers", 0.0);
  s.seed = seed_of(a);
  if (a.has("board-warp")) {  // the board's bow, core/board_warp.h, in board units
    const auto w = parse_list(a.get("board-warp"), 2, "--board-warp");
    s.board_warp = cv::Vec2d(w[0], w[1]);
  }
  if (a.has("kb")) {
    const auto k = parse_list(a.get("kb"), 4, "--kb");
    s.kb = cv::Vec4d(k[0], k[1], k[2], k[3]);
  }
  if (a.has("ds")) {
    const auto d = parse_list(a.get("ds"), 2, "--ds");
    s.ds_xi = d[0];
    s.ds_alpha = d[1];
  }
  if (a.has("tangential")) {
    const auto p = parse_list(a.get("tangential"), 2, "--tangential");
    s.tangential = cv::Vec2d(p[0], p[1]);
  }
  if (a.has("decentring")) {
    const auto p = parse_list(a.get("decentring"), 2, "--decentring");
    s.decentring = cv::Vec2d(p[0], p[1]);
  }
  if (a.has("thin-prism")) {
    const auto p = parse_list(a.get("thin-prism"), 4, "--thin-prism");
    s.thin_prism = cv::Vec4d(p[0], p[1], p[2], p[3]);
  }
  s.max_incidence_deg = a.get_double_or("max-incidence-deg", 0.0);
  if (a.has("max-incidence-deg") && !(s.max_incidence_deg >= 1 && s.max_incidence_deg <= 180))
    throw InputError("--max-incidence-deg: must be in 1..180");
  s.partial_fraction = a.get_double_or("partial", 0.0);
  if (a.has("tilt-range")) {
    const auto t = parse_list(a.get("tilt-range"), 2, "--tilt-range");
    s.min_tilt_deg = t[0];
    s.max_tilt_deg = t[1];
  }
  const std::string generator = generator_of(argv, s.seed);
  OutputTransaction outputs;  // the three files checked before the simulation, written all or none
  if (a.has("object-points")) outputs.input(a.get("object-points"), "--object-points");
  plan_outputs(outputs, a.get("out"), {"corners.vnl", "test-corners.vnl", "truth.yaml"});
  const Simulation sim = simulate(s);
  write_simulation(a.get("out"), sim, generator);
  outputs.commit();
  return kExitOk;
}

const bool registered = register_command(
    {"simulate", "ground-truth synthetic corners of a known wide-angle camera", kUsage, run});

}  // namespace
}  // namespace decal::tool

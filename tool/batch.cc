// decal batch [--jobs N] [--timeout S] --out-dir DIR [calibrate flags] DATASET_DIR ...
//
// Each data set directory holds corners.vnl (and optionally test-corners.vnl); each is
// calibrated by its own "decal calibrate" process (fork + exec of /proc/self/exe, so a
// crash in one camera never stops the others, and the numbers do not depend on --jobs).
#include <cstdlib>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <set>

#include "core/io/atomic_file.h"
#include "core/io/output_plan.h"
#include "core/error.h"
#include "tool/args.h"
#include "tool/batch_summary.h"
#include "tool/calibrate_exports.h"
#include "tool/calibrate_flags.h"
#include "tool/command.h"
#include "tool/process_pool.h"

namespace decal::tool {
namespace {

namespace fs = std::filesystem;

const char* kUsage =
    "usage: decal batch [--jobs N] [--timeout S] --out-dir DIR [--quiet]\n"
    "                   [--cameramodel] [--report] [--plots] [--ros-camera-info] [--save-corners]\n"
    "                   [calibrate flags] DATASET_DIR...\n"
    "\n"
    "Calibrates every DATASET_DIR (holding corners.vnl and optionally test-corners.vnl, or else\n"
    "the camera's images, detected as calibrate --images DIR does) with\n"
    "the same calibrate flags, each in its own process, N at a time (default: the number of\n"
    "CPUs). <name> is the last component of the directory's absolute path ('.' is named after\n"
    "the current directory); a directory that gives no name ('/'), an empty path, a name with\n"
    "a control character (newline, tab, ...), two data sets of one name, or the name 'summary'\n"
    "are refused (exit 2) before anything runs.\n"
    "Writes per camera DIR/<name>.yaml and DIR/<name>.log, with --cameramodel DIR/<name>.cameramodel,\n"
    "with --report DIR/<name>.json, with --plots DIR/<name>-plots/, with --ros-camera-info\n"
    "DIR/<name>.ros.yaml, with --save-corners (image folders) DIR/<name>.corners.vnl; a camera's outputs of an\n"
    "earlier run are removed first (a camera that fails leaves none). Then DIR/summary.csv and\n"
    "DIR/summary.json, one row per camera: name, status, exit code, rms, test rms, fx fy cx cy,\n"
    "seconds, error, model, outliers, opencv fit rms, board_warp kx ky (board's unit),\n"
    "uncertainty median px, imager coverage, test rms over all test corners, test outliers,\n"
    "cross-validation halves diff rms and max px, held-out rms px; empty\n"
    "(null) where a camera gave no value. Status: ok, gate-failed, bad-input, numerical-failure,\n"
    "crashed, failed, timeout, interrupted. One camera's failure never stops the others.\n"
    "Calibrate flags passed on: --board --spacing --object-points --units --image-size\n"
    "--method --correction --refine --no-refine --model --cai-deg --focal --focal-weight\n"
    "--max-rms --board-warp --flat-board --max-uncertainty --min-coverage --marker --dictionary\n"
    "--cross-validate --for --max-export-error; calibrate's\n"
    "--corners and --test-corners are the data set's\n"
    "corners.vnl and test-corners.vnl (--images DIR for a folder of images; --image-size is then\n"
    "optional), its -o is DIR/<name>.yaml, its --quiet is always given.\n"
    "--timeout S: a camera still running after S seconds is stopped (its process group gets\n"
    "SIGTERM, SIGKILL 3 s later); status timeout.\n"
    "SIGTERM, SIGINT, SIGHUP: no camera is started any more, the signal is forwarded to the\n"
    "running ones (SIGKILL 3 s later or at a second signal), they are waited for, the summary of\n"
    "what finished is written (the others: status interrupted) and batch ends by that signal. The\n"
    "calibrations never outlive batch, even when it is killed (SIGKILL).\n"
    "Progress (done/total, failures, ETA) on stderr when it is a terminal; the failed cameras on\n"
    "stderr; a last line on stdout with the counts by status. --quiet: only the failed cameras.\n"
    "Exit: 0 all cameras calibrated, 1 one or more failed, 2 bad usage; killed by the signal that\n"
    "stopped it.\n";

// calibrate's extra outputs: a switch of batch, a file (or folder) per camera in the output directory.
struct PerCameraOutput {
  const char* flag;
  const char* suffix;  // OUT/<name><suffix>
};
const PerCameraOutput kOutputs[] = {{"cameramodel", ".cameramodel"}, {"report", ".json"},
                                     {"plots", "-plots"},           {"ros-camera-info", ".ros.yaml"},
                                     {"save-corners", ".corners.vnl"}};
// What batch writes per camera, the earlier run's copies of which it removes first.
const char* kAllSuffixes[] = {".yaml", ".log", ".cameramodel", ".json", "-plots", ".ros.yaml", ".corners.vnl"};

// A name as it can be shown on one line (control characters as \n, \xHH).
std::string printable(const std::string& s) {
  std::string out;
  for (unsigned char c : s) {
    if (c == '\n') out += "\\n";
    else if (c < 0x20 || c == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
    } else {
      out += static_cast<char>(c);
    }
  }
  return out;
}

// The camera's name: the last component of the directory's absolute, lexically normal
// path, so that "." and "a/.." are named after the directory they are. Refused (exit 2):
// paths that name nothing ("", "/"), and names with control characters (a newline would
// split the one-line reports and the summary's rows).
std::string name_of(const std::string& dir) {
  if (dir.empty()) throw InputError("batch: an empty DATASET_DIR was given (a camera's directory is needed)");
  std::error_code ec;
  fs::path p = fs::absolute(dir, ec).lexically_normal();
  if (ec) throw InputError(printable(dir), 0, "cannot resolve the path: " + ec.message());
  if (!p.has_filename()) p = p.parent_path();  // "/x/cams/a/" -> "/x/cams/a"
  const std::string n = p.filename().string();
  if (n.empty() || n == "." || n == "..")
    throw InputError(printable(dir), 0, "gives no camera name (give the camera's own directory)");
  for (unsigned char c : n)
    if (c < 0x20 || c == 0x7f)
      throw InputError(printable(dir), 0,
                       "camera name '" + printable(n) + "' has a control character: rename the directory");
  return n;
}

std::string clock_text(double seconds) {
  const long s = static_cast<long>(seconds + 0.5);
  char buf[32];
  if (s >= 3600) std::snprintf(buf, sizeof(buf), "%ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
  else std::snprintf(buf, sizeof(buf), "%ld:%02ld", s / 60, s % 60);
  return buf;
}

std::string signal_name(int sig) {
  switch (sig) {
    case SIGTERM: return "SIGTERM";
    case SIGINT: return "SIGINT";
    case SIGHUP: return "SIGHUP";
    case SIGKILL: return "SIGKILL";
    default: return "signal " + std::to_string(sig);
  }
}

// Removes a camera's outputs (all kinds batch writes; its log too unless `keep_log`).
// Returns "FILE: why" for one that stays, "" when all are gone.
std::string remove_outputs(const fs::path& out, const std::string& name, bool keep_log = false) {
  for (const char* suffix : kAllSuffixes) {
    if (keep_log && std::strcmp(suffix, ".log") == 0) continue;
    const fs::path p = out / (name + suffix);
    std::error_code ec;
    fs::remove_all(p, ec);
    if (ec) return p.string() + ": cannot remove: " + ec.message();
  }
  return "";
}

// The data sets' camera names (name_of), refused when two are alike or one is "summary".
std::vector<std::string> camera_names(const std::vector<std::string>& dirs) {
  std::vector<std::string> names;
  std::set<std::string> seen;
  for (const auto& d : dirs) {
    names.push_back(name_of(d));
    if (names.back() == "summary") throw InputError(d, 0, "a data set may not be called 'summary' (it would overwrite the summary)");
    if (!seen.insert(names.back()).second)
      throw InputError(printable(d), 0, "two data sets named '" + names.back() + "': their outputs would collide");
  }
  return names;
}

// The output plan, checked before an earlier run's outputs are removed: no file batch writes
// or removes is a data set's corner file, and no camera's -plots folder (removed whole)
// holds a data set.
void check_outputs(const fs::path& out, const std::vector<std::string>& dirs, const std::vector<std::string>& names) {
  OutputPlan plan;
  for (const auto& d : dirs)
    for (const char* f : {"corners.vnl", "test-corners.vnl"}) plan.input((fs::path(d) / f).string(), "DATASET_DIR");
  plan.folder(out.string(), "--out-dir");
  for (const char* s : {"summary.csv", "summary.json"}) plan.output((out / s).string(), "--out-dir");
  for (const auto& n : names)
    for (const char* suffix : kAllSuffixes) {
      const fs::path p = out / (n + suffix);
      if (std::strcmp(suffix, "-plots") != 0) {
        plan.output(p.string(), "--out-dir");
        continue;
      }
      std::error_code ec;
      const std::string plots = fs::canonical(p, ec).string() + "/";
      if (ec) continue;
      for (const auto& d : dirs) {
        const std::string data = fs::canonical(d, ec).string() + "/";
        if (!ec && data.compare(0, plots.size(), plots) == 0)
          throw InputError(p.string(), 0, "--out-dir: refusing to remove the data set " + printable(d) +
                                              " (the camera's plots folder of an earlier run)");
      }
    }
  plan.check();
}

// The calibrate flags given to batch, passed to every camera's calibrate as given.
std::vector<std::string> forwarded_args(const Args& a) {
  std::vector<std::string> forwarded;
  for (const FlagSpec& f : calibration_flags()) {
    if (!a.has(f.name)) continue;
    if (f.repeatable && f.values == 1) {  // each value with its flag, as given
      for (const auto& v : a.all(f.name)) forwarded.insert(forwarded.end(), {"--" + f.name, v});
      continue;
    }
    forwarded.push_back("--" + f.name);
    if (f.values > 0)
      for (const auto& v : a.all(f.name)) forwarded.push_back(v);
  }
  return forwarded;
}

// One calibrate process per data set that can be calibrated; the others get their status
// (bad-input) in `cams` at once.
struct CameraJobs {
  std::vector<ChildJob> jobs;
  std::vector<size_t> camera;  // child job -> camera index
};

CameraJobs camera_jobs(const Args& a, const std::vector<std::string>& dirs, const std::vector<std::string>& names,
                       const fs::path& out, const std::vector<std::string>& forwarded, std::vector<CameraSummary>& cams) {
  CameraJobs cj;
  std::vector<ChildJob>& child_jobs = cj.jobs;
  std::vector<size_t>& job_camera = cj.camera;
  // An input file is anything but a directory (calibrate reports what it cannot read).
  auto is_input = [](const fs::path& p) { return fs::exists(p) && !fs::is_directory(p); };
  for (size_t i = 0; i < dirs.size(); ++i) {
    cams[i].name = names[i];
    const std::string corners = (fs::path(dirs[i]) / "corners.vnl").string();
    // A data set without corners.vnl is calibrated from its images (calibrate --images DIR).
    const bool from_images = fs::is_directory(dirs[i]) && !fs::exists(corners);
    if (!fs::is_directory(dirs[i]) || (!from_images && !is_input(corners))) {
      cams[i].status = "bad-input";
      cams[i].exit_code = kExitInput;
      cams[i].error = !fs::is_directory(dirs[i]) ? dirs[i] + ": not a directory" : corners + ": is a directory";
      continue;
    }
    if (!from_images && !a.has("image-size")) {
      cams[i].status = "bad-input";
      cams[i].exit_code = kExitInput;
      cams[i].error = corners + ": --image-size is needed with corner files";
      continue;
    }
    ChildJob j;
    j.argv = {"/proc/self/exe", "calibrate"};
    if (from_images) {
      j.argv.push_back("--images");
      j.argv.push_back(dirs[i]);
    } else {
      j.argv.push_back("--corners");
      j.argv.push_back(corners);
    }
    const fs::path test = fs::path(dirs[i]) / "test-corners.vnl";
    if (is_input(test)) {
      j.argv.push_back("--test-corners");
      j.argv.push_back(test.string());
    }
    j.argv.insert(j.argv.end(), forwarded.begin(), forwarded.end());
    j.argv.push_back("-o");
    j.argv.push_back((out / (names[i] + ".yaml")).string());
    for (const auto& o : kOutputs)
      if (a.has(o.flag) && (from_images || std::string(o.flag) != "save-corners")) {
        j.argv.push_back(std::string("--") + o.flag);
        j.argv.push_back((out / (names[i] + o.suffix)).string());
      }
    j.argv.push_back("--quiet");
    j.log_path = (out / (names[i] + ".log")).string();
    child_jobs.push_back(std::move(j));
    job_camera.push_back(i);
  }
  return cj;
}

// A finished child's status, figures (from its YAML) and error line in its camera's row;
// a camera stopped half-way loses its outputs (all or none).
void record_result(CameraSummary& c, const ChildResult& r, const fs::path& out, const Args& a) {
  c.exit_code = r.exit_code;
  c.seconds = r.seconds;
  if (r.timed_out) c.status = "timeout";
  else if (r.interrupted) c.status = "interrupted";
  else c.status = r.spawn_error.empty() ? status_of_exit(r.exit_code) : "failed";
  if (c.status == "ok" || c.status == "gate-failed") read_numbers_from_yaml((out / (c.name + ".yaml")).string(), &c);
  // A camera stopped half-way keeps none of what it wrote: all of its outputs or none.
  std::string not_removed;
  if (c.status == "timeout" || c.status == "interrupted")
    not_removed = remove_outputs(out, c.name, /*keep_log=*/true);
  const std::string last = error_line_of_log(r.log);
  if (!r.spawn_error.empty()) {
    c.error = r.spawn_error;
  } else if (r.timed_out) {
    c.error = "still running after --timeout " + a.get("timeout") + " s: stopped";
  } else if (r.interrupted) {
    c.error = "stopped by " + signal_name(r.signal) + " (batch interrupted)";
  } else if (r.signal != 0) {
    c.error = "killed by signal " + std::to_string(r.signal) + (last.empty() ? "" : ": " + last);
  } else if (r.exit_code != 0) {
    c.error = last;
  }
  if (!not_removed.empty()) c.error += "; " + not_removed;
}

// The progress line (done/total, failures, ETA; on stderr when it is a terminal) and the
// failed cameras' lines.
class Progress {
 public:
  Progress(size_t total, bool shown) : total_(total), shown_(shown), start_(std::chrono::steady_clock::now()) {}

  void failure(const CameraSummary& c) const {
    if (shown_) std::cerr << "\r\033[K";
    std::cerr << "decal batch: " << c.name << ": " << c.status
              << (c.exit_code ? " (exit " + std::to_string(*c.exit_code) + ")" : std::string())
              << (c.error.empty() ? "" : ": " + c.error) << "\n";
  }
  void show() const {
    if (!shown_) return;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    std::cerr << "\r\033[Kdecal batch: " << done << "/" << total_ << " done, " << failed << " failed";
    if (done > 0 && done < total_) std::cerr << ", ETA " << clock_text(elapsed / done * (total_ - done));
    std::cerr << std::flush;
  }
  double seconds() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }
  bool shown() const { return shown_; }

  size_t done = 0, failed = 0;

 private:
  size_t total_;
  bool shown_;
  std::chrono::steady_clock::time_point start_;
};

int run(const std::vector<std::string>& argv) {
  // The cameras run as parallel processes: each one single-threaded. OpenBLAS (loaded with
  // OpenCV) otherwise starts a thread per core in every child, ~0.1 s CPU each for nothing.
  ::setenv("OPENBLAS_NUM_THREADS", "1", 0);
  ::setenv("OMP_NUM_THREADS", "1", 0);
  std::vector<FlagSpec> spec = {{"jobs"}, {"out-dir"}, {"quiet", 0}, {"timeout"}};
  for (const auto& o : kOutputs) spec.push_back({o.flag, 0});
  spec.insert(spec.end(), calibration_flags().begin(), calibration_flags().end());
  const Args a("batch", argv, spec, /*allow_positionals=*/true);
  a.require("out-dir");
  a.require("board");
  {  // --for's values once here, not once per camera
    CalibrateOptions for_check;
    for_check.model = a.get_or("model", a.has("method") ? "" : kAutoModel);
    apply_for(a, for_check);
  }
  const int jobs = static_cast<int>(a.get_int_or("jobs", available_cpus()));
  if (jobs < 1 || jobs > 1024) throw InputError("--jobs: must be 1..1024");
  PoolOptions pool;
  pool.max_parallel = jobs;
  if (a.has("timeout")) {
    pool.timeout_seconds = a.get_double("timeout");
    if (!(pool.timeout_seconds > 0)) throw InputError("--timeout: must be a positive number of seconds");
  }
  const std::vector<std::string>& dirs = a.positionals();
  if (dirs.empty()) throw InputError("batch: no DATASET_DIR given (see 'decal help batch')");
  for (const auto& d : dirs)
    if (d.size() > 1 && d[0] == '-') throw InputError("batch: unknown flag " + d + " (see 'decal help batch')");
  const std::vector<std::string> names = camera_names(dirs);

  const fs::path out = a.get("out-dir");
  check_outputs(out, dirs, names);
  std::error_code ec;
  fs::create_directories(out, ec);
  if (!fs::is_directory(out)) throw InputError(out.string(), 0, "cannot create the output directory");

  // From here on a termination signal is handled (forwarded, summary written), not fatal at once.
  const TerminationSignalsHeld held;
  // The output directory shows this run only: no camera keeps an earlier run's outputs, and
  // no summary of an earlier run stays if this one is killed.
  for (const auto& n : names)
    if (const std::string why = remove_outputs(out, n); !why.empty())
      throw InputError(why + " (an earlier run's output)");
  for (const char* s : {"summary.csv", "summary.json"}) fs::remove(out / s, ec);

  std::vector<CameraSummary> cams(dirs.size());
  const CameraJobs cj = camera_jobs(a, dirs, names, out, forwarded_args(a), cams);

  const bool quiet = a.has("quiet");
  Progress progress(dirs.size(), !quiet && ::isatty(STDERR_FILENO));
  for (const auto& c : cams)
    if (!c.status.empty()) {
      ++progress.done;
      ++progress.failed;
      progress.failure(c);
    }
  progress.show();

  const PoolRun ran = run_processes(cj.jobs, pool, [&](size_t j, const ChildResult& r) {
    CameraSummary& c = cams[cj.camera[j]];
    record_result(c, r, out, a);
    ++progress.done;
    if (c.status != "ok") {
      ++progress.failed;
      progress.failure(c);
    }
    progress.show();
  });
  if (ran.signal != 0)
    for (size_t j = 0; j < cj.jobs.size(); ++j)
      if (!ran.results[j].started) {
        CameraSummary& c = cams[cj.camera[j]];
        c.status = "interrupted";
        c.error = "not started: batch stopped by " + signal_name(ran.signal);
        ++progress.failed;
      }
  if (progress.shown()) std::cerr << "\n";

  const double seconds = progress.seconds();
  write_file_atomic((out / "summary.csv").string(), format_summary_csv(cams));
  write_file_atomic((out / "summary.json").string(), format_summary_json(cams, jobs, seconds));
  if (!quiet) {
    std::cout << "decal batch: " << (ran.signal ? "stopped by " + signal_name(ran.signal) + "; " : std::string())
              << status_counts(cams) << " in " << clock_text(seconds) << "; " << (out / "summary.csv").string()
              << std::endl;
  }
  // Ends by the signal that stopped it (delivered when `held` restores the mask), as a
  // program killed by it would: the caller's shell then stops too.
  if (ran.signal != 0) {
    std::fflush(nullptr);
    ::signal(ran.signal, SIG_DFL);
    ::raise(ran.signal);
  }
  return progress.failed > 0 ? kExitGate : kExitOk;
}

const bool registered =
    register_command({"batch", "calibrate many cameras (data set directories) in parallel", kUsage, run});

}  // namespace
}  // namespace decal::tool

// decal batch [--jobs N] --out-dir DIR [calibrate flags] DATASET_DIR ...
//
// Each data set directory holds corners.vnl (and optionally test-corners.vnl); each is
// calibrated by its own "decal calibrate" process (fork + exec of /proc/self/exe, so a
// crash in one camera never stops the others, and the numbers do not depend on --jobs).
#include <cstdlib>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <set>

#include "core/io/atomic_file.h"
#include "core/error.h"
#include "tool/args.h"
#include "tool/batch_summary.h"
#include "tool/command.h"
#include "tool/process_pool.h"

namespace decal::tool {
namespace {

namespace fs = std::filesystem;

const char* kUsage =
    "usage: decal batch [--jobs N] --out-dir DIR [--quiet] [calibrate flags] DATASET_DIR...\n"
    "\n"
    "Calibrates every DATASET_DIR (holding corners.vnl and optionally test-corners.vnl) with\n"
    "the same calibrate flags, each in its own process, N at a time (default: the number of\n"
    "CPUs). Writes DIR/<name>.yaml and DIR/<name>.log per camera (<name> = the data set\n"
    "directory's name) and DIR/summary.csv + DIR/summary.json (name, status, exit code, rms,\n"
    "test rms, fx fy cx cy, seconds, error). One camera's failure never stops the others.\n"
    "Calibrate flags passed on: --board --spacing --object-points --units --image-size\n"
    "--method --correction --refine --no-refine --model --cai-deg --focal --max-rms --board-warp.\n"
    "Progress (done/total, failures, ETA) on stderr when it is a terminal and --quiet is not\n"
    "given; otherwise only the failed cameras are reported.\n"
    "Exit: 0 all cameras calibrated, 1 one or more failed, 2 bad usage.\n";

// calibrate flags that batch forwards unchanged, with their number of values.
const std::vector<FlagSpec> kForwarded = {
    {"board"},  {"spacing"}, {"object-points"}, {"units"},   {"image-size"}, {"method"},
    {"correction"}, {"refine", 0}, {"no-refine", 0}, {"model"}, {"cai-deg"}, {"focal"}, {"max-rms"},
    {"board-warp", 0}};

std::string name_of(const std::string& dir) {
  fs::path p(dir);
  while (!p.empty() && p.filename().empty()) p = p.parent_path();  // "cams/a/" -> "cams/a"
  const std::string n = p.filename().string();
  return n.empty() || n == "." || n == ".." ? fs::absolute(p).lexically_normal().filename().string() : n;
}

std::string clock_text(double seconds) {
  const long s = static_cast<long>(seconds + 0.5);
  char buf[32];
  if (s >= 3600) std::snprintf(buf, sizeof(buf), "%ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
  else std::snprintf(buf, sizeof(buf), "%ld:%02ld", s / 60, s % 60);
  return buf;
}

int run(const std::vector<std::string>& argv) {
  // The cameras run as parallel processes: each one single-threaded. OpenBLAS (loaded with
  // OpenCV) otherwise starts a thread per core in every child, ~0.1 s CPU each for nothing.
  ::setenv("OPENBLAS_NUM_THREADS", "1", 0);
  ::setenv("OMP_NUM_THREADS", "1", 0);
  std::vector<FlagSpec> spec = {{"jobs"}, {"out-dir"}, {"quiet", 0}};
  spec.insert(spec.end(), kForwarded.begin(), kForwarded.end());
  const Args a("batch", argv, spec, /*allow_positionals=*/true);
  a.require("out-dir");
  a.require("board");
  a.require("image-size");
  const int jobs = static_cast<int>(a.get_int_or("jobs", available_cpus()));
  if (jobs < 1 || jobs > 1024) throw InputError("decal batch: --jobs must be 1..1024");
  const std::vector<std::string>& dirs = a.positionals();
  if (dirs.empty()) throw InputError("decal batch: no DATASET_DIR given (see 'decal help batch')");
  for (const auto& d : dirs)
    if (d.size() > 1 && d[0] == '-') throw InputError("decal batch: unknown flag " + d + " (see 'decal help batch')");

  const std::string out = a.get("out-dir");
  std::error_code ec;
  fs::create_directories(out, ec);
  if (!fs::is_directory(out)) throw InputError(out, 0, "cannot create the output directory");

  std::vector<std::string> names;
  std::set<std::string> seen;
  for (const auto& d : dirs) {
    names.push_back(name_of(d));
    if (names.back() == "summary") throw InputError(d, 0, "a data set may not be called 'summary' (it would overwrite the summary)");
    if (!seen.insert(names.back()).second)
      throw InputError(d, 0, "two data sets named '" + names.back() + "': their outputs would collide");
  }

  // Flags passed to every camera's calibrate, in the order given.
  std::vector<std::string> forwarded;
  for (const FlagSpec& f : kForwarded) {
    if (!a.has(f.name)) continue;
    forwarded.push_back("--" + f.name);
    if (f.values > 0)
      for (const auto& v : a.all(f.name)) forwarded.push_back(v);
  }

  std::vector<CameraSummary> cams(dirs.size());
  std::vector<ChildJob> child_jobs;
  std::vector<size_t> job_camera;  // child job -> camera index
  for (size_t i = 0; i < dirs.size(); ++i) {
    cams[i].name = names[i];
    const std::string corners = (fs::path(dirs[i]) / "corners.vnl").string();
    if (!fs::is_directory(dirs[i]) || !fs::is_regular_file(corners)) {
      cams[i].status = "bad-input";
      cams[i].exit_code = kExitInput;
      cams[i].error = fs::is_directory(dirs[i]) ? corners + ": no such file" : dirs[i] + ": not a directory";
      continue;
    }
    ChildJob j;
    j.argv = {"/proc/self/exe", "calibrate", "--corners", corners};
    const fs::path test = fs::path(dirs[i]) / "test-corners.vnl";
    if (fs::is_regular_file(test)) {
      j.argv.push_back("--test-corners");
      j.argv.push_back(test.string());
    }
    j.argv.insert(j.argv.end(), forwarded.begin(), forwarded.end());
    j.argv.push_back("-o");
    j.argv.push_back((fs::path(out) / (names[i] + ".yaml")).string());
    j.argv.push_back("--quiet");
    j.log_path = (fs::path(out) / (names[i] + ".log")).string();
    child_jobs.push_back(std::move(j));
    job_camera.push_back(i);
  }

  const bool progress = !a.has("quiet") && ::isatty(STDERR_FILENO);
  const auto start = std::chrono::steady_clock::now();
  size_t done = 0, failed = 0;
  const size_t total = dirs.size();
  auto report_failure = [&](const CameraSummary& c) {
    if (progress) std::cerr << "\r\033[K";
    std::cerr << "decal batch: " << c.name << ": " << c.status << " (exit " << c.exit_code << ")"
              << (c.error.empty() ? "" : ": " + c.error) << "\n";
  };
  auto show_progress = [&]() {
    if (!progress) return;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::cerr << "\r\033[Kdecal batch: " << done << "/" << total << " done, " << failed << " failed";
    if (done > 0 && done < total) std::cerr << ", ETA " << clock_text(elapsed / done * (total - done));
    std::cerr << std::flush;
  };
  for (const auto& c : cams)
    if (!c.status.empty()) {
      ++done;
      ++failed;
      report_failure(c);
    }
  show_progress();

  run_processes(child_jobs, jobs, [&](size_t j, const ChildResult& r) {
    CameraSummary& c = cams[job_camera[j]];
    c.exit_code = r.exit_code;
    c.seconds = r.seconds;
    c.status = r.spawn_error.empty() ? status_of_exit(r.exit_code) : "failed";
    read_numbers_from_yaml((fs::path(out) / (c.name + ".yaml")).string(), &c);
    if (!r.spawn_error.empty()) {
      c.error = r.spawn_error;
    } else if (r.signal != 0) {
      c.error = "killed by signal " + std::to_string(r.signal);
      const std::string last = error_line_of_log(r.log);
      if (!last.empty()) c.error += ": " + last;
    } else if (r.exit_code != 0) {
      c.error = error_line_of_log(r.log);
    }
    ++done;
    if (c.status != "ok") {
      ++failed;
      report_failure(c);
    }
    show_progress();
  });
  if (progress) std::cerr << "\n";

  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  write_file_atomic((fs::path(out) / "summary.csv").string(), format_summary_csv(cams));
  write_file_atomic((fs::path(out) / "summary.json").string(), format_summary_json(cams, jobs, seconds));
  return failed > 0 ? kExitGate : kExitOk;
}

const bool registered =
    register_command({"batch", "calibrate many cameras (data set directories) in parallel", kUsage, run});

}  // namespace
}  // namespace decal::tool

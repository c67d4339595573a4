// OutputPlan: an output that is an input under another spelling, a symlink or a hard link,
// two outputs that are one file, a special file and a missing folder are each refused with
// one message naming the output; a planned folder may be missing; good plans pass.
#include <catch2/catch.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <sys/stat.h>
#include <unistd.h>

#include "core/error.h"
#include "core/io/output_plan.h"
#include "support/temp_dir.h"

using namespace decal;
namespace fs = std::filesystem;

namespace {

using decal::testing::TempDir;

void touch(const std::string& path) { std::ofstream(path) << "x\n"; }

// The message of the plan's refusal, "" when it holds.
std::string refusal(const OutputPlan& plan) {
  try {
    plan.check();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("output plan: an output is never an input, under any name", "[io][output_plan]") {
  TempDir t;
  touch(t / "cal.yaml");
  fs::create_directory(t / "sub");
  fs::create_symlink(t / "cal.yaml", t / "soft.yaml");
  fs::create_hard_link(t / "cal.yaml", t / "hard.yaml");
  for (const std::string& spelling :
       {t / "cal.yaml", t / "sub/../cal.yaml", t / "./cal.yaml", t / "soft.yaml", t / "hard.yaml"}) {
    OutputPlan plan;
    plan.input(t / "cal.yaml", "--calib");
    plan.output(spelling, "--maps");
    CHECK(refusal(plan) == spelling + ": --maps: refusing to overwrite the input --calib " + (t / "cal.yaml"));
  }
  OutputPlan other;  // another file in the same folder is fine
  other.input(t / "cal.yaml", "--calib");
  other.output(t / "maps.yaml", "--maps");
  CHECK(refusal(other).empty());
}

TEST_CASE("output plan: two outputs that are one file", "[io][output_plan]") {
  TempDir t;
  fs::create_directory(t / "sub");
  fs::create_directory_symlink(t / "sub", t / "link");
  OutputPlan missing;  // neither exists: the canonical folder and name
  missing.output(t / "sub/a.yaml", "-o");
  missing.output(t / "link/../sub/./a.yaml", "--report");
  CHECK(refusal(missing) == (t / "link/../sub/./a.yaml") + ": --report: the same file as -o " + (t / "sub/a.yaml"));
  touch(t / "b.yaml");
  fs::create_hard_link(t / "b.yaml", t / "c.yaml");
  OutputPlan existing;  // both exist: st_dev/st_ino
  existing.output(t / "b.yaml", "-o");
  existing.output(t / "c.yaml", "--report");
  CHECK(refusal(existing).find("--report: the same file as -o") != std::string::npos);
  const fs::path cwd = fs::current_path();
  fs::current_path(t.path);
  OutputPlan relative;  // relative spellings of one missing file
  relative.output("r.yaml", "-o");
  relative.output("./r.yaml", "--report");
  const std::string why = refusal(relative);
  fs::current_path(cwd);
  CHECK(why == "./r.yaml: --report: the same file as -o r.yaml");
  OutputPlan different;
  different.output(t / "sub/a.yaml", "-o");
  different.output(t / "link/b.yaml", "--report");
  CHECK(refusal(different).empty());
}

TEST_CASE("output plan: special files and folders", "[io][output_plan]") {
  TempDir t;
  REQUIRE(::mkfifo((t / "fifo.yaml").c_str(), 0600) == 0);
  fs::create_directory(t / "dir.yaml");
  const std::pair<std::string, std::string> cases[] = {
      {t / "fifo.yaml", "refusing to replace a FIFO"},
      {t / "dir.yaml", "refusing to replace a directory"},
      {"/dev/null", "refusing to replace a character device"},
      {t / "missing/m.yaml", "cannot write: folder " + (t / "missing")},
  };
  for (const auto& [path, problem] : cases) {
    OutputPlan plan;
    plan.output(t / "good.yaml", "-o");
    plan.output(path, "--maps");
    const std::string why = refusal(plan);
    CHECK(why.rfind(path + ": --maps: " + problem, 0) == 0);
    CHECK(why.find('\n') == std::string::npos);
  }
  REQUIRE(fs::is_fifo(t / "fifo.yaml"));
}

TEST_CASE("output plan: a folder the command creates", "[io][output_plan]") {
  TempDir t;
  OutputPlan plan;  // missing, with a writable ancestor
  plan.folder(t / "new/deeper", "--out-dir");
  plan.output(t / "new/deeper/a.png", "--out-dir");
  plan.output(t / "new/deeper/b.png", "--out-dir");
  CHECK(refusal(plan).empty());
  plan.output(t / "new/./deeper/a.png", "--maps");
  CHECK(refusal(plan).find("--maps: the same file as --out-dir") != std::string::npos);
  CHECK(!fs::exists(t / "new"));  // checking creates nothing
  OutputPlan parent;  // an output in a parent of a planned folder: created with it
  parent.folder(t / "new/deeper", "--cameramodel-dir");
  parent.output(t / "new/rig.yaml", "-o");
  CHECK(refusal(parent).empty());
  OutputPlan sibling;
  sibling.folder(t / "new/deeper", "--cameramodel-dir");
  sibling.output(t / "other/rig.yaml", "-o");
  CHECK(refusal(sibling).find("cannot write: folder " + (t / "other")) != std::string::npos);

  touch(t / "file");
  OutputPlan under_file;
  under_file.folder(t / "file/sub", "--out-dir");
  under_file.output(t / "file/sub/a.png", "--out-dir");
  const std::string not_dir = "cannot create folder " + (t / "file/sub") + ": " + (t / "file") + " is not a directory";
  CHECK(refusal(under_file).find(not_dir) != std::string::npos);
  OutputPlan is_file;
  is_file.folder(t / "file", "--out-dir");
  CHECK(refusal(is_file) == (t / "file") + ": --out-dir: not a directory");

  if (::geteuid() != 0) {  // root writes anywhere
    fs::create_directory(t / "ro");
    fs::permissions(t / "ro", fs::perms::owner_read | fs::perms::owner_exec);
    OutputPlan read_only;
    read_only.folder(t / "ro/new", "--out-dir");
    read_only.output(t / "ro/new/a.png", "--out-dir");
    CHECK(refusal(read_only).find("cannot create folder") != std::string::npos);
    fs::permissions(t / "ro", fs::perms::owner_all);
  }
}

// Output transactions: nothing is written onto a special file or an input, nothing is
// visible before every output is complete, no temp file survives a failure or SIGTERM.
#include <catch2/catch.hpp>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "core/error.h"
#include "core/io/atomic_file.h"
#include "support/temp_dir.h"

using namespace decal;
namespace fs = std::filesystem;

namespace {

using decal::testing::TempDir;

std::string slurp(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

void spit(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

}  // namespace

TEST_CASE("a FIFO, a directory or /dev/null is never replaced", "[atomic]") {
  TempDir d;
  REQUIRE(::mkfifo((d / "f.yaml").c_str(), 0644) == 0);
  CHECK_THROWS_WITH(write_file_atomic(d / "f.yaml", "x"), Catch::Contains("refusing to replace a FIFO"));
  struct stat st {};
  REQUIRE(::stat((d / "f.yaml").c_str(), &st) == 0);
  CHECK(S_ISFIFO(st.st_mode));
  fs::create_directory(d / "sub");
  CHECK_THROWS_WITH(write_file_atomic(d / "sub", "x"), Catch::Contains("refusing to replace a directory"));
  fs::create_symlink("/dev/null", d / "null-link");  // (as root, the old writer replaced /dev/null itself)
  CHECK_THROWS_WITH(write_file_atomic(d / "null-link", "x"), Catch::Contains("a character device"));
  CHECK(fs::is_symlink(d / "null-link"));
  CHECK(d.entries() == 3);  // no temp left
}

TEST_CASE("an output that is an input, or another output, is refused before anything is written", "[atomic]") {
  TempDir d;
  spit(d / "in.vnl", "input");
  fs::create_hard_link(d / "in.vnl", d / "hard.yaml");
  fs::create_symlink("in.vnl", d / "soft.yaml");
  for (const char* out : {"in.vnl", "hard.yaml", "soft.yaml"}) {
    OutputTransaction t;
    t.input(d / "in.vnl", "--corners");
    t.output(d / out, "-o");
    CHECK_THROWS_WITH(t.check(), Catch::Contains("-o: refusing to overwrite the input --corners"));
  }
  {
    OutputTransaction t;  // the same new file under two spellings
    t.output(d / "g.yaml", "-o");
    t.output(d.path.string() + "/./g.yaml", "--report");
    CHECK_THROWS_WITH(t.check(), Catch::Contains("--report: the same file as -o"));
  }
  {
    OutputTransaction t;  // a missing folder is found by check(), before any work
    t.output(d / "g.yaml", "-o");
    t.output(d / "missing/r.json", "--report");
    CHECK_THROWS_WITH(t.check(), Catch::Contains("--report: cannot write: folder"));
  }
  CHECK(slurp(d / "in.vnl") == "input");
  CHECK(d.entries() == 3);
}

TEST_CASE("outputs appear all together at commit, or not at all", "[atomic]") {
  TempDir d;
  spit(d / "a.yaml", "old a");
  {
    OutputTransaction t;
    write_file_atomic(d / "a.yaml", "new a");  // staged: the old file is still there
    write_file_atomic(d / "b.json", "new b");
    CHECK(slurp(d / "a.yaml") == "old a");
    CHECK_FALSE(fs::exists(d / "b.json"));
    CHECK(d.entries() == 3);  // a.yaml and two temps
    t.commit();
  }
  CHECK(slurp(d / "a.yaml") == "new a");
  CHECK(slurp(d / "b.json") == "new b");
  CHECK(d.entries() == 2);
  {
    OutputTransaction t;
    t.commit();
    CHECK(OutputTransaction::current() == nullptr);  // committed: a later write is not staged
    write_file_atomic(d / "b.json", "after");
    CHECK(slurp(d / "b.json") == "after");
  }
  {
    OutputTransaction t;  // a failing second output: the first is not replaced
    write_file_atomic(d / "a.yaml", "newer a");
    CHECK_THROWS_AS(write_file_atomic(d / "missing/b.json", "x"), InputError);
  }
  CHECK(slurp(d / "a.yaml") == "new a");
  CHECK(d.entries() == 2);
  {
    OutputTransaction t;  // written twice within one transaction
    write_file_atomic(d / "c", "1");
    CHECK_THROWS_WITH(write_file_atomic(d / "c", "2"), Catch::Contains("the same file as the output"));
  }
  CHECK_FALSE(fs::exists(d / "c"));
  CHECK(d.entries() == 2);
}

TEST_CASE("a planted file or symlink at a temp name is not followed; a 255-byte name works", "[atomic]") {
  TempDir d;
  spit(d / "victim", "keep");
  // the old writer's predictable temp name, pointing at another file
  fs::create_symlink(d / "victim", d / ("out.yaml.tmp." + std::to_string(::getpid())));
  write_file_atomic(d / "out.yaml", "content");
  CHECK(slurp(d / "victim") == "keep");
  CHECK(slurp(d / "out.yaml") == "content");
  CHECK_FALSE(fs::is_symlink(d / "out.yaml"));
  const std::string longest(255, 'n');
  write_file_atomic(d / longest, "long");
  CHECK(slurp(d / longest) == "long");
}

TEST_CASE("a new output gets the umask's permissions, not mkstemp's 0600", "[atomic]") {
  TempDir d;
  const mode_t old = ::umask(022);
  write_file_atomic(d / "m", "x");
  ::umask(old);
  struct stat st {};
  REQUIRE(::stat((d / "m").c_str(), &st) == 0);
  CHECK((st.st_mode & 0777) == 0644);
}

TEST_CASE("SIGTERM while outputs are staged removes the temp files and still terminates", "[atomic]") {
  TempDir d;
  for (int sig : {SIGTERM, SIGINT}) {
    const pid_t pid = ::fork();
    REQUIRE(pid >= 0);
    if (pid == 0) {
      for (int s : {SIGTERM, SIGINT}) std::signal(s, SIG_DFL);  // not the test framework's handlers
      OutputTransaction t;
      write_file_atomic(d / "a.yaml", "a");
      write_file_atomic(d / "b.yaml", "b");
      ::raise(sig);
      ::_exit(0);  // not reached
    }
    int status = 0;
    REQUIRE(::waitpid(pid, &status, 0) == pid);
    CHECK(WIFSIGNALED(status));
    CHECK(WTERMSIG(status) == sig);
    CHECK(d.entries() == 0);
  }
}

TEST_CASE("remove_on_commit removes a stale regular file but never a FIFO", "[atomic]") {
  TempDir d;
  spit(d / "stale.vnl", "old");
  REQUIRE(::mkfifo((d / "fifo.vnl").c_str(), 0644) == 0);
  OutputTransaction t;
  write_file_atomic(d / "new.vnl", "new");
  t.remove_on_commit(d / "stale.vnl");
  t.remove_on_commit(d / "fifo.vnl");
  t.remove_on_commit(d / "never-was.vnl");
  CHECK(fs::exists(d / "stale.vnl"));
  t.commit();
  CHECK_FALSE(fs::exists(d / "stale.vnl"));
  CHECK(fs::is_fifo(d / "fifo.vnl"));
  CHECK(slurp(d / "new.vnl") == "new");
}

// Views given twice: files by name and by identity, image bytes, identical corners.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "core/distinct_inputs.h"
#include "core/error.h"

using namespace decal;
namespace fs = std::filesystem;

TEST_CASE("distinct inputs: the same file under any name, the same bytes", "[distinct]") {
  const fs::path d = fs::temp_directory_path() / ("decal_distinct_" + std::to_string(::getpid()));
  fs::create_directories(d);
  const std::string a = (d / "a").string(), b = (d / "b").string(), c = (d / "c").string();
  std::ofstream(a) << "one";
  std::ofstream(b) << "two";
  std::ofstream(c) << "one";
  DistinctFiles f("image");
  f.add(a);
  f.add(b);
  CHECK_THROWS_WITH(f.add(a), a + ": image given twice");
  CHECK_THROWS_WITH(f.add((d / "." / "a").string()), (d / "." / "a").string() + ": is the same file as " + a + " (image given twice)");
  fs::create_hard_link(b, d / "hard");
  CHECK_THROWS_WITH(f.add((d / "hard").string()), Catch::StartsWith((d / "hard").string() + ": is the same file as " + b));
  f.add(c);
  f.add((d / "missing").string());  // left to its reader
  f.add_content(a, fnv1a64(reinterpret_cast<const unsigned char*>("one"), 3));
  f.add_content(b, fnv1a64(reinterpret_cast<const unsigned char*>("two"), 3));
  CHECK_THROWS_WITH(f.add_content(c, fnv1a64(reinterpret_cast<const unsigned char*>("one"), 3)),
                    c + ": has the same content as " + a + " (image given twice)");
  // A hash collision is no duplicate: the bytes decide.
  f.add_content(c, fnv1a64(reinterpret_cast<const unsigned char*>("two"), 3));
  fs::remove_all(d);
  CHECK(fnv1a64(reinterpret_cast<const unsigned char*>("a"), 1) == 0xaf63dc4c8601ec8cull);  // FNV's published test vector
}

TEST_CASE("distinct inputs: views with identical corners", "[distinct]") {
  Observations obs;
  auto view = [](const std::string& name, double dx, double w3) {
    View v;
    v.name = name;
    for (int i = 0; i < 4; ++i) v.points.push_back({10.0 * i + dx, 5.0 * i});
    v.weights = {1, 1, 1, w3};
    if (w3 == 0) v.points[3] = {123, 456};  // a missing corner's position does not count
    return v;
  };
  obs.views = {view("a", 0, 1), view("b", 1e-9, 1), view("c", 0, 0.5), view("d", 0, 0)};
  CHECK_FALSE(first_repeated_view(obs));
  obs.views.push_back(view("e", 1e-9, 1));
  auto r = first_repeated_view(obs);
  REQUIRE(r);
  CHECK(r->earlier == 1);
  CHECK(r->later == 4);
  obs.views.back() = view("e", 0, 0);
  obs.views.back().points[3] = {0, 0};
  r = first_repeated_view(obs);
  REQUIRE(r);
  CHECK(r->earlier == 3);
}

#include "core/sim/portable_random.h"

#include <cmath>

namespace decal {

PortableRandom::PortableRandom(std::uint32_t seed, std::uint32_t stream) {
  std::seed_seq seq{seed, stream};
  gen_.seed(seq);
}

double PortableRandom::uniform01() {
  const std::uint32_t a = gen_() >> 5, b = gen_() >> 6;
  return (a * 67108864.0 + b) * (1.0 / 9007199254740992.0);
}

double PortableRandom::uniform(double lo, double hi) { return lo + (hi - lo) * uniform01(); }

double PortableRandom::normal() {
  constexpr double kTwoPi = 6.28318530717958647692;
  const double u1 = 1.0 - uniform01();  // (0, 1]: log is finite
  const double u2 = uniform01();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(kTwoPi * u2);
}

std::uint32_t PortableRandom::index(std::uint32_t n) {
  const std::uint64_t range = 4294967296ull;
  const std::uint64_t limit = range - range % n;
  std::uint64_t x;
  do x = gen_(); while (x >= limit);
  return static_cast<std::uint32_t>(x % n);
}

}  // namespace decal

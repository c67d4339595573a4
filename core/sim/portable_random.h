// Random numbers that are the same on every platform and standard library.
// std::mt19937's output sequence is fixed by the C++ standard, and so is std::seed_seq's
// algorithm; the std:: distributions (uniform_real_distribution, normal_distribution, ...)
// are not, so decal draws from the raw 32-bit output itself:
//   uniform01   (a >> 5, b >> 6) -> (a 2^26 + b) / 2^53, in [0, 1) with 53 random bits
//               (Matsumoto-Nishimura's genrand_res53)
//   normal      Box-Muller, one value per call: sqrt(-2 ln(1 - u1)) cos(2 pi u2)
//   index(n)    unbiased by rejection of the top 2^32 mod n raw values
// The only platform dependence left is libm's last-bit rounding of log/cos/sqrt.
#pragma once
#include <cstdint>
#include <random>

namespace decal {

class PortableRandom {
 public:
  // Independent streams for one seed: the generator is seeded with seed_seq{seed, stream}.
  PortableRandom(std::uint32_t seed, std::uint32_t stream);

  double uniform01();                        // [0, 1)
  double uniform(double lo, double hi);      // [lo, hi)
  double normal();                           // N(0, 1)
  std::uint32_t index(std::uint32_t n);      // uniform in [0, n), n >= 1

 private:
  std::mt19937 gen_;
};

}  // namespace decal

#pragma once
// The synthesizer's random numbers. std::mt19937_64 is specified bit for bit by the
// standard, but the std:: distributions are not (libstdc++ and libc++ draw different
// values), so every distribution here is written out by hand: same seed, same scene,
// whichever standard library built the binary.
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <vector>

namespace prime::synth {

// SplitMix64 finaliser: spreads a counter or seed over all 64 bits, so nearby seeds
// (7, 8, 9...) give unrelated streams.
inline std::uint64_t mix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// The stream of scene `index` of a run with `seed`; `salt` separates the sub-streams one
// scene uses (layout, traffic, noise), so adding a draw to one leaves the others alone.
inline std::uint64_t scene_stream_seed(std::uint64_t seed, std::uint64_t index, std::uint64_t salt) {
  return mix64(mix64(seed) ^ mix64(index * 0x632be59bd9b4e019ULL + 1) ^ mix64(salt + 0x1234567ULL));
}

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}

  std::uint64_t next() { return engine_(); }
  // [0, 1) with 53 random bits.
  double uniform01() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform01(); }
  // [0, n) without modulo bias; n must be >= 1.
  std::uint64_t below(std::uint64_t n) {
    const std::uint64_t limit = UINT64_MAX - UINT64_MAX % n;
    std::uint64_t x = engine_();
    while (x >= limit) x = engine_();
    return x % n;
  }
  int integer(int lo, int hi) {  // inclusive
    return lo + static_cast<int>(below(static_cast<std::uint64_t>(hi - lo + 1)));
  }
  bool chance(double p) { return uniform01() < p; }
  // Box-Muller, one value per call (no cached second value: the stream stays a plain
  // function of how many draws were made).
  double normal(double mean, double sigma) {
    double u1 = uniform01();
    while (u1 <= 0.0) u1 = uniform01();
    const double u2 = uniform01();
    return mean + sigma * std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
  }
  template <class T>
  const T& pick(const std::vector<T>& items) {
    return items[static_cast<std::size_t>(below(items.size()))];
  }

 private:
  std::mt19937_64 engine_;
};

}  // namespace prime::synth

#pragma once
/// @file rng.hpp
/// The one random number generator levysim uses, and the rule that derives every
/// stream from a seed.
///
/// The generator is xoshiro256** (Blackman and Vigna), seeded through splitmix64. It is
/// written here rather than taken from <random> because the standard distributions are
/// implementation-defined: the same seed must give the same numbers on every compiler.

#include <cmath>
#include <cstdint>
#include <numbers>

namespace levysim {

/// splitmix64 step: a bijective 64-bit mixer (Steele, Lea, Flood 2014).
constexpr std::uint64_t splitmix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

/// Independent streams of one trial. Each consumer draws from its own stream, so turning
/// a feature on (wind, say) never changes the draws of another (the Lévy flights).
enum class Stream : std::uint64_t {
  Rewards = 1,
  Search = 2,
  Wind = 3,
  Sensors = 4,
  Imu = 5,     ///< the IMU's noise and bias walks
  Motors = 6,  ///< rotor-speed noise
  Team = 7,    ///< members' starts under team.spread
};

/// The seed of stream `stream` of a trial: splitmix64 applied in turn to the trial seed
/// and the stream id. Documented in the README; sweeps derive trial seeds the same way.
constexpr std::uint64_t derive_seed(std::uint64_t seed, std::uint64_t stream) {
  std::uint64_t s = seed;
  std::uint64_t a = splitmix64(s);
  s = a ^ (stream * 0xd1b54a32d192ed03ULL);
  return splitmix64(s);
}

/// The seed member k of a team draws its own streams (Search, Wind) from: the trial seed
/// for member 0 (so a team of one is the single searcher), and for k >= 1 the trial seed
/// passed through derive_seed with the id 2^32 + k, which no Stream uses.
constexpr std::uint64_t member_seed(std::uint64_t seed, int k) {
  return k == 0 ? seed
                : derive_seed(seed, (std::uint64_t{1} << 32) + static_cast<std::uint64_t>(k));
}

/// xoshiro256**: 2^256 - 1 period, passes BigCrush; about 1 ns a draw.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) {
    std::uint64_t s = seed;
    for (auto& w : s_) w = splitmix64(s);
  }
  Rng(std::uint64_t seed, Stream stream)
      : Rng(derive_seed(seed, static_cast<std::uint64_t>(stream))) {}

  std::uint64_t next() {
    const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }

  /// Uniform in [0, 1), 53 random bits.
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

  /// Uniform in [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

  /// Uniform integer in [0, n), n > 0 (Lemire's multiply-shift; bias below 2^-64 * n).
  std::uint64_t below(std::uint64_t n) {
    __extension__ typedef unsigned __int128 u128;  // GCC and Clang; silences -Wpedantic
    return static_cast<std::uint64_t>((static_cast<u128>(next()) * n) >> 64);
  }

  /// Standard normal by the polar Box-Muller method (no cached second value, so the
  /// stream position depends only on how many normals were drawn).
  double normal() {
    for (;;) {
      const double u = 2.0 * uniform() - 1.0;
      const double v = 2.0 * uniform() - 1.0;
      const double s = u * u + v * v;
      if (s > 0.0 && s < 1.0) return u * std::sqrt(-2.0 * std::log(s) / s);
    }
  }

  /// n standard normals into out, two per polar draw (half the logarithms of n normal()
  /// calls; a stream of its own kind: not the values n normal() calls would give).
  void normals(double* out, int n) {
    for (int i = 0; i < n;) {
      const double u = 2.0 * uniform() - 1.0;
      const double v = 2.0 * uniform() - 1.0;
      const double s = u * u + v * v;
      if (!(s > 0.0 && s < 1.0)) continue;
      const double f = std::sqrt(-2.0 * std::log(s) / s);
      out[i++] = u * f;
      if (i < n) out[i++] = v * f;
    }
  }

  /// Exponential with the given mean.
  double exponential(double mean) { return -mean * std::log1p(-uniform()); }

 private:
  static constexpr std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t s_[4];
};

}  // namespace levysim

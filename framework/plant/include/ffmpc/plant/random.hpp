#pragma once
// One seeded generator per run. std::mt19937_64 is fully specified by the standard; the uniform and
// normal transforms are our own because std::uniform_real_distribution and
// std::normal_distribution are implementation-defined, and a run must replay bit for bit on any
// standard library.

#include <cstdint>
#include <random>

namespace ffmpc::plant {

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}

  // Uniform on [0, 1) with the 53 high bits of one engine draw.
  [[nodiscard]] double uniform01() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  // Uniform on [low, high); returns `low` exactly when low == high (one draw is still consumed, so
  // the sequence of later draws does not depend on the bounds).
  [[nodiscard]] double uniform(double low, double high) { return low + (high - low) * uniform01(); }
  // Standard normal by Box-Muller; draws come in pairs and the second of a pair is cached.
  [[nodiscard]] double normal();
  [[nodiscard]] double normal(double mean, double stddev) { return mean + stddev * normal(); }

 private:
  std::mt19937_64 engine_;
  double cached_ = 0.0;
  bool has_cached_ = false;
};

}  // namespace ffmpc::plant

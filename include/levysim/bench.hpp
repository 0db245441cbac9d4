#pragma once
/// @file bench.hpp
/// `levysim bench`: the searcher's speed, measured against a baseline run in the same
/// process so the ratio means something on any machine.

#include <cstdint>
#include <string>

namespace levysim {

struct BenchOptions {
  std::int64_t flights = 5'000'000;  ///< flights per timed run
  int repeats = 3;                   ///< best of this many
};

struct BenchResult {
  double baseline_flights_per_s;  ///< drawing lengths and directions only
  double flights_per_s;           ///< full Lévy search: sampler, detection, walls, metrics
  double metres_per_s;            ///< metres searched per second
  double detections_per_flight;
  std::int64_t rewards;
};

/// The benchmark world: NDF Lévy search, mu = 2, r_d = 1, l_min = 1, l_max = 1000, in a
/// periodic 4 km x 4 km Poisson field of density 5e-4 m^-2 (8000 rewards, lambda = 1 km).
std::string bench_world_yaml();

BenchResult run_bench(const BenchOptions& options);

}  // namespace levysim

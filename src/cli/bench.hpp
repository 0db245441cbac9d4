#pragma once
/// @file bench.hpp
/// `levysim bench`: the searcher's speed, measured against a baseline run in the same
/// process so the ratio means something on any machine.

#include <cstdint>
#include <string>

#include "levysim/io/run_io.hpp"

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

struct QuadrotorBenchResult {
  double bare_step_us;      ///< (a) a Bullet world stepping one free rigid body, per step
  double full_step_us;      ///< (b) the quadrotor trial per physics step: controller, motors,
                            ///<     drag, Bullet, detection, metrics
  double real_time_factor;  ///< simulated / wall time of (b)
  double fidelity_step_us;  ///< (c) (b) with every fidelity model on (bench.cpp lists them)
  std::int64_t steps;
};

/// (a) and (b) in one process, `seconds` of simulated flight each at 1 kHz; (b) is the
/// paper's second world flown by the Crazyflie with summary logs. Best of `repeats`.
/// Needs the physics layer (LEVYSIM_HAVE_PHYSICS).
QuadrotorBenchResult run_quadrotor_bench(double seconds, int repeats);

/// The run `levysim bench --render` draws (as a 1600 x 1200 top view): a reflecting Lévy
/// walk (mu = 2, l_min = 1 m) of `points` trajectory vertices, a tenth of its segments in
/// Mode B, and `rewards` rewards in four clusters, half of them collected.
RunData render_bench_run(std::size_t points, std::size_t rewards);

}  // namespace levysim

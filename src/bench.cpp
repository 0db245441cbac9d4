#include "levysim/bench.hpp"

#include <fmt/format.h>
#include <algorithm>

#include <chrono>

#include "levysim/levy.hpp"
#include "levysim/trial.hpp"
#include "levysim/world_io.hpp"

namespace levysim {

std::string bench_world_yaml() {
  return R"(name: bench_poisson
seed: 7
dimensions: 2
arena: {min: [-2000, -2000], max: [2000, 2000], boundary: periodic}
start: [0, 0]
rewards: {poisson: {density: 5.0e-4}}
search:
  policy: levy
  mu: 2.0
  min_flight: 1
  max_flight: 1000
  detection_radius: 1
  collect_radius: 0.5
  foraging: non_destructive
  speed: 1.0
stop: {max_time: 1.0e15, max_flights: 1000000000, when: max_time}
)";
}

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

BenchResult run_bench(const BenchOptions& o) {
  BenchResult out{};
  World w =
      load_world_text(bench_world_yaml(), "bench", {fmt::format("stop.max_flights={}", o.flights)});

  // Baseline: the draws every Lévy walker makes, and nothing else.
  double best_base = 1e300;
  volatile double sink = 0;
  for (int rep = 0; rep < o.repeats; ++rep) {
    Rng rng(1, Stream::Search);
    const PowerLaw law(w.search.mu, w.search.min_flight, w.search.max_flight);
    Vec3 acc = Vec3::Zero();
    const auto t0 = std::chrono::steady_clock::now();
    for (std::int64_t i = 0; i < o.flights; ++i) acc += law.sample(rng) * random_direction_2d(rng);
    best_base = std::min(best_base, seconds_since(t0));
    sink = sink + acc.x();
  }
  double best = 1e300;
  TrialResult r;
  for (int rep = 0; rep < o.repeats; ++rep) {
    const auto t0 = std::chrono::steady_clock::now();
    r = run_trial(w, w.seed, TrialOptions{.full_logs = false});
    best = std::min(best, seconds_since(t0));
  }
  out.baseline_flights_per_s = static_cast<double>(o.flights) / best_base;
  out.flights_per_s = static_cast<double>(r.flights) / best;
  out.metres_per_s = r.distance / best;
  out.detections_per_flight = static_cast<double>(r.visits) / static_cast<double>(r.flights);
  out.rewards = r.rewards_total;
  return out;
}

}  // namespace levysim

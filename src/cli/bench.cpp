#include "bench.hpp"

#include <fmt/format.h>
#include <algorithm>

#include <chrono>

#include "levysim/core/levy.hpp"
#ifdef LEVYSIM_HAVE_PHYSICS
#include "levysim/physics/physics.hpp"
#endif
#include "levysim/core/trial.hpp"
#include "levysim/io/world_io.hpp"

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

#ifdef LEVYSIM_HAVE_PHYSICS
QuadrotorBenchResult run_quadrotor_bench(double seconds, int repeats) {
  QuadrotorBenchResult out{};
  const auto steps = static_cast<std::int64_t>(seconds * 1000);
  out.steps = steps;
  const std::string yaml = R"(
name: bench_quadrotor
dimensions: 2
arena: {min: [-100, -100], max: [100, 100]}
start: [-100, 100]
rewards:
  clusters:
    - {center: [-50, -10], radius: 20, count: 500}
    - {center: [40, 50], radius: 10, count: 1000}
search: {detection_radius: 10}
agent: {type: quadrotor, vehicle: crazyflie}
stop: {when: max_time}
)";
  const World world =
      load_world_text(yaml, "bench_quadrotor", {fmt::format("stop.max_time={}", seconds)});
  // (c): every fidelity model on: rotor drag at the hubs, translational lift, flapping,
  // rotor-speed noise, the IMU and the Mahony filter flying the inner loop, the battery.
  const World fidelity = load_world_text(
      yaml, "bench_quadrotor",
      {fmt::format("stop.max_time={}", seconds),
       "agent.vehicle={preset: crazyflie, rotor_drag_at: hubs, k_h: 1.0e-5, k_flap: 1.0e-9, "
       "motor_noise: 10}",
       "navigation.attitude=imu", "agent.battery=preset"});
  // (a) and (b) alternate, so a change in the machine's speed during the run (this VM
  // has them) hits both and not just one side of the ratio.
  double bare = 1e300, full = 1e300, all = 1e300;
  TrialResult r, rf;
  for (int rep = 0; rep < repeats; ++rep) {
    PhysicsWorld w(9.81);
    // A free body that moves and turns as a flying vehicle does (gravity balanced), so
    // Bullet does the same work per step in (a) as in (b).
    BodyState s0;
    s0.p_W = Vec3(0, 0, 2);
    s0.v_W = Vec3(2, 0, 0);
    s0.omega_B = Vec3(0.5, 0.3, 0.2);
    const int b = w.add_body(0.027, Vec3(1.4e-5, 1.4e-5, 2.17e-5), 0.06, s0);
    auto t0 = std::chrono::steady_clock::now();
    for (std::int64_t i = 0; i < steps; ++i) {
      w.apply(b, Vec3(0, 0, 0.027 * 9.81), Vec3::Zero());
      w.step(1e-3);
    }
    bare = std::min(bare, seconds_since(t0));
    t0 = std::chrono::steady_clock::now();
    r = run_trial(world, 1, TrialOptions{.full_logs = false});
    full = std::min(full, seconds_since(t0));
    t0 = std::chrono::steady_clock::now();
    rf = run_trial(fidelity, 1, TrialOptions{.full_logs = false});
    all = std::min(all, seconds_since(t0));
  }
  if (rf.status != Status::MaxTime)
    throw std::runtime_error("bench --quadrotor: the full-fidelity flight ended " +
                             std::string(to_string(rf.status)) + " (" + rf.failure + ")");
  out.fidelity_step_us = all / static_cast<double>(rf.vehicle.physics_steps) * 1e6;
  out.bare_step_us = bare / static_cast<double>(steps) * 1e6;
  out.full_step_us = full / static_cast<double>(r.vehicle.physics_steps) * 1e6;
  out.real_time_factor = r.time / full;
  return out;
}
#endif

RunData render_bench_run(std::size_t points, std::size_t rewards) {
  RunData run;
  run.world = load_world_text(R"(
name: render_bench
dimensions: 2
rewards:
  clusters:
    - {center: [-50, -10], radius: 20, count: 1}
    - {center: [40, 50], radius: 10, count: 1}
    - {center: [50, -60], radius: 15, count: 1}
    - {center: [-60, 60], radius: 12, count: 1}
search: {detection_radius: 2}
)",
                              "render_bench");
  Rng rng(11);
  const PowerLaw law(2.0, 1.0, 200.0);
  Vec3 p = Vec3::Zero();
  double t = 0;
  for (std::size_t i = 0; i < points; ++i) {
    const Vec3 d = random_direction_2d(rng);
    p += law.sample(rng) * d;
    for (int k = 0; k < 2; ++k) {  // reflect into the arena
      if (p[k] > 100) p[k] = 200 - p[k];
      if (p[k] < -100) p[k] = -200 - p[k];
      p[k] = std::clamp(p[k], -100.0, 100.0);
    }
    t += 1;
    run.trajectory.push_back({t, p, rng.uniform() < 0.1 ? Mode::Collect : Mode::Forage});
  }
  const auto& cl = run.world.rewards.clusters;
  for (std::size_t i = 0; i < rewards; ++i) {
    const auto& c = cl[i % cl.size()];
    const Vec3 q = c.center + c.radius * std::sqrt(rng.uniform()) * random_direction_2d(rng);
    run.rewards.push_back({q, static_cast<std::int32_t>(i % cl.size())});
    run.collected_time.push_back(i % 2 ? t * rng.uniform() : kNaN);
  }
  run.time = t;
  run.status = "max_time";
  run.rewards_total = static_cast<std::int64_t>(rewards);
  run.rewards_collected = static_cast<std::int64_t>(rewards / 2);

  return run;
}

}  // namespace levysim

#include "levysim/vehicle/wind.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "levysim/core/trial.hpp"
#include "levysim/io/world_io.hpp"
#include "stats.hpp"

namespace levysim {
namespace {

World flown(std::vector<std::string> sets) {
  sets.insert(sets.begin(), "agent.type=quadrotor");
  return load_world(std::string(LEVYSIM_SOURCE_DIR) + "/worlds/paper_two_clusters.yaml", sets);
}

TEST(Wind, DrydenVarianceAndCorrelationTimeMatchTheModel) {
  // Explicit sigmas and short length scales so a long seeded run holds many correlation
  // times: V = 2 m/s, L = 4 m, T = L / V = 2 s. 20 000 s hold ~5000 T.
  WindDef wd;
  wd.turbulence = Turbulence::Custom;
  wd.sigma = Vec3(1.0, 0.8, 0.5);
  wd.length_scale = Vec3(4, 4, 4);
  wd.airspeed = 2;
  WindField f(wd, 9);
  const double dt = 0.01;
  const int n = 2000000;
  std::vector<double> u(n), v(n);
  for (int i = 0; i < n; ++i) {
    const Vec3 w = f.step(i * dt, dt);
    u[i] = w.x(), v[i] = w.y();
  }
  // Variance: the standard error of a sample variance of a correlated series with
  // integral time T_int over a span S is about sigma^2 sqrt(2 T_int / S); T_int = T for
  // the exponential form, at most 2 T for the lateral one: 4 SE ~ 4 sqrt(4 / 20000) = 6%.
  EXPECT_NEAR(test::variance(u), 1.0, 0.06);
  EXPECT_NEAR(test::variance(v), 0.64, 0.64 * 0.06);
  // Longitudinal autocorrelation at lag T is exp(-1) for the Dryden form (1 + T s)^-1.
  const int lag = 200;  // 2 s
  double c = 0;
  const double m = test::mean(u);
  for (int i = 0; i + lag < n; ++i) c += (u[i] - m) * (u[i + lag] - m);
  c /= (n - lag) * test::variance(u);
  EXPECT_NEAR(c, std::exp(-1.0), 0.05);
  // Lateral: rho(tau) = (1 - tau / (2T)) exp(-tau / T); at tau = T, exp(-1) / 2.
  c = 0;
  const double mv = test::mean(v);
  for (int i = 0; i + lag < n; ++i) c += (v[i] - mv) * (v[i + lag] - mv);
  c /= (n - lag) * test::variance(v);
  EXPECT_NEAR(c, std::exp(-1.0) / 2, 0.05);
}

TEST(Wind, DrydenLowAltitudeLevels) {
  // MIL-F-8785C at h = 10 ft (the floor): L_w = 10 ft, sigma_w = 0.1 W20.
  Vec3 s, L;
  dryden_low_altitude(Turbulence::Moderate, 2.0, s, L);
  EXPECT_NEAR(s.z(), 0.1 * 30 * 0.514444, 1e-9);
  EXPECT_NEAR(L.z(), 3.048, 1e-9);
  EXPECT_NEAR(s.x(), s.z() / std::pow(0.177 + 0.000823 * 10, 0.4), 1e-9);
  EXPECT_NEAR(L.x(), 10 / std::pow(0.177 + 0.000823 * 10, 1.2) * 0.3048, 1e-9);
}

TEST(Wind, GustIsOneMinusCosine) {
  WindDef wd;
  wd.mean = Vec3(1, 0, 0);
  wd.gusts.push_back({10, 4, Vec3(0, 2, 0)});
  const WindField f(wd, 1);
  EXPECT_EQ(f.deterministic(9.9), Vec3(1, 0, 0));
  EXPECT_NEAR(f.deterministic(10).y(), 0, 1e-12);
  EXPECT_NEAR(f.deterministic(11).y(), 1.0, 1e-12);  // a quarter in: A/2 (1 - cos(pi/2))
  EXPECT_NEAR(f.deterministic(12).y(), 2.0, 1e-12);  // peak at mid-gust
  EXPECT_NEAR(f.deterministic(14).y(), 0.0, 1e-12);
  EXPECT_EQ(f.deterministic(14.1), Vec3(1, 0, 0));
}

TEST(Wind, AirRelativeNavigationDriftsDownwindByWindTimesTime) {
  // Legs flown relative to the air mass: the ground track drifts by wind * time, so the
  // mean drift velocity is the wind (to the truncation of a finite run: 1%).
  const World w =
      flown({"wind.mean=[1.2, -0.5, 0]", "navigation.source=air_relative", "stop.max_time=1500"});
  const TrialResult r = run_trial(w, 2, TrialOptions{.full_logs = false});
  ASSERT_TRUE(r.status == Status::MaxTime || r.status == Status::Completed) << r.failure;
  const Vec3 drift = r.drift_sum / r.drift_time;
  EXPECT_NEAR(drift.x(), 1.2, 0.012);
  EXPECT_NEAR(drift.y(), -0.5, 0.012);
}

TEST(Wind, GroundTruthControllerRejectsSteadyWind) {
  // The controller sees the truth: the integral action holds the ground track, so the
  // realised displacement matches the commanded one.
  const World w = flown({"wind.mean=[1.2, -0.5, 0]", "stop.max_time=600"});
  const TrialResult r = run_trial(w, 2, TrialOptions{.full_logs = false});
  ASSERT_TRUE(r.status == Status::MaxTime || r.status == Status::Completed) << r.failure;
  EXPECT_LT((r.drift_sum / r.drift_time).norm(), 0.01);
  EXPECT_LT(r.vehicle.mean_tracking_error, 0.15);
}

TEST(Wind, ZeroWindReproducesTheNoWindRunExactly) {
  const TrialResult a = run_trial(flown({"stop.max_time=200"}), 3);
  const TrialResult b =
      run_trial(flown({"stop.max_time=200", "wind.mean=[0, 0, 0]", "wind.turbulence=none"}), 3);
  ASSERT_EQ(a.trajectory.size(), b.trajectory.size());
  for (std::size_t i = 0; i < a.trajectory.size(); ++i)
    ASSERT_EQ(a.trajectory[i].p, b.trajectory[i].p);
  EXPECT_EQ(a.distance, b.distance);
  // And turning wind on leaves the Lévy draws alone: the same commanded lengths.
  const TrialResult c = run_trial(flown({"stop.max_time=200", "wind.mean=[0.5, 0, 0]"}), 3);
  ASSERT_GE(c.flights_log.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i)
    EXPECT_EQ(c.flights_log[i].commanded_length, a.flights_log[i].commanded_length);
}

TEST(Wind, OdometryErrorGrowsLikeARandomWalk) {
  // White velocity noise alone (no bias walk): the position error is a random walk,
  // E|e|^2 = 2 sigma^2 dt t in 2D, so the mean squared error over [0, t] grows
  // linearly in t: quadrupling t quadruples it. Over 12 seeds, within 25%.
  double ms[2] = {0, 0};
  const double horizon[2] = {100, 400};
  for (int k = 0; k < 2; ++k)
    for (std::uint64_t seed = 1; seed <= 12; ++seed) {
      const World w =
          flown({"navigation.source=odometry", "navigation.velocity_noise=0.5",
                 "navigation.bias_walk=0", fmt::format("stop.max_time={}", horizon[k])});
      const TrialResult r = run_trial(w, seed, TrialOptions{.full_logs = false});
      ms[k] += r.vehicle.mean_navigation_error;
    }
  // mean |e| grows like sqrt(t): the ratio of means over [0, 4t] and [0, t] is 2.
  EXPECT_NEAR(ms[1] / ms[0], 2.0, 0.5);
  EXPECT_GT(ms[0], 0);
}

TEST(Wind, KinematicDriftMovesTheIdealizedSearcher) {
  const World w = load_world(std::string(LEVYSIM_SOURCE_DIR) + "/worlds/paper_two_clusters.yaml",
                             {"search.drift.velocity=[0.4, 0.3]", "stop.max_time=3000"});
  const TrialResult r = run_trial(w, 1, TrialOptions{.full_logs = false});
  // Walls cut drifting flights too, so the realised drift is slightly less than the
  // commanded one; Mode B approaches (relative sensing) do not drift.
  const Vec3 d = r.drift_sum / r.drift_time;
  EXPECT_NEAR(d.x(), 0.4, 0.02);
  EXPECT_NEAR(d.y(), 0.3, 0.02);
}

TEST(Wind, BadWindAndNavigationSettingsAreClearErrors) {
  auto error_of = [](const std::string& world, std::vector<std::string> sets) {
    try {
      load_world(std::string(LEVYSIM_SOURCE_DIR) + "/worlds/" + world + ".yaml", sets);
    } catch (const WorldError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error_of("paper_two_clusters", {"wind.mean=[1, 0, 0]"}).find("acts on the quadrotor"),
            std::string::npos);
  EXPECT_NE(error_of("quadrotor_two_clusters", {"wind.turbulence=stormy"})
                .find("must be one of none | light"),
            std::string::npos);
  EXPECT_NE(
      error_of("quadrotor_two_clusters", {"wind.mean=[1, 0]"}).find("must be a list of 3 numbers"),
      std::string::npos);
  EXPECT_NE(error_of("quadrotor_two_clusters", {"wind.mean=[1, 0, 0]", "wind.mean_speed=2"})
                .find("not both"),
            std::string::npos);
  EXPECT_NE(
      error_of("quadrotor_two_clusters", {"wind.heading_deg=90"}).find("needs wind.mean_speed"),
      std::string::npos);
  EXPECT_NE(error_of("quadrotor_two_clusters", {"wind.gusts=[{start: 1, duration: 0}]"})
                .find("duration: must be > 0"),
            std::string::npos);
  EXPECT_NE(
      error_of("quadrotor_two_clusters", {"wind.mean_speed=80"}).find("beyond any small vehicle"),
      std::string::npos);
  EXPECT_NE(error_of("quadrotor_two_clusters", {"navigation.source=gps"})
                .find("must be one of ground_truth"),
            std::string::npos);
  EXPECT_NE(error_of("paper_two_clusters", {"search.drift.velocity=[3, 0]"})
                .find("slower than search.speed"),
            std::string::npos);
  const World ok =
      load_world(std::string(LEVYSIM_SOURCE_DIR) + "/worlds/quadrotor_two_clusters.yaml",
                 {"wind.mean_speed=2", "wind.heading_deg=90"});
  EXPECT_NEAR(ok.wind.mean.y(), 2.0, 1e-12);
  EXPECT_NEAR(ok.wind.mean.x(), 0.0, 1e-12);
}

TEST(Wind, WindBeyondThrustAuthorityEndsInLostControlWithOutputs) {
  // 30 m/s of mean wind is more than a Crazyflie's tilt and thrust can hold against
  // (about 10 m/s): the trial ends lost_control, with its logs, and does not throw.
  const World w =
      load_world(std::string(LEVYSIM_SOURCE_DIR) + "/worlds/quadrotor_two_clusters.yaml",
                 {"wind.mean_speed=30", "stop.max_time=120"});
  const TrialResult r = run_trial(w, 1);
  EXPECT_EQ(r.status, Status::LostControl) << r.failure;
  EXPECT_NE(r.failure.find("lost_control"), std::string::npos) << r.failure;
  EXPECT_LT(r.time, 120.0);
  EXPECT_FALSE(r.trajectory.empty());
}

}  // namespace
}  // namespace levysim

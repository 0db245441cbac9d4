#include "levysim/physics/agent_quadrotor.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "levysim/core/trial.hpp"
#include "levysim/io/output.hpp"
#include "levysim/io/world_io.hpp"
#include "run_files.hpp"

namespace levysim {
namespace {

namespace fs = std::filesystem;

World paper(const std::string& name, std::vector<std::string> sets) {
  sets.insert(sets.begin(), "agent.type=quadrotor");
  return load_world(std::string(LEVYSIM_SOURCE_DIR) + "/worlds/" + name + ".yaml", sets);
}

// Invariants of a flown destructive run: detections where the true path crosses r_d
// (the vehicle is logged at the end of that physics step, at most one step's travel
// further), collections within collect_radius, none twice.
void check_flown_invariants(const World& w, const TrialResult& r) {
  const double step = 2 * w.search.speed / w.agent.physics_rate;
  std::vector<int> collected(r.rewards.size(), 0);
  for (const auto& e : r.events) {
    const double d =
        (r.rewards[static_cast<std::size_t>(std::max(0, e.reward))].position - e.p).norm();
    if (e.kind == EventKind::Detect) {
      EXPECT_LE(d, w.search.detection_radius + 1e-9);
      EXPECT_GE(d, w.search.detection_radius - step);
    }
    if (e.kind == EventKind::Collect) {
      EXPECT_LE(d, w.search.collect_radius + 1e-9);
      EXPECT_EQ(++collected[static_cast<std::size_t>(e.reward)], 1);
    }
  }
}

TEST(QuadrotorTrial, PaperWorldsFlyWithoutLosingControl) {
  for (const char* name :
       {"paper_single_cluster", "paper_two_clusters", "paper_four_clusters_3d"}) {
    const World w = paper(name, {"stop.max_time=400"});
    const TrialResult r = run_trial(w, 2);
    EXPECT_TRUE(r.status == Status::MaxTime || r.status == Status::Completed)
        << name << ": " << r.failure;
    EXPECT_GT(r.vehicle.physics_steps, 390000);
    EXPECT_LT(r.vehicle.mean_tracking_error, 0.15) << name;
    EXPECT_LT(r.vehicle.max_tilt, w.agent.gains.max_tilt + 0.05) << name;
    EXPECT_GT(r.vehicle.energy, 0);
    EXPECT_EQ(r.vehicle_log.size(), r.trajectory.size());
    check_flown_invariants(w, r);
    // The flown distance is the vehicle's, below the ideal speed x time (it brakes at
    // the end of every leg) but not by much.
    EXPECT_LT(r.distance, w.search.speed * r.time);
    EXPECT_GT(r.distance, 0.8 * w.search.speed * r.time) << name;
  }
}

TEST(QuadrotorTrial, TwoClusterWorldCompletes) {
  const World w = paper("paper_two_clusters", {"stop.max_time=20000"});
  const TrialResult r = run_trial(w, 1, TrialOptions{.full_logs = false});
  EXPECT_EQ(r.status, Status::Completed) << r.failure;
  EXPECT_EQ(r.rewards_collected, 1500);
}

TEST(QuadrotorTrial, HandBuiltWorldDetectsAndCollectsOnTheFlownPath) {
  const World w = load_world_text(R"(
dimensions: 2
arena: {min: [0, 0], max: [100, 100]}
start: [0, 0]
rewards: {points: [[50, 5]]}
search: {policy: lawnmower, detection_radius: 5, collect_radius: 0.5, speed: 2}
agent: {type: quadrotor, vehicle: hummingbird}
)",
                                  "hand");
  const TrialResult r = run_trial(w, 1);
  ASSERT_EQ(r.status, Status::Completed) << r.failure;
  ASSERT_GE(r.events.size(), 4u);
  EXPECT_EQ(r.events[0].kind, EventKind::Detect);
  EXPECT_NEAR(r.events[0].p.x(), 45.0, 0.1);  // along the first lane, y = 5
  EXPECT_NEAR(r.events[0].p.y(), 5.0, 0.1);
  EXPECT_EQ(r.events[3].kind, EventKind::Collect);
  EXPECT_LE((r.events[3].p - Vec3(50, 5, 0)).norm(), 0.5 + 1e-9);
  // 2D worlds fly at arena.altitude.
  EXPECT_NEAR(r.trajectory[r.trajectory.size() / 2].p.z(), 2.0, 0.1);
}

TEST(QuadrotorTrial, ShortFlightIsByteIdenticalForTheSameSeed) {
  const fs::path tmp = fs::temp_directory_path() / fmt::format("levysim_quad_det_{}", ::getpid());
  const World w = paper("paper_two_clusters", {"stop.max_time=120"});
  const auto a = test::run_files(w, 3, tmp / "a"), b = test::run_files(w, 3, tmp / "b");
  ASSERT_EQ(a.size(), 5u);
  for (const auto& [name, text] : a) EXPECT_EQ(text, b.at(name)) << name;
  EXPECT_NE(a.at("trajectory.csv").find("qw,qx,qy,qz,vx,vy,vz,w1,w2,w3,w4"), std::string::npos);
  fs::remove_all(tmp);
}

TEST(QuadrotorTrial, PathPickUpsLeaveTheDetectedRewardToModeB) {
  // With collect: path and collect_radius = r_d a reward enters both balls on the same
  // physics step: it is detected (Mode B approaches and collects it), not silently picked
  // up in Mode A with no detection at all.
  const World w = paper("paper_two_clusters",
                        {"search.collect=path", "search.collect_radius=10", "stop.max_time=800"});
  const TrialResult r = run_trial(w, 1);
  int detects = 0;
  std::vector<int> collected(r.rewards.size(), 0);
  for (const auto& e : r.events) {
    if (e.kind == EventKind::Collect) collected[static_cast<std::size_t>(e.reward)] = 1;
    if (e.kind == EventKind::Detect) {
      ++detects;
      EXPECT_EQ(collected[static_cast<std::size_t>(e.reward)], 0) << "t = " << e.t;
    }
  }
  EXPECT_GT(detects, 0);
  EXPECT_GT(r.rewards_collected, 0);
}

TEST(QuadrotorTrial, SkimmingTheGroundFastIsNoCrash) {
  // Flown 2 cm above its collision radius over a ground plane, the vehicle touches the
  // ground while cruising at 2 m/s, with no speed to speak of into it: no crash (the old
  // rule took |v| on touching and crashed it).
  const std::vector<std::string> skim = {"arena.ground_z=0", "arena.altitude=0.065",
                                         "stop.max_time=60"};
  const TrialResult r = run_trial(paper("paper_two_clusters", skim), 1, {.full_logs = false});
  EXPECT_NE(r.status, Status::Crashed) << r.failure;
  EXPECT_DOUBLE_EQ(r.time, 60.0) << r.failure;
  // It does touch: with a crash speed of almost nothing the same flight is a crash.
  auto touchy = skim;
  touchy.push_back("agent.crash_speed=0.0001");
  const TrialResult t = run_trial(paper("paper_two_clusters", touchy), 1, {.full_logs = false});
  EXPECT_EQ(t.status, Status::Crashed) << t.failure;
}

TEST(QuadrotorTrial, LosingControlEndsWithAStatusNotACrash) {
  const TrialResult lost =
      run_trial(paper("paper_two_clusters", {"agent.lost_distance=0.001", "stop.max_time=60"}), 1);
  EXPECT_EQ(lost.status, Status::LostControl);
  EXPECT_NE(lost.failure.find("from its reference"), std::string::npos) << lost.failure;
  // Skimming a ground plane 1 cm below the vehicle's collision sphere: it touches it.
  const TrialResult crash =
      run_trial(paper("paper_two_clusters", {"arena.ground_z=0", "arena.altitude=0.07",
                                             "agent.crash_speed=0.0001", "stop.max_time=60"}),
                1);
  EXPECT_EQ(crash.status, Status::Crashed);
  EXPECT_NE(crash.failure.find("hit the ground"), std::string::npos) << crash.failure;
  EXPECT_LT(crash.time, 60.0);
}

TEST(QuadrotorTrial, PresetFilesMatchTheBuiltInPresets) {
  for (const auto& [name, builtin] :
       {std::pair{"crazyflie", crazyflie()}, std::pair{"hummingbird", hummingbird()}}) {
    const World w = paper("paper_two_clusters", {fmt::format("agent.vehicle={}", name)});
    const auto& v = w.agent.vehicle;
    EXPECT_EQ(v.name, name);
    EXPECT_DOUBLE_EQ(v.mass, builtin.mass);
    EXPECT_DOUBLE_EQ(v.kf, builtin.kf);
    EXPECT_DOUBLE_EQ(v.km, builtin.km);
    EXPECT_DOUBLE_EQ(v.rotor_speed_max, builtin.rotor_speed_max);
    EXPECT_EQ(v.inertia, builtin.inertia);
    EXPECT_EQ(v.drag, builtin.drag);
    EXPECT_DOUBLE_EQ(v.motor_time_constant, builtin.motor_time_constant);
    // Every field, the IMU and battery included: the file and the table are one preset.
    World b = w;
    b.agent.vehicle = builtin;
    EXPECT_EQ(world_to_json(w)["agent"]["vehicle"].dump(),
              world_to_json(b)["agent"]["vehicle"].dump())
        << name;
  }
}

TEST(QuadrotorTrial, BadVehicleAndAgentSettingsAreClearErrors) {
  auto error_of = [](std::vector<std::string> sets) {
    try {
      paper("paper_two_clusters", sets);
    } catch (const WorldError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error_of({"agent.vehicle=rocket"}).find("no vehicle preset 'rocket'"),
            std::string::npos);
  EXPECT_NE(error_of({"agent.vehicle=../../etc/passwd"}).find("is not a preset name"),
            std::string::npos);
  EXPECT_NE(error_of({"agent.vehicle={preset: crazyflie, rotor_speed_max: 1000}"})
                .find("not enough to lift"),
            std::string::npos);
  EXPECT_NE(error_of({"arena.boundary=periodic"}).find("periodic needs the kinematic agent"),
            std::string::npos);
  EXPECT_NE(error_of({"agent.control_rate=5000"}).find("must not exceed agent.physics_rate"),
            std::string::npos);
  EXPECT_NE(error_of({"agent.vehicle={mass: -1}"}).find("agent.vehicle.mass: must be > 0"),
            std::string::npos);
  const World inline_vehicle =
      paper("paper_two_clusters", {"agent.vehicle={preset: hummingbird, mass: 0.6}"});
  EXPECT_DOUBLE_EQ(inline_vehicle.agent.vehicle.mass, 0.6);
  EXPECT_DOUBLE_EQ(inline_vehicle.agent.vehicle.arm, 0.17);
}

}  // namespace
}  // namespace levysim

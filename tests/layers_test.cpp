// The seams between layers: the agent registry (core), the data folder and the logger (io).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "levysim/core/agent.hpp"
#include "levysim/core/agent_kinematic.hpp"
#include "levysim/core/search.hpp"
#include "levysim/core/trial.hpp"
#include "levysim/io/log.hpp"
#include "levysim/io/output.hpp"
#include "levysim/io/world_io.hpp"
#include "levysim/physics/agent_quadrotor.hpp"

namespace levysim {
namespace {

namespace fs = std::filesystem;

std::string world_path(const std::string& name) {
  return std::string(LEVYSIM_SOURCE_DIR) + "/worlds/" + name + ".yaml";
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Restores the quadrotor's registration however a test ends.
struct Unregistered {
  Unregistered() { register_agent(AgentType::Quadrotor, nullptr); }
  ~Unregistered() { register_quadrotor_agent(); }
};

TEST(AgentRegistry, TheKinematicSearcherIsBuiltIn) {
  EXPECT_TRUE(agent_available(AgentType::Kinematic));
  const World w = load_world(world_path("paper_single_cluster"));
  EXPECT_NE(dynamic_cast<KinematicAgent*>(make_agent(w, 1).get()), nullptr);
}

TEST(AgentRegistry, AnUnregisteredTypeIsRefusedAtItsKeyBeforeAnyWork) {
  const std::string quad = world_path("quadrotor_two_clusters");
  const World w = load_world(quad);  // registered (tests/agents.cpp)
  EXPECT_NE(dynamic_cast<QuadrotorAgent*>(make_agent(w, 1).get()), nullptr);
  const Unregistered gone;
  EXPECT_FALSE(agent_available(AgentType::Quadrotor));
  try {
    load_world(quad);
    FAIL() << "a quadrotor world loaded without the quadrotor";
  } catch (const WorldError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("quadrotor_two_clusters.yaml:"), std::string::npos) << m;
    EXPECT_NE(m.find("agent.type: 'quadrotor' is not available"), std::string::npos) << m;
  }
  EXPECT_THROW(make_agent(w, 1), std::invalid_argument);
  EXPECT_THROW(run_trial(w, 1), std::invalid_argument);
}

TEST(AgentRegistry, TheIdealizedDriftIsTheAgentsOwnAndSeeded) {
  // The drift now lives in KinematicAgent: per flight u = v_d + N(0, s^2), ground speed
  // |speed d + u|, and `believed` = speed d t. One flight, checked by hand.
  World w = load_world(world_path("paper_single_cluster"),
                       {"search.drift.velocity=[0.5,0]", "search.drift.noise=0"});
  KinematicAgent a(w, 7);
  AgentState s;
  s.p = Vec3(0, -50, 0);  // inside the arena, away from its walls
  RewardField field(w, {});
  Sensing sense;
  const Vec3 d(0, 1, 0);
  const MoveResult m = a.forage(s, d, 10.0, field, sense, 1e9, nullptr);
  const double v = w.search.speed, g = std::hypot(v, 0.5);
  EXPECT_NEAR(s.t, 10.0 / v, 1e-12);  // the commanded duration
  EXPECT_NEAR(m.displacement.x(), 0.5 * s.t, 1e-9);
  EXPECT_NEAR(m.displacement.y(), v * s.t, 1e-9);
  EXPECT_NEAR(m.executed, 10.0 / v * g, 1e-9);
  EXPECT_NEAR((m.believed - v * s.t * d).norm(), 0.0, 1e-12);
}

TEST(AgentRegistry, AVehicleDoesNotTakeTheIdealizedDrift) {
  // Before the drift moved into KinematicAgent, this world crashed the trial; now it is
  // refused at its key (a vehicle drifts through the wind and its navigation).
  try {
    load_world(world_path("quadrotor_two_clusters"), {"search.drift.velocity=[0.5,0]"});
    FAIL() << "a quadrotor world with search.drift loaded";
  } catch (const WorldError& e) {
    EXPECT_NE(std::string(e.what()).find("search.drift: applies to the idealized searcher"),
              std::string::npos)
        << e.what();
  }
}

TEST(DataDir, FoundBesideTheExecutableAndOverriddenByTheEnvironment) {
  const fs::path root = fs::temp_directory_path() / "levysim_data_dir_test";
  fs::remove_all(root);
  fs::create_directories(root / "bin");
  fs::create_directories(root / "share/levysim/worlds/vehicles");
  const std::string before = data_dir();
  ::unsetenv("LEVYSIM_DATA_DIR");
  EXPECT_EQ(set_data_dir_from_executable((root / "bin").string()),
            (root / "share/levysim").string());
  EXPECT_EQ(data_dir(), (root / "share/levysim").string());
  EXPECT_EQ(set_data_dir_from_executable((root / "nowhere").string()), "");
  ::setenv("LEVYSIM_DATA_DIR", "/elsewhere", 1);
  EXPECT_EQ(data_dir(), "/elsewhere");
  ::unsetenv("LEVYSIM_DATA_DIR");
  // A preset named in a world outside the data folder comes from <data>/worlds/vehicles:
  // a changed copy there wins over the built-in table.
  std::ofstream(root / "share/levysim/worlds/vehicles/crazyflie.yaml") << "mass: 0.031\n";
  const fs::path world = root / "w.yaml";
  std::ofstream(world) << slurp(world_path("quadrotor_two_clusters"));
  EXPECT_DOUBLE_EQ(load_world(world.string()).agent.vehicle.mass, 0.031);
  set_data_dir(before);
  EXPECT_NE(load_world(world.string()).agent.vehicle.mass, 0.031);
  fs::remove_all(root);
}

TEST(Log, TheFileTakesEveryLevelAndStderrOnlyItsOwn) {
  const fs::path p = fs::temp_directory_path() / "levysim_log_test.log";
  set_log_level(LogLevel::Warn);
  testing::internal::CaptureStderr();
  open_log_file(p.string());
  log_debug("detail {}", 1);
  log_info("progress {}", 2);
  log_warn("careful {}", 3);
  set_log_rank(4);
  log_error("broken {}", 5);
  set_log_rank(-1);
  close_log_file();
  log_info("after close");
  const std::string err = testing::internal::GetCapturedStderr();
  set_log_level(LogLevel::Info);
  EXPECT_EQ(err, "careful 3\n[rank 4] broken 5\n");
  const std::string file = slurp(p);
  for (const char* line :
       {"debug   detail 1", "info    progress 2", "warning careful 3", "error   [rank 4] broken 5"})
    EXPECT_NE(file.find(line), std::string::npos) << line << " in\n" << file;
  EXPECT_EQ(file.find("after close"), std::string::npos);
  // A UTC timestamp leads each line.
  EXPECT_EQ(file.substr(4, 1), "-");
  EXPECT_EQ(file.substr(23, 2), "Z ");
  // Appending keeps what was there (sweep --resume).
  open_log_file(p.string(), true);
  log_debug("again");
  close_log_file();
  const std::string both = slurp(p);
  EXPECT_NE(both.find("detail 1"), std::string::npos);
  EXPECT_NE(both.find("again"), std::string::npos);
  // Errors that end a command are shown even with stderr's diagnostics off.
  set_log_level(LogLevel::Off);
  testing::internal::CaptureStderr();
  log_warn("hidden");
  log_error("shown");
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "shown\n");
  set_log_level(LogLevel::Info);
  EXPECT_THROW(parse_log_level("loud"), std::invalid_argument);
  EXPECT_EQ(parse_log_level("off"), LogLevel::Off);
  // Under a plain file, no folder can be made for it.
  EXPECT_THROW(open_log_file((p / "x.log").string()), std::runtime_error);
  fs::remove(p);
}

}  // namespace
}  // namespace levysim

namespace levysim {
namespace {

TEST(OutsidePolicy, DrawingAsTheBuiltInReproducesTheRunAndBadFlightsAreRefused) {
  const World w = load_world(world_path("paper_two_clusters"), {"stop.max_flights=300"});
  const TrialResult base = run_trial(w, 5);
  SearchPolicy same(w);
  TrialOptions o;
  o.policy = [&](const Vec3& p, Rng& rng) { return same.next_flight(p, rng); };
  const TrialResult mine = run_trial(w, 5, o);
  EXPECT_EQ(log_csv(w, mine, "flights"), log_csv(w, base, "flights"));
  EXPECT_EQ(log_csv(w, mine, "events"), log_csv(w, base, "events"));
  EXPECT_EQ(mine.time, base.time);
  o.policy = [](const Vec3&, Rng&) { return FlightPlan{Vec3(1, 1, 0), 5.0}; };
  EXPECT_THROW(run_trial(w, 5, o), std::invalid_argument);
  o.policy = [](const Vec3&, Rng&) { return FlightPlan{Vec3(0.6, 0, 0.8), 5.0}; };
  EXPECT_THROW(run_trial(w, 5, o), std::invalid_argument);  // z in a 2D world
  o.policy = [](const Vec3&, Rng&) { return FlightPlan{Vec3(1, 0, 0), 0.0}; };
  EXPECT_THROW(run_trial(w, 5, o), std::invalid_argument);
}

TEST(LogCsv, IsExactlyWhatTheRunFolderHolds) {
  const World w = load_world(world_path("quadrotor_two_clusters"), {"stop.max_time=60"});
  const TrialResult r = run_trial(w, 2);
  const fs::path dir = fs::temp_directory_path() / "levysim_log_csv_test";
  fs::remove_all(dir);
  write_run(dir.string(), w, r, true);
  for (const char* log : {"trajectory", "flights", "events", "rewards"})
    EXPECT_EQ(log_csv(w, r, log), slurp(dir / (std::string(log) + ".csv"))) << log;
  EXPECT_THROW(log_csv(w, r, "summary"), std::invalid_argument);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace levysim

// Teams of quadrotors (a Fleet): every member a body of one Bullet world, flown in
// lockstep. These tests check a head-on touch against its kinematics, that a vehicle far
// from the others flies exactly as it would alone, the shared field's rules by brute force
// over whole runs, and the refusals (sweep_test checks that a team of quadrotors does not
// depend on the thread count).
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "core/lockstep.hpp"
#include "levysim/core/trial.hpp"
#include "levysim/io/output.hpp"
#include "levysim/io/world_io.hpp"
#include "levysim/physics/agent_quadrotor.hpp"
#include "run_files.hpp"

namespace levysim {
namespace {

// A 2D world of crazyflies at 2 m over the ground.
const char* kOpen = R"(
name: fleet
dimensions: 2
start: [0, 0]
agent: {type: quadrotor, vehicle: crazyflie}
)";
const char* kArena =
    "arena: {min: [-20, -20], max: [20, 20], boundary: reflect, altitude: 2.0, ground_z: 0.0}\n";
const char* kSearch =
    "search: {policy: levy, mu: 2.0, detection_radius: 1.0, collect_radius: 0.2, speed: 1.0, "
    "min_flight: 1.0}\n";

// Two vehicles 2 m apart fly at each other along x at 1 m/s (ramping at 2 m/s^2): their
// collision spheres (r_c = 0.06 m) meet when each has flown 1 - r_c = 0.94 m, at
// t = 0.5 s (the ramp, 0.25 m) + 0.69 m / (1 m/s) = 1.19 s, at a closing speed of 2 m/s
// (measured: 1.173 s, 2.09 m/s, each vehicle overshooting its cruise speed by 5%). Both
// crash there, at the same step, each naming the other.
TEST(Fleet, TwoVehiclesFlyingHeadOnBothCrashWhereTheyMeet) {
  World w = load_world_text(std::string(kOpen) + kArena + kSearch +
                                "rewards: {clusters: [{center: [10, 10], radius: 1, count: 3}]}\n"
                                "team: {size: 2, starts: [[-1, 0], [1, 0]]}\n",
                            "w.yaml");
  detail::Lockstep lockstep;
  auto fleet = make_fleet(w, [&] { return lockstep.sync(); });
  ASSERT_NE(fleet, nullptr);
  const Vec3 starts[2] = {{-1, 0, 0}, {1, 0, 0}};
  const Vec3 dirs[2] = {{1, 0, 0}, {-1, 0, 0}};
  std::vector<std::unique_ptr<Agent>> agents;
  for (int k = 0; k < 2; ++k) agents.push_back(fleet->member(w, 1 + k, k, starts[k]));
  const RewardField field(w, place_rewards(w, 1));
  MoveResult result[2];
  AgentState state[2];
  for (int k = 0; k < 2; ++k)
    lockstep.add([&, k] {
      Sensing sense;  // no detection: only the other vehicle can end the flight
      state[k].p = starts[k];
      result[k] = agents[static_cast<std::size_t>(k)]->forage(state[k], dirs[k], 10.0, field, sense,
                                                              5.0, nullptr);
      lockstep.halt();  // the first to end ends the run
    });
  lockstep.run([&] { fleet->step(); });
  for (int k = 0; k < 2; ++k) {
    EXPECT_EQ(result[k].end, LegEnd::Failed) << k;
    const Failure f = agents[static_cast<std::size_t>(k)]->failure();
    EXPECT_EQ(f.kind, FailureKind::Crashed) << k;
    ASSERT_EQ(f.touched.size(), 1u);
    EXPECT_EQ(f.touched[0].member, 1 - k);
    EXPECT_NE(f.message.find(fmt::format("hit member {}", 1 - k)), std::string::npos) << f.message;
    EXPECT_NEAR(f.touched[0].speed, 2.0, 0.1) << "the closing speed of two at cruise";
    EXPECT_GE(state[k].t, 1.15);
    EXPECT_LE(state[k].t, 1.35);
    EXPECT_NEAR(state[k].distance, 0.94, 0.03);
  }
  EXPECT_EQ(state[0].t, state[1].t) << "both at the same physics step";
}

// The lockstep's contract: the step runs once per round, after every routine still
// running has synced, and routines resume in the order they were added; halt() ends the
// steps (sync() returns false at once); an exception in one routine unwinds the others,
// even one that ignores sync()'s answer, and reaches run()'s caller.
TEST(Fleet, LockstepStepsRoutinesInOrderAndUnwindsThemOnAnError) {
  {
    detail::Lockstep ls;
    std::vector<int> order;
    int steps = 0;
    for (int k = 0; k < 3; ++k)
      ls.add([&, k] {
        for (int i = 0; i < 5 + k; ++i) {
          order.push_back(k);
          ASSERT_TRUE(ls.sync());
        }
        if (k == 2) ls.halt();
        EXPECT_EQ(ls.sync(), k != 2 ? true : false);
      });
    ls.run([&] { ++steps; });
    // Routine k syncs 5 + k times in its loop, then once more: routine 2's seventh sync
    // is the last step taken (it halts after it; its last sync() answers false at once).
    std::vector<int> want;
    for (int r = 0; r < 7; ++r)
      for (int k = 0; k < 3; ++k)
        if (r < 5 + k) want.push_back(k);
    EXPECT_EQ(order, want);
    EXPECT_EQ(steps, 7);
  }
  {
    detail::Lockstep ls;
    int rounds = 0;
    bool unwound = false;
    struct Guard {
      bool& flag;
      ~Guard() { flag = true; }
    };
    ls.add([&] {
      Guard g{unwound};
      for (;;) ls.sync();  // ignores the answer: only the unwinding can end it
    });
    ls.add([&] {
      for (;; ++rounds) {
        if (rounds == 10) throw std::runtime_error("boom");
        ls.sync();
      }
    });
    EXPECT_THROW(ls.run([] {}), std::runtime_error);
    EXPECT_TRUE(unwound) << "the other routine's objects were destroyed";
    EXPECT_EQ(rounds, 10);
  }
}

// Members interact only through contact and the field. Non-destructive members never
// change the field, so member 0 of a team far from the others flies, step for step, the
// single vehicle's path: a shared Bullet world adds nothing to a body alone in it.
TEST(Fleet, AVehicleAwayFromTheOthersFliesExactlyAsAlone) {
  const std::string base =
      std::string(kOpen) + kArena +
      "rewards: {clusters: [{center: [-10, 8], radius: 3, count: 20}]}\n"
      "search: {policy: levy, mu: 2.0, detection_radius: 1.0, collect_radius: 0.2, speed: 1.0,\n"
      "         min_flight: 1.0, foraging: non_destructive}\n"
      "wind: {mean: [0.3, 0.1, 0], turbulence: light}\n"
      "stop: {max_time: 40, when: max_time}\n";
  const World alone = load_world_text(base, "w.yaml");
  // The others start 15 m away, and flying at 1 m/s for 40 s cannot come within 2 r_c of
  // member 0 unless both head for each other; checked below on the flown paths.
  const World team =
      load_world_text(base + "team: {size: 3, starts: [[0, 0], [15, 15], [15, -15]]}\n", "w.yaml");
  const TrialResult a = run_trial(alone, 3);
  const TrialResult t = run_trial(team, 3);
  std::vector<TrajectoryPoint> mine;
  for (const auto& p : t.trajectory)
    if (p.agent == 0) mine.push_back(p);
  ASSERT_EQ(mine.size(), a.trajectory.size());
  for (std::size_t i = 0; i < mine.size(); ++i) {
    ASSERT_EQ(mine[i].t, a.trajectory[i].t) << i;
    ASSERT_EQ(mine[i].p, a.trajectory[i].p) << i;
  }
  EXPECT_EQ(t.team[0].distance, a.distance);
  EXPECT_EQ(t.status, Status::MaxTime);
}

// A flown team's run, checked from its logs alone.
struct FleetAudit {
  int collections = 0;
  int cut_approaches = 0;  // approaches whose target another member collected first
};

FleetAudit check_fleet_run(const World& w, const TrialResult& r) {
  FleetAudit out;
  const int n = w.team.size;
  const double dt = 1.0 / w.agent.physics_rate;
  const double rc = w.agent.vehicle.collision_radius;
  // Per member: rows in time order, ending within a log interval of the team's end.
  std::vector<std::vector<TrajectoryPoint>> rows(static_cast<std::size_t>(n));
  for (const auto& p : r.trajectory) rows.at(static_cast<std::size_t>(p.agent)).push_back(p);
  for (int k = 0; k < n; ++k) {
    const auto& m = rows[static_cast<std::size_t>(k)];
    EXPECT_FALSE(m.empty());
    for (std::size_t i = 1; i < m.size(); ++i) EXPECT_GE(m[i].t, m[i - 1].t) << k;
    EXPECT_LE(m.back().t, r.time + 1e-9);
    EXPECT_GE(m.back().t, r.time - 1.0 / w.agent.log_rate - 1e-9) << k;
  }
  // Apart at every common row time (the rows of all members are logged at the same
  // physics steps), unless the trial ended in a crash of those two.
  std::map<double, std::vector<std::pair<int, Vec3>>> at;
  for (const auto& p : r.trajectory) at[p.t].emplace_back(p.agent, p.p);
  for (const auto& [t, v] : at)
    for (std::size_t i = 0; i < v.size(); ++i)
      for (std::size_t j = 0; j < i; ++j)
        if (v[i].first != v[j].first && !(r.status == Status::Crashed && t >= r.time - dt)) {
          EXPECT_GT((v[i].second - v[j].second).norm(), 2 * rc) << "t = " << t;
        }
  // Collections: each reward once, by a member within collect_radius of it.
  std::map<RewardId, double> collected;
  std::vector<std::int64_t> per(static_cast<std::size_t>(n), 0);
  double last = -1;
  // Each member's pending approach: its target and when it set out.
  std::vector<RewardId> target(static_cast<std::size_t>(n), kNone);
  std::vector<double> cut_at(static_cast<std::size_t>(n), -1);
  for (const auto& e : r.events) {
    EXPECT_GE(e.t, last) << "events in time order";
    last = e.t;
    const auto k = static_cast<std::size_t>(e.agent);
    if (cut_at[k] >= 0) {
      // The next event of a member whose target was taken comes at the end of that physics
      // step (a pick-up on the way is timed inside its step), or of the next one for a
      // member earlier in index order.
      EXPECT_LE(e.t - cut_at[k], 2 * dt + 1e-9) << "member " << k << " at " << e.t;
      cut_at[k] = -1;
    }
    if (e.kind == EventKind::Approach) target[k] = e.reward;
    if (e.kind != EventKind::Collect) continue;
    ++out.collections;
    EXPECT_TRUE(collected.emplace(e.reward, e.t).second) << "reward " << e.reward << " twice";
    EXPECT_LE((r.rewards[static_cast<std::size_t>(e.reward)].position - e.p).norm(),
              w.search.collect_radius + 1e-9);
    ++per[k];
    target[k] = kNone;
    for (std::size_t b = 0; b < target.size(); ++b)
      if (b != k && target[b] == e.reward) {
        target[b] = kNone;
        cut_at[b] = e.t;
        ++out.cut_approaches;
      }
  }
  for (int k = 0; k < n; ++k)
    EXPECT_EQ(per[static_cast<std::size_t>(k)], r.team[static_cast<std::size_t>(k)].visits);
  EXPECT_EQ(out.collections, r.visits);
  return out;
}

// Four vehicles from the corners of a small arena, crowding one dense cluster (so that
// approaches are cut), over several seeds; with `collect: path`, which a flown team runs
// at each step.
TEST(Fleet, SharedFieldRulesHoldOverWholeFlownRuns) {
  int cuts = 0, collections = 0;
  for (const char* collect : {"picked", "path"})
    for (std::uint64_t seed : {1u, 2u, 3u}) {
      const World w = load_world_text(std::string(kOpen) + fmt::format(R"(
arena: {{min: [-8, -8], max: [8, 8], boundary: reflect, altitude: 2.0, ground_z: 0.0}}
rewards: {{clusters: [{{center: [0, 0], radius: 1.0, count: 40}}]}}
search: {{policy: levy, mu: 2.0, detection_radius: 2.0, collect_radius: 0.2, speed: 1.0,
         min_flight: 1.0, collect: {}}}
team: {{size: 4, starts: [[-7, -7], [7, -7], [-7, 7], [7, 7]]}}
stop: {{max_time: 120}}
)",
                                                                       collect),
                                      "w.yaml");
      const TrialResult r = run_trial(w, seed);
      const FleetAudit a = check_fleet_run(w, r);
      cuts += a.cut_approaches;
      collections += a.collections;
      // Statuses: a crash names both vehicles; the others were stopped by it.
      int crashed = 0;
      for (const auto& m : r.team) crashed += m.failed == Status::Crashed;
      EXPECT_EQ(crashed, r.status == Status::Crashed ? 2 : 0) << seed;
    }
  EXPECT_GT(collections, 100);
  EXPECT_GT(cuts, 3) << "the cluster is crowded enough to cut approaches";
  std::printf("flown team audit: %d collections, %d cut approaches\n", collections, cuts);
}

// Two vehicles see the same reward from the start, 0.5 m and 0.8 m away, on one line, and
// set out for it at once. Member 0 collects it (within 0.2 m, having flown 0.3 m); member
// 1, which has flown as far by then, is cut there: about 0.5 m from the reward, at that
// physics step or the next, where it looks again (a second reward, 3 m away, is out of its
// sight: it goes back to foraging).
TEST(Fleet, AnApproachEndsWhereAnotherVehicleCollectsItsTarget) {
  const World w = load_world_text(std::string(kOpen) + kArena + kSearch + R"(
rewards: {clusters: [{center: [0, 0], radius: 0.001, count: 1}, {center: [0, 3], radius: 0.001, count: 1}]}
team: {size: 2, starts: [[-0.5, 0], [0.8, 0]]}
stop: {max_time: 30}
)",
                                  "w.yaml");
  const TrialResult r = run_trial(w, 1);
  const double dt = 1.0 / w.agent.physics_rate;
  double collected = -1;
  const Event* after = nullptr;
  for (const auto& e : r.events) {
    if (e.kind == EventKind::Collect && e.reward == 0) {
      EXPECT_EQ(e.agent, 0);
      collected = e.t;
    } else if (collected >= 0 && e.agent == 1 && !after) {
      after = &e;
    }
  }
  ASSERT_GE(collected, 0);
  ASSERT_NE(after, nullptr);
  EXPECT_EQ(after->kind, EventKind::ModeForage);
  EXPECT_GE(after->t, collected);
  EXPECT_LE(after->t - collected, dt + 1e-12);
  EXPECT_NEAR(after->p.x(), 0.5, 0.05) << "cut where it was, not at the reward";
  EXPECT_NEAR(after->p.y(), 0.0, 0.02);
}

using test::world_error;

TEST(Fleet, TeamsOfQuadrotorsMustStartApart) {
  const std::string base = std::string(kOpen) + kArena +
                           "rewards: {clusters: [{center: [10, 10], radius: 1, count: 3}]}\n";
  const std::vector<std::tuple<std::string, std::string, std::string>> cases = {
      {"team: {size: 2}\n", "team.starts", "needs team.starts or team.spread"},
      {"team: {size: 2, starts: [[0, 0], [0.2, 0]]}\n", "team.starts[1]", "at least 0.24 m apart"},
      {"team: {size: 40, spread: 0.5}\n", "team.spread", "do not fit"},
  };
  for (const auto& [yaml, key, text] : cases) {
    const std::string msg = world_error(base + yaml);
    EXPECT_NE(msg.find(key), std::string::npos) << yaml << " -> " << msg;
    EXPECT_NE(msg.find(text), std::string::npos) << yaml << " -> " << msg;
  }
  EXPECT_EQ(world_error(base + "team: {size: 2, starts: [[0, 0], [0.3, 0]]}\n"), "");
  // A flown team takes pick-ups on the way at their physics step.
  EXPECT_EQ(world_error(base + "team: {size: 2, spread: 5}\nsearch: {collect: path}\n"), "");
  // Spread starts are drawn apart too.
  const World w =
      load_world_text(base + "team: {size: 8, spread: 1.5}\nstop: {max_time: 0.5}\n", "w.yaml");
  const TrialResult r = run_trial(w, 4);
  for (std::size_t i = 0; i < r.team.size(); ++i)
    for (std::size_t j = 0; j < i; ++j) EXPECT_GE((r.team[i].start - r.team[j].start).norm(), 0.24);
  EXPECT_EQ(r.status, Status::MaxTime);
}

}  // namespace
}  // namespace levysim

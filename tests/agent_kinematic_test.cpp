#include "levysim/core/agent_kinematic.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <gtest/gtest.h>

#include "levysim/io/world_io.hpp"

namespace levysim {
namespace {

World world(const std::string& boundary) {
  return load_world_text(fmt::format(R"(
dimensions: 2
arena: {{min: [-10, -10], max: [10, 10], boundary: {}}}
search: {{detection_radius: 1, collect_radius: 0.1, speed: 2}}
)",
                                     boundary),
                         "test");
}

struct Fixture {
  World w;
  RewardField field;
  KinematicAgent agent;
  explicit Fixture(const std::string& b, std::vector<Vec3> pts = {})
      : w(world(b)), field(w, to_rewards(pts)), agent(w) {}
  static std::vector<Reward> to_rewards(const std::vector<Vec3>& pts) {
    std::vector<Reward> r;
    for (const auto& p : pts) r.push_back({p, -1});
    return r;
  }
};

TEST(KinematicAgent, TimeIsDistanceOverSpeed) {
  Fixture f("truncate");
  AgentState s;
  Sensing sense{1.0, {}, 1.0, {}, 0};
  const auto m = f.agent.move(s, Vec3(0.6, 0.8, 0), 5, f.field, sense, 100, Mode::Forage, nullptr);
  EXPECT_EQ(m.end, LegEnd::Completed);
  EXPECT_NEAR(s.p.x(), 3.0, 1e-12);
  EXPECT_NEAR(s.p.y(), 4.0, 1e-12);
  EXPECT_DOUBLE_EQ(s.t, 2.5);
  EXPECT_DOUBLE_EQ(s.distance, 5.0);
}

TEST(KinematicAgent, TruncateWallEndsTheFlightOnTheWall) {
  Fixture f("truncate");
  AgentState s;
  Sensing sense;
  const auto m = f.agent.move(s, Vec3::UnitX(), 25, f.field, sense, 100, Mode::Forage, nullptr);
  EXPECT_EQ(m.end, LegEnd::Boundary);
  EXPECT_DOUBLE_EQ(m.executed, 10.0);
  EXPECT_EQ(s.p.x(), 10.0);
}

TEST(KinematicAgent, ReflectMirrorsAndKeepsTheLength) {
  Fixture f("reflect");
  AgentState s;
  Sensing sense;
  std::vector<TrajectoryPoint> traj;
  const auto m = f.agent.move(s, Vec3::UnitX(), 25, f.field, sense, 100, Mode::Forage, &traj);
  EXPECT_EQ(m.end, LegEnd::Completed);
  EXPECT_DOUBLE_EQ(m.executed, 25.0);
  EXPECT_NEAR(s.p.x(), -5.0, 1e-12);
  ASSERT_EQ(traj.size(), 2u);  // the bounce, then the end
  EXPECT_EQ(traj[0].p.x(), 10.0);
  // Into a corner at 45 degrees: both axes reflect at once.
  AgentState c;
  const Vec3 d = Vec3(1, 1, 0).normalized();
  f.agent.move(c, d, 10 * std::sqrt(2.0) + 1, f.field, sense, 100, Mode::Forage, nullptr);
  EXPECT_NEAR(c.p.x(), 10 - 1 / std::sqrt(2.0), 1e-9);
  EXPECT_NEAR(c.p.y(), 10 - 1 / std::sqrt(2.0), 1e-9);
}

TEST(KinematicAgent, PeriodicEdgeWrapsInsteadOfStalling) {
  // docs/model.md section 13: exactly on the edge and heading out.
  Fixture f("periodic");
  AgentState s;
  s.p = {10, 0, 0};
  Sensing sense;
  std::vector<TrajectoryPoint> traj;
  const auto m = f.agent.move(s, Vec3::UnitX(), 5, f.field, sense, 100, Mode::Forage, &traj);
  EXPECT_EQ(m.end, LegEnd::Completed);
  EXPECT_NEAR(s.p.x(), -5.0, 1e-12);
  EXPECT_DOUBLE_EQ(s.distance, 5.0);
  // A long flight wraps many times and still flies its whole length.
  AgentState l;
  f.agent.move(l, Vec3::UnitY(), 95, f.field, sense, 100, Mode::Forage, &traj);
  EXPECT_NEAR(l.p.y(), -5.0, 1e-9);
  // The wrap is two vertices at the same time on opposite edges.
  bool wrap = false;
  for (std::size_t i = 1; i < traj.size(); ++i)
    wrap |= traj[i].t == traj[i - 1].t && std::abs(traj[i].p.y() - traj[i - 1].p.y()) == 20.0;
  EXPECT_TRUE(wrap);
}

TEST(KinematicAgent, DetectsAcrossTheWrapAndStopsThere) {
  Fixture f("periodic", {{-9.5, 0, 0}});
  AgentState s;
  s.p = {5, 0, 0};
  Sensing sense{1.0, {}, 1.0, {}, 0};
  const auto m = f.agent.move(s, Vec3::UnitX(), 50, f.field, sense, 100, Mode::Forage, nullptr);
  ASSERT_EQ(m.end, LegEnd::Detection);
  EXPECT_NEAR(m.executed, 4.5, 1e-12);
  EXPECT_NEAR(s.p.x(), 9.5, 1e-12);
  EXPECT_NEAR(f.field.offset_to(s.p, m.hit.id).norm(), 1.0, 1e-12);
}

TEST(KinematicAgent, TimeLimitCutsTheMoveExactly) {
  Fixture f("truncate");
  AgentState s;
  Sensing sense;
  const auto m = f.agent.move(s, Vec3::UnitX(), 8, f.field, sense, 1.5, Mode::Forage, nullptr);
  EXPECT_EQ(m.end, LegEnd::Stopped);
  EXPECT_EQ(s.t, 1.5);
  EXPECT_NEAR(s.p.x(), 3.0, 1e-12);
}

TEST(KinematicAgent, VisitedRewardHiddenUntilLeftBehind) {
  // NDF restart rule: r_o = 2; the searcher starts 0.1 m from the visited reward.
  Fixture f("truncate", {{0.1, 0, 0}});
  AgentState s;
  Sensing sense{1.0, {0}, 2.0, {}, 0};
  // Straight through it and on: the ball is left at once; no detection on this leg.
  auto m = f.agent.move(s, Vec3::UnitX(), 3, f.field, sense, 100, Mode::Forage, nullptr);
  EXPECT_EQ(m.end, LegEnd::Completed);
  EXPECT_TRUE(sense.hidden.empty());  // farther than r_o now: detectable again
  // Coming back, it is detected at r_d.
  m = f.agent.move(s, -Vec3::UnitX(), 3, f.field, sense, 100, Mode::Forage, nullptr);
  ASSERT_EQ(m.end, LegEnd::Detection);
  EXPECT_NEAR(s.p.x(), 1.1, 1e-12);
  // A short leg that stays within r_o keeps it hidden.
  Sensing near{1.0, {0}, 2.0, {}, 0};
  AgentState t;
  m = f.agent.move(t, Vec3::UnitY(), 1, f.field, near, 100, Mode::Forage, nullptr);
  EXPECT_EQ(m.end, LegEnd::Completed);
  EXPECT_EQ(near.hidden.size(), 1u);
}

TEST(KinematicAgent, HiddenRewardLeftBehindIsReleasedOnALegCutByADetection) {
  // r_d = r_o = 1. Reward 0 (just visited, hidden) sits at the start; the leg leaves its
  // restart ball at x = 1 and is then cut by reward 1 at x = 5 - sqrt(0.75). The next leg
  // starts from there, so reward 0 must already be released: it is 4.1 m away, and a
  // later flight back past it must detect it.
  Fixture f("truncate", {{0, 0, 0}, {5, 0.5, 0}});
  AgentState s;
  Sensing sense{1.0, {0}, 1.0, {}, 0};
  const auto m = f.agent.move(s, Vec3::UnitX(), 9, f.field, sense, 100, Mode::Forage, nullptr);
  ASSERT_EQ(m.end, LegEnd::Detection);
  EXPECT_EQ(m.hit.id, 1);
  EXPECT_NEAR(s.p.x(), 5 - std::sqrt(0.75), 1e-12);
  EXPECT_TRUE(sense.hidden.empty());
  // Still inside its ball when the leg is cut: it stays hidden.
  Fixture g("truncate", {{0, 0, 0}, {1.2, 0.5, 0}});
  AgentState t;
  Sensing near{1.0, {0}, 1.0, {}, 0};
  const auto n = g.agent.move(t, Vec3::UnitX(), 9, g.field, near, 100, Mode::Forage, nullptr);
  ASSERT_EQ(n.end, LegEnd::Detection);
  EXPECT_LT(t.p.x(), 1.0);
  EXPECT_EQ(near.hidden.size(), 1u);
}

TEST(KinematicAgent, PickUpsAlongTheWayComeInPathOrder) {
  // Three rewards near the x axis; one 0.3 m off it (inside a 0.5 m pick-up radius), one
  // 0.6 m off (outside), one on it; and one behind the start.
  Fixture f("truncate", {{4, 0.3, 0}, {2, 0.6, 0}, {6, 0, 0}, {-3, 0, 0}});
  std::vector<Pickup> got;
  f.agent.set_pickup(0.5, [&](const Pickup& k) { got.push_back(k); });
  AgentState s;
  Sensing none;
  f.agent.move(s, Vec3::UnitX(), 8, f.field, none, 100, Mode::Collect, nullptr);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0].id, 0);
  EXPECT_NEAR(got[0].p.x(), 4 - std::sqrt(0.25 - 0.09), 1e-12);
  EXPECT_NEAR(got[0].t, got[0].p.x() / 2, 1e-12);  // speed 2
  EXPECT_NEAR(got[0].distance, got[0].p.x(), 1e-12);
  EXPECT_EQ(got[1].id, 2);
  EXPECT_NEAR(got[1].p.x(), 5.5, 1e-12);
}

}  // namespace
}  // namespace levysim

// ObstacleWorld (physics/obstacles.hpp): analytic cases, and brute force over random
// worlds: segments sampled finely and points tested against every obstacle with a
// containment test written here, not the library's.
#include "levysim/physics/obstacles.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <random>

namespace levysim {
namespace {

Obstacle box(Vec3 c, Vec3 s, double yaw_deg = 0) {
  Obstacle o;
  o.kind = Obstacle::Kind::Box, o.center = c, o.size = s, o.yaw = yaw_deg * std::numbers::pi / 180;
  o.name = "box";
  return o;
}
Obstacle cylinder(Vec3 c, double r, double h) {
  Obstacle o;
  // c is the middle of its axis here; the library's cylinder stands on `base`.
  o.kind = Obstacle::Kind::Cylinder, o.center = c, o.radius = r, o.height = h;
  o.base = c.z() - h / 2;
  o.name = "cylinder";
  return o;
}

// Containment, written independently of the library: a box through its axes' unit
// vectors, a cylinder through its axis distance.
bool contains(const Obstacle& o, const Vec3& p) {
  const Vec3 d = p - o.center;
  if (o.kind == Obstacle::Kind::Cylinder)
    return std::hypot(d.x(), d.y()) <= o.radius && p.z() >= o.base && p.z() <= o.base + o.height;
  const Vec3 ux(std::cos(o.yaw), std::sin(o.yaw), 0), uy(-std::sin(o.yaw), std::cos(o.yaw), 0);
  return std::abs(d.dot(ux)) <= o.size.x() / 2 && std::abs(d.dot(uy)) <= o.size.y() / 2 &&
         std::abs(d.z()) <= o.size.z() / 2;
}

TEST(Obstacles, AnalyticCases) {
  const ObstacleWorld w({box({10, 0, 0}, {2, 4, 6}), box({0, 10, 0}, {2, 2, 2}, 45),
                         cylinder({-10, 0, 0}, 1.5, 4), box({20, 0, 0}, {2, 2, 2})});
  // Along +x into the first box's -x face at x = 9.
  auto h = w.first_hit({0, 0, 0}, {30, 0, 0});
  ASSERT_TRUE(h);
  EXPECT_EQ(h->obstacle, 0);
  EXPECT_NEAR(h->fraction, 9.0 / 30, 1e-15);
  EXPECT_NEAR((h->normal - Vec3(-1, 0, 0)).norm(), 0, 1e-15);
  // From inside the first box: blocked at once.
  h = w.first_hit({10, 0, 0}, {30, 0, 0});
  ASSERT_TRUE(h);
  EXPECT_EQ(h->obstacle, 0);
  EXPECT_EQ(h->fraction, 0);
  // From its +x face outwards: that box does not block, the next one (x = 19) does.
  h = w.first_hit({11, 0, 0}, {30, 0, 0});
  ASSERT_TRUE(h);
  EXPECT_EQ(h->obstacle, 3);
  EXPECT_NEAR(h->point.x(), 19, 1e-12);
  // From its -x face inwards: blocked at once, through that face.
  h = w.first_hit({9, 0, 0}, {30, 0, 0});
  ASSERT_TRUE(h);
  EXPECT_EQ(h->obstacle, 0);
  EXPECT_EQ(h->fraction, 0);
  EXPECT_NEAR((h->normal - Vec3(-1, 0, 0)).norm(), 0, 1e-15);
  // A hair inside a face after a hit (rounding), leaving at a grazing angle: the box is
  // behind that face's plane, so it does not block (were it judged by the run inside, it
  // would, through the wrong face: a reflecting searcher would bounce in place).
  EXPECT_TRUE(w.visible({11 - 1e-14, 0, 0}, {11 - 1e-14 + 1e-7, -1, 0}));
  EXPECT_FALSE(w.visible({11 - 1e-14, 0, 0}, {11 - 1e-7, -1, 0})) << "a grazing entry still blocks";
  EXPECT_TRUE(w.visible({-10, 1.5 - 1e-14, 0}, {-9, 2.5, 0})) << "leaving the cylinder's side";
  EXPECT_TRUE(w.visible({-10, 0, 2 - 1e-14}, {-9, 0.5, 2 + 1e-9})) << "leaving its top cap";
  // A tangent to the cylinder touches one point: not blocked (obstacles.hpp, kGrazeLength).
  EXPECT_TRUE(w.visible({-20, 1.5, 0}, {0, 1.5, 0}));
  EXPECT_FALSE(w.visible({-20, 1.49, 0}, {0, 1.49, 0}));
  EXPECT_TRUE(w.blocks(2, {-20, 1.49, 0}, {0, 1.49, 0}));
  EXPECT_FALSE(w.blocks(0, {-20, 1.49, 0}, {0, 1.49, 0}));
  std::vector<int> near;
  w.overlapping({8, -1, -1}, {21, 1, 1}, near);
  EXPECT_EQ(near, (std::vector<int>{0, 3}));
  // The diamond (a 2 m box turned 45 degrees) is met at its corner, sqrt(2) from its centre.
  h = w.first_hit({0, 0, 0}, {0, 20, 0});
  ASSERT_TRUE(h);
  EXPECT_EQ(h->obstacle, 1);
  EXPECT_NEAR(h->point.y(), 10 - std::sqrt(2.0), 1e-12);
  // The cylinder's side at x = -8.5, normal +x; its top cap from above, normal +z.
  h = w.first_hit({0, 0, 0}, {-20, 0, 0});
  ASSERT_TRUE(h);
  EXPECT_EQ(h->obstacle, 2);
  EXPECT_NEAR(h->point.x(), -8.5, 1e-12);
  EXPECT_NEAR((h->normal - Vec3(1, 0, 0)).norm(), 0, 1e-12);
  h = w.first_hit({-10.5, 0.5, 10}, {-10.5, 0.5, -10});
  ASSERT_TRUE(h);
  EXPECT_NEAR(h->point.z(), 2, 1e-12);
  EXPECT_NEAR((h->normal - Vec3(0, 0, 1)).norm(), 0, 1e-12);
  // Misses: over the box, beside the cylinder, short of the box.
  EXPECT_FALSE(w.first_hit({0, 0, 3.5}, {30, 0, 3.5}));
  EXPECT_FALSE(w.first_hit({-10, 2, 0}, {-10, 20, 0}));
  EXPECT_FALSE(w.first_hit({0, 0, 0}, {8.9, 0, 0}));
  EXPECT_TRUE(w.visible({0, 0, 0}, {8.9, 0, 0}));
  EXPECT_FALSE(w.visible({0, 0, 0}, {9.1, 0, 0}));
  EXPECT_EQ(w.inside({10, 1.9, 2.9}), 0);
  EXPECT_EQ(w.inside({10, 2.1, 0}), -1);
  EXPECT_EQ(w.inside({-10, 1.4, -1.9}), 2);
  EXPECT_EQ(w.inside({0, 10 + 1.4, 0}), 1);
  EXPECT_EQ(w.inside({0.8, 10.8, 0}), -1) << "outside the diamond, inside its AABB";
  // Bad shapes are refused, named.
  auto bad = box({0, 0, 0}, {1, 0, 1});
  bad.name = "obstacles[7]";
  try {
    ObstacleWorld x({bad});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("obstacles[7]"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ObstacleWorld({cylinder({0, 0, 0}, -1, 2)}), std::invalid_argument);
  EXPECT_THROW(ObstacleWorld({box({0, NAN, 0}, {1, 1, 1})}), std::invalid_argument);
}

TEST(Obstacles, AgreeWithBruteForceOverRandomWorlds) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-50, 50), s(1, 15), yaw(-180, 180), r(0.5, 6);
  int hits = 0, segments = 0;
  for (int world = 0; world < 4; ++world) {  // 4 worlds x 150 segments x 4000 samples
    std::vector<Obstacle> obs;
    for (int k = 0; k < 30; ++k)
      obs.push_back(k % 2 ? box({u(rng), u(rng), u(rng) / 5}, {s(rng), s(rng), s(rng)}, yaw(rng))
                          : cylinder({u(rng), u(rng), u(rng) / 5}, r(rng), s(rng)));
    const ObstacleWorld w(obs);
    for (int t = 0; t < 150; ++t, ++segments) {
      Vec3 a;
      do a = Vec3(u(rng), u(rng), u(rng) / 5);
      while (
          std::any_of(obs.begin(), obs.end(), [&](const Obstacle& o) { return contains(o, a); }));
      const Vec3 b(u(rng), u(rng), u(rng) / 5);
      // Brute force: the first of 4000 samples inside an obstacle (a is in none).
      constexpr int N = 4000;
      int first = -1;
      for (int i = 0; i <= N && first < 0; ++i) {
        const Vec3 p = a + (b - a) * (static_cast<double>(i) / N);
        for (const auto& o : obs)
          if (contains(o, p)) {
            first = i;
            break;
          }
      }
      const auto h = w.first_hit(a, b);
      if (first < 0) {
        // None sampled: at most a crossing thinner than one sample step.
        if (h) {
          const Vec3 in = h->point - h->normal * 1e-9;
          EXPECT_TRUE(contains(obs[static_cast<std::size_t>(h->obstacle)], in) ||
                      (b - a).norm() / N > 1e-3)
              << "world " << world << " segment " << t;
        }
        continue;
      }
      ++hits;
      ASSERT_TRUE(h) << "world " << world << " segment " << t << ": brute force hits at sample "
                     << first;
      EXPECT_LE(h->fraction, static_cast<double>(first) / N + 1e-12);
      EXPECT_GE(h->fraction, static_cast<double>(first - 1) / N - 1e-12);
      const Obstacle& o = obs[static_cast<std::size_t>(h->obstacle)];
      EXPECT_FALSE(contains(o, a));
      // On the surface: just inside along -normal, just outside along +normal.
      EXPECT_TRUE(contains(o, h->point - h->normal * kHitTolerance));
      EXPECT_FALSE(contains(o, h->point + h->normal * kHitTolerance));
      EXPECT_NEAR(h->normal.norm(), 1, 1e-12);
    }
    // inside(): the lowest-index obstacle holding the point, as brute force says.
    for (int t = 0; t < 2000; ++t) {
      const Vec3 p(u(rng), u(rng), u(rng) / 5);
      int want = -1;
      for (std::size_t k = 0; k < obs.size() && want < 0; ++k)
        if (contains(obs[k], p)) want = static_cast<int>(k);
      EXPECT_EQ(w.inside(p), want);
    }
  }
  EXPECT_GT(hits, segments / 4) << "the random worlds are cluttered enough to test anything";
}

TEST(Obstacles, FirstHitIsTheLeastOverEveryObstacleAlone) {
  // The tree walk skips boxes entered after the best hit so far: its answer must be exactly
  // (fraction, point, normal, index) the least over every obstacle asked alone, ties to the
  // lower index. A town grid with duplicated buildings (exact ties), random cylinders,
  // long segments, axis-aligned ones along the streets and faces, and 3D ones.
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-120, 120), z(-3, 3);
  std::vector<Obstacle> obs;
  for (int bx = -3; bx <= 3; ++bx)
    for (int by = -3; by <= 3; ++by) {
      obs.push_back(box({30.0 * bx, 30.0 * by, 0}, {15, 15, 8}, 0));
      if ((bx + by) % 3 == 0) obs.push_back(obs.back());  // the same building twice
    }
  for (int k = 0; k < 60; ++k) obs.push_back(cylinder({u(rng), u(rng), 0}, 1.5, 6));
  std::vector<std::unique_ptr<ObstacleWorld>> alone;
  for (const auto& o : obs) alone.push_back(std::make_unique<ObstacleWorld>(std::vector{o}));
  const ObstacleWorld w(obs);
  int hits = 0, ties = 0;
  for (int t = 0; t < 3000; ++t) {
    Vec3 a(u(rng), u(rng), t % 3 == 0 ? z(rng) : 0.0), b(u(rng), u(rng), t % 3 == 0 ? z(rng) : 0.0);
    if (t % 5 == 1) b.y() = a.y();              // along x
    if (t % 5 == 2) a.x() = b.x() = 7.5;        // along a face plane x = 7.5
    if (t % 7 == 3) a = Vec3(-7.5, u(rng), 0);  // starting on a face plane
    std::optional<ObstacleHit> want;
    int count = 0;
    for (std::size_t k = 0; k < obs.size(); ++k)
      if (const auto h = alone[k]->first_hit(a, b)) {
        if (want && h->fraction == want->fraction) ++count;
        if (!want || h->fraction < want->fraction) {
          want = h, want->obstacle = static_cast<int>(k), count = 1;
        }
      }
    const auto got = w.first_hit(a, b);
    ASSERT_EQ(got.has_value(), want.has_value()) << "segment " << t;
    if (!got) continue;
    ++hits;
    ties += count > 1;
    ASSERT_EQ(got->fraction, want->fraction) << "segment " << t;
    ASSERT_EQ(got->obstacle, want->obstacle) << "segment " << t;
    ASSERT_EQ(got->point, want->point) << "segment " << t;
    ASSERT_EQ(got->normal, want->normal) << "segment " << t;
  }
  EXPECT_GT(hits, 1500);
  EXPECT_GT(ties, 50) << "the duplicated buildings must test the tie rule";
}

// first_visible (core/obstacles.hpp) against sampling: along random flights, the first of
// 4000 samples from which the target is visible (visible() is itself checked above).
TEST(Obstacles, FirstVisibleAgreesWithSampling) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-40, 40), s(2, 12), yaw(-180, 180), r(0.5, 5);
  int hidden_at_start = 0, never = 0, cases = 0;
  for (int world = 0; world < 4; ++world) {
    std::vector<Obstacle> obs;
    for (int k = 0; k < 40; ++k)
      obs.push_back(k % 2 ? box({u(rng), u(rng), 0}, {s(rng), s(rng), 2}, yaw(rng))
                          : cylinder({u(rng), u(rng), 0}, r(rng), 2));
    const ObstacleWorld w(obs);
    auto free = [&](const Vec3& p) { return w.inside(p) < 0; };
    std::vector<int> scratch;
    for (int t = 0; t < 150; ++t) {
      Vec3 p0, target;
      do p0 = Vec3(u(rng), u(rng), 0);
      while (!free(p0));
      do target = Vec3(u(rng), u(rng), 0);
      while (!free(target));
      const double ang = yaw(rng) * std::numbers::pi / 180;
      const Vec3 d(std::cos(ang), std::sin(ang), 0);
      const double len = 30;
      const double tol = 1e-9;
      const double got = first_visible(w, p0, d, 0, len, target, tol, scratch);
      constexpr int N = 4000;
      int first = -1;
      for (int i = 0; i <= N && first < 0; ++i)
        if (w.visible(p0 + (len * i / N) * d, target)) first = i;
      ++cases;
      if (first < 0) {
        ++never;
        // None of the samples sees it: at most a window narrower than one sample step.
        if (std::isfinite(got)) {
          EXPECT_TRUE(w.visible(p0 + got * d, target));
        }
        continue;
      }
      if (first > 0) ++hidden_at_start;
      ASSERT_TRUE(std::isfinite(got)) << "world " << world << " case " << t;
      EXPECT_LE(got, len * first / N + tol);
      EXPECT_TRUE(w.visible(p0 + got * d, target)) << "the moment returned is visible";
      // Where it is not the flight's start, it begins a window of sight: hidden a hair
      // before it. (A window earlier than the first visible sample is narrower than a
      // sample step, and finding it is right.)
      if (got > 0) {
        EXPECT_FALSE(w.visible(p0 + std::max(0.0, got - 2 * tol) * d, target));
      }
    }
  }
  EXPECT_GT(hidden_at_start, cases / 10) << "enough targets start hidden to test the intervals";
  EXPECT_GT(cases - never, cases / 2);
}

}  // namespace
}  // namespace levysim

// The searcher among obstacles (docs/model.md, section 2a): analytic cases through the
// agent and the trial.
#include "levysim/core/agent_kinematic.hpp"
#include "levysim/core/trial.hpp"
#include "levysim/io/world_io.hpp"

namespace levysim {
namespace {

World world_of(const std::string& yaml) {
  return load_world_text(yaml, "test.yaml");
}

// A flight from `from` along `d` for `length` m in world w, as the kinematic agent flies it.
MoveResult fly(const World& w, Vec3 from, Vec3 d, double length, AgentState* out = nullptr) {
  const auto obs = make_obstacle_query(w);
  KinematicAgent agent(w);
  agent.set_obstacles(obs.get());
  RewardField field(w, {});
  Sensing sense;
  AgentState s;
  s.p = from;
  const MoveResult m =
      agent.move(s, d.normalized(), length, field, sense, 1e9, Mode::Forage, nullptr);
  if (out) *out = s;
  return m;
}

TEST(ObstacleSearch, FlightsStopAtOrReflectOffSurfaces) {
  const std::string wall = "obstacles:\n  - {box: {center: [6, 0], size: [2, 40]}}\n";
  AgentState s;
  // truncate: the flight ends on the face x = 5, `obstacle`.
  MoveResult m = fly(world_of(wall), {0, 0, 0}, {1, 0, 0}, 8, &s);
  EXPECT_EQ(m.end, LegEnd::Obstacle);
  EXPECT_NEAR(m.executed, 5, 1e-12);
  EXPECT_NEAR((s.p - Vec3(5, 0, 0)).norm(), 0, 1e-12);
  // reflect: straight back for the remaining 3 m; at 45 degrees, mirrored on the face.
  const World r = world_of(wall + "arena: {boundary: reflect}\n");
  m = fly(r, {0, 0, 0}, {1, 0, 0}, 8, &s);
  EXPECT_EQ(m.end, LegEnd::Completed);
  EXPECT_NEAR((s.p - Vec3(2, 0, 0)).norm(), 0, 1e-12);
  EXPECT_NEAR(s.distance, 8, 1e-12);
  m = fly(r, {0, 0, 0}, {1, 1, 0}, 10 * std::sqrt(2.0), &s);
  EXPECT_NEAR((s.p - Vec3(0, 10, 0)).norm(), 0, 1e-12);
  // A cylinder's side reflects about its radius: head-on, straight back.
  const World c = world_of(
      "arena: {boundary: reflect}\nobstacles:\n  - {cylinder: {center: [10, 0], radius: 2}}\n");
  m = fly(c, {0, 0, 0}, {1, 0, 0}, 12, &s);
  EXPECT_NEAR((s.p - Vec3(4, 0, 0)).norm(), 0, 1e-12);
  // Standing on the face after a truncated flight, a flight away from it is free.
  m = fly(world_of(wall), {5, 0, 0}, {-1, 0, 0}, 3, &s);
  EXPECT_EQ(m.end, LegEnd::Completed);
  EXPECT_NEAR(s.p.x(), 2, 1e-12);
}

TEST(ObstacleSearch, DetectionWaitsForTheLineOfSight) {
  // A wall x in [2, 4], y in [-5, 1] between the flight x = 0 (going +y from y = -20) and
  // the reward at (6, 0). The line from (0, y) to the reward crosses the wall's x range at
  // heights y (1 - x/6), x in [2, 4]: it is blocked for y in [-15, 3], and at y = 3 it
  // touches only the corner (4, 1). The flight enters r_d = 10 at y = -8, hidden; the
  // detection comes at y = 3 (kSightTolerance).
  const World w = world_of(R"(start: [0, -20]
rewards: {points: [[6, 0]]}
obstacles:
  - {box: {center: [3, -2], size: [2, 6]}}
search: {detection_radius: 10}
stop: {max_time: 30}
)");
  TrialOptions opt;
  opt.policy = [](const Vec3&, Rng&) { return FlightPlan{Vec3(0, 1, 0), 100.0}; };
  const TrialResult r = run_trial(w, 1, opt);
  ASSERT_FALSE(r.events.empty());
  const auto det = std::find_if(r.events.begin(), r.events.end(),
                                [](const Event& e) { return e.kind == EventKind::Detect; });
  ASSERT_NE(det, r.events.end());
  EXPECT_NEAR(det->p.x(), 0, 1e-12);
  EXPECT_NEAR(det->p.y(), 3, 2e-9);
  EXPECT_EQ(r.rewards_collected, 1);
  // Without the wall the same flight detects it where it enters r_d, at y = -8.
  const World open =
      world_of("start: [0, -20]\nrewards: {points: [[6, 0]]}\nstop: {max_time: 30}\n");
  const TrialResult o = run_trial(open, 1, opt);
  const auto det2 = std::find_if(o.events.begin(), o.events.end(),
                                 [](const Event& e) { return e.kind == EventKind::Detect; });
  ASSERT_NE(det2, o.events.end());
  EXPECT_NEAR(det2->p.y(), -8, 1e-12);
}

TEST(ObstacleSearch, WithoutLineOfSightABlockedRewardIsPassedBy) {
  // The wall and reward of the test above, seen through (line_of_sight: false). Flight 0
  // (+y from y = -20) detects the reward where it enters r_d, at y = -8, through the wall;
  // its approach is blocked, so it is passed by. Flight 1 (+y, 20 m) does not detect it
  // again, though it starts on its ball and runs inside it to y = 8: it leaves the ball
  // there and ends at y = 12. Flight 2 (-y) enters the ball again at y = 8, where the line is
  // free: detected and collected.
  const World w = world_of(R"(start: [0, -20]
rewards: {points: [[6, 0]]}
obstacles:
  - {box: {center: [3, -2], size: [2, 6]}}
search: {detection_radius: 10, line_of_sight: false}
stop: {max_time: 60}
)");
  auto n = std::make_shared<int>(0);
  TrialOptions opt;
  opt.policy = [n](const Vec3&, Rng&) {
    const int k = (*n)++;
    return k == 0   ? FlightPlan{Vec3(0, 1, 0), 100.0}
           : k == 1 ? FlightPlan{Vec3(0, 1, 0), 20.0}
                    : FlightPlan{Vec3(0, -1, 0), 100.0};
  };
  const TrialResult r = run_trial(w, 1, opt);
  std::vector<Event> det, appr;
  for (const auto& e : r.events) {
    if (e.kind == EventKind::Detect) det.push_back(e);
    if (e.kind == EventKind::Approach) appr.push_back(e);
  }
  ASSERT_EQ(det.size(), 2u);
  EXPECT_NEAR(det[0].p.y(), -8, 1e-12);
  EXPECT_NEAR(det[1].p.y(), 8, 1e-9);
  ASSERT_EQ(appr.size(), 1u);
  EXPECT_NEAR(appr[0].p.y(), 8, 1e-9);
  EXPECT_EQ(r.rewards_collected, 1);
  ASSERT_GE(r.flights_log.size(), 3u);
  EXPECT_EQ(r.flights_log[1].end, LegEnd::Completed);
  EXPECT_NEAR(r.flights_log[1].executed_length, 20, 1e-12);
  // The flight was stopped by the detection all the same, and Mode B found nothing free.
  EXPECT_EQ(r.flights_log[0].end, LegEnd::Detection);
}

TEST(ObstacleSearch, WithoutLineOfSightDetectionIsOnTheBallAndApproachesAreFree) {
  // Whole urban runs, both boundary rules: every detection lies on its reward's r_d ball
  // (seen through, as in open space: each reward in range was collected or passed by before
  // the flight), every approach's line is free, and a reward passed by (detected, not
  // approached from there) is not detected again before the searcher has left its ball.
  for (const char* boundary : {"truncate", "reflect"}) {
    const World w = load_world(std::string(LEVYSIM_SOURCE_DIR) + "/worlds/urban_blocks.yaml",
                               {std::string("arena.boundary=") + boundary, "stop.max_time=20000",
                                "search.line_of_sight=false"});
    const ObstacleWorld obs(obstacle_solids(w));
    const TrialResult r = run_trial(w, 7);
    const double rd = w.search.detection_radius;
    auto reward_at = [&](RewardId id) { return r.rewards[static_cast<std::size_t>(id)].position; };
    int blocked = 0, detections = 0;
    for (std::size_t i = 0; i < r.events.size(); ++i) {
      const Event& e = r.events[i];
      if (e.kind == EventKind::Approach) {
        ASSERT_TRUE(obs.visible(e.p, reward_at(e.reward))) << boundary << " t = " << e.t;
      }
      if (e.kind != EventKind::Detect) continue;
      ++detections;
      ASSERT_NEAR((e.p - reward_at(e.reward)).norm(), rd, 1e-9) << boundary << " t = " << e.t;
      if (obs.visible(e.p, reward_at(e.reward))) continue;
      ++blocked;
      // Passed by: the next detection of it comes only after the path left its ball.
      double far = 0;
      std::size_t j = 0;
      while (j < r.trajectory.size() && r.trajectory[j].t < e.t) ++j;
      // (The path's farthest point from the reward between two events is a vertex.)
      for (std::size_t k = i + 1; k < r.events.size(); ++k) {
        const Event& f = r.events[k];
        if (f.reward != e.reward || (f.kind != EventKind::Detect && f.kind != EventKind::Approach))
          continue;
        for (; j < r.trajectory.size() && r.trajectory[j].t <= f.t; ++j)
          far = std::max(far, (r.trajectory[j].p - reward_at(e.reward)).norm());
        ASSERT_GT(far, rd) << boundary << ": detected or approached again at t = " << f.t
                           << " without leaving its ball";
        break;
      }
    }
    EXPECT_GT(detections, 20) << boundary;
    EXPECT_GT(blocked, 3) << boundary << ": the run must test passing by";
  }
}

TEST(ObstacleSearch, PathPickUpsNeedAFreeLine) {
  // collect: path, c = 0.5, a flight along y = 0 from x = -10 to 10. A wall x in [-1, -0.1],
  // y in [0.175, 0.225]. Reward 0 at (0, 0.4): its chord is x in [-0.3, 0.3]; the line from
  // (x, 0) crosses the wall's band y in [0.175, 0.225] at x' = x (1 - y / 0.4), in
  // [0.5625 x, 0.4375 x] for x < 0, so it is blocked until 0.5625 x > -0.1: picked up at
  // x = -0.1 / 0.5625, not at -0.3. Reward 1
  // at (-0.6, 0.4) is hidden over its whole chord: never picked up. Reward 2 at (5, -0.3),
  // in the open, at its entry x = 5 - 0.4.
  const World w = world_of(R"(start: [-10, 0]
obstacles:
  - {box: {center: [-0.55, 0.2], size: [0.9, 0.05]}}
search: {collect: path, collect_radius: 0.5}
)");
  const std::vector<Reward> rewards = {{{0, 0.4, 0}, -1}, {{-0.6, 0.4, 0}, -1}, {{5, -0.3, 0}, -1}};
  for (const bool wall : {true, false}) {
    const auto obs = make_obstacle_query(w);
    KinematicAgent agent(w);
    if (wall) agent.set_obstacles(obs.get());
    std::vector<Pickup> got;
    agent.set_pickup(0.5, [&](const Pickup& k) { got.push_back(k); });
    RewardField field(w, rewards);
    Sensing sense;
    AgentState s;
    s.p = w.start;
    agent.move(s, Vec3(1, 0, 0), 20, field, sense, 1e9, Mode::Forage, nullptr);
    if (wall) {
      ASSERT_EQ(got.size(), 2u);
      EXPECT_EQ(got[0].id, 0);
      EXPECT_NEAR(got[0].p.x(), -0.1 / 0.5625, 2e-9);
      EXPECT_NEAR(got[0].t, (10 - 0.1 / 0.5625) / 2, 2e-9) << "at 2 m/s";
      EXPECT_EQ(got[1].id, 2);
      EXPECT_NEAR(got[1].p.x(), 4.6, 1e-12);
    } else {
      ASSERT_EQ(got.size(), 3u);
      EXPECT_EQ(got[0].id, 1);
      EXPECT_NEAR(got[0].p.x(), -0.9, 1e-12);
      EXPECT_NEAR(got[1].p.x(), -0.3, 1e-12);
    }
  }
  // Whole urban runs under `path`: every collection's line is free, and runs repeat.
  const World u =
      load_world(std::string(LEVYSIM_SOURCE_DIR) + "/worlds/urban_blocks.yaml",
                 {"search.collect=path", "search.collect_radius=3", "stop.max_time=20000"});
  const ObstacleWorld wo(obstacle_solids(u));
  const TrialResult r = run_trial(u, 4);
  int collected = 0;
  for (const auto& e : r.events)
    if (e.kind == EventKind::Collect) {
      ++collected;
      ASSERT_TRUE(wo.visible(e.p, r.rewards[static_cast<std::size_t>(e.reward)].position))
          << "t = " << e.t;
    }
  EXPECT_GT(collected, 50);
  EXPECT_EQ(run_trial(u, 4).events.size(), r.events.size());
}

TEST(ObstacleSearch, ACollectionUnseenFromEveryLookFindsItsCluster) {
  // From the start only cluster 0's reward (9, 0) is visible: a post at (3, 0.75) hides
  // cluster 1's (6, 1.5). On the way to (9, 0) that one comes into view within c = 2 and is
  // picked up (path) or collected on arrival (arrival) without any look having sighted it:
  // its cluster is found there, so all_clusters_found completes, in that order.
  for (const char* rule : {"path", "arrival"}) {
    const World w = world_of(std::string(R"(start: [0, 0]
rewards:
  clusters:
    - {center: [9, 0], radius: 0.01, count: 1}
    - {center: [6, 1.5], radius: 0.01, count: 1}
obstacles:
  - {box: {center: [3, 0.75], size: [0.2, 0.2]}}
search: {detection_radius: 10, collect_radius: 2, collect: )") +
                             rule + "}\nstop: {when: all_clusters_found, max_time: 200}\n");
    const TrialResult r = run_trial(w, 1);
    EXPECT_EQ(r.status, Status::Completed) << rule;
    ASSERT_EQ(r.arrival_order, (std::vector<int>{0, 1})) << rule;
    EXPECT_EQ(r.rewards_collected, 2) << rule;
    EXPECT_EQ(r.clusters[1].first_detection_time, r.clusters[1].first_collection_time) << rule;
    EXPECT_LT(r.clusters[0].first_detection_time, r.clusters[1].first_detection_time) << rule;
  }
}

TEST(ObstacleSearch, ModeBPicksOnlyVisibleRewards) {
  // From the start both rewards lie within r_d, but a wall hides (0, 5): Mode B goes for
  // (5, 0) only, and from there (0, 5) is still hidden (the line crosses the wall).
  const World w = world_of(R"(rewards: {points: [[5, 0], [0, 5]]}
obstacles:
  - {box: {center: [0, 3], size: [4, 1]}}
stop: {max_time: 4}
)");
  const TrialResult r = run_trial(w, 3);
  const ObstacleWorld obs(obstacle_solids(w));
  std::vector<RewardId> approached;
  for (const auto& e : r.events)
    if (e.kind == EventKind::Approach) {
      approached.push_back(e.reward);
      EXPECT_TRUE(obs.visible(e.p, r.rewards[static_cast<std::size_t>(e.reward)].position))
          << "approach at t = " << e.t;
    }
  ASSERT_FALSE(approached.empty());
  EXPECT_EQ(approached.front(), 0) << "the hidden reward is not picked at the start";
  EXPECT_EQ(r.events.front().kind, EventKind::ModeCollect);
}

TEST(ObstacleSearch, RewardsAreNeverPlacedInsideObstacles) {
  const World w = load_world(std::string(LEVYSIM_SOURCE_DIR) + "/worlds/urban_blocks.yaml");
  const auto solids = obstacle_solids(w);
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const auto rewards = place_rewards(w, seed);
    ASSERT_EQ(static_cast<std::int64_t>(rewards.size()), w.total_rewards());
    for (const auto& rw : rewards)
      for (const auto& o : solids) ASSERT_FALSE(contains(o, rw.position)) << o.name;
  }
}

TEST(ObstacleSearch, TrajectoriesStayOutOfObstaclesAndRunsRepeat) {
  // Whole runs in both boundary rules, checked with this file's own containment: every
  // trajectory segment sampled every 5 cm lies outside every obstacle (to 1e-7 m).
  for (const char* boundary : {"truncate", "reflect"}) {
    World w = load_world(std::string(LEVYSIM_SOURCE_DIR) + "/worlds/urban_blocks.yaml",
                         {std::string("arena.boundary=") + boundary, "stop.max_time=3000"});
    const auto solids = obstacle_solids(w);
    const TrialResult r = run_trial(w, 5);
    ASSERT_GT(r.trajectory.size(), 100u);
    long samples = 0;
    for (std::size_t i = 1; i < r.trajectory.size(); ++i) {
      const Vec3 a = r.trajectory[i - 1].p, b = r.trajectory[i].p;
      const int n = 1 + static_cast<int>((b - a).norm() / 0.05);
      for (int k = 0; k <= n; ++k, ++samples) {
        const Vec3 p = a + (b - a) * (static_cast<double>(k) / n);
        for (const auto& o : solids) {
          Obstacle shrunk = o;  // surfaces are where flights stop: test the interior
          shrunk.size -= Vec3::Constant(2e-7), shrunk.radius -= 1e-7;
          shrunk.base += 1e-7, shrunk.height -= 2e-7;
          ASSERT_FALSE(contains(shrunk, p)) << boundary << ": row " << i << " inside " << o.name;
        }
      }
    }
    EXPECT_GT(samples, 10000);
    const TrialResult again = run_trial(w, 5);
    ASSERT_EQ(again.trajectory.size(), r.trajectory.size());
    for (std::size_t i = 0; i < r.trajectory.size(); ++i)
      ASSERT_EQ(again.trajectory[i].p, r.trajectory[i].p);
    std::size_t at_obstacle = 0;
    for (const auto& f : r.flights_log) at_obstacle += f.end == LegEnd::Obstacle;
    if (std::string(boundary) == "truncate") {
      EXPECT_GT(at_obstacle, 10u);
    }
  }
}

}  // namespace
}  // namespace levysim

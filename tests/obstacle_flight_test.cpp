// The quadrotor among obstacles (docs/model.md, section 2a): the clearance a leg keeps
// (clearance_cut against analytic answers and against sampling with a distance written
// here), Bullet contacts with static obstacles, and whole flights: no contact, no crash,
// detection behind walls, crashes named.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "levysim/core/trial.hpp"
#include "levysim/io/world_io.hpp"
#include "levysim/physics/obstacles.hpp"
#include "levysim/physics/physics.hpp"
#include "levysim/physics/quadrotor.hpp"

namespace levysim {
namespace {

Obstacle box(Vec3 c, Vec3 s, double yaw_deg = 0) {
  Obstacle o;
  o.kind = Obstacle::Kind::Box, o.center = c, o.size = s, o.yaw = yaw_deg * std::numbers::pi / 180;
  o.name = "box";
  return o;
}
Obstacle cylinder(Vec3 c, double r, double base, double h) {
  Obstacle o;
  o.kind = Obstacle::Kind::Cylinder, o.center = c, o.radius = r, o.base = base, o.height = h;
  o.name = "cylinder";
  return o;
}

// Distance from p to an obstacle, written independently of the library: the minimum over
// a fine sampling of its surface (or 0 inside), refined by a local search.
double sampled_distance(const Obstacle& o, const Vec3& p) {
  const Vec3 ux(std::cos(o.yaw), std::sin(o.yaw), 0), uy(-std::sin(o.yaw), std::cos(o.yaw), 0);
  if (o.kind == Obstacle::Kind::Box) {
    const Vec3 d = p - o.center;
    const Vec3 l(d.dot(ux), d.dot(uy), d.z());
    // Per axis, the gap outside the slab: the Euclidean norm of the gaps is the distance
    // of a point to an axis-aligned box (in its own frame).
    Vec3 gap;
    for (int k = 0; k < 3; ++k) gap[k] = std::max(0.0, std::abs(l[k]) - o.size[k] / 2);
    return gap.norm();
  }
  const double rho = std::hypot(p.x() - o.center.x(), p.y() - o.center.y());
  const double dr = std::max(0.0, rho - o.radius);
  const double dz = std::max({0.0, o.base - p.z(), p.z() - (o.base + o.height)});
  return std::hypot(dr, dz);
}

TEST(Clearance, ClosestPointAgreesWithTheDistanceWrittenHere) {
  std::mt19937_64 g(7);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int i = 0; i < 2000; ++i) {
    const Obstacle o =
        i % 2 ? box({u(g), u(g), u(g)}, {1 + u(g) * 0.5, 2 + u(g), 1.5 + u(g)}, 180 * u(g))
              : cylinder({u(g), u(g), 0}, 1 + 0.5 * u(g), u(g), 2 + u(g));
    const Vec3 p(4 * u(g), 4 * u(g), 4 * u(g));
    EXPECT_NEAR((p - closest_point(o, p)).norm(), sampled_distance(o, p), 1e-12) << i;
  }
}

TEST(Clearance, LegsStopAtTheAnalyticPoint) {
  const ObstacleWorld obs({box({10, 0, 0}, {2, 2, 2}), cylinder({0, 10, 0}, 1, -1, 2)});
  std::vector<int> scratch;
  const double R = 1.0, tol = 1e-9;
  // Head-on at the face x = 9: stop at x = 8.
  auto c = clearance_cut(obs, {0, 0, 0}, {1, 0, 0}, 20, R, tol, scratch);
  ASSERT_TRUE(c);
  EXPECT_NEAR(c->t, 8, 2e-9);
  EXPECT_LE(c->t, 8);
  EXPECT_EQ(c->obstacle, 0);
  EXPECT_NEAR((c->normal - Vec3(-1, 0, 0)).norm(), 0, 1e-6);
  // Past the edge (9, 1) along y = 1.5: the distance to the edge is sqrt((x - 9)^2 + 0.25),
  // 1 at x = 9 - sqrt(0.75). (A box grown by R with square corners would stop at x = 8.)
  c = clearance_cut(obs, {0, 1.5, 0}, {1, 0, 0}, 20, R, tol, scratch);
  ASSERT_TRUE(c);
  EXPECT_NEAR(c->t, 9 - std::sqrt(0.75), 2e-9);
  // Along y = 2.5 the leg keeps 1.5 m from the box: free.
  EXPECT_FALSE(clearance_cut(obs, {0, 2.5, 0}, {1, 0, 0}, 20, R, tol, scratch));
  // Too short to get there: free.
  EXPECT_FALSE(clearance_cut(obs, {0, 0, 0}, {1, 0, 0}, 7.9, R, tol, scratch));
  // At the cylinder of radius 1 centred 10 m away: stop 2 m short of its axis.
  c = clearance_cut(obs, {0, 0, 0}, {0, 1, 0}, 20, R, tol, scratch);
  ASSERT_TRUE(c);
  EXPECT_NEAR(c->t, 8, 2e-9);
  EXPECT_EQ(c->obstacle, 1);
  // Standing at the clearance: heading closer stops at once; away or along, free.
  c = clearance_cut(obs, {8, 0, 0}, Vec3(1, 1, 0).normalized(), 20, R, tol, scratch);
  ASSERT_TRUE(c);
  EXPECT_EQ(c->t, 0);
  EXPECT_FALSE(clearance_cut(obs, {8, 0, 0}, {-1, 0, 0}, 20, R, tol, scratch));
  EXPECT_FALSE(clearance_cut(obs, {7.9, -5, 0}, {0, 1, 0}, 10, R, tol, scratch));
  // Within the slack of it (stopped a few centimetres short), the same.
  c = clearance_cut(obs, {7.95, 0, 0}, {1, 0, 0}, 20, R, tol, scratch);
  ASSERT_TRUE(c);
  EXPECT_EQ(c->t, 0);
}

TEST(Clearance, NoPointBeforeTheCutBreaksItAndTheCutIsTight) {
  // Random worlds and legs; along each leg, points every 1 cm and the points the cut
  // names are judged with sampled_distance: before the cut every point keeps R, and a
  // point 1e-6 m past it does not (when the cut is not at 0).
  std::mt19937_64 g(11);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<int> scratch;
  int cuts = 0;
  for (int world = 0; world < 20; ++world) {
    std::vector<Obstacle> solids;
    for (int i = 0; i < 30; ++i)
      solids.push_back(i % 2 ? box({30 * u(g), 30 * u(g), 5 * u(g)},
                                   {2 + u(g), 3 + 2 * u(g), 4 + 2 * u(g)}, 180 * u(g))
                             : cylinder({30 * u(g), 30 * u(g), 0}, 1 + 0.5 * u(g), -3, 6));
    const ObstacleWorld obs(solids);
    for (int leg = 0; leg < 50; ++leg) {
      const Vec3 p(35 * u(g), 35 * u(g), 6 * u(g));
      const Vec3 d = Vec3(u(g), u(g), 0.2 * u(g)).normalized();
      const double R = 0.5 + 0.5 * (u(g) + 1), L = 60;
      double start = kInf;
      for (const auto& o : solids) start = std::min(start, sampled_distance(o, p));
      if (start < R + kClearanceSlack) continue;  // judged by the start rule, tested above
      const auto c = clearance_cut(obs, p, d, L, R, 1e-9, scratch);
      const double end = c ? c->t : L;
      for (double t = 0; t <= end; t += 0.01) {
        double dmin = kInf;
        for (const auto& o : solids) dmin = std::min(dmin, sampled_distance(o, p + t * d));
        ASSERT_GE(dmin, R - 1e-9) << "world " << world << " leg " << leg << " t " << t;
      }
      if (c) {
        ++cuts;
        EXPECT_LT(
            sampled_distance(solids[static_cast<std::size_t>(c->obstacle)], p + (c->t + 1e-6) * d),
            R);
      }
    }
  }
  EXPECT_GT(cuts, 100);
}

TEST(ObstacleContacts, ABodyIsStoppedByABoxAndTheContactIsReported) {
  // No gravity: a sphere of 0.1 m at 3 m/s along +x hits the face x = 1 of a box.
  PhysicsWorld world(0.0);
  world.add_obstacles({box({2, 0, 0}, {2, 2, 2}), cylinder({0, 5, 0}, 0.5, -1, 2)});
  BodyState s;
  s.p_W = Vec3(0, 0, 0);
  s.v_W = Vec3(3, 0, 0);
  const int b = world.add_body(1.0, Vec3::Constant(0.01), 0.1, s);
  std::optional<PhysicsWorld::Contact> first;
  int step = 0;
  for (; step < 1000 && !first; ++step) {
    world.step(1e-3);
    first = world.contact(b);
  }
  ASSERT_TRUE(first);
  EXPECT_EQ(first->obstacle, 0);
  EXPECT_NEAR((first->normal - Vec3(-1, 0, 0)).norm(), 0, 1e-6);
  // The body reaches the face (x = 1 - 0.1) about 0.9 / 3 s after the start.
  EXPECT_NEAR(step * 1e-3, 0.9 / 3, 2e-3);
  EXPECT_LT(world.state(b).v_W.x(), 1.0) << "the contact removed the speed into the face";
  EXPECT_LE(world.state(b).p_W.x(), 0.9 + 0.01);
  // A second body sent at the cylinder (obstacle 1, its side at y = 4.5) is reported with
  // that index and the side's normal.
  s.p_W = Vec3(0, 3, 0), s.v_W = Vec3(0, 2, 0);
  PhysicsWorld w2(0.0);
  w2.add_obstacles({box({2, 0, 0}, {2, 2, 2}), cylinder({0, 5, 0}, 0.5, -1, 2)});
  const int b2 = w2.add_body(1.0, Vec3::Constant(0.01), 0.1, s);
  std::optional<PhysicsWorld::Contact> c2;
  for (int k = 0; k < 2000 && !c2; ++k) {
    w2.step(1e-3);
    c2 = w2.contact(b2);
  }
  ASSERT_TRUE(c2);
  EXPECT_EQ(c2->obstacle, 1);
  EXPECT_NEAR((c2->normal - Vec3(0, -1, 0)).norm(), 0, 1e-3);
}

TEST(ObstacleContacts, TheSimJudgesTheImpactSpeedBeforeTheContact) {
  QuadrotorConfig c;
  c.obstacles = {box({1, 0, 0}, {1, 4, 4})};
  QuadrotorSim sim(c, Vec3::Zero());
  // Hovering, no ground: driven into the face x = 0.5 by a reference moving at 1.5 m/s.
  std::optional<QuadrotorSim::ObstacleImpact> hit;
  for (int i = 0; i < 5000 && !hit; ++i) {
    Reference ref;
    const double t = sim.time();
    ref.p = Vec3(std::min(1.5 * t, 3.0), 0, 0);
    ref.v = Vec3(t < 2 ? 1.5 : 0, 0, 0);
    sim.step(ref);
    hit = sim.obstacle_impact();
  }
  ASSERT_TRUE(hit);
  EXPECT_EQ(hit->obstacle, 0);
  EXPECT_GT(hit->speed, 0.5);
  EXPECT_LT(hit->speed, 3.0);
}

World world_of(const std::string& yaml, std::vector<std::string> sets = {}) {
  return load_world_text(yaml, "test.yaml", sets);
}

// The least clearance of the trajectory rows flown in `mode` to any obstacle.
double min_clearance(const World& w, const TrialResult& r, Mode mode) {
  const auto solids = obstacle_solids(w);
  double dmin = kInf;
  for (const auto& row : r.trajectory) {
    if (row.mode != mode) continue;
    Vec3 p = row.p;
    if (w.dimensions == 2) p.z() = 0;
    for (const auto& o : solids) dmin = std::min(dmin, sampled_distance(o, p));
  }
  return dmin;
}

TEST(QuadrotorAmongObstacles, UrbanFlightsKeepTheirMarginInBothBoundaryRules) {
  for (const char* boundary : {"truncate", "reflect"}) {
    const World w = load_world(
        std::string(LEVYSIM_SOURCE_DIR) + "/worlds/urban_blocks.yaml",
        {"agent.type=quadrotor", std::string("arena.boundary=") + boundary, "stop.max_time=400"});
    const TrialResult r = run_trial(w, 3);
    EXPECT_NE(r.status, Status::Crashed) << boundary << ": " << r.failure;
    EXPECT_NE(r.status, Status::LostControl) << boundary << ": " << r.failure;
    std::size_t at_obstacle = 0;
    for (const auto& f : r.flights_log) at_obstacle += f.end == LegEnd::Obstacle;
    if (std::string(boundary) == "truncate") {
      EXPECT_GT(at_obstacle, 3u);
    }
    // Every direction is checked against the obstacles the vehicle stands near (after an
    // approach too): no flight of length zero.
    for (const auto& f : r.flights_log)
      EXPECT_FALSE(f.end == LegEnd::Obstacle && f.executed_length == 0)
          << boundary << ": flight " << f.index << " at t = " << f.t_start;
    // The body never touched a building: Mode A's rows keep about obstacle_margin (0.5 m)
    // less the tracking error; approaches (no margin) keep more than the body's radius.
    const double r_b = w.agent.vehicle.collision_radius;
    EXPECT_GT(min_clearance(w, r, Mode::Forage), r_b + 0.25) << boundary;
    EXPECT_GT(min_clearance(w, r, Mode::Collect), r_b) << boundary;
    ASSERT_GT(r.trajectory.size(), 1000u);
  }
}

TEST(QuadrotorAmongObstacles, DetectionWaitsForTheLineOfSight) {
  // The kinematic test's wall (obstacles_test.cpp): the line from (0, y) to the reward at
  // (6, 0) is blocked for y in [-15, 3]. The vehicle, flying +y along x = 0 from y = -20,
  // enters r_d = 10 at y = -8 and must detect the reward at y = 3, within a physics step's
  // path (2 mm at 2 m/s) and its cross-track error.
  const World w = world_of(R"(start: [0, -20]
rewards: {points: [[6, 0]]}
obstacles:
  - {box: {center: [3, -2], size: [2, 6]}}
search: {detection_radius: 10}
agent: {type: quadrotor}
stop: {max_time: 30}
)");
  TrialOptions opt;
  opt.policy = [](const Vec3&, Rng&) { return FlightPlan{Vec3(0, 1, 0), 100.0}; };
  const TrialResult r = run_trial(w, 1, opt);
  const auto det = std::find_if(r.events.begin(), r.events.end(),
                                [](const Event& e) { return e.kind == EventKind::Detect; });
  ASSERT_NE(det, r.events.end());
  const ObstacleWorld obs(obstacle_solids(w));
  EXPECT_TRUE(obs.visible(det->p, r.rewards[0].position));
  EXPECT_NEAR(det->p.y(), 3, 0.02);
  EXPECT_EQ(r.rewards_collected, 1);
}

TEST(QuadrotorAmongObstacles, AnApproachGrazingATrunkIsFlownSlowly) {
  // The line from the start to the reward at (10, 0) passes 3 cm from a trunk (its side at
  // y = 0.03), nearer than the body's radius (6 cm): the approach is flown at half
  // crash_speed (0.5 m/s), so touching the trunk on the way is no crash.
  const World w = world_of(R"(rewards: {points: [[10, 0]]}
obstacles:
  - {cylinder: {center: [5, 0.5], radius: 0.47}}
search: {detection_radius: 12}
agent: {type: quadrotor}
stop: {max_time: 60}
)");
  const TrialResult r = run_trial(w, 1);
  EXPECT_EQ(r.rewards_collected, 1) << to_string(r.status) << " " << r.failure;
  ASSERT_EQ(r.vehicle_log.size(), r.trajectory.size());
  double v_max = 0;
  std::size_t collect_rows = 0;
  for (std::size_t i = 0; i < r.trajectory.size(); ++i)
    if (r.trajectory[i].mode == Mode::Collect) {
      ++collect_rows;
      v_max = std::max(v_max, r.vehicle_log[i].v_W.norm());
    }
  EXPECT_GT(collect_rows, 500u);  // 9.5 m at 0.5 m/s, 50 rows a second
  EXPECT_LT(v_max, 0.8);          // the start from hover overshoots 0.5 a little
  EXPECT_GT(v_max, 0.45);
}

TEST(QuadrotorAmongObstacles, TouchingAnObstacleTooFastIsACrashThatNamesIt) {
  // No margin and a touchy crash speed: the first leg that stops at a building stops with
  // the body at its surface, and the tracking overshoot touches it.
  const World w = load_world(std::string(LEVYSIM_SOURCE_DIR) + "/worlds/urban_blocks.yaml",
                             {"agent.type=quadrotor", "agent.obstacle_margin=0",
                              "agent.crash_speed=0.0001", "stop.max_time=2000"});
  const TrialResult r = run_trial(w, 3);
  ASSERT_EQ(r.status, Status::Crashed) << r.failure;
  EXPECT_NE(r.failure.find("crashed: hit obstacles["), std::string::npos) << r.failure;
}

TEST(QuadrotorAmongObstacles, StartsTooCloseAndBadMarginsAreRefused) {
  const std::string wall = "obstacles:\n  - {box: {center: [1, 0], size: [1.9, 4]}}\n";
  try {
    world_of(wall, {"agent.type=quadrotor"});
    FAIL() << "a start 0.05 m from a wall was accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("start: is within the vehicle's collision_radius"),
              std::string::npos)
        << e.what();
  }
  try {
    world_of("obstacles:\n  - {box: {center: [9, 0], size: [2, 4]}}\n",
             {"agent.type=quadrotor", "agent.obstacle_margin=-1"});
    FAIL() << "a negative margin was accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("agent.obstacle_margin"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace levysim

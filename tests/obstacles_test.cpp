// ObstacleWorld (physics/obstacles.hpp): analytic cases, and brute force over random
// worlds: segments sampled finely and points tested against every obstacle with a
// containment test written here, not the library's.
#include "levysim/physics/obstacles.hpp"

#include <gtest/gtest.h>

#include <cmath>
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
  o.kind = Obstacle::Kind::Cylinder, o.center = c, o.radius = r, o.height = h;
  o.name = "cylinder";
  return o;
}

// Containment, written independently of the library: a box through its axes' unit
// vectors, a cylinder through its axis distance.
bool contains(const Obstacle& o, const Vec3& p) {
  const Vec3 d = p - o.center;
  if (o.kind == Obstacle::Kind::Cylinder)
    return std::hypot(d.x(), d.y()) <= o.radius && std::abs(d.z()) <= o.height / 2;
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
  // From inside the first box: it is left, and the next one (x = 19) counts.
  h = w.first_hit({10, 0, 0}, {30, 0, 0});
  ASSERT_TRUE(h);
  EXPECT_EQ(h->obstacle, 3);
  EXPECT_NEAR(h->point.x(), 19, 1e-12);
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
      const Vec3 a(u(rng), u(rng), u(rng) / 5), b(u(rng), u(rng), u(rng) / 5);
      // Brute force: the first of 4000 samples inside an obstacle that a is not in.
      constexpr int N = 4000;
      int first = -1;
      for (int i = 0; i <= N && first < 0; ++i) {
        const Vec3 p = a + (b - a) * (static_cast<double>(i) / N);
        for (const auto& o : obs)
          if (!contains(o, a) && contains(o, p)) {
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

}  // namespace
}  // namespace levysim

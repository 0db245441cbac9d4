#include "levysim/core/search.hpp"

#include <gtest/gtest.h>

#include "levysim/core/agent_kinematic.hpp"
#include "levysim/io/world_io.hpp"

namespace levysim {
namespace {

double distance_to_polyline(const Vec3& q, const std::vector<Vec3>& pts) {
  double best = kInf;
  for (std::size_t i = 1; i < pts.size(); ++i) {
    const Vec3 ab = pts[i] - pts[i - 1];
    const double t = std::clamp((q - pts[i - 1]).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    best = std::min(best, (pts[i - 1] + t * ab - q).norm());
  }
  return best;
}

TEST(Lawnmower, CoversEveryPointWithinDetectionRadius) {
  for (int dims : {2, 3}) {
    const World w = load_world_text(
        dims == 2 ? "dimensions: 2\nstart: [-100, 100]\nsearch: {policy: lawnmower, "
                    "detection_radius: 7}\n"
                  : "dimensions: 3\nstart: [0, 0, 0]\narena: {min: [-30, -30, -30], max: [30, 30, "
                    "30]}\nsearch: {policy: lawnmower, detection_radius: 7}\n",
        "test");
    const auto wp = lawnmower_waypoints(w, w.start);
    ASSERT_GE(wp.size(), 4u);
    Rng rng(3);
    for (int i = 0; i < 5000; ++i) {
      Vec3 q = Vec3::Zero();
      for (int j = 0; j < dims; ++j) q[j] = rng.uniform(w.arena.min[j], w.arena.max[j]);
      ASSERT_LE(distance_to_polyline(q, wp), 7.0 + 1e-9) << dims << "D point " << q.transpose();
    }
  }
}

TEST(SearchPolicy, TruncateNeverDrawsADirectionOutOfTheArena) {
  const World w = load_world_text("dimensions: 2\nstart: [-100, 100]\n", "test");
  SearchPolicy policy(w);
  Rng rng(5);
  for (int i = 0; i < 1000; ++i) {
    const auto plan = policy.next_flight(w.start, rng);  // from the corner
    EXPECT_GT(distance_to_boundary(w, w.start, plan.direction), 1e-9);
    EXPECT_GE(plan.length, w.search.min_flight);
  }
}

TEST(SearchPolicy, BrownianStepsHaveTheStatedScale) {
  const World w = load_world_text(
      "dimensions: 2\narena: {boundary: periodic}\nsearch: {policy: brownian, step_length: 3}\n",
      "test");
  SearchPolicy policy(w);
  Rng rng(6);
  double sum = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) sum += policy.next_flight(Vec3::Zero(), rng).length;
  EXPECT_NEAR(sum / n, 3.0, 4 * 3.0 / std::sqrt(n));  // exponential: sd = mean
}

}  // namespace
}  // namespace levysim

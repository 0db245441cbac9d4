#include "levysim/core/rewards.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <gtest/gtest.h>

#include "levysim/io/world_io.hpp"

namespace levysim {
namespace {

World world_2d(const std::string& boundary = "truncate", double r_d = 1) {
  return load_world_text(fmt::format(R"(
dimensions: 2
arena: {{min: [-10, -10], max: [10, 10], boundary: {}}}
start: [0, 0]
search: {{detection_radius: {}, collect_radius: 0.1}}
)",
                                     boundary, r_d),
                         "test");
}

RewardField field_with(const World& w, std::vector<Vec3> pts, double cell = 0) {
  std::vector<Reward> r;
  for (const auto& p : pts) r.push_back({p, -1});
  return RewardField(w, std::move(r), cell);
}

TEST(FirstEntry, TangentEndpointsAndOrder) {
  const World w = world_2d();
  const Vec3 x = Vec3::UnitX();
  // A reward at perpendicular distance exactly r_d is touched at its foot point.
  {
    auto f = field_with(w, {{5, 1, 0}});
    const Hit h = f.first_entry({0, 0, 0}, x, 10, 1.0);
    ASSERT_TRUE(h);
    EXPECT_NEAR(h.t, 5.0, 1e-12);
  }
  // Entry where the segment crosses the detection circle: t = along - sqrt(r^2 - perp^2).
  {
    auto f = field_with(w, {{5, 0.5, 0}});
    EXPECT_NEAR(f.first_entry({0, 0, 0}, x, 10, 1.0).t, 5.0 - std::sqrt(0.75), 1e-12);
  }
  // Beyond the end: found while its circle reaches the end point, not after.
  {
    auto f = field_with(w, {{9.5, 0, 0}});
    EXPECT_NEAR(f.first_entry({0, 0, 0}, x, 9, 1.0).t, 8.5, 1e-12);
    auto g = field_with(w, {{9.5, 0, 0}});
    EXPECT_FALSE(g.first_entry({0, 0, 0}, x, 8.4, 1.0));
  }
  // The nearer entry wins, whatever the order of ids.
  {
    auto f = field_with(w, {{7, 0, 0}, {4, 0.9, 0}, {4, -0.2, 0}});
    const Hit h = f.first_entry({0, 0, 0}, x, 10, 1.0);
    EXPECT_EQ(h.id, 2);
    EXPECT_NEAR(h.t, 4.0 - std::sqrt(1 - 0.04), 1e-12);
  }
}

TEST(FirstEntry, BehindTheStartIsNotADetection) {
  // docs/model.md section 13: in the line's detection band but behind the searcher.
  const World w = world_2d();
  auto f = field_with(w, {{-3, 0.5, 0}, {-1.5, 0, 0}});
  EXPECT_FALSE(f.first_entry({0, 0, 0}, Vec3::UnitX(), 10, 1.0));
  // A reward whose circle the start is inside of is ahead enough: detected at t = 0.
  auto g = field_with(w, {{-0.5, 0, 0}});
  const Hit h = g.first_entry({0, 0, 0}, Vec3::UnitX(), 10, 1.0);
  ASSERT_TRUE(h);
  EXPECT_EQ(h.t, 0.0);
}

TEST(FirstEntry, RemovedAndHiddenRewardsAreSkipped) {
  const World w = world_2d();
  auto f = field_with(w, {{3, 0, 0}, {6, 0, 0}});
  f.remove(0);
  EXPECT_EQ(f.first_entry({0, 0, 0}, Vec3::UnitX(), 10, 1.0).id, 1);
  const Hidden h[] = {{1, 5.5}};
  EXPECT_FALSE(f.first_entry({0, 0, 0}, Vec3::UnitX(), 10, 1.0, h));
}

TEST(FirstEntry, AcrossThePeriodicEdge) {
  // docs/model.md section 13: a reward near one edge is within r_d of a searcher near the
  // opposite edge.
  const World w = world_2d("periodic");
  auto f = field_with(w, {{-9.5, 0.2, 0}});
  const Hit h = f.first_entry({8, 0, 0}, Vec3::UnitX(), 2, 1.0);
  ASSERT_TRUE(h);
  EXPECT_NEAR(h.t, (10.5 - 8) - std::sqrt(1 - 0.04), 1e-12);
  EXPECT_DOUBLE_EQ(h.image_shift.x(), 20.0);
  // And the corner: an image shifted on both axes.
  auto g = field_with(w, {{-9.8, -9.8, 0}});
  std::vector<Sighting> seen;
  g.within({9.8, 9.8, 0}, 1.0, seen);
  ASSERT_EQ(seen.size(), 1u);
  EXPECT_NEAR(seen[0].offset.x(), 0.4, 1e-12);
  EXPECT_NEAR(seen[0].offset.y(), 0.4, 1e-12);
  EXPECT_NEAR(g.offset_to({9.8, 9.8, 0}, 0).norm(), std::sqrt(0.32), 1e-12);
  // Without periodic images nothing is there.
  auto t = field_with(world_2d("truncate"), {{-9.8, -9.8, 0}});
  t.within({9.8, 9.8, 0}, 1.0, seen);
  EXPECT_TRUE(seen.empty());
}

TEST(FirstEntry, AgreesWithBruteForceOnRandomSegments) {
  // Every grid layout (tiny cells to one cell) must give the exact brute-force answer.
  for (const char* boundary : {"truncate", "periodic"}) {
    const World w = world_2d(boundary, 0.7);
    Rng rng(17);
    std::vector<Vec3> pts;
    for (int i = 0; i < 300; ++i) pts.emplace_back(rng.uniform(-10, 10), rng.uniform(-10, 10), 0);
    for (double cell : {0.7, 2.0, 20.0}) {
      auto f = field_with(w, pts, cell);
      for (int trial = 0; trial < 2000; ++trial) {
        const Vec3 a(rng.uniform(-10, 10), rng.uniform(-10, 10), 0);
        const double th = rng.uniform(0, 2 * M_PI);
        const Vec3 d(std::cos(th), std::sin(th), 0);
        const double len = rng.uniform(0, 6);
        const Hit h = f.first_entry(a, d, len, 0.7);
        // Brute force over the 9 images.
        double best = kInf;
        const int span = std::string(boundary) == "periodic" ? 1 : 0;
        for (std::size_t i = 0; i < pts.size(); ++i)
          for (int sx = -span; sx <= span; ++sx)
            for (int sy = -span; sy <= span; ++sy) {
              const Vec3 q = pts[i] + Vec3(20.0 * sx, 20.0 * sy, 0);
              const Vec3 wv = q - a;
              const double along = wv.dot(d), perp2 = wv.squaredNorm() - along * along;
              if (perp2 > 0.49) continue;
              const double hc = std::sqrt(0.49 - perp2);
              if (along + hc < 0 || along - hc > len) continue;
              best = std::min(best, std::max(0.0, along - hc));
            }
        if (std::isinf(best)) {
          ASSERT_FALSE(h) << boundary << " cell " << cell << " trial " << trial;
        } else {
          ASSERT_TRUE(h) << boundary << " cell " << cell << " trial " << trial;
          ASSERT_NEAR(h.t, best, 1e-9);
        }
      }
    }
  }
}

TEST(PlaceRewards, CountsShapesAndSeeds) {
  World w = load_world_text(R"(
dimensions: 2
rewards:
  clusters:
    - {center: [0, 0], radius: 10, count: 20000}
    - {center: [95, 95], radius: 10, count: 500}
    - {center: [-50, 0], radius: 5, count: 3000, distribution: gaussian}
  poisson: {density: 0.001}
  points: [[1, 2]]
search: {detection_radius: 1}
)",
                            "test");
  const auto r = place_rewards(w, 3);
  ASSERT_EQ(r.size(), 20000u + 500 + 3000 + 40 + 1);
  int inner = 0, c1 = 0;
  double sx2 = 0;
  for (const auto& x : r) {
    ASSERT_TRUE(x.position.x() >= -100 && x.position.x() <= 100 && x.position.y() >= -100 &&
                x.position.y() <= 100);
    if (x.cluster == 0) {
      ASSERT_LE(x.position.norm(), 10.0);
      inner += x.position.norm() < 5.0;
    }
    if (x.cluster == 1) {
      ++c1;
      ASSERT_LE((x.position - Vec3(95, 95, 0)).norm(), 10.0);
    }
    if (x.cluster == 2) sx2 += (x.position.x() + 50) * (x.position.x() + 50);
  }
  // Uniform in the disc: a quarter of the points lie within half the radius (binomial SE).
  EXPECT_NEAR(inner / 20000.0, 0.25, 4 * std::sqrt(0.25 * 0.75 / 20000));
  // A cluster cut by the arena keeps its count.
  EXPECT_EQ(c1, 500);
  // Gaussian: variance sigma^2 per axis (SE sigma^2 sqrt(2/n)).
  EXPECT_NEAR(sx2 / 3000, 25.0, 4 * 25.0 * std::sqrt(2.0 / 3000));
  EXPECT_EQ(r.back().position, Vec3(1, 2, 0));
  // The layout depends on the seed only.
  const auto again = place_rewards(w, 3);
  EXPECT_EQ(again[123].position, r[123].position);
  w.search.mu = 1.5;
  EXPECT_EQ(place_rewards(w, 3)[77].position, r[77].position);
  EXPECT_NE(place_rewards(w, 4)[77].position, r[77].position);
}

TEST(PlaceRewards, ClustersFarLargerThanTheArenaOrCutByAStripStillPlaceQuickly) {
  // A disc of radius 1e9 on a 200 m arena used to loop for ever (rejection from the
  // disc). Now it is drawn within the overlap: uniform over the arena, the count held.
  const World huge = load_world_text(R"(
dimensions: 2
rewards: {clusters: [{center: [0, 0], radius: 1.0e9, count: 20000}]}
search: {detection_radius: 1}
)",
                                     "test");
  const auto r = place_rewards(huge, 1);
  ASSERT_EQ(r.size(), 20000u);
  double sx = 0;
  int left = 0;
  for (const auto& x : r) {
    ASSERT_TRUE(std::abs(x.position.x()) <= 100 && std::abs(x.position.y()) <= 100);
    sx += x.position.x();
    left += x.position.x() < 0;
  }
  // Uniform on [-100, 100]: mean 0 with SE 100 / sqrt(3 n); half on each side.
  EXPECT_NEAR(sx / 20000, 0.0, 4 * 100 / std::sqrt(3.0 * 20000));
  EXPECT_NEAR(left / 20000.0, 0.5, 4 * std::sqrt(0.25 / 20000));
  // A uniform disc across a 2 mm strip: drawn in the overlap, all inside both.
  const World strip = load_world_text(R"(
dimensions: 2
arena: {min: [-100, -0.001], max: [100, 0.001]}
rewards: {clusters: [{center: [0, 0], radius: 10, count: 1000}]}
search: {detection_radius: 0.0005, collect_radius: 0.0001}
)",
                                      "test");
  for (const auto& x : place_rewards(strip, 2)) {
    ASSERT_LE(x.position.norm(), 10.0);
    ASSERT_LE(std::abs(x.position.y()), 0.001);
  }
  // A Gaussian across the same strip keeps 8e-5 of its draws on that axis: refused at
  // validation with the reason, instead of a near-endless loop.
  try {
    load_world_text(R"(
dimensions: 2
arena: {min: [-100, -0.001], max: [100, 0.001]}
rewards: {clusters: [{center: [0, 0], radius: 10, count: 1000, distribution: gaussian}]}
search: {detection_radius: 0.0005, collect_radius: 0.0001}
)",
                    "strip.yaml");
    FAIL() << "accepted";
  } catch (const WorldError& e) {
    EXPECT_NE(std::string(e.what()).find("rewards.clusters[0].radius: only about 8e-05 of its "
                                         "draws would fall inside the arena"),
              std::string::npos)
        << e.what();
  }
}

TEST(PlaceRewards, PeriodicClustersWrapAcrossTheEdge) {
  // A uniform disc of radius 10 centred on the periodic edge x = 100: on a torus it
  // continues across, so half its points lie near x = -100 (binomial SE), and every point
  // is within 10 m of the centre in the periodic metric. Behind a wall they are redrawn.
  const std::string text = R"(
dimensions: 2
arena: {min: [-100, -100], max: [100, 100], boundary: BOUNDARY}
rewards: {clusters: [{center: [100, 0], radius: 10, count: 4000}]}
search: {detection_radius: 1}
)";
  auto load = [&](const std::string& b) {
    std::string t = text;
    t.replace(t.find("BOUNDARY"), 8, b);
    return load_world_text(t, "test");
  };
  const World w = load("periodic");
  const RewardField field(w, place_rewards(w, 5));
  int across = 0;
  for (std::size_t i = 0; i < field.size(); ++i) {
    const Vec3 p = field.reward(static_cast<RewardId>(i)).position;
    ASSERT_TRUE(p.x() >= -100 && p.x() < 100) << p.x();
    ASSERT_LE(field.offset_to(Vec3(100, 0, 0), static_cast<RewardId>(i)).norm(), 10 + 1e-9);
    across += p.x() < 0;
  }
  EXPECT_NEAR(across / 4000.0, 0.5, 4 * std::sqrt(0.25 / 4000));
  for (const auto& r : place_rewards(load("truncate"), 5)) ASSERT_GE(r.position.x(), 90.0);
}

}  // namespace
}  // namespace levysim

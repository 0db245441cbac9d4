// Terrain (docs/model.md, section 2a): the prisms against a ground height written here
// (the two triangles of each cell, interpolated independently), segment hits against
// sampling, the nearest point of a prism against a sampled surface, world files, and whole
// runs over the hills for the idealized searcher and the quadrotor.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "levysim/core/trial.hpp"
#include "levysim/io/world_io.hpp"
#include "levysim/physics/obstacles.hpp"

namespace levysim {
namespace {

Terrain random_terrain(std::mt19937_64& g, int nx, int ny, double cell) {
  std::uniform_real_distribution<double> u(0, 8);
  Terrain t;
  t.origin = Vec3(-10, -5, 0);
  t.cell = cell, t.nx = nx, t.ny = ny;
  for (int k = 0; k < nx * ny; ++k) t.heights.push_back(u(g));
  return t;
}

// The ground's height at (x, y), or NaN outside the footprint: the cell, then the triangle
// by which side of the diagonal y - y_j = x - x_i (in cell units) the point lies, then
// linear interpolation on that triangle's corners.
double ground(const Terrain& t, double x, double y) {
  const double fx = (x - t.origin.x()) / t.cell, fy = (y - t.origin.y()) / t.cell;
  if (fx < 0 || fy < 0 || fx > t.nx - 1 || fy > t.ny - 1) return std::nan("");
  const int i = std::min(static_cast<int>(fx), t.nx - 2),
            j = std::min(static_cast<int>(fy), t.ny - 2);
  const double a = fx - i, b = fy - j;
  const double h00 = t.height(i, j), h10 = t.height(i + 1, j), h01 = t.height(i, j + 1),
               h11 = t.height(i + 1, j + 1);
  if (a >= b) return h00 + a * (h10 - h00) + b * (h11 - h10);  // below the diagonal
  return h00 + b * (h01 - h00) + a * (h11 - h01);
}

TEST(Terrain, PrismsAreTheSolidUnderTheGround) {
  std::mt19937_64 g(3);
  const Terrain t = random_terrain(g, 9, 7, 2.5);
  const double base = -2;
  const auto prisms = terrain_prisms(t, base);
  ASSERT_EQ(prisms.size(), 2u * 8 * 6);
  const ObstacleWorld obs(prisms);
  std::uniform_real_distribution<double> ux(-12, 12), uy(-7, 12), uz(-3, 10);
  int inside = 0;
  for (int k = 0; k < 20000; ++k) {
    const Vec3 p(ux(g), uy(g), uz(g));
    const double h = ground(t, p.x(), p.y());
    // Away from the surface by a hair (the closed sets agree on it to rounding).
    if (std::isfinite(h) && (std::abs(p.z() - h) < 1e-9 || std::abs(p.z() - base) < 1e-9)) continue;
    const bool expect = std::isfinite(h) && p.z() <= h && p.z() >= base;
    ASSERT_EQ(obs.inside(p) >= 0, expect) << p.transpose() << " ground " << h;
    inside += expect;
  }
  EXPECT_GT(inside, 3000);
}

TEST(Terrain, SegmentsHitTheGroundWhereSamplingFindsIt) {
  std::mt19937_64 g(5);
  const Terrain t = random_terrain(g, 12, 10, 3);
  const ObstacleWorld obs(terrain_prisms(t, -2));
  std::uniform_real_distribution<double> ux(-12, 25), uy(-7, 25), uz(0, 14);
  int hits = 0;
  for (int k = 0; k < 400; ++k) {
    const Vec3 a(ux(g), uy(g), uz(g)), b(ux(g), uy(g), uz(g));
    const double ha = ground(t, a.x(), a.y());
    if (std::isfinite(ha) && a.z() <= ha + 1e-6) continue;  // starts in the ground
    // The first of 20000 samples at or below the ground.
    double first = kInf;
    for (int s = 0; s <= 20000; ++s) {
      const double f = s / 20000.0;
      const Vec3 p = a + f * (b - a);
      const double h = ground(t, p.x(), p.y());
      if (std::isfinite(h) && p.z() <= h && p.z() >= -2) {
        first = f;
        break;
      }
    }
    const auto hit = obs.first_hit(a, b);
    if (!std::isfinite(first)) continue;  // no sample in the ground: at most a graze
    ++hits;
    ASSERT_TRUE(hit) << "segment " << k << " sampled into the ground at " << first;
    EXPECT_NEAR(hit->fraction, first, 1.0 / 20000 + 1e-9) << k;
    // The hit lies on the ground, and its normal is the face's (up-facing through a top).
    const double h = ground(t, hit->point.x(), hit->point.y());
    if (hit->normal.z() > 0.01) {
      EXPECT_NEAR(hit->point.z(), h, 1e-6) << k;
    }
  }
  EXPECT_GT(hits, 100);
}

// Distance to a prism by sampling its surface on a fine grid (written here).
double sampled_prism_distance(const Obstacle& o, const Vec3& p) {
  const auto& c = o.corners;
  double best = kInf;
  constexpr int n = 300;
  auto see = [&](const Vec3& x) { best = std::min(best, (x - p).norm()); };
  for (int i = 0; i <= n; ++i)
    for (int j = 0; i + j <= n; ++j) {
      const double a = static_cast<double>(i) / n, b = static_cast<double>(j) / n;
      const Vec3 top = c[0] + a * (c[1] - c[0]) + b * (c[2] - c[0]);
      see(top);
      see(Vec3(top.x(), top.y(), o.base));
    }
  for (int k = 0; k < 3; ++k) {
    const Vec3 a = c[static_cast<std::size_t>(k)], b = c[static_cast<std::size_t>((k + 1) % 3)];
    for (int i = 0; i <= n; ++i)
      for (int j = 0; j <= n; ++j) {
        const Vec3 e = a + (b - a) * (static_cast<double>(i) / n);
        see(Vec3(e.x(), e.y(), o.base + (e.z() - o.base) * static_cast<double>(j) / n));
      }
  }
  return best;
}

TEST(Terrain, ClosestPointOfAPrismAgreesWithASampledSurface) {
  std::mt19937_64 g(9);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int k = 0; k < 60; ++k) {
    Obstacle o;
    o.kind = Obstacle::Kind::Prism;
    o.base = -1;
    o.corners = {Vec3(0, 0, 2 + u(g)), Vec3(2, 0, 2 + u(g)), Vec3(1 + 0.5 * u(g), 2, 2 + u(g))};
    const Vec3 p(1 + 3 * u(g), 1 + 3 * u(g), 1 + 4 * u(g));
    const double d = (p - closest_point(o, p)).norm();
    bool inside = true;
    for (const auto& pl : prism_planes(o)) inside = inside && pl.n.dot(p) <= pl.c;
    if (inside) {
      EXPECT_EQ(d, 0);
      continue;
    }
    // The sampled surface is within half a grid diagonal (about 0.01 m) of the true one.
    EXPECT_NEAR(d, sampled_prism_distance(o, p), 0.012) << k;
    EXPECT_LE(d, sampled_prism_distance(o, p) + 1e-12) << k;
  }
}

TEST(Terrain, ALegLevelWithFlatGroundIsNotCutAtTheSeams) {
  // Flat ground (all heights 0), cells of 5 m: a vehicle 0.6 m up (clearance R = 0.56) next
  // to a cell's diagonal, or 0.54 m up (within R), flies level across the seams: the
  // distance to the ground never falls, so nothing cuts the leg (judged per prism, the
  // neighbouring prism's distance falls at the start).
  Terrain t;
  t.origin = Vec3(0, 0, 0), t.cell = 5, t.nx = 9, t.ny = 9;
  t.heights.assign(81, 0.0);
  const ObstacleWorld obs(terrain_prisms(t, -1));
  std::vector<int> scratch;
  for (double z : {0.6, 0.54, 0.3})
    for (const Vec3& d : {Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(-1, 1, 0).normalized()}) {
      const Vec3 p(12.5 + 0.03, 12.5, z);  // 3 cm from a diagonal
      EXPECT_FALSE(clearance_cut(obs, p, d, 10, 0.56, 1e-9, scratch))
          << "z " << z << " d " << d.transpose();
    }
  // Heading down is cut at once within the slack; from 2 m up, at 2 - 0.56 m of descent.
  auto c = clearance_cut(obs, {12.53, 12.5, 0.6}, {0, 0, -1}, 10, 0.56, 1e-9, scratch);
  ASSERT_TRUE(c);
  EXPECT_EQ(c->t, 0);
  c = clearance_cut(obs, {12.53, 12.5, 2}, {0, 0, -1}, 10, 0.56, 1e-9, scratch);
  ASSERT_TRUE(c);
  EXPECT_NEAR(c->t, 2 - 0.56, 2e-9);
}

std::string write_heights(const std::string& name, const std::string& text) {
  const auto dir = std::filesystem::temp_directory_path() / "levysim_terrain_test";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / name) << text;
  return dir.string();
}

const char* kTerrainWorld = R"(dimensions: 3
arena: {min: [-10, -10, 0], max: [10, 10, 20]}
start: [0, 0, 15]
obstacles:
  - {box: {center: [5, 5, 10], size: [1, 1, 1]}}
  - {terrain: {file: h.csv, cell: 10, origin: [-10, -10]}}
)";

TEST(Terrain, WorldFilesReadItAndSummariesLoadItBack) {
  const std::string dir = write_heights("h.csv", "# a ramp\n0, 1, 2\n\n1,2,3\n2,3,4\n");
  const World w = load_world_text(kTerrainWorld, dir + "/w.yaml");
  ASSERT_TRUE(w.terrain);
  EXPECT_EQ(w.terrain->nx, 3);
  EXPECT_EQ(w.terrain->ny, 3);
  EXPECT_EQ(w.terrain->height(2, 1), 3);
  const auto solids = obstacle_solids(w);
  ASSERT_EQ(solids.size(), 1u + 8u);
  EXPECT_EQ(solids[1].name, "terrain cell (0, 0) a");
  EXPECT_EQ(solids[1].base, -1);  // 1 m below the arena's floor (the lowest height is 0)
  // summary.json carries the heights inline and loads back to the same world.
  const std::string json = world_to_json(w).dump();
  const World back = load_world_text(json, "summary.json");
  ASSERT_TRUE(back.terrain);
  EXPECT_EQ(back.terrain->heights, w.terrain->heights);
  EXPECT_EQ(world_to_json(back).dump(), json);
  // A prism handed over as an obstacle in code is refused, not checked as a cylinder.
  World code = w;
  code.obstacles.push_back(solids[1]);
  const auto problems = validate(code);
  ASSERT_FALSE(problems.empty());
  EXPECT_EQ(problems[0].key, "obstacles[1]");
  EXPECT_NE(problems[0].message.find("write the ground as a terrain"), std::string::npos);
}

TEST(Terrain, BadTerrainIsRefusedWithTheFileLineAndKey) {
  const std::string dir = write_heights("h.csv", "0,1,2\n1,2,3\n");
  write_heights("bad.csv", "0,1,2\n1,x,3\n");
  write_heights("ragged.csv", "0,1,2\n1,2\n");
  auto refused = [&](const std::string& yaml, const std::string& what) {
    try {
      load_world_text(yaml, dir + "/w.yaml");
      ADD_FAILURE() << "accepted: " << yaml;
    } catch (const std::exception& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  const std::string head =
      "dimensions: 3\narena: {min: [-10, -10, 0], max: [10, 10, 20]}\n"
      "start: [0, 0, 15]\n";
  auto with = [&](const std::string& terrain) {
    return head + "obstacles:\n  - " + terrain + "\n";
  };
  refused(with("{terrain: {file: nope.csv, cell: 10, origin: [-10, -10]}}"),
          "obstacles[0].terrain.file: cannot open the heights file");
  refused(with("{terrain: {file: bad.csv, cell: 10, origin: [-10, -10]}}"),
          "bad.csv:2: obstacles[0].terrain.file: column 2: 'x' is not a finite number");
  refused(with("{terrain: {file: ragged.csv, cell: 10, origin: [-10, -10]}}"),
          "ragged.csv:2: obstacles[0].terrain.file: 2 heights, the first row has 3");
  refused(with("{terrain: {file: h.csv, cell: 0, origin: [-10, -10]}}"),
          "obstacles[0].terrain.cell: must be a finite number of metres > 0");
  refused(with("{terrain: {heights: [[1, 2]], cell: 1, origin: [0, 0]}}"),
          "needs at least 2 rows of at least 2 heights");
  refused(with("{terrain: {file: h.csv, heights: [[1, 2], [1, 2]], cell: 1, origin: [0, 0]}}"),
          "needs exactly one of file");
  refused(with("{terrain: {file: h.csv, cell: 10, origin: [.nan, 0]}}"),
          "obstacles[0].terrain.origin: must be finite");
  refused(with("{terrain: {heights: [[1, 2], [1, 1e9]], cell: 10, origin: [-10, -10]}}"),
          "heights must be finite numbers of at most 1e6 m");
  refused(with("{terrain: {file: h.csv, cell: 1, origin: [50, 50]}}"),
          "lies wholly outside the arena");
  refused(head +
              "obstacles:\n  - {terrain: {file: h.csv, cell: 10, origin: [-10, -10]}}\n"
              "  - {box: {center: [5, 5, 10], size: [1, 1, 1]}}\n",
          "obstacles[0].terrain: must be the last item of obstacles");
  refused("obstacles:\n  - {terrain: {file: h.csv, cell: 10, origin: [-10, -10]}}\n",
          "terrain needs a 3D world");
  refused(
      "dimensions: 3\narena: {min: [-10, -10, 0], max: [10, 10, 20]}\nstart: [0, 0, 1]\n"
      "obstacles:\n  - {terrain: {file: h.csv, cell: 10, origin: [-10, -10]}}\n",
      "start: lies inside terrain cell");
}

World hills(std::vector<std::string> sets = {}) {
  return load_world(std::string(LEVYSIM_SOURCE_DIR) + "/worlds/hills.yaml", sets);
}

TEST(Terrain, HillRunsStayAboveTheGroundAndRepeat) {
  for (const char* boundary : {"truncate", "reflect"}) {
    const World w = hills({std::string("arena.boundary=") + boundary, "stop.max_time=2000"});
    const Terrain& t = *w.terrain;
    const TrialResult r = run_trial(w, 2);
    ASSERT_GT(r.trajectory.size(), 50u);
    long samples = 0;
    for (std::size_t i = 1; i < r.trajectory.size(); ++i) {
      const Vec3 a = r.trajectory[i - 1].p, b = r.trajectory[i].p;
      const int n = 1 + static_cast<int>((b - a).norm() / 0.05);
      for (int k = 0; k <= n; ++k, ++samples) {
        const Vec3 p = a + (b - a) * (static_cast<double>(k) / n);
        const double h = ground(t, p.x(), p.y());
        ASSERT_TRUE(!std::isfinite(h) || p.z() >= h - 1e-7)
            << boundary << ": row " << i << " at " << p.transpose() << " is under the ground " << h;
      }
    }
    EXPECT_GT(samples, 10000);
    for (const auto& rw : r.rewards) {
      const double h = ground(t, rw.position.x(), rw.position.y());
      ASSERT_TRUE(!std::isfinite(h) || rw.position.z() > h) << rw.position.transpose();
    }
    std::size_t at_ground = 0;
    for (const auto& f : r.flights_log) at_ground += f.end == LegEnd::Obstacle;
    if (std::string(boundary) == "truncate") {
      EXPECT_GT(at_ground, 5u);
    }
    const TrialResult again = run_trial(w, 2);
    ASSERT_EQ(again.trajectory.size(), r.trajectory.size());
    for (std::size_t i = 0; i < r.trajectory.size(); ++i)
      ASSERT_EQ(again.trajectory[i].p, r.trajectory[i].p);
  }
}

TEST(Terrain, TheQuadrotorFliesOverTheHillsKeepingItsMargin) {
  const World w = hills({"agent.type=quadrotor", "stop.max_time=150"});
  const Terrain& t = *w.terrain;
  const TrialResult r = run_trial(w, 4);
  EXPECT_NE(r.status, Status::Crashed) << r.failure;
  EXPECT_NE(r.status, Status::LostControl) << r.failure;
  double gap = kInf;
  for (const auto& row : r.trajectory)
    if (const double h = ground(t, row.p.x(), row.p.y()); std::isfinite(h))
      gap = std::min(gap, row.p.z() - h);
  // Above the ground by more than the body's radius plus most of the margin (0.5 m).
  EXPECT_GT(gap, w.agent.vehicle.collision_radius + 0.25);
  ASSERT_GT(r.trajectory.size(), 1000u);
}

}  // namespace
}  // namespace levysim

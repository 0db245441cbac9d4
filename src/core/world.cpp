#include "levysim/core/world.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <tuple>

#include "levysim/core/agent.hpp"
#include "levysim/core/rewards.hpp"
#include "levysim/core/rng.hpp"
#include "levysim/core/search.hpp"

namespace levysim {

double World::arena_measure() const {
  double m = 1.0;
  for (int i = 0; i < dimensions; ++i) m *= arena.max[i] - arena.min[i];
  return m;
}

std::int64_t World::poisson_count() const {
  if (rewards.poisson_density == 0) return 0;  // even in an arena whose area overflows
  const double n = std::round(rewards.poisson_density * arena_measure());
  return std::isfinite(n) && n < 9e18 ? static_cast<std::int64_t>(n) : INT64_MAX;
}

std::int64_t World::total_rewards() const {
  // Summed in double and saturated, so absurd counts (two clusters of 5e18) cannot
  // overflow.
  double n = static_cast<double>(rewards.points.size()) + static_cast<double>(poisson_count());
  for (const auto& c : rewards.clusters)
    n += static_cast<double>(std::max<std::int64_t>(0, c.count));
  return n < 9e18 ? static_cast<std::int64_t>(n) : INT64_MAX;
}

double mean_free_path(double density, double r, int dimensions) {
  if (!(density > 0)) return kInf;
  return dimensions == 2 ? 1.0 / (2.0 * density * r) : 1.0 / (std::numbers::pi * density * r * r);
}

namespace {

class Checker {
 public:
  explicit Checker(std::vector<Problem>& out) : out_(out) {}
  void fail(std::string key, std::string message) {
    out_.push_back({std::move(key), std::move(message)});
  }
  std::size_t count() const { return out_.size(); }
  bool finite(const std::string& key, double v) {
    if (std::isfinite(v)) return true;
    fail(key, fmt::format("must be a finite number, got {}", v));
    return false;
  }
  void positive(const std::string& key, double v) {
    if (finite(key, v) && !(v > 0)) fail(key, fmt::format("must be > 0, got {}", v));
  }
  void nonnegative(const std::string& key, double v) {
    if (finite(key, v) && !(v >= 0)) fail(key, fmt::format("must be >= 0, got {}", v));
  }
  void inside(const std::string& key, const Vec3& p, const World& w) {
    for (int i = 0; i < w.dimensions; ++i) {
      if (!finite(key, p[i])) return;
      if (p[i] < w.arena.min[i] || p[i] > w.arena.max[i]) {
        fail(key, fmt::format("lies outside the arena (axis {}: {} not in [{}, {}])", "xyz"[i],
                              p[i], w.arena.min[i], w.arena.max[i]));
        return;
      }
    }
  }

 private:
  std::vector<Problem>& out_;
};

}  // namespace

bool inside_arena(const World& w, const Vec3& p);

// Half extents of an obstacle's bounding box about its centre (x, y; z from its solid).
static Vec3 half_extent(const Obstacle& o) {
  if (o.kind == Obstacle::Kind::Cylinder) return Vec3(o.radius, o.radius, o.height / 2);
  const double c = std::abs(std::cos(o.yaw)), s = std::abs(std::sin(o.yaw));
  return Vec3(c * o.size.x() / 2 + s * o.size.y() / 2, s * o.size.x() / 2 + c * o.size.y() / 2,
              o.size.z() / 2);
}

// Obstacles (core/obstacles.hpp): their shapes, that they meet the arena, and what they
// do to the start and the rewards; and the settings not yet supported with them.
static void check_obstacles(const World& w, Checker& c, bool arena_ok) {
  bool shapes_ok = true;
  for (std::size_t k = 0; k < w.obstacles.size(); ++k) {
    const Obstacle& o = w.obstacles[k];
    if (o.kind == Obstacle::Kind::Prism) {
      // Built in code: a prism is the terrain's own piece (World::terrain makes them).
      c.fail(fmt::format("obstacles[{}]", k),
             "a prism cannot be given as an obstacle: write the ground as a terrain");
      shapes_ok = false;
      continue;
    }
    const bool box = o.kind == Obstacle::Kind::Box;
    const std::string key = fmt::format("obstacles[{}].{}", k, box ? "box" : "cylinder");
    const std::size_t before = c.count();
    for (int i = 0; i < (box ? w.dimensions : 2); ++i) c.finite(key + ".center", o.center[i]);
    if (box) {
      for (int i = 0; i < w.dimensions; ++i) c.positive(key + ".size", o.size[i]);
      c.finite(key + ".yaw_deg", o.yaw);
    } else {
      c.positive(key + ".radius", o.radius);
      // Ignored in 2D, but written back to summary.json: a number there too.
      c.positive(key + ".height", o.height);
      if (w.dimensions == 3) c.finite(key + ".base", o.base);
    }
    if (c.count() != before) {
      shapes_ok = false;
      continue;
    }
    if (!arena_ok) continue;
    // Partly outside is fine (the walls cut it); wholly outside is a mistake.
    const Vec3 h = half_extent(o);
    const Vec3 mid = box ? o.center : Vec3(o.center.x(), o.center.y(), o.base + o.height / 2);
    bool out = false;
    for (int i = 0; i < w.dimensions && !out; ++i)
      if (mid[i] + h[i] < w.arena.min[i] || mid[i] - h[i] > w.arena.max[i]) {
        c.fail(key + ".center",
               fmt::format("lies wholly outside the arena (axis {}: it spans [{}, {}], the arena "
                           "[{}, {}])",
                           "xyz"[i], mid[i] - h[i], mid[i] + h[i], w.arena.min[i], w.arena.max[i]));
        out = true;
      }
    if (out) continue;
    // Its bounding box meets the arena; the shape itself may still miss it beyond a
    // corner: a disc farther from the arena's rectangle than its radius, a turned box
    // separated from it along one of its own axes.
    const double ax0 = w.arena.min.x(), ax1 = w.arena.max.x(), ay0 = w.arena.min.y(),
                 ay1 = w.arena.max.y();
    bool misses = false;
    if (!box) {
      const double dx = std::max({ax0 - o.center.x(), 0.0, o.center.x() - ax1}),
                   dy = std::max({ay0 - o.center.y(), 0.0, o.center.y() - ay1});
      misses = std::hypot(dx, dy) > o.radius;
    } else {
      const double cs = std::cos(o.yaw), sn = std::sin(o.yaw);
      for (const auto& [ux, uy, half] :
           {std::tuple{cs, sn, o.size.x() / 2}, std::tuple{-sn, cs, o.size.y() / 2}}) {
        const double mine = o.center.x() * ux + o.center.y() * uy;
        double lo = kInf, hi = -kInf;
        for (double x : {ax0, ax1})
          for (double y : {ay0, ay1}) {
            lo = std::min(lo, x * ux + y * uy);
            hi = std::max(hi, x * ux + y * uy);
          }
        misses = misses || mine + half < lo || mine - half > hi;
      }
    }
    if (misses) c.fail(key + ".center", "lies wholly outside the arena (beyond a corner)");
  }
  if (const auto& t = w.terrain) {
    // A terrain built in code gets the reader's checks too.
    const std::string key = fmt::format("obstacles[{}].terrain", w.obstacles.size());
    const std::size_t before = c.count();
    if (w.dimensions != 3) c.fail(key, "terrain needs a 3D world (dimensions: 3)");
    if (t->nx < 2 || t->ny < 2 ||
        t->heights.size() != static_cast<std::size_t>(t->nx) * static_cast<std::size_t>(t->ny))
      c.fail(key,
             fmt::format("needs at least 2 x 2 heights and nx x ny of them ({} x {}, {} given)",
                         t->nx, t->ny, t->heights.size()));
    if (!(t->cell >= 1e-3 && t->cell <= 1e6))
      c.fail(key + ".cell", "must be a number of metres in [0.001, 1e6]");
    if (!(std::abs(t->origin.x()) <= 1e9 && std::abs(t->origin.y()) <= 1e9))
      c.fail(key + ".origin", "must be finite (at most 1e9 m)");
    for (double h : t->heights)
      if (!(std::abs(h) <= 1e6)) {
        c.fail(key, "heights must be finite numbers of at most 1e6 m");
        break;
      }
    if (c.count() != before) shapes_ok = false;
  }
  if (const auto& t = w.terrain; t && arena_ok && shapes_ok) {
    // Its footprint must meet the arena, and it must not fill it to the ceiling.
    const std::string key = fmt::format("obstacles[{}].terrain", w.obstacles.size());
    const double x1 = t->origin.x() + (t->nx - 1) * t->cell,
                 y1 = t->origin.y() + (t->ny - 1) * t->cell;
    if (x1 < w.arena.min.x() || t->origin.x() > w.arena.max.x() || y1 < w.arena.min.y() ||
        t->origin.y() > w.arena.max.y())
      c.fail(key + ".origin",
             fmt::format("the terrain's footprint [{}, {}] x [{}, {}] lies wholly outside the "
                         "arena",
                         t->origin.x(), x1, t->origin.y(), y1));
    const double low = *std::min_element(t->heights.begin(), t->heights.end());
    if (low >= w.arena.max.z())
      c.fail(key, fmt::format("lies wholly above the arena's ceiling (z = {}): its lowest point "
                              "is {} m",
                              w.arena.max.z(), low));
  }
  if (w.arena.boundary == Boundary::Periodic)
    c.fail("arena.boundary",
           "periodic is not supported with obstacles (they would need images across the "
           "wrap): use truncate or reflect");
  if (w.search.policy == Policy::Lawnmower)
    c.fail("search.policy",
           "lawnmower is not supported with obstacles (its lanes would run into them)");
  if (!obstacles_available()) {
    c.fail("obstacles",
           "need the physics layer (Bullet): this levysim was built without it "
           "(LEVYSIM_PHYSICS=OFF)");
    return;
  }
  if (!shapes_ok || !arena_ok) return;
  const auto q = make_obstacle_query(w);
  if (const int k = q->inside(w.start); k >= 0) {
    c.fail("start", fmt::format("lies inside {}", (*q)[static_cast<std::size_t>(k)].name));
  } else if (w.agent.type == AgentType::Quadrotor) {
    // The vehicle's body must not start in contact (a start "inside" for it).
    const double r = w.agent.vehicle.collision_radius;
    std::vector<int> near;
    q->overlapping(w.start - Vec3::Constant(r), w.start + Vec3::Constant(r), near);
    for (int k : near)
      if ((w.start - closest_point((*q)[static_cast<std::size_t>(k)], w.start)).norm() < r) {
        c.fail("start", fmt::format("is within the vehicle's collision_radius ({} m) of "
                                    "{}: its body would start inside it",
                                    r, (*q)[static_cast<std::size_t>(k)].name));
        break;
      }
  }
  for (std::size_t i = 0; i < w.team.starts.size(); ++i)
    if (const int k = q->inside(w.team.starts[i]); k >= 0)
      c.fail(fmt::format("team.starts[{}]", i),
             fmt::format("lies inside {}", (*q)[static_cast<std::size_t>(k)].name));
  for (std::size_t i = 0; i < w.rewards.points.size(); ++i)
    if (const int k = q->inside(w.rewards.points[i]); k >= 0)
      c.fail(fmt::format("rewards.points[{}]", i),
             fmt::format("lies inside {}", (*q)[static_cast<std::size_t>(k)].name));
  for (std::size_t i = 0; i < w.rewards.clusters.size(); ++i) {
    const auto& cl = w.rewards.clusters[i];
    if (cl.count <= 0 || !(cl.radius > 0) || !std::isfinite(cl.radius) ||
        !inside_arena(w, cl.center) || cluster_acceptance(w, cl) < 1e-4)
      continue;  // reported above
    // Bounded effort: fewer than about 0.1% of the draws kept (inside the arena, then
    // outside obstacles: 8 of 8192) is refused, so placing never runs out of budget.
    const double f = cluster_free_fraction(w, cl, *q), keep = f * cluster_acceptance(w, cl);
    if (f < 8.0 / 8192 || keep < 1e-3)
      c.fail(fmt::format("rewards.clusters[{}]", i),
             fmt::format("lies almost wholly inside obstacles ({:.2g}% of its draws in the arena "
                         "are free, {:.2g}% of all its draws kept): its {} rewards cannot be "
                         "placed outside them",
                         100 * f, 100 * keep, cl.count));
  }
  if (w.poisson_count() > 0) {
    // The same bound for the Poisson field, over the arena.
    if (arena_free_fraction(w, *q) < 8.0 / 8192)
      c.fail(
          "rewards.poisson.density",
          "the obstacles fill almost the whole arena: its rewards cannot be placed outside them");
  }
}

std::optional<Vec3> draw_spread_start(const World& w, const ObstacleQuery* obstacles, Rng& rng) {
  const double r = w.team.spread;
  Vec3 u = Vec3::Zero();
  do {  // uniform in the unit disc or ball, by rejection from its square or cube
    for (int i = 0; i < w.dimensions; ++i) u[i] = rng.uniform(-1.0, 1.0);
  } while (u.squaredNorm() > 1.0);
  const Vec3 p = w.start + r * u;
  if (!inside_arena(w, p) || (obstacles && obstacles->inside(p) >= 0)) return std::nullopt;
  return p;
}

// team: its size and starts, each member's own search keys (checked as the world's are,
// and reported under team.members[k].search), and that a team's lawnmowers have a lane each.
static void check_team(World& w, Checker& c, bool arena_ok) {
  auto& t = w.team;
  if (t.size < 1 || t.size > kMaxTeam) {
    c.fail("team.size", fmt::format("must be from 1 to {}, got {}", kMaxTeam, t.size));
    return;
  }
  if (!t.starts.empty() && static_cast<int>(t.starts.size()) != t.size)
    c.fail("team.starts", fmt::format("has {} positions but team.size is {}: give one per member",
                                      t.starts.size(), t.size));
  if (!(std::isfinite(t.spread) && t.spread >= 0))
    c.fail("team.spread", fmt::format("must be a finite number >= 0, got {}", t.spread));
  else if (t.spread > 0 && !t.starts.empty())
    c.fail("team.spread", "cannot go with team.starts: give one or the other");
  if (static_cast<int>(t.members.size()) > t.size)
    c.fail("team.members",
           fmt::format("has {} entries but team.size is {}", t.members.size(), t.size));
  for (std::size_t i = 0; i < t.starts.size(); ++i) {
    for (int a = w.dimensions; a < 3; ++a) t.starts[i][a] = 0.0;
    if (arena_ok) c.inside(fmt::format("team.starts[{}]", i), t.starts[i], w);
  }
  for (std::size_t k = 0; k < t.members.size(); ++k) {
    auto& m = t.members[k];
    if (!m.own_search) continue;
    // The member's keys are checked as the world's own: a copy of the world with them.
    World one = w;
    one.search = m.search;
    one.team = TeamDef{};
    const std::string key = fmt::format("team.members[{}].", k);
    for (auto& pr : validate(one))
      if (pr.key.rfind("search", 0) == 0) c.fail(key + pr.key, pr.message);
    m.search = one.search;  // min_flight, restart_distance, step_length resolved
    if (m.search.foraging != w.search.foraging)
      c.fail(key + "search.foraging",
             fmt::format("must be the world's ({}): the members share one reward field",
                         to_string(w.search.foraging)));
  }
  if (t.spread > 0 && arena_ok && std::isfinite(t.spread)) {
    // Bounded effort, as for clusters: fewer than 8 of 8192 draws kept is refused (for any
    // size: a team of one is drawn too).
    const auto q = w.has_obstacles() && obstacles_available() ? make_obstacle_query(w) : nullptr;
    Rng rng(0x5eed5b4ead, Stream::Team);
    int kept = 0;
    for (int i = 0; i < 8192; ++i) kept += draw_spread_start(w, q.get(), rng).has_value();
    if (kept < 8)
      c.fail("team.spread",
             "almost all of its disc lies outside the arena or inside obstacles: members "
             "cannot be placed there");
  }
  if (t.size == 1) return;
  const bool flown = w.agent.type != AgentType::Kinematic;
  // A vehicle cannot be flown again from a saved state: its team must fly in lockstep, as
  // a fleet (one physics world), never through the idealized searcher's event queue.
  if (flown && agent_available(w.agent.type) && !fleet_available(w.agent.type))
    c.fail("team.size", fmt::format("agent.type {} has no fleet in this build: its teams cannot "
                                    "be flown",
                                    to_string(w.agent.type)));
  if (flown) {
    // The vehicles share one physical world: they must not start touching (two vehicle
    // diameters apart, centre to centre; a 2D world flies them all at arena.altitude).
    const double min = 4 * w.agent.vehicle.collision_radius;
    if (t.starts.empty() && !(t.spread > 0))
      c.fail("team.starts",
             "a team of quadrotors needs team.starts or team.spread: every vehicle at `start` "
             "would start inside the others");
    for (std::size_t i = 0; i < t.starts.size(); ++i)
      for (std::size_t j = 0; j < i; ++j)
        if ((t.starts[i] - t.starts[j]).norm() < min) {
          c.fail(fmt::format("team.starts[{}]", i),
                 fmt::format("is {:.6g} m from team.starts[{}]: quadrotors must start at least "
                             "{:.6g} m apart (4 agent.vehicle.collision_radius)",
                             (t.starts[i] - t.starts[j]).norm(), j, min));
          break;
        }
    if (t.spread > 0 && arena_ok && std::isfinite(t.spread)) {
      // Trial placements of the whole team, bounded, from four seeds: the disc must hold
      // them apart easily, or a trial's own draws could take very long.
      const auto q = w.has_obstacles() && obstacles_available() ? make_obstacle_query(w) : nullptr;
      bool fits = true;
      for (std::uint64_t seed = 1; seed <= 4 && fits; ++seed) {
        Rng rng(seed, Stream::Team);
        std::vector<Vec3> placed;
        for (int draws = 0; static_cast<int>(placed.size()) < t.size && draws < 100 * t.size;
             ++draws) {
          const auto p = draw_spread_start(w, q.get(), rng);
          if (p && std::none_of(placed.begin(), placed.end(),
                                [&](const Vec3& o) { return (o - *p).norm() < min; }))
            placed.push_back(*p);
        }
        fits = static_cast<int>(placed.size()) == t.size;
      }
      if (!fits)
        c.fail("team.spread",
               fmt::format(
                   "{} quadrotors do not fit {:.6g} m apart (4 agent.vehicle.collision_radius) "
                   "within {} m of start: make it larger",
                   t.size, min, t.spread));
    }
  }
  // A team's lawnmowers share the lanes (search.hpp, lawnmower_part): each needs one.
  int mowers = 0;
  for (int k = 0; k < t.size; ++k) mowers += w.member_search(k).policy == Policy::Lawnmower;
  for (int k = 0; k < t.size && mowers > 1 && arena_ok; ++k) {
    if (w.member_search(k).policy != Policy::Lawnmower) continue;
    World one = w;
    one.search = w.member_search(k);
    const double rd = one.search.detection_radius;
    if (!(rd > 0 && std::isfinite(rd))) continue;  // reported at its key
    const long lanes = lawnmower_lanes(one);
    if (lanes < mowers) {
      c.fail(&w.member_search(k) == &w.search ? std::string("team.size")
                                              : fmt::format("team.members[{}].search.policy", k),
             fmt::format("{} members sweep with the lawnmower, but its pattern has {} lanes "
                         "(spaced by detection_radius): each member needs one",
                         mowers, lanes));
      break;
    }
  }
}

bool inside_arena(const World& w, const Vec3& p) {
  for (int i = 0; i < w.dimensions; ++i)
    if (!(p[i] >= w.arena.min[i] && p[i] <= w.arena.max[i])) return false;
  return true;
}

std::vector<Problem> validate(World& w) {
  std::vector<Problem> problems;
  Checker c(problems);

  if (w.name.empty() || w.name.size() > 100 || w.name[0] == '.' ||
      w.name.find_first_not_of(
          "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-.") != std::string::npos)
    c.fail("name",
           "must be 1 to 100 characters of letters, digits, '_', '-' or '.', not starting "
           "with '.' (it names the output folder)");
  if (w.dimensions != 2 && w.dimensions != 3) {
    c.fail("dimensions", fmt::format("must be 2 or 3, got {}", w.dimensions));
    return problems;  // every vector check below depends on it
  }
  for (int i = w.dimensions; i < 3; ++i) w.arena.min[i] = w.arena.max[i] = w.start[i] = 0.0;

  bool arena_ok = true;
  for (int i = 0; i < w.dimensions; ++i) {
    if (!c.finite("arena.min", w.arena.min[i]) || !c.finite("arena.max", w.arena.max[i])) {
      arena_ok = false;
    } else if (!(w.arena.max[i] > w.arena.min[i])) {
      c.fail("arena.max", fmt::format("must exceed arena.min on every axis (axis {}: {} <= {})",
                                      "xyz"[i], w.arena.max[i], w.arena.min[i]));
      arena_ok = false;
    }
  }

  if (arena_ok && !std::isfinite(w.arena_measure())) {
    c.fail("arena.max", fmt::format("the arena's {} overflows a double: make it smaller",
                                    w.dimensions == 2 ? "area" : "volume"));
    arena_ok = false;
  }

  auto& s = w.search;
  c.positive("search.detection_radius", s.detection_radius);
  // The checks against r_d, and those of defaults derived from it, need a valid r_d: with
  // a bad one they would only repeat its error with a sentinel (-1) in the message.
  const bool rd_ok = std::isfinite(s.detection_radius) && s.detection_radius > 0;
  c.positive("search.collect_radius", s.collect_radius);
  c.positive("search.speed", s.speed);
  if (c.finite("search.mu", s.mu) && !(s.mu > 1.0 && s.mu <= 3.0))
    c.fail("search.mu", fmt::format("must be in (1, 3], got {}", s.mu));
  if (std::isfinite(s.detection_radius)) {
    if (s.min_flight < 0) s.min_flight = s.detection_radius;
    if (s.restart_distance < 0) s.restart_distance = s.detection_radius;
    if (s.step_length < 0) s.step_length = s.detection_radius;
  }
  if (rd_ok) {
    c.positive("search.min_flight", s.min_flight);
    c.positive("search.step_length", s.step_length);
  }
  if (rd_ok && (std::isnan(s.max_flight) || !(s.max_flight > s.min_flight)))
    c.fail("search.max_flight",
           fmt::format("must exceed search.min_flight ({}), got {}", s.min_flight, s.max_flight));
  if (rd_ok && c.finite("search.restart_distance", s.restart_distance) &&
      s.restart_distance < s.detection_radius)
    c.fail("search.restart_distance",
           fmt::format("must be >= search.detection_radius ({}), got {}: a visited reward must be "
                       "left behind before it can be detected again",
                       s.detection_radius, s.restart_distance));
  if (rd_ok && s.collect_radius > s.detection_radius)
    c.fail("search.collect_radius",
           fmt::format("must not exceed search.detection_radius ({}), got {}", s.detection_radius,
                       s.collect_radius));

  if (arena_ok) {
    c.inside("start", w.start, w);
    double extent = 0;
    for (int i = 0; i < w.dimensions; ++i)
      extent = std::max(extent, w.arena.max[i] - w.arena.min[i]);
    if (s.detection_radius >= extent)
      c.fail("search.detection_radius",
             fmt::format("covers the whole arena ({} m >= {} m): nothing would be searched",
                         s.detection_radius, extent));
  }

  for (std::size_t k = 0; k < w.rewards.clusters.size(); ++k) {
    const auto& cl = w.rewards.clusters[k];
    const std::string key = fmt::format("rewards.clusters[{}]", k);
    if (arena_ok) c.inside(key + ".center", cl.center, w);
    c.positive(key + ".radius", cl.radius);
    if (cl.count < 0) c.fail(key + ".count", fmt::format("must be >= 0, got {}", cl.count));
    // Placing must terminate quickly: refuse a cluster that hardly touches the arena.
    if (arena_ok && cl.count > 0 && std::isfinite(cl.radius) && cl.radius > 0 &&
        inside_arena(w, cl.center)) {
      const double keep = cluster_acceptance(w, cl);
      if (keep < 1e-4)
        c.fail(key + ".radius",
               fmt::format("only about {:.2g} of its draws would fall inside the arena (the "
                           "arena is a thin strip across the cluster); placing {} rewards would "
                           "take too long: move its center, change its radius or widen the arena",
                           keep, cl.count));
    }
  }
  for (std::size_t k = 0; k < w.rewards.points.size(); ++k)
    if (arena_ok) c.inside(fmt::format("rewards.points[{}]", k), w.rewards.points[k], w);
  if (c.finite("rewards.poisson.density", w.rewards.poisson_density) &&
      w.rewards.poisson_density < 0)
    c.fail("rewards.poisson.density",
           fmt::format("must be >= 0, got {}", w.rewards.poisson_density));
  if (arena_ok && w.total_rewards() > kMaxRewards)
    c.fail("rewards",
           fmt::format("places {} rewards, more than the limit of {}",
                       w.total_rewards() == INT64_MAX ? std::string("over 9e18")
                                                      : std::to_string(w.total_rewards()),
                       kMaxRewards));

  c.positive("stop.max_time", w.stop.max_time);
  if (w.stop.max_flights <= 0)
    c.fail("stop.max_flights", fmt::format("must be > 0, got {}", w.stop.max_flights));
  if (w.stop.when == StopWhen::AllClustersFound && w.rewards.clusters.empty())
    c.fail("stop.when", "is all_clusters_found but the world has no clusters");
  // Wind and navigation act on the flown vehicle; the idealized searcher has drift.
  if (w.agent.type == AgentType::Kinematic) {
    if (w.wind.any())
      c.fail("wind",
             "acts on the quadrotor; the idealized searcher drifts with search.drift instead");
    if (w.navigation.source != NavSource::GroundTruth)
      c.fail("navigation.source",
             "applies to the quadrotor; the idealized searcher knows nothing but drifts");
  } else if (w.search.drift_velocity != Vec3::Zero() || w.search.drift_noise != 0) {
    // The flown vehicle drifts through the wind and its navigation, never by decree.
    c.fail("search.drift",
           "applies to the idealized searcher; a vehicle drifts with the wind (wind.*) "
           "under navigation.source");
  }
  c.finite("search.drift.velocity",
           w.search.drift_velocity.x() + w.search.drift_velocity.y() + w.search.drift_velocity.z());
  if (!(w.search.drift_noise >= 0)) c.fail("search.drift.noise", "must be >= 0");
  if (w.search.drift_velocity.norm() >= w.search.speed)
    c.fail("search.drift.velocity",
           fmt::format("must be slower than search.speed ({} m/s)", w.search.speed));
  {
    auto& wd = w.wind;
    for (int i = 0; i < 3; ++i)
      if (!std::isfinite(wd.mean[i])) c.fail("wind.mean", "must be finite");
    if (wd.airspeed <= 0) wd.airspeed = w.search.speed;
    const double h =
        w.dimensions == 2
            ? w.arena.altitude - (std::isfinite(w.arena.ground_z) ? w.arena.ground_z : 0.0)
            : (std::isfinite(w.arena.ground_z) ? w.start.z() - w.arena.ground_z : 10.0);
    if (wd.turbulence != Turbulence::None) {
      Vec3 sigma, L;
      dryden_low_altitude(
          wd.turbulence == Turbulence::Custom ? Turbulence::Moderate : wd.turbulence, h, sigma, L);
      if (wd.turbulence != Turbulence::Custom && wd.sigma == Vec3::Zero()) wd.sigma = sigma;
      for (int i = 0; i < 3; ++i) {
        if (!(wd.length_scale[i] > 0)) wd.length_scale[i] = L[i];
        if (!(wd.sigma[i] >= 0) || !std::isfinite(wd.sigma[i]))
          c.fail("wind.sigma", "must be >= 0 and finite");
      }
      c.positive("wind.length_scale", wd.length_scale.minCoeff());
    }
    for (std::size_t k = 0; k < wd.gusts.size(); ++k) {
      c.positive(fmt::format("wind.gusts[{}].duration", k), wd.gusts[k].duration);
      c.finite(fmt::format("wind.gusts[{}].start", k), wd.gusts[k].start);
    }
    c.positive("wind.sine.period", wd.sine_period);
    const double peak = wd.mean.norm() + 3 * wd.sigma.norm() + wd.sine_amplitude.norm();
    if (peak > 50)
      c.fail("wind", fmt::format("reaches {:.0f} m/s: beyond any small vehicle", peak));
  }
  if (!(w.navigation.velocity_noise >= 0)) c.fail("navigation.velocity_noise", "must be >= 0");
  if (!(w.navigation.bias_walk >= 0)) c.fail("navigation.bias_walk", "must be >= 0");
  if (w.navigation.attitude == AttitudeSource::Imu) {
    if (w.agent.type != AgentType::Quadrotor)
      c.fail("navigation.attitude",
             "imu needs agent.type quadrotor (the point agent has no attitude)");
    c.positive("navigation.estimator.kp", w.navigation.estimator.kp);
    c.nonnegative("navigation.estimator.ki", w.navigation.estimator.ki);
  }
  if (w.agent.battery && w.agent.type != AgentType::Quadrotor)
    c.fail("agent.battery", "needs agent.type quadrotor (the point agent draws no power)");
  if (w.agent.type == AgentType::Quadrotor) {
    const auto& a = w.agent;
    if (w.arena.boundary == Boundary::Periodic)
      c.fail("arena.boundary", "periodic needs the kinematic agent: a vehicle cannot wrap around");
    c.positive("agent.physics_rate", a.physics_rate);
    c.positive("agent.control_rate", a.control_rate);
    c.positive("agent.log_rate", a.log_rate);
    c.positive("agent.acceleration", a.acceleration);
    if (a.control_rate > a.physics_rate)
      c.fail("agent.control_rate",
             fmt::format("must not exceed agent.physics_rate ({} Hz)", a.physics_rate));
    if (a.log_rate > a.physics_rate)
      c.fail("agent.log_rate",
             fmt::format("must not exceed agent.physics_rate ({} Hz)", a.physics_rate));
    if (a.physics_rate > 100000) c.fail("agent.physics_rate", "must be at most 100000 Hz");
    c.positive("agent.crash_speed", a.crash_speed);
    if (!(a.obstacle_margin >= 0) || !std::isfinite(a.obstacle_margin))
      c.fail("agent.obstacle_margin", "must be a finite number of metres >= 0");
    const auto& v = a.vehicle;
    c.positive("agent.vehicle.mass", v.mass);
    c.positive("agent.vehicle.arm", v.arm);
    c.positive("agent.vehicle.kf", v.kf);
    c.positive("agent.vehicle.km", v.km);
    c.positive("agent.vehicle.collision_radius", v.collision_radius);
    for (int i = 0; i < 3; ++i) c.positive("agent.vehicle.inertia", v.inertia[i]);
    if (!(v.motor_time_constant >= 0)) c.fail("agent.vehicle.motor_time_constant", "must be >= 0");
    if (!(v.rotor_speed_max > v.rotor_speed_min) || v.rotor_speed_min < 0)
      c.fail("agent.vehicle.rotor_speed_max", "must exceed rotor_speed_min >= 0");
    else if (v.max_thrust() <= v.mass * 9.81)
      c.fail("agent.vehicle.rotor_speed_max",
             fmt::format("gives {:.3g} N of thrust, not enough to lift {:.3g} N", v.max_thrust(),
                         v.mass * 9.81));
    c.nonnegative("agent.vehicle.k_h", v.k_h);
    c.finite("agent.vehicle.k_flap", v.k_flap);  // either sign: docs/model.md says why
    c.nonnegative("agent.vehicle.motor_noise", v.motor_noise);
    if (w.navigation.attitude == AttitudeSource::Imu && !v.imu) {
      c.fail("navigation.attitude",
             fmt::format("imu, but the vehicle '{}' has no IMU of its own; give "
                         "agent.vehicle.imu",
                         v.name));
    } else if (w.navigation.attitude == AttitudeSource::Imu) {
      const auto& m = *v.imu;
      c.positive("agent.vehicle.imu.rate", m.rate);
      if (m.rate > a.physics_rate)
        c.fail("agent.vehicle.imu.rate",
               fmt::format("must not exceed agent.physics_rate ({} Hz)", a.physics_rate));
      else if (m.rate > 0) {
        const double k = a.physics_rate / m.rate;
        if (std::abs(k - std::round(k)) > 1e-9 * k)
          c.fail("agent.vehicle.imu.rate",
                 fmt::format("must divide agent.physics_rate ({} Hz) evenly", a.physics_rate));
        // The filter's step must stay small against its gain: k_p dt <= 0.1.
        if (std::isfinite(w.navigation.estimator.kp) && w.navigation.estimator.kp / m.rate > 0.1)
          c.fail("navigation.estimator.kp",
                 fmt::format("{} is too large for a {} Hz IMU (k_p / rate must be at most 0.1)",
                             w.navigation.estimator.kp, m.rate));
      }
      for (auto [key, x] : {std::pair{"gyro_noise", m.gyro_noise},
                            {"gyro_bias_walk", m.gyro_bias_walk},
                            {"accel_noise", m.accel_noise},
                            {"accel_bias_walk", m.accel_bias_walk}})
        c.nonnegative(std::string("agent.vehicle.imu.") + key, x);
    }
    if (a.battery) {
      const auto& b = *a.battery;
      if (c.finite("agent.battery.capacity_mah", b.capacity * 1000) && !(b.capacity > 0))
        c.fail("agent.battery.capacity_mah", fmt::format("must be > 0, got {}", b.capacity * 1000));
      if (b.cells < 1 || b.cells > 24) c.fail("agent.battery.cells", "must be from 1 to 24");
      c.nonnegative("agent.battery.resistance", b.resistance);
      c.positive("agent.battery.cutoff", b.cutoff);
      if (c.finite("agent.battery.efficiency", b.efficiency) &&
          !(b.efficiency > 0 && b.efficiency <= 1))
        c.fail("agent.battery.efficiency", "must be in (0, 1]");
      c.nonnegative("agent.battery.avionics_power", b.avionics_power);
      if (c.finite("agent.battery.initial_charge", b.initial_charge) &&
          !(b.initial_charge > 0 && b.initial_charge <= 1))
        c.fail("agent.battery.initial_charge", "must be in (0, 1]");
      if (b.soc.size() < 2 || b.soc.size() != b.ocv.size())
        c.fail("agent.battery.ocv", "needs soc and ocv lists of one length, at least 2");
      else {
        bool rising = b.soc.front() == 0 && b.soc.back() == 1;
        for (std::size_t i = 1; i < b.soc.size(); ++i)
          rising = rising && b.soc[i] > b.soc[i - 1] && b.ocv[i] >= b.ocv[i - 1];
        for (double x : b.ocv) rising = rising && std::isfinite(x) && x > 0;
        if (!rising)
          c.fail("agent.battery.soc",
                 "must rise strictly from 0 to 1, with finite positive ocv volts that do not fall");
        else if (std::isfinite(b.initial_charge) && std::isfinite(b.cutoff) &&
                 open_circuit_voltage(b, b.initial_charge) <= b.cutoff * b.cells)
          c.fail("agent.battery.initial_charge",
                 "leaves the open-circuit voltage at or below the cut-off: it starts empty");
      }
    }
    for (int i = 0; i < 3; ++i) {
      if (!(v.drag[i] >= 0)) c.fail("agent.vehicle.drag", "must be >= 0");
      if (!(v.rotor_drag[i] >= 0)) c.fail("agent.vehicle.rotor_drag", "must be >= 0");
    }
    if (w.dimensions == 2 && std::isfinite(w.arena.ground_z) &&
        w.arena.altitude <= w.arena.ground_z + v.collision_radius)
      c.fail("arena.altitude", "must clear the ground plane by the vehicle's collision radius");
    if (w.dimensions == 3 && std::isfinite(w.arena.ground_z) &&
        w.start.z() <= w.arena.ground_z + v.collision_radius)
      c.fail("start", "must clear the ground plane by the vehicle's collision radius");
    if (w.search.speed > 20) c.fail("search.speed", "above 20 m/s is beyond these vehicles");
  }
  // The lawnmower's pattern is built before the trial: bound its size first.
  if (w.search.policy == Policy::Lawnmower && arena_ok && rd_ok) {
    const double spacing = (w.dimensions == 2 ? 2.0 : std::sqrt(2.0)) * s.detection_radius;
    double waypoints = 2;
    for (int i = 1; i < w.dimensions; ++i)
      waypoints *= std::max(1.0, std::ceil((w.arena.max[i] - w.arena.min[i]) / spacing));
    if (waypoints > 1e6)
      c.fail("search.policy",
             fmt::format("lawnmower: the pattern would have {:.3g} waypoints, more than the limit "
                         "of 1e6 (a larger detection radius or a smaller arena)",
                         waypoints));
  }
  if (w.search.policy == Policy::Lawnmower && w.search.foraging == Foraging::NonDestructive)
    c.fail("search.policy", "lawnmower supports destructive foraging only");
  if (w.search.collect != CollectRule::Picked && w.search.foraging == Foraging::NonDestructive)
    c.fail("search.collect",
           "applies to destructive foraging only (non-destructive visits take the picked reward)");
  if (w.has_obstacles()) check_obstacles(w, c, arena_ok);
  check_team(w, c, arena_ok);
  // Last, so every other problem is reported too: a build without the physics layer
  // (LEVYSIM_PHYSICS=OFF) refuses quadrotor worlds here, before any work.
  if (!agent_available(w.agent.type))
    c.fail("agent.type", fmt::format("'{}' is not available: this levysim was built without it "
                                     "(the quadrotor needs LEVYSIM_PHYSICS=ON)",
                                     to_string(w.agent.type)));
  return problems;
}

const char* to_string(Boundary b) {
  switch (b) {
    case Boundary::Truncate:
      return "truncate";
    case Boundary::Reflect:
      return "reflect";
    case Boundary::Periodic:
      return "periodic";
  }
  return "?";
}
const char* to_string(Policy p) {
  switch (p) {
    case Policy::Levy:
      return "levy";
    case Policy::Brownian:
      return "brownian";
    case Policy::Ballistic:
      return "ballistic";
    case Policy::Lawnmower:
      return "lawnmower";
  }
  return "?";
}
const char* to_string(Foraging f) {
  return f == Foraging::Destructive ? "destructive" : "non_destructive";
}
const char* to_string(CollectRule c) {
  switch (c) {
    case CollectRule::Picked:
      return "picked";
    case CollectRule::Arrival:
      return "arrival";
    case CollectRule::Path:
      return "path";
  }
  return "?";
}
const char* to_string(StopWhen s) {
  switch (s) {
    case StopWhen::AllCollected:
      return "all_collected";
    case StopWhen::AllClustersFound:
      return "all_clusters_found";
    case StopWhen::MaxTime:
      return "max_time";
  }
  return "?";
}
const char* to_string(ClusterShape c) {
  return c == ClusterShape::Uniform ? "uniform" : "gaussian";
}
const char* to_string(StepDistribution s) {
  return s == StepDistribution::Exponential ? "exponential" : "gaussian";
}
const char* to_string(AgentType a) {
  return a == AgentType::Kinematic ? "kinematic" : "quadrotor";
}

const char* to_string(YawMode y) {
  return y == YawMode::Hold ? "hold" : "along";
}

const char* to_string(NavSource n) {
  return n == NavSource::GroundTruth ? "ground_truth"
         : n == NavSource::Odometry  ? "odometry"
                                     : "air_relative";
}

const char* to_string(AttitudeSource a) {
  return a == AttitudeSource::GroundTruth ? "ground_truth" : "imu";
}

const char* to_string(Turbulence t) {
  switch (t) {
    case Turbulence::None:
      return "none";
    case Turbulence::Light:
      return "light";
    case Turbulence::Moderate:
      return "moderate";
    case Turbulence::Severe:
      return "severe";
    case Turbulence::Custom:
      return "custom";
  }
  return "?";
}

}  // namespace levysim

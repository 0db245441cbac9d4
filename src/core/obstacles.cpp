#include "levysim/core/obstacles.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <stdexcept>

#include "levysim/core/world.hpp"

namespace levysim {

namespace {
std::atomic<ObstacleFactory>& factory() {
  static std::atomic<ObstacleFactory> f{nullptr};
  return f;
}
}  // namespace

void register_obstacle_query(ObstacleFactory make) {
  factory().store(make);
}

bool obstacles_available() {
  return factory().load() != nullptr;
}

std::vector<Obstacle> obstacle_solids(const World& w) {
  std::vector<Obstacle> out = w.obstacles;
  if (w.dimensions == 2)
    for (auto& o : out) {
      o.center.z() = 0;
      o.size.z() = 2;
      o.base = -1;
      o.height = 2;
    }
  if (w.terrain) {
    const auto& h = w.terrain->heights;
    const double low = h.empty() ? 0.0 : *std::min_element(h.begin(), h.end());
    for (auto& p : terrain_prisms(*w.terrain, std::min(w.arena.min.z(), low) - 1.0))
      out.push_back(std::move(p));
  }
  return out;
}

std::vector<Obstacle> terrain_prisms(const Terrain& t, double base) {
  std::vector<Obstacle> out;
  if (t.nx < 2 || t.ny < 2) return out;
  out.reserve(2 * static_cast<std::size_t>(t.nx - 1) * static_cast<std::size_t>(t.ny - 1));
  auto at = [&](int i, int j) {
    return Vec3(t.origin.x() + i * t.cell, t.origin.y() + j * t.cell, t.height(i, j));
  };
  for (int j = 0; j + 1 < t.ny; ++j)
    for (int i = 0; i + 1 < t.nx; ++i) {
      Obstacle o;
      o.kind = Obstacle::Kind::Prism;
      o.base = base;
      // The diagonal from (i, j) to (i + 1, j + 1); both triangles counter-clockwise.
      o.corners = {at(i, j), at(i + 1, j), at(i + 1, j + 1)};
      o.name = fmt::format("terrain cell ({}, {}) a", i, j);
      out.push_back(o);
      o.corners = {at(i, j), at(i + 1, j + 1), at(i, j + 1)};
      o.name = fmt::format("terrain cell ({}, {}) b", i, j);
      out.push_back(o);
    }
  return out;
}

std::array<Plane, 5> prism_planes(const Obstacle& o) {
  const auto& c = o.corners;
  std::array<Plane, 5> p;
  Vec3 top = (c[1] - c[0]).cross(c[2] - c[0]).normalized();  // up: counter-clockwise
  p[0] = {top, top.dot(c[0])};
  for (int k = 0; k < 3; ++k) {
    const Vec3 a = c[k], b = c[(k + 1) % 3];
    // Outward in the plane: the edge turned clockwise (the triangle lies to its left).
    const Vec3 n = Vec3(b.y() - a.y(), -(b.x() - a.x()), 0).normalized();
    p[1 + k] = {n, n.dot(a)};
  }
  p[4] = {Vec3(0, 0, -1), -o.base};
  return p;
}

namespace {
// The point of segment [a, b] nearest to p.
Vec3 nearest_on_segment(const Vec3& a, const Vec3& b, const Vec3& p) {
  const Vec3 d = b - a;
  const double dd = d.squaredNorm();
  const double t = dd > 0 ? std::clamp((p - a).dot(d) / dd, 0.0, 1.0) : 0.0;
  return a + t * d;
}
// The point of a planar convex polygon (counter-clockwise about its normal n) nearest to p.
template <std::size_t N>
Vec3 nearest_on_polygon(const std::array<Vec3, N>& v, const Vec3& n, const Vec3& p) {
  const Vec3 q = p - n.dot(p - v[0]) * n;
  bool inside = true;
  for (std::size_t k = 0; k < N; ++k)
    inside = inside && (v[(k + 1) % N] - v[k]).cross(q - v[k]).dot(n) >= 0;
  if (inside) return q;
  Vec3 best = v[0];
  double bd = kInf;
  for (std::size_t k = 0; k < N; ++k) {
    const Vec3 x = nearest_on_segment(v[k], v[(k + 1) % N], p);
    if (const double d = (x - p).squaredNorm(); d < bd) bd = d, best = x;
  }
  return best;
}
}  // namespace

std::unique_ptr<ObstacleQuery> make_obstacle_query(const World& w) {
  if (!w.has_obstacles()) return nullptr;
  const ObstacleFactory f = factory().load();
  if (!f)
    throw std::invalid_argument(
        "obstacles: this build of levysim has no physics layer (Bullet) to answer obstacle "
        "queries");
  return f(obstacle_solids(w));
}

double first_visible(const ObstacleQuery& obs, const Vec3& p0, const Vec3& d, double lo, double hi,
                     const Vec3& target, double tolerance, std::vector<int>& candidates) {
  if (!(hi >= lo)) return kInf;
  auto at = [&](double u) -> Vec3 { return p0 + u * d; };
  const Vec3 a = at(lo), b = at(hi);
  // Every line from the flight to the target lies in the triangle (a, b, target): only the
  // obstacles whose boxes meet the triangle's box can hide it.
  obs.overlapping(a.cwiseMin(b).cwiseMin(target), a.cwiseMax(b).cwiseMax(target), candidates);
  double u = lo;
  for (;;) {
    const Vec3 x = at(u);
    auto it = std::find_if(candidates.begin(), candidates.end(),
                           [&](int k) { return obs.blocks(k, x, target); });
    if (it == candidates.end()) return u;
    const int k = *it;
    // Obstacle k hides the target over one interval of u that contains u; if it still
    // does at hi, it does all the way there.
    if (obs.blocks(k, b, target)) return kInf;
    double l = u, h = hi;  // k blocks at l, not at h
    for (int i = 0; i < 200 && h - l > tolerance; ++i) {
      const double m = 0.5 * (l + h);
      if (m <= l || m >= h) break;
      (obs.blocks(k, at(m), target) ? l : h) = m;
    }
    u = h;
    // Past its interval, k never hides the target again on this flight.
    candidates.erase(it);
  }
}

Vec3 closest_point(const Obstacle& o, const Vec3& p) {
  if (o.kind == Obstacle::Kind::Prism) {
    const auto planes = prism_planes(o);
    bool inside = true;
    for (const auto& pl : planes) inside = inside && pl.n.dot(p) <= pl.c;
    if (inside) return p;
    // The nearest point of the surface: of its five faces, the nearest.
    const auto& c = o.corners;
    const Vec3 b0(c[0].x(), c[0].y(), o.base), b1(c[1].x(), c[1].y(), o.base),
        b2(c[2].x(), c[2].y(), o.base);
    const std::array<Vec3, 3> bottom{b0, b1, b2};
    Vec3 best = nearest_on_polygon(c, planes[0].n, p);
    auto offer = [&](const Vec3& x) {
      if ((x - p).squaredNorm() < (best - p).squaredNorm()) best = x;
    };
    // The bottom seen from below is clockwise: its normal is -z.
    offer(nearest_on_polygon(std::array<Vec3, 3>{b0, b2, b1}, planes[4].n, p));
    for (int k = 0; k < 3; ++k) {
      const int m = (k + 1) % 3;
      offer(nearest_on_polygon(
          std::array<Vec3, 4>{bottom[static_cast<std::size_t>(k)],
                              bottom[static_cast<std::size_t>(m)], c[static_cast<std::size_t>(m)],
                              c[static_cast<std::size_t>(k)]},
          planes[static_cast<std::size_t>(1 + k)].n, p));
    }
    return best;
  }
  if (o.kind == Obstacle::Kind::Cylinder) {
    const double h = o.height / 2, mid = o.base + h;
    Vec3 q(p.x() - o.center.x(), p.y() - o.center.y(), p.z() - mid);
    const double rho = std::hypot(q.x(), q.y());
    if (rho > o.radius) q.x() *= o.radius / rho, q.y() *= o.radius / rho;
    q.z() = std::clamp(q.z(), -h, h);
    return {q.x() + o.center.x(), q.y() + o.center.y(), q.z() + mid};
  }
  const double c = std::cos(o.yaw), s = std::sin(o.yaw);
  const Vec3 w = p - o.center;
  Vec3 q(c * w.x() + s * w.y(), -s * w.x() + c * w.y(), w.z());
  for (int k = 0; k < 3; ++k) q[k] = std::clamp(q[k], -o.size[k] / 2, o.size[k] / 2);
  return o.center + Vec3(c * q.x() - s * q.y(), s * q.x() + c * q.y(), q.z());
}

std::optional<ClearanceHit> clearance_cut(const ObstacleQuery& obs, const Vec3& p, const Vec3& d,
                                          double length, double clearance, double tolerance,
                                          std::vector<int>& candidates) {
  const double R = clearance;
  const double L = std::max(0.0, std::isfinite(length) ? length : 0.0);
  const Vec3 b = p + L * d, reach = Vec3::Constant(R + kClearanceSlack);
  obs.overlapping(p.cwiseMin(b) - reach, p.cwiseMax(b) + reach, candidates);
  auto dist = [&](const Obstacle& o, double t) {
    const Vec3 x = p + t * d;
    return (x - closest_point(o, x)).norm();
  };
  auto away = [&](const Obstacle& o, double t) -> Vec3 {
    const Vec3 x = p + t * d, w = x - closest_point(o, x);
    const double n = w.norm();
    return n > 0 ? Vec3(w / n) : Vec3(-d);
  };
  // Boxes and cylinders are judged one by one (each is convex). The terrain's prisms are
  // judged together, on the distance to the ground D = min over them: they touch and form
  // no convex set, and a leg level with flat ground passes from one prism's side to the
  // next's without coming closer to the ground.
  std::vector<double> f0(candidates.size());
  double ground0 = kInf;
  for (std::size_t c = 0; c < candidates.size(); ++c) {
    const Obstacle& o = obs[static_cast<std::size_t>(candidates[c])];
    f0[c] = dist(o, 0);
    if (o.kind == Obstacle::Kind::Prism) ground0 = std::min(ground0, f0[c]);
  }
  std::optional<ClearanceHit> best;
  auto offer = [&](double t, const Vec3& n, int k) {
    if (!best || t < best->t) best = ClearanceHit{t, n, k};  // indices ascend: ties keep the lower
  };
  // At the start: within the clearance (or its slack) and heading closer stops the leg at
  // once (inside: any leg); for the ground, heading closer to one of its nearest prisms.
  for (std::size_t c = 0; c < candidates.size(); ++c) {
    const Obstacle& o = obs[static_cast<std::size_t>(candidates[c])];
    const bool prism = o.kind == Obstacle::Kind::Prism;
    if (!(f0[c] < R + kClearanceSlack) || (prism && f0[c] > ground0 + 1e-9)) continue;
    const Vec3 n = away(o, 0);
    if (f0[c] == 0 || d.dot(n) < 0) offer(0, n, candidates[c]);
  }
  if (best || L == 0) return best;
  const double ground_level = std::min(R, ground0);
  for (std::size_t c = 0; c < candidates.size(); ++c) {
    const Obstacle& o = obs[static_cast<std::size_t>(candidates[c])];
    const bool prism = o.kind == Obstacle::Kind::Prism;
    // Close at the start and not heading closer: never closer (convexity). A prism farther
    // than the ground's nearest is cut where it falls below the ground's level.
    if (prism ? f0[c] <= ground_level + 1e-9 : f0[c] < R + kClearanceSlack) continue;
    const double T = prism && ground_level < R ? ground_level - 1e-9 : R;
    // Convex along the leg: its minimum by golden section, then the first crossing of T
    // before it (where it only falls) by bisection.
    const double g = (std::sqrt(5.0) - 1) / 2;
    double lo = 0, hi = best ? std::min(L, best->t) : L;
    double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
    double f1 = dist(o, x1), f2 = dist(o, x2);
    for (int i = 0; i < 200 && hi - lo > tolerance; ++i) {
      if (f1 <= f2)
        hi = x2, x2 = x1, f2 = f1, x1 = hi - g * (hi - lo), f1 = dist(o, x1);
      else
        lo = x1, x1 = x2, f1 = f2, x2 = lo + g * (hi - lo), f2 = dist(o, x2);
    }
    double t_min = f1 <= f2 ? x1 : x2;
    if (dist(o, hi) < std::min(f1, f2)) t_min = hi;  // the minimum at the search's end
    if (!(dist(o, t_min) < T)) continue;             // along the level is no cut
    double a = 0, z = t_min;                         // dist(a) >= T > dist(z)
    for (int i = 0; i < 200 && z - a > tolerance; ++i) {
      const double m = 0.5 * (a + z);
      if (m <= a || m >= z) break;
      (dist(o, m) >= T ? a : z) = m;
    }
    offer(a, away(o, a), candidates[c]);
  }
  return best;
}

}  // namespace levysim

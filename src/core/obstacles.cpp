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
  return out;
}

std::unique_ptr<ObstacleQuery> make_obstacle_query(const World& w) {
  if (w.obstacles.empty()) return nullptr;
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
  std::optional<ClearanceHit> best;
  auto offer = [&](double t, const Vec3& n, int k) {
    if (!best || t < best->t) best = ClearanceHit{t, n, k};  // indices ascend: ties keep the lower
  };
  for (int k : candidates) {
    const Obstacle& o = obs[static_cast<std::size_t>(k)];
    auto dist = [&](double t) {
      const Vec3 x = p + t * d;
      return (x - closest_point(o, x)).norm();
    };
    auto away = [&](double t) -> Vec3 {
      const Vec3 x = p + t * d, w = x - closest_point(o, x);
      const double n = w.norm();
      return n > 0 ? Vec3(w / n) : Vec3(-d);
    };
    const double f0 = dist(0);
    if (f0 < R + kClearanceSlack) {
      // Already close: only a leg that heads closer is stopped (inside: any leg).
      const Vec3 n = away(0);
      if (f0 == 0 || d.dot(n) < 0) offer(0, n, k);
      continue;
    }
    if (L == 0 || (best && best->t == 0)) continue;
    // The distance is convex along the leg: its minimum by golden section, then the first
    // crossing of R before it (where it only falls) by bisection.
    const double g = (std::sqrt(5.0) - 1) / 2;
    double lo = 0, hi = best ? std::min(L, best->t) : L;
    double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
    double f1 = dist(x1), f2 = dist(x2);
    for (int i = 0; i < 200 && hi - lo > tolerance; ++i) {
      if (f1 <= f2)
        hi = x2, x2 = x1, f2 = f1, x1 = hi - g * (hi - lo), f1 = dist(x1);
      else
        lo = x1, x1 = x2, f1 = f2, x2 = lo + g * (hi - lo), f2 = dist(x2);
    }
    double t_min = f1 <= f2 ? x1 : x2;
    if (dist(hi) < std::min(f1, f2)) t_min = hi;  // the minimum at the search's end
    if (!(dist(t_min) < R)) continue;             // along the clearance, at R, is no cut
    double a = 0, z = t_min;                      // dist(a) >= R > dist(z)
    for (int i = 0; i < 200 && z - a > tolerance; ++i) {
      const double m = 0.5 * (a + z);
      if (m <= a || m >= z) break;
      (dist(m) >= R ? a : z) = m;
    }
    offer(a, away(a), k);
  }
  return best;
}

}  // namespace levysim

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

}  // namespace levysim

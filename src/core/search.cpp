#include "levysim/core/search.hpp"

#include <algorithm>
#include <cmath>

#include "levysim/core/agent_kinematic.hpp"

namespace levysim {

std::vector<Vec3> lawnmower_waypoints(const World& w, const Vec3& start) {
  const double r = w.search.detection_radius;
  const double spacing = w.dimensions == 2 ? 2.0 * r : std::sqrt(2.0) * r;
  auto lanes = [&](int axis) {
    const double lo = w.arena.min[axis], hi = w.arena.max[axis];
    const int n = std::max(1, static_cast<int>(std::ceil((hi - lo) / spacing)));
    std::vector<double> c;
    for (int k = 0; k < n; ++k) c.push_back(lo + (k + 0.5) * (hi - lo) / n);
    // Begin at the side nearest the start.
    if (std::abs(start[axis] - hi) < std::abs(start[axis] - lo)) std::reverse(c.begin(), c.end());
    return c;
  };
  const auto ys = lanes(1);
  const std::vector<double> zs = w.dimensions == 3 ? lanes(2) : std::vector<double>{0.0};
  double x_from = w.arena.min.x(), x_to = w.arena.max.x();
  if (std::abs(start.x() - x_to) < std::abs(start.x() - x_from)) std::swap(x_from, x_to);
  std::vector<Vec3> out;
  bool y_forward = true;
  for (double z : zs) {
    for (std::size_t k = 0; k < ys.size(); ++k) {
      const double y = y_forward ? ys[k] : ys[ys.size() - 1 - k];
      out.emplace_back(x_from, y, z);
      out.emplace_back(x_to, y, z);
      std::swap(x_from, x_to);
    }
    y_forward = !y_forward;
  }
  return out;
}

long lawnmower_lanes(const World& w) {
  const double r = w.search.detection_radius;
  const double spacing = w.dimensions == 2 ? 2.0 * r : std::sqrt(2.0) * r;
  auto count = [&](int axis) {
    return std::max(
        1L, static_cast<long>(std::ceil((w.arena.max[axis] - w.arena.min[axis]) / spacing)));
  };
  return count(1) * (w.dimensions == 3 ? count(2) : 1L);
}

std::vector<Vec3> lawnmower_part(const World& w, const Vec3& start, int part, int parts) {
  const std::vector<Vec3> all = lawnmower_waypoints(w, w.start);
  const auto lanes = static_cast<long>(all.size() / 2);  // two waypoints per lane
  const long from = part * lanes / parts, to = (part + 1) * lanes / parts;
  std::vector<Vec3> out(all.begin() + 2 * from, all.begin() + 2 * to);
  if (!out.empty() && (out.back() - start).norm() < (out.front() - start).norm())
    std::reverse(out.begin(), out.end());
  return out;
}

SearchPolicy::SearchPolicy(const World& w) : world_(w) {
  if (w.search.policy == Policy::Levy)
    levy_.emplace(w.search.mu, w.search.min_flight, w.search.max_flight);
  if (w.search.policy == Policy::Lawnmower) waypoints_ = lawnmower_waypoints(w, w.start);
}

SearchPolicy::SearchPolicy(const World& w, const Vec3& start, int part, int parts)
    : SearchPolicy(w) {
  if (w.search.policy == Policy::Lawnmower && parts > 1)
    waypoints_ = lawnmower_part(w, start, part, parts);
}

bool SearchPolicy::stuck(const Vec3& p, const Vec3& d) const {
  if (world_.arena.boundary != Boundary::Truncate) return false;
  if (!(distance_to_boundary(world_, p, d) > 1e-9)) return true;
  return blocked_ && at_obstacle_ >= 0 && blocked_(at_obstacle_, p, d);
}

Vec3 SearchPolicy::draw_direction(const Vec3& p, Rng& rng) const {
  // A flight that would end at once is no flight: draw the direction again. (Bounded: a
  // searcher wedged in a crevice of obstacles takes the last draw, a flight of length 0.)
  Vec3 d = Vec3::UnitX();
  for (int tries = 0; tries < 100000; ++tries) {
    d = random_direction(rng, world_.dimensions);
    if (!stuck(p, d)) return d;
  }
  return d;
}

FlightPlan SearchPolicy::next_flight(const Vec3& p, Rng& rng) {
  const auto& s = world_.search;
  switch (s.policy) {
    case Policy::Levy: {
      const double l = levy_->sample(rng);
      return {draw_direction(p, rng), l};
    }
    case Policy::Brownian: {
      if (s.step_distribution == StepDistribution::Exponential) {
        const double l = rng.exponential(s.step_length);
        return {draw_direction(p, rng), l};
      }
      for (int tries = 0;; ++tries) {
        Vec3 v = Vec3::Zero();
        for (int i = 0; i < world_.dimensions; ++i) v[i] = s.step_length * rng.normal();
        const double l = v.norm();
        if (!(l > 0)) continue;
        const Vec3 d = v / l;
        if (stuck(p, d) && tries < 100000) continue;  // bounded as draw_direction
        return {d, l};
      }
    }
    case Policy::Ballistic:
      return {draw_direction(p, rng), kInf};
    case Policy::Lawnmower: {
      for (int guard = 0; guard < 4; ++guard) {
        Vec3 target = resume_ ? *resume_ : waypoints_[next_waypoint_];
        const Vec3 delta = target - p;
        const double l = delta.norm();
        // A flown vehicle ends a leg within centimetres of its waypoint, never on it:
        // closer than 2% of r_d counts as there (coverage shrinks by at most that much).
        if (l > 0.02 * s.detection_radius) return {delta / l, l};
        if (resume_) {
          resume_.reset();
          continue;
        }
        // Reached this waypoint: on to the next; at either end, run the pattern back.
        if (waypoints_.size() == 1) return {draw_direction(p, rng), s.detection_radius};
        const auto n = static_cast<long>(waypoints_.size());
        long next = static_cast<long>(next_waypoint_) + waypoint_step_;
        if (next < 0 || next >= n) {
          waypoint_step_ = -waypoint_step_;
          next = static_cast<long>(next_waypoint_) + waypoint_step_;
        }
        next_waypoint_ = static_cast<std::size_t>(next);
      }
      return {draw_direction(p, rng), s.detection_radius};
    }
  }
  return {Vec3::UnitX(), 0.0};
}

void SearchPolicy::interrupted(const Vec3& p) {
  if (world_.search.policy == Policy::Lawnmower && !resume_) resume_ = p;
}

}  // namespace levysim

#include "levysim/core/agent_kinematic.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

namespace levysim {

namespace {
std::array<std::atomic<AgentFactory>, 2>& factories() {
  static std::array<std::atomic<AgentFactory>, 2> f{};
  return f;
}
std::unique_ptr<Agent> make_kinematic(const World& w, std::uint64_t seed) {
  return std::make_unique<KinematicAgent>(w, seed);
}
std::size_t slot(AgentType t) {
  return t == AgentType::Kinematic ? 0 : 1;
}
}  // namespace

void register_agent(AgentType type, AgentFactory make) {
  factories()[slot(type)].store(make);
}

bool agent_available(AgentType type) {
  return type == AgentType::Kinematic || factories()[slot(type)].load() != nullptr;
}

std::unique_ptr<Agent> make_agent(const World& world, std::uint64_t seed) {
  AgentFactory f = factories()[slot(world.agent.type)].load();
  if (!f && world.agent.type == AgentType::Kinematic) f = make_kinematic;
  if (!f)
    throw std::invalid_argument(fmt::format(
        "agent.type: {}: not available in this build of levysim", to_string(world.agent.type)));
  return f(world, seed);
}

namespace {
std::array<std::atomic<FleetFactory>, 2>& fleets() {
  static std::array<std::atomic<FleetFactory>, 2> f{};
  return f;
}
}  // namespace

void register_fleet(AgentType type, FleetFactory make) {
  fleets()[slot(type)].store(make);
}

bool fleet_available(AgentType type) {
  return fleets()[slot(type)].load() != nullptr;
}

std::unique_ptr<Fleet> make_fleet(const World& world, std::function<bool()> sync) {
  const FleetFactory f = fleets()[slot(world.agent.type)].load();
  return f ? f(world, std::move(sync)) : nullptr;
}

const char* to_string(Mode m) {
  return m == Mode::Forage ? "forage" : "collect";
}

const char* to_string(LegEnd e) {
  switch (e) {
    case LegEnd::Completed:
      return "completed";
    case LegEnd::Detection:
      return "detection";
    case LegEnd::Boundary:
      return "boundary";
    case LegEnd::Stopped:
      return "stopped";
    case LegEnd::Failed:
      return "failed";
    case LegEnd::Obstacle:
      return "obstacle";
  }
  return "?";
}

KinematicAgent::KinematicAgent(const World& world, std::uint64_t seed)
    : world_(world),
      speed_(world.search.speed),
      drift_(world.search.drift_velocity != Vec3::Zero() || world.search.drift_noise > 0),
      drift_rng_(seed, Stream::Wind) {}

MoveResult KinematicAgent::forage(AgentState& s, const Vec3& d, double length,
                                  const RewardField& field, Sensing& sense, double t_limit,
                                  std::vector<TrajectoryPoint>* traj) {
  const double v = world_.search.speed;
  Vec3 dir = d;
  if (drift_) {
    Vec3 u = world_.search.drift_velocity;
    for (int i = 0; i < world_.dimensions && world_.search.drift_noise > 0; ++i)
      u[i] += world_.search.drift_noise * drift_rng_.normal();
    const Vec3 g = v * d + u;
    const double gs = g.norm();
    if (gs > 0) dir = g / gs;
    length = length / v * gs;
    set_ground_speed(std::max(gs, 1e-12));
  }
  const double t0 = s.t;
  MoveResult m = move(s, dir, length, field, sense, t_limit, Mode::Forage, traj);
  m.believed = v * (s.t - t0) * d;
  return m;
}

void Agent::pick_up_along(const RewardField& field, const Vec3& p0, const Vec3& d, double length,
                          double t0, double dist0, double speed, RewardId except) {
  if (!(length >= 0) || !std::isfinite(length)) return;
  field.entries_along(p0, d, length, pickup_radius_, order_, except);
  if (obstacles_ && !order_.empty()) {
    // Among obstacles a pick-up needs a free line too, whatever search.line_of_sight says
    // (a robot cannot grab through a wall): each reward is picked up at the first moment of
    // its chord from which it is visible (first_visible), or not at all.
    for (auto& e : order_)
      e.first = visible_in_ball(field, p0, d, e.first, length, pickup_radius_, e.second);
    std::erase_if(order_, [](const auto& e) { return !std::isfinite(e.first); });
    std::sort(order_.begin(), order_.end());
  }
  // The sink may remove rewards as it goes: one still alive is reported.
  for (const auto& [u, id] : order_)
    if (field.alive(id)) pickup_({id, t0 + u / speed, p0 + u * d, dist0 + u});
}

MoveResult KinematicAgent::approach(AgentState& s, const Vec3& offset, double radius,
                                    const RewardField& field, Sensing& sense, double t_limit,
                                    std::vector<TrajectoryPoint>* traj) {
  const double dist = offset.norm();
  if (dist <= radius) return {};
  // Relative sensing: the approach goes straight at the reward at cruise speed, whatever
  // the drift of the flights.
  // Blind, but the restart rule follows the path.
  Sensing blind{0.0, {}, sense.restart_distance, {}, sense.pass_distance};
  blind.hidden.swap(sense.hidden);
  blind.passed.swap(sense.passed);
  const double keep = speed_;
  speed_ = world_.search.speed;
  // Among obstacles the trial approaches only rewards whose straight line from here it has
  // checked is free (and checks again before it comes here): the approach, a part of that
  // line, is not tested a second time on a rounded copy of it.
  approaching_ = true;
  const MoveResult m =
      move(s, offset / dist, dist - radius, field, blind, t_limit, Mode::Collect, traj);
  approaching_ = false;
  speed_ = keep;
  sense.hidden.swap(blind.hidden);
  sense.passed.swap(blind.passed);
  return m;
}

double Agent::visible_in_ball(const RewardField& field, const Vec3& p0, const Vec3& d, double from,
                              double length, double r, RewardId id) {
  const Vec3 w = field.offset_to(p0, id);
  const double along = w.dot(d);
  const double half = std::sqrt(std::max(0.0, r * r - w.squaredNorm() + along * along));
  // The reward's own position as the line's end: the trial's checks of the same line
  // (Mode B's picks, the approach) then ask exactly the same question.
  return first_visible(*obstacles_, p0, d, from, std::min(along + half, length),
                       field.reward(id).position, kSightTolerance, sight_candidates_);
}

Hit Agent::sighting(const RewardField& field, const Vec3& p0, const Vec3& d, double leg, double r,
                    const std::vector<Hidden>& hidden, bool line_of_sight,
                    const std::vector<RewardId>* among) {
  auto entry = [&](double length, const std::vector<Hidden>& h) {
    return among ? field.first_entry_among(*among, p0, d, length, r, h)
                 : field.first_entry(p0, d, length, r, h);
  };
  if (!obstacles_ || !line_of_sight) return entry(leg, hidden);
  // Rewards in the order the leg enters their balls; each is seen from the first moment of
  // its chord that has a free line to it. A reward entered later than the best moment so
  // far cannot beat it.
  skip_.assign(hidden.begin(), hidden.end());
  Hit best;
  for (;;) {
    const Hit h = entry(std::min(leg, best.t), skip_);
    if (!h || h.t > best.t) break;
    const double u = visible_in_ball(field, p0, d, h.t, leg, r, h.id);
    if (u < best.t || (u == best.t && std::isfinite(u) && h.id < best.id)) {
      best = h;
      best.t = u;
    }
    skip_.push_back({h.id, kInf});  // this reward is done with
  }
  return best;
}

void Agent::gather_hidden(const RewardField& field, const Vec3& p, const Vec3& d, Sensing& sense,
                          std::vector<Hidden>& out) {
  out.clear();
  auto gather = [&](std::vector<RewardId>& ids, double r) {
    const double r2 = r * r;
    std::erase_if(ids, [&](RewardId id) {
      const Vec3 w = field.offset_to(p, id);
      if (w.squaredNorm() > r2) return true;
      const double along = w.dot(d), perp2 = w.squaredNorm() - along * along;
      out.push_back({id, along + std::sqrt(std::max(0.0, r2 - perp2))});
      return false;
    });
  };
  if (!sense.hidden.empty()) gather(sense.hidden, sense.restart_distance);
  if (!sense.passed.empty()) gather(sense.passed, sense.pass_distance);
}

void Agent::release_hidden(Sensing& sense, const std::vector<Hidden>& h, double along) {
  for (const auto& x : h)
    if (along > x.until) {
      std::erase(sense.hidden, x.id);
      std::erase(sense.passed, x.id);
    }
}

void Agent::release_outside(const RewardField& field, const Vec3& p, Sensing& sense) {
  auto release = [&](std::vector<RewardId>& ids, double r) {
    std::erase_if(ids, [&](RewardId id) { return field.offset_to(p, id).squaredNorm() > r * r; });
  };
  if (!sense.hidden.empty()) release(sense.hidden, sense.restart_distance);
  if (!sense.passed.empty()) release(sense.passed, sense.pass_distance);
}

bool Agent::blocked_at_once(int k, const Vec3& p, const Vec3& d) const {
  if (!obstacles_ || k < 0) return false;
  const auto h = obstacles_->first_hit_near(k, p, p + 1e-6 * d);
  return h && !(h->fraction * 1e-6 > 1e-9);
}

MoveResult KinematicAgent::move(AgentState& s, Vec3 d, double length, const RewardField& field,
                                Sensing& sense, double t_limit, Mode mode,
                                std::vector<TrajectoryPoint>* traj) {
  const double speed = speed_;
  const auto& arena = world_.arena;
  MoveResult res;
  double remaining = length;
  int zero_pieces = 0;
  for (std::uint64_t pieces = 1;; ++pieces) {
    // A flight can wrap or reflect millions of times: an interrupt and the log limit act
    // inside it, every 4096 pieces.
    if (pieces % 4096 == 0 && (cancelled() || log_at_limit())) {
      res.end = LegEnd::Stopped;
      return res;
    }
    unsigned axes = 0;
    const double to_wall = distance_to_boundary(world_, s.p, d, &axes);
    const double to_limit = std::max(0.0, (t_limit - s.t) * speed);
    double leg = std::min({remaining, to_wall, to_limit});

    // Each visited reward's restart ball: hidden until the searcher leaves it (r_o >= r_d,
    // so no detection of it can come earlier on this leg).
    gather_hidden(field, s.p, d, sense, hidden_);
    // Obstacles cut the leg where it first runs into one (core/obstacles.hpp).
    bool at_obstacle = false;
    Vec3 normal = Vec3::Zero();
    int hit_obstacle = -1;
    if (obstacles_ && leg > 0 && !approaching_) {
      if (const auto h = obstacles_->first_hit(s.p, s.p + leg * d)) {
        leg = h->fraction * leg;
        at_obstacle = true;
        normal = h->normal;
        hit_obstacle = h->obstacle;
      }
    }
    if (sense.radius > 0) {
      const Hit hit =
          sighting(field, s.p, d, leg, sense.radius, hidden_, world_.search.line_of_sight);
      if (hit) {
        // Rewards left beyond r_o before the detection are released too: the next leg
        // starts from the detection (or from Mode B), perhaps back inside their ball.
        release_hidden(sense, hidden_, hit.t);
        // Pick-ups before the detection point; the detected reward itself (met at the
        // same point when collect_radius = r_d) is Mode B's to approach and collect.
        if (picking_up()) pick_up_along(field, s.p, d, hit.t, s.t, s.distance, speed, hit.id);
        s.p += hit.t * d;
        s.t += hit.t / speed;
        s.distance += hit.t;
        res.executed += hit.t;
        res.displacement += hit.t * d;
        res.end = LegEnd::Detection;
        res.hit = hit;
        if (traj) traj->push_back({s.t, s.p, mode});
        return res;
      }
    }
    release_hidden(sense, hidden_, leg);

    if (picking_up()) pick_up_along(field, s.p, d, leg, s.t, s.distance, speed);
    s.p += leg * d;
    s.t += leg / speed;
    s.distance += leg;
    res.executed += leg;
    res.displacement += leg * d;
    remaining -= leg;
    const bool at_wall = !at_obstacle && leg == to_wall;
    if (at_wall) {
      // Land exactly on the wall, so the next leg starts there and not a hair outside.
      for (int i = 0; i < world_.dimensions; ++i)
        if (axes & (1u << i)) s.p[i] = d[i] > 0 ? arena.max[i] : arena.min[i];
    }
    if (traj && leg > 0) traj->push_back({s.t, s.p, mode});
    if (remaining <= 0) {
      res.end = LegEnd::Completed;
      return res;
    }
    if (!at_obstacle && leg == to_limit) {
      res.end = LegEnd::Stopped;
      s.t = t_limit;  // not a rounding hair short of it
      return res;
    }
    if (at_obstacle) {
      // truncate: the flight ends on the surface. reflect: mirrored on its normal; a
      // searcher wedged where obstacles meet (many reflections in place) stops there.
      zero_pieces = leg > 0 ? 0 : zero_pieces + 1;
      if (arena.boundary == Boundary::Truncate || zero_pieces > 16) {
        res.end = LegEnd::Obstacle;
        res.obstacle = hit_obstacle;
        return res;
      }
      d -= 2 * d.dot(normal) * normal;
      d.normalize();
      continue;
    }
    switch (arena.boundary) {
      case Boundary::Truncate:
        res.end = LegEnd::Boundary;
        return res;
      case Boundary::Reflect:
        for (int i = 0; i < world_.dimensions; ++i)
          if (axes & (1u << i)) d[i] = -d[i];
        break;
      case Boundary::Periodic:
        for (int i = 0; i < world_.dimensions; ++i)
          if (axes & (1u << i)) s.p[i] = d[i] > 0 ? arena.min[i] : arena.max[i];
        if (traj) traj->push_back({s.t, s.p, mode});
        break;
    }
  }
}

}  // namespace levysim

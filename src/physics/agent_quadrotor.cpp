#include "levysim/physics/agent_quadrotor.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

namespace levysim {
namespace {

QuadrotorConfig config_of(const World& w, std::uint64_t seed) {
  QuadrotorConfig c;
  c.battery = w.agent.battery;
  c.attitude_from_imu = w.navigation.attitude == AttitudeSource::Imu;
  c.estimator = w.navigation.estimator;
  c.seed = seed;
  c.vehicle = w.agent.vehicle;
  c.gains = w.agent.gains;
  c.physics_rate = w.agent.physics_rate;
  c.control_rate = w.agent.control_rate;
  if (std::isfinite(w.arena.ground_z)) c.ground_z = w.arena.ground_z;
  // The bodies it can hit. A 2D world's footprints become walls from 1 km below the flight
  // altitude to 1 km above it: the vehicle cannot fly over or under them.
  c.obstacles = obstacle_solids(w);
  if (w.dimensions == 2)
    for (auto& o : c.obstacles) {
      o.center.z() = w.arena.altitude;
      o.size.z() = 2000;
      o.base = w.arena.altitude - 1000;
      o.height = 2000;
    }
  return c;
}

Vec3 physical_start(const World& w, const Vec3& start) {
  Vec3 p = start;
  if (w.dimensions == 2) p.z() = w.arena.altitude;
  return p;
}

}  // namespace

QuadrotorAgent::QuadrotorAgent(const World& w, std::uint64_t seed)
    : QuadrotorAgent(w, seed, w.start, nullptr, {}) {}

QuadrotorAgent::QuadrotorAgent(const World& w, std::uint64_t seed, const Vec3& start,
                               PhysicsWorld& shared, std::function<bool()> sync)
    : QuadrotorAgent(w, seed, start, &shared, std::move(sync)) {}

QuadrotorAgent::QuadrotorAgent(const World& w, std::uint64_t seed, const Vec3& start,
                               PhysicsWorld* shared, std::function<bool()> sync)
    : world_(w),
      sim_(config_of(w, seed), physical_start(w, start), shared, std::move(sync)),
      log_every_(
          std::max(1, static_cast<int>(std::lround(w.agent.physics_rate / w.agent.log_rate)))),
      nav_rng_(seed, Stream::Sensors),
      cos_lost_tilt_(std::cos(w.agent.lost_tilt)) {
  if (w.wind.any()) wind_.emplace(w.wind, seed);
  nav_ = sim_.state();
}

void QuadrotorAgent::update_navigation(const Vec3& wind_W) {
  const BodyState& b = sim_.state();
  const double dt = sim_.dt();
  const auto& nd = world_.navigation;
  const Vec3 p_prev = nav_.p_W;
  nav_ = b;  // rates (and, for ground truth, everything) from the true state
  nav_.q_WB = sim_.estimated_attitude();  // the true one unless navigation.attitude is imu
  if (nd.source == NavSource::GroundTruth) return;
  Vec3 v = b.v_W;
  if (nd.source == NavSource::Odometry) {
    // Velocity measured with white noise and a slowly wandering (random-walk) bias.
    for (int i = 0; i < world_.dimensions; ++i) {
      bias_[i] += nd.bias_walk * std::sqrt(dt) * nav_rng_.normal();
      v[i] += bias_[i] + nd.velocity_noise * nav_rng_.normal();
    }
  } else {
    // Dead reckoning from airspeed: the air mass's motion is invisible.
    for (int i = 0; i < world_.dimensions; ++i) v[i] -= wind_W[i];
  }
  nav_.v_W = v;
  nav_.p_W = p_prev + v * dt;
  // 2D worlds hold altitude on a true height sensor: only x and y are dead-reckoned.
  if (world_.dimensions == 2) {
    nav_.p_W.z() = b.p_W.z();
    nav_.v_W.z() = b.v_W.z();
  }
}

Vec3 QuadrotorAgent::search_position(const Vec3& p) const {
  return world_.dimensions == 2 ? Vec3(p.x(), p.y(), 0.0) : p;
}

void QuadrotorAgent::begin(const AgentState& start, std::vector<TrajectoryPoint>* traj) {
  AgentState s = start;
  s.p = search_position(sim_.state().p_W);
  log(traj, s, Mode::Forage);
}

bool QuadrotorAgent::fail(FailureKind kind, std::string why) {
  const char* head = kind == FailureKind::Crashed           ? "crashed: "
                     : kind == FailureKind::BatteryDepleted ? "battery_depleted: "
                                                            : "lost_control: ";
  failure_ = Failure{kind, head + why, {}};
  return false;
}

namespace {
std::unique_ptr<Agent> make_quadrotor(const World& w, std::uint64_t seed) {
  return std::make_unique<QuadrotorAgent>(w, seed);
}

// A team's vehicles: one Bullet world with the ground, the obstacles (once) and a body per
// member, stepped once all members have applied their forces.
class QuadrotorFleet final : public Fleet {
 public:
  QuadrotorFleet(const World& w, std::function<bool()> sync) : sync_(std::move(sync)) {
    const QuadrotorConfig c = config_of(w, 0);
    world_ = std::make_unique<PhysicsWorld>(c.gravity, c.ground_z);
    if (!c.obstacles.empty()) world_->add_obstacles(c.obstacles);
    dt_ = 1.0 / c.physics_rate;
  }
  std::unique_ptr<Agent> member(const World& w, std::uint64_t seed, int k,
                                const Vec3& start) override {
    auto a = std::make_unique<QuadrotorAgent>(w, seed, start, *world_, sync_);
    if (a->sim().body() != k)
      throw std::logic_error("levysim bug: a fleet's members must be made in index order");
    return a;
  }
  void step() override { world_->step(dt_); }

 private:
  std::function<bool()> sync_;
  std::unique_ptr<PhysicsWorld> world_;
  double dt_ = 0;
};

std::unique_ptr<Fleet> make_quadrotor_fleet(const World& w, std::function<bool()> sync) {
  return std::make_unique<QuadrotorFleet>(w, std::move(sync));
}
}  // namespace

void register_quadrotor_agent() {
  register_agent(AgentType::Quadrotor, make_quadrotor);
  register_fleet(AgentType::Quadrotor, make_quadrotor_fleet);
}

void QuadrotorAgent::log(std::vector<TrajectoryPoint>* traj, const AgentState& s, Mode mode) {
  if (!traj) return;
  last_logged_t_ = s.t;
  const BodyState& b = sim_.state();
  traj->push_back({s.t, world_.dimensions == 2 ? b.p_W : s.p, mode});
  if (samples_)
    samples_->push_back({b.q_WB, b.v_W, sim_.rotor_speeds(), last_error_, nav_.p_W,
                         sim_.estimated_attitude(), sim_.attitude_error()});
}

void QuadrotorAgent::measure_stopped_step(const Reference& ref, bool believed) {
  const BodyState& b = sim_.state();
  if (!b.p_W.allFinite() || !b.q_WB.coeffs().allFinite()) return;
  const double e = sim_.attitude_error();
  sum_attitude_error_ += e;
  max_attitude_error_ = std::max(max_attitude_error_, e);
  const auto& q = b.q_WB;
  min_cos_tilt_ = std::min(min_cos_tilt_, 1 - 2 * (q.x() * q.x() + q.y() * q.y()));
  const double err = ((believed ? nav_.p_W : b.p_W) - ref.p).norm();
  last_error_ = err;
  sum_error_ += err;
  max_error_ = std::max(max_error_, err);
}

bool QuadrotorAgent::healthy(const Reference& ref, bool believed) {
  const BodyState& b = sim_.state();
  const auto& a = world_.agent;
  // Attitude error, every step: the estimator's (0 on ground truth).
  {
    const double e = sim_.attitude_error();
    sum_attitude_error_ += e;
    max_attitude_error_ = std::max(max_attitude_error_, e);
  }
  if (sim_.diverged()) {
    return fail(FailureKind::LostControl, "the controller asked for a non-finite force or torque");
  }
  if (!b.p_W.allFinite() || !b.v_W.allFinite() || !b.omega_B.allFinite() ||
      !b.q_WB.coeffs().allFinite()) {
    return fail(FailureKind::LostControl, "the state is not finite");
  }
  // Vehicles of a team that touch all crash, at any speed (rotors meet): checked before
  // the vehicle's own limits, so that a touch is never reported as a tilt or a fall. The
  // others are told by the trial, from `touched`.
  if (const auto hits = sim_.vehicle_impacts(); !hits.empty()) {
    fail(FailureKind::Crashed,
         fmt::format("hit member {} at {:.2f} m/s", hits[0].other, hits[0].speed));
    for (const auto& h : hits) failure_.touched.push_back({h.other, h.speed});
    return false;
  }
  // cos(tilt) is the world-z component of body z: 1 - 2 (qx^2 + qy^2).
  const auto& q = b.q_WB;
  const double cos_tilt = 1 - 2 * (q.x() * q.x() + q.y() * q.y());
  min_cos_tilt_ = std::min(min_cos_tilt_, cos_tilt);
  if (cos_tilt < cos_lost_tilt_) {
    return fail(FailureKind::LostControl,
                fmt::format("tilted {:.0f} degrees",
                            std::acos(std::clamp(cos_tilt, -1.0, 1.0)) * 180 / M_PI));
  }
  if (b.omega_B.norm() > a.lost_rate) {
    return fail(FailureKind::LostControl,
                fmt::format("spinning at {:.0f} rad/s", b.omega_B.norm()));
  }
  // Tracking error as the controller sees it: against the believed position when the
  // leg is flown on navigation (the navigation error is reported on its own).
  const double err = ((believed ? nav_.p_W : b.p_W) - ref.p).norm();
  last_error_ = err;
  sum_error_ += err;
  max_error_ = std::max(max_error_, err);
  if (err > a.lost_distance) {
    return fail(FailureKind::LostControl, fmt::format("{:.3g} m from its reference", err));
  }
  for (int i = 0; i < world_.dimensions; ++i)
    if (b.p_W[i] < world_.arena.min[i] - a.lost_distance ||
        b.p_W[i] > world_.arena.max[i] + a.lost_distance) {
      return fail(FailureKind::LostControl, "left the arena");
    }
  // An impact is judged by the speed into the ground before contact (the contact step
  // has already removed it from the state); sliding along the ground is no crash.
  if (sim_.touching_ground() && sim_.descent_before_step() > a.crash_speed) {
    return fail(FailureKind::Crashed,
                fmt::format("hit the ground descending at {:.2f} m/s", sim_.descent_before_step()));
  }
  // Touching an obstacle is judged the same way, on the speed into its surface.
  if (const auto hit = sim_.obstacle_impact(); hit && hit->speed > a.crash_speed) {
    const std::size_t k = static_cast<std::size_t>(hit->obstacle);
    return fail(FailureKind::Crashed, fmt::format("hit {} at {:.2f} m/s",
                                                  sim_.config().obstacles.at(k).name, hit->speed));
  }
  // An empty battery ends the search where it is: the energy budget is spent. Checked
  // last, so a vehicle that crashes or loses control on the same step says so.
  if (sim_.battery_depleted()) return fail(FailureKind::BatteryDepleted, sim_.battery()->why());
  return true;
}

template <class Stop>
QuadrotorAgent::LegOutcome QuadrotorAgent::fly_leg(AgentState& s, const Vec3& d, double L,
                                                   double t_limit, Mode mode,
                                                   std::vector<TrajectoryPoint>* traj, Stop&& stop,
                                                   bool truth, double cruise) {
  const bool believed = !truth && world_.navigation.source != NavSource::GroundTruth;
  const BodyState& b = believed ? nav_ : sim_.state();
  // Re-planned from where the vehicle is, keeping the speed it has along the leg; 2D legs
  // hold the flight altitude exactly.
  Vec3 p0 = b.p_W;
  if (world_.dimensions == 2) p0.z() = world_.arena.altitude;
  // A careful leg (cruise given) starts its reference no faster than that: the vehicle
  // brakes from where it is, instead of the reference easing down over a metre.
  const double v_along = std::max(0.0, b.v_W.dot(d));
  const LegReference leg(p0, d, L, cruise > 0 ? std::min(v_along, cruise) : v_along,
                         cruise > 0 ? cruise : world_.search.speed, world_.agent.acceleration);
  if (world_.agent.yaw == YawMode::Along && std::hypot(d.x(), d.y()) > 0.1)
    yaw_ = std::atan2(d.y(), d.x());
  const double t0 = sim_.time();
  for (;;) {
    // An interrupt (Ctrl-C) ends the leg within about a simulated second; the trial
    // then reports `interrupted`.
    if (s.t >= t_limit || (sim_.steps() % 1024 == 0 && (cancelled() || log_at_limit())))
      return LegOutcome::Stopped;
    const double tau = sim_.time() - t0;
    const Reference ref = leg.at(tau, yaw_);
    const Vec3 prev = s.p;
    const Vec3 wind = wind_ ? wind_->step(sim_.time(), sim_.dt()) : Vec3::Zero();
    sim_.step(ref, wind, believed ? &nav_ : nullptr);
    if (sim_.halted()) {
      // The team's trial ended before this step: the vehicle ends where it is, with a row
      // there (unless its last row is already at this time).
      if (last_logged_t_ != s.t) log(traj, s, mode);
      return LegOutcome::Stopped;
    }
    update_navigation(wind);
    nav_error_sum_ += (nav_.p_W - sim_.state().p_W).norm();
    s.t = sim_.time();
    s.p = search_position(sim_.state().p_W);
    const double step_len = (s.p - prev).norm();
    s.distance += step_len;
    // Pick-ups on this step's segment; a reward detected on it (met at the same point when
    // collect_radius = r_d) is Mode B's to approach and collect, as for the exact searcher.
    // A step that did not move (a vehicle at rest, on its first step) picks up what is
    // within reach of where it stands.
    auto pick_ups = [&] {
      if (picking_up() && field_)
        pick_up_along(*field_, prev, step_len > 0 ? Vec3((s.p - prev) / step_len) : Vec3::UnitX(),
                      step_len, s.t - sim_.dt(), s.distance - step_len,
                      step_len > 0 ? step_len / sim_.dt() : 1.0, step_hit_);
    };
    // In a team: the trial stopped at this step, or the target was collected by another.
    // The step was flown: it counts in the metrics, as every other step does, and its
    // pick-ups are made (the trial takes none after its stop).
    if (aborted()) {
      measure_stopped_step(ref, believed);
      step_hit_ = kNone;
      pick_ups();
      log(traj, s, mode);
      return LegOutcome::Stopped;
    }
    if (!healthy(ref, believed)) {
      log(traj, s, mode);
      return LegOutcome::Failed;
    }
    step_hit_ = kNone;
    const bool stopping = stop(prev, s.p);
    pick_ups();
    if (stopping) {
      log(traj, s, mode);
      return LegOutcome::Interrupted;
    }
    const bool done = tau + sim_.dt() >= leg.duration();
    if (done || sim_.steps() % log_every_ == 0) log(traj, s, mode);
    if (done) return LegOutcome::Done;
  }
}

MoveResult QuadrotorAgent::move(AgentState& s, Vec3 d, double length, const RewardField& field,
                                Sensing& sense, double t_limit, Mode mode,
                                std::vector<TrajectoryPoint>* traj) {
  field_ = &field;
  MoveResult res;
  const double start_distance = s.distance;
  const Vec3 true_start = s.p, believed_start = believed_search_position();
  auto finish = [&](LegEnd e) {
    res.end = e;
    res.executed = s.distance - start_distance;
    res.displacement = s.p - true_start;
    res.believed = believed_search_position() - believed_start;
    return res;
  };
  double remaining = length;
  int zero_legs = 0;
  for (;;) {
    // Walls are sensed, like rewards, relative to the vehicle: the leg to a wall is
    // measured from the true position whatever navigation believes.
    unsigned axes = 0;
    const double to_wall = distance_to_boundary(world_, s.p, d, &axes);
    double L = std::min(remaining, to_wall);
    // So are obstacles (range sensing): the leg stops where the body would come within
    // obstacle_margin of one.
    std::optional<ClearanceHit> cut;
    if (obstacles_) {
      cut = clearance_cut(*obstacles_, s.p, d, L, clearance(), kClearanceTolerance, near_);
      if (cut) L = cut->t;
    }
    if (cut && !(L > 0)) {
      // Nowhere to go along d: truncate ends the flight here; reflect turns on the normal
      // (a vehicle wedged where obstacles meet stops after 16 turns in place).
      if (world_.arena.boundary == Boundary::Truncate || ++zero_legs > 16) {
        res.obstacle = cut->obstacle;
        return finish(LegEnd::Obstacle);
      }
      d -= 2 * d.dot(cut->normal) * cut->normal;
      d.normalize();
      continue;
    }
    // Sensing on every physics step's true segment. The rewards within r_d + 1 m of the
    // planned leg are gathered once; while the vehicle stays within 1 m of that segment
    // (checked every step) they are the only ones its step can reach, so testing them is
    // exact. Off the leg, or with many candidates (inside a cluster), the grid is asked.
    constexpr double kMargin = 1.0;
    const Vec3 leg_start = s.p;
    const double leg_len = std::isfinite(L) ? L : 0.0;
    bool cached = false;
    if (sense.radius > 0) {
      field.near_segment(leg_start, d, leg_len, sense.radius + kMargin, candidates_);
      cached = candidates_.size() <= 64;
    }
    auto near_leg = [&](const Vec3& p) {
      const Vec3 w = p - leg_start;
      const double t = std::clamp(w.dot(d), 0.0, leg_len);
      return (w - t * d).squaredNorm() < kMargin * kMargin;
    };
    auto detect = [&](const Vec3& a, const Vec3& b) {
      if (sense.radius <= 0) return false;
      const Vec3 step = b - a;
      const double len = step.norm();
      if (!(len > 0)) return false;
      const Vec3 u = step / len;
      gather_hidden(field, a, u, sense, hidden_);
      // Among obstacles, with line of sight: the first moment on the step a reward is both
      // within r_d and visible (Agent::sighting, as for the idealized searcher).
      const bool among = cached && near_leg(a) && near_leg(b);
      const Hit hit = obstacles_ && world_.search.line_of_sight
                          ? sighting(field, a, u, len, sense.radius, hidden_, true,
                                     among ? &candidates_ : nullptr)
                      : among
                          ? field.first_entry_among(candidates_, a, u, len, sense.radius, hidden_)
                          : field.first_entry(a, u, len, sense.radius, hidden_);
      if (hit) res.hit = hit, step_hit_ = hit.id;
      return static_cast<bool>(hit);
    };
    bool left = false;
    auto stop = [&](const Vec3& a, const Vec3& b) {
      if (detect(a, b)) return true;
      // A drifting vehicle can meet the true wall before its believed leg ends.
      for (int i = 0; i < world_.dimensions; ++i)
        if (b[i] < world_.arena.min[i] - 0.1 || b[i] > world_.arena.max[i] + 0.1) {
          left = true;
          axes = 1u << i;
          return true;
        }
      return false;
    };
    const LegOutcome out = fly_leg(s, d, L, t_limit, mode, traj, stop);
    res.executed = s.distance - start_distance;
    switch (out) {
      case LegOutcome::Interrupted:
        if (!left) return finish(LegEnd::Detection);
        {
          // Past the true wall (drift can carry a vehicle there): the wall is sensed, so
          // fly back, on relative sensing, to 0.5 m inside it before anything else.
          Vec3 in = s.p;
          for (int i = 0; i < world_.dimensions; ++i)
            in[i] = std::clamp(in[i], world_.arena.min[i] + 0.5, world_.arena.max[i] - 0.5);
          auto back = [&](const Vec3&, const Vec3& now) { return (in - now).norm() < 0.1; };
          const Vec3 to = in - s.p;
          const LegOutcome r =
              fly_leg(s, to.normalized(), to.norm(), t_limit, mode, traj, back, true);
          if (r == LegOutcome::Failed) return finish(LegEnd::Failed);
          if (r == LegOutcome::Stopped) return finish(LegEnd::Stopped);
        }
        if (world_.arena.boundary == Boundary::Truncate) return finish(LegEnd::Boundary);
        for (int i = 0; i < world_.dimensions; ++i)
          if (axes & (1u << i)) d[i] = -d[i];
        continue;
      case LegOutcome::Stopped:
        return finish(LegEnd::Stopped);
      case LegOutcome::Failed:
        return finish(LegEnd::Failed);
      case LegOutcome::Done:
        break;
    }
    if (cut) {
      remaining -= L;
      zero_legs = 0;
      if (world_.arena.boundary == Boundary::Truncate) {
        res.obstacle = cut->obstacle;
        return finish(LegEnd::Obstacle);
      }
      d -= 2 * d.dot(cut->normal) * cut->normal;
      d.normalize();
      continue;
    }
    const bool at_wall = to_wall < remaining;
    remaining -= L;
    if (!at_wall) return finish(LegEnd::Completed);
    if (world_.arena.boundary == Boundary::Truncate || axes == 0) return finish(LegEnd::Boundary);
    for (int i = 0; i < world_.dimensions; ++i)
      if (axes & (1u << i)) d[i] = -d[i];
  }
}

bool QuadrotorAgent::blocked_at_once(int, const Vec3& p, const Vec3& d) const {
  // Any obstacle the vehicle keeps clear of, not only the one it stopped at: it may stand
  // near several.
  return obstacles_ &&
         clearance_cut(*obstacles_, p, d, 0.0, clearance(), kClearanceTolerance, near_);
}

MoveResult QuadrotorAgent::approach(AgentState& s, const Vec3& offset, double radius,
                                    const RewardField& field, Sensing& sense, double t_limit,
                                    std::vector<TrajectoryPoint>* traj) {
  field_ = &field;
  MoveResult res;
  // A flown vehicle cannot stop on a point: it is there within collect_radius (the
  // non-destructive visit asks for 0).
  radius = std::max(radius, world_.search.collect_radius);
  const Vec3 target = s.p + offset;
  const double start_distance = s.distance;
  const double t_start = s.t;
  auto reached = [&](const Vec3&, const Vec3& now) {
    // The restart rule follows the flown path in Mode B too.
    release_outside(field, now, sense);
    return (target - now).norm() <= radius;
  };
  // The line to the reward is free, but the body (carrying the last leg's momentum, off the
  // line by its tracking error) may pass closer to an obstacle than its radius: an approach
  // whose line does not keep the legs' clearance (collision_radius + obstacle_margin) is
  // flown at half crash_speed, so a touch on the way is no crash (the body slides along the
  // surface). A forest trial crashed at 2 m/s on a line 0.16 m clear of a trunk.
  double careful = 0;  // m/s; 0: not careful, at search.speed
  if (obstacles_ && offset.norm() > 0 &&
      clearance_cut(*obstacles_, s.p, offset.normalized(), offset.norm(), clearance(),
                    kClearanceTolerance, near_))
    careful = std::min(world_.search.speed, 0.5 * world_.agent.crash_speed);
  const double cruise = careful > 0 ? careful : world_.search.speed;
  // Fly at the reward; if the leg ends with it still out of reach (tracking error),
  // plan again from where the vehicle is, for at most 5 s.
  while ((target - s.p).norm() > radius) {
    const Vec3 to = target - s.p;
    // Relative sensing: the reward's position relative to the vehicle does not drift.
    const LegOutcome out = fly_leg(s, to.normalized(), to.norm(), t_limit, Mode::Collect, traj,
                                   reached, true, careful);
    res.executed = s.distance - start_distance;
    if (out == LegOutcome::Stopped) return res.end = LegEnd::Stopped, res;
    if (out == LegOutcome::Failed) return res.end = LegEnd::Failed, res;
    if (out == LegOutcome::Interrupted) break;
    if (s.t - t_start > 5.0 + to.norm() / cruise) {
      fail(FailureKind::LostControl, "could not reach a reward within 5 s of its planned arrival");
      return res.end = LegEnd::Failed, res;
    }
  }
  res.end = LegEnd::Completed;
  return res;
}

QuadrotorMetrics QuadrotorAgent::metrics() const {
  QuadrotorMetrics m;
  m.energy = sim_.energy();
  m.physics_steps = sim_.steps();
  m.mean_tracking_error =
      m.physics_steps > 0 ? sum_error_ / static_cast<double>(m.physics_steps) : 0;
  m.max_tracking_error = max_error_;
  m.max_tilt = std::acos(std::clamp(min_cos_tilt_, -1.0, 1.0));
  m.mean_navigation_error =
      m.physics_steps > 0 ? nav_error_sum_ / static_cast<double>(m.physics_steps) : 0;
  m.attitude_estimated = world_.navigation.attitude == AttitudeSource::Imu;
  m.mean_attitude_error =
      m.physics_steps > 0 ? sum_attitude_error_ / static_cast<double>(m.physics_steps) : 0;
  m.max_attitude_error = max_attitude_error_;
  if (const auto& bat = sim_.battery()) {
    m.battery = true;
    m.electrical_energy = bat->energy();
    m.remaining_charge = bat->state_of_charge();
    m.battery_voltage = bat->voltage();
  }
  return m;
}

}  // namespace levysim

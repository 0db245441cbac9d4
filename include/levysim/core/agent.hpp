#pragma once
/// @file agent.hpp
/// What carries the searcher, as the trial sees it: the Agent interface, the types every
/// agent shares (modes, move results, sensing, trajectory rows, vehicle samples), and the
/// registry that makes an agent for a world's `agent.type`. The idealized searcher
/// (agent_kinematic.hpp) is built in; the quadrotor (physics/agent_quadrotor.hpp) is added
/// by register_quadrotor_agent() when the physics layer is linked.

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "levysim/core/rewards.hpp"
#include "levysim/core/world.hpp"

namespace levysim {

/// m: along a flight, a detection behind obstacles comes at most this far after the first
/// moment the reward is both within r_d and visible.
inline constexpr double kSightTolerance = 1e-9;

enum class Mode { Forage, Collect };
const char* to_string(Mode m);

/// How a straight move ended.
enum class LegEnd {
  Completed,  ///< the commanded length was flown
  Detection,  ///< a reward came within the sensing radius
  Boundary,   ///< a truncate wall cut it
  Stopped,    ///< the trial's time limit cut it
  Failed,     ///< the vehicle lost control or crashed (see Agent::failure)
  Obstacle,   ///< an obstacle cut it (truncate), or it was wedged among obstacles (reflect)
};
const char* to_string(LegEnd e);

/// One row of trajectory.csv: a vertex of the flown polyline. Two consecutive vertices
/// with the same t and different positions mark a periodic wrap (no line between them).
struct TrajectoryPoint {
  double t;                ///< s
  Vec3 p;                  ///< m
  Mode mode;               ///< the mode in which the searcher travelled to this vertex
  std::int32_t agent = 0;  ///< the team member (0 for a single searcher)
};

/// The agent's changing state.
struct AgentState {
  Vec3 p = Vec3::Zero();  ///< position, m
  double t = 0;           ///< s
  double distance = 0;    ///< m travelled
};

/// What a move senses for. radius <= 0: no detection (Mode B approaches); the hidden list
/// is kept up to date either way.
struct Sensing {
  double radius = 0;  ///< m (r_d)
  /// NDF: visited rewards not yet left behind. Each is undetectable until the searcher
  /// has been farther than restart_distance from it; then it leaves this list.
  std::vector<RewardId> hidden;
  double restart_distance = 0;  ///< m (r_o)
  /// With obstacles and `search.line_of_sight: false`: rewards detected (within r_d,
  /// seen through obstacles) whose straight approach was blocked. Each is undetectable
  /// until the searcher has been farther than pass_distance (r_d) from it. Never shares an
  /// id with `hidden`.
  std::vector<RewardId> passed;
  double pass_distance = 0;  ///< m (r_d, also while radius is 0 in Mode B)
};

struct MoveResult {
  LegEnd end = LegEnd::Completed;
  double executed = 0;               ///< m flown
  Hit hit;                           ///< the detection, with end == Detection
  Vec3 displacement = Vec3::Zero();  ///< true ground displacement, m (unwrapped)
  Vec3 believed = Vec3::Zero();      ///< displacement in the searcher's own frame, m
  int obstacle = -1;                 ///< with end == Obstacle: the obstacle it stopped at
};

/// Distance from p along the unit vector d to the arena boundary (+inf if d never
/// leaves it). `axes` receives a bit per axis whose wall is reached there.
inline double distance_to_boundary(const World& w, const Vec3& p, const Vec3& d,
                                   unsigned* axes = nullptr) {
  double best = kInf;
  unsigned mask = 0;
  for (int i = 0; i < w.dimensions; ++i) {
    double t = kInf;
    if (d[i] > 0)
      t = (w.arena.max[i] - p[i]) / d[i];
    else if (d[i] < 0)
      t = (w.arena.min[i] - p[i]) / d[i];
    t = std::max(t, 0.0);
    if (t < best)
      best = t, mask = 1u << i;
    else if (t == best && t < kInf)
      mask |= 1u << i;
  }
  if (axes) *axes = mask;
  return best;
}

/// A reward that came within the pick-up radius on the way (`search.collect: path`): where
/// and when the searcher first came within that radius of it.
struct Pickup {
  RewardId id;
  double t;         ///< s
  Vec3 p;           ///< searcher position, m
  double distance;  ///< m travelled by then
};

/// Why a vehicle's move failed: the trial's status follows the kind.
enum class FailureKind {
  None,
  LostControl,      ///< tilt, spin, tracking error, non-finite state, left the arena
  Crashed,          ///< hit something faster than agent.crash_speed
  BatteryDepleted,  ///< the battery ran out (agent.battery): the energy budget is spent
};
struct Failure {
  FailureKind kind = FailureKind::None;
  std::string message;  ///< "lost_control: tilted 95 degrees", "crashed: ..." (summary.json)
  /// In a team of flown vehicles: the members this one touched (all of them crashed),
  /// with each one's closing speed just before the step (m/s).
  struct Touch {
    int member;
    double speed;
  };
  std::vector<Touch> touched;
};

/// A flown vehicle's state at one trajectory row (trajectory.csv's vehicle columns).
struct VehicleSample {
  Eigen::Quaterniond q_WB;
  Vec3 v_W;
  Vec4 rotor_speeds;      ///< rad/s
  double tracking_error;  ///< m, |p - p_ref| at this row
  Vec3 believed_W;        ///< m, where the controller believes the vehicle is
  Eigen::Quaterniond estimated_q_WB = Eigen::Quaterniond::Identity();  ///< the estimator's
  double attitude_error = 0;  ///< rad, between the estimated and the true attitude
};

/// A flown vehicle's totals over a trial (summary.json's `vehicle`).
struct QuadrotorMetrics {
  double energy = 0;               ///< J, rotor mechanical work
  double mean_tracking_error = 0;  ///< m, |p - p_ref| over physics steps
  double max_tracking_error = 0;   ///< m
  double max_tilt = 0;             ///< rad
  std::int64_t physics_steps = 0;
  double mean_navigation_error = 0;  ///< m, |believed - true| over physics steps
  bool attitude_estimated = false;   ///< navigation.attitude is imu
  double mean_attitude_error = 0;    ///< rad, estimated against true, over physics steps
  double max_attitude_error = 0;     ///< rad
  bool battery = false;              ///< agent.battery is set; then:
  double electrical_energy = 0;      ///< J delivered by the battery
  double remaining_charge = 1;       ///< state of charge at the end, fraction
  double battery_voltage = 0;        ///< V under the last load
};

/// What carries the searcher: the exact point (KinematicAgent) or a flown vehicle
/// (QuadrotorAgent, physics/agent_quadrotor.hpp). The trial drives any agent through this
/// interface only.
class Agent {
 public:
  virtual ~Agent() = default;

  /// Moves from s.p along unit d for `length` m (may be +inf) or until the time
  /// `t_limit` (s), sensing as asked; reflect mirrors d, periodic wraps s.p. Appends
  /// vertices to `trajectory` when it is not null. A reward leaves `sense.hidden` once
  /// the searcher is farther than r_o from it.
  virtual MoveResult move(AgentState& s, Vec3 d, double length, const RewardField& field,
                          Sensing& sense, double t_limit, Mode mode,
                          std::vector<TrajectoryPoint>* trajectory) = 0;

  /// Mode B: goes towards the point s.p + offset until it is within `radius` of it,
  /// sensing nothing, but releasing from `sense.hidden` every reward whose r_o ball the
  /// path leaves.
  virtual MoveResult approach(AgentState& s, const Vec3& offset, double radius,
                              const RewardField& field, Sensing& sense, double t_limit,
                              std::vector<TrajectoryPoint>* trajectory) = 0;

  /// Why the last Failed move failed.
  virtual Failure failure() const { return {}; }

  /// Called once before the first move: logs the start row (the vehicle's, for a vehicle).
  virtual void begin(const AgentState& s, std::vector<TrajectoryPoint>* trajectory) {
    if (trajectory) trajectory->push_back({s.t, s.p, Mode::Forage});
  }

  /// Mode A: one flight of the policy, commanded as unit direction d and length (m, may
  /// be +inf) at the search speed. The agent flies it as it can (the idealized searcher
  /// adds its drift; a vehicle its wind); `believed` in the result is the displacement
  /// the searcher thinks it made. By default: move() in Mode::Forage.
  virtual MoveResult forage(AgentState& s, const Vec3& d, double length, const RewardField& field,
                            Sensing& sense, double t_limit,
                            std::vector<TrajectoryPoint>* trajectory) {
    return move(s, d, length, field, sense, t_limit, Mode::Forage, trajectory);
  }

  /// A flown vehicle keeps one VehicleSample per trajectory row here (null: none). The
  /// idealized searcher has no vehicle and ignores it.
  virtual void set_vehicle_log(std::vector<VehicleSample>* /*log*/) {}
  /// The vehicle's totals at the end of a trial; none for the idealized searcher.
  virtual std::optional<QuadrotorMetrics> vehicle_metrics() const { return std::nullopt; }

  /// Every move and approach from now on reports, through `sink` and in the order they
  /// are met, the alive rewards whose ball of `radius` its path enters (the sink may
  /// remove them from the field; removed ones are not reported). radius <= 0: none.
  void set_pickup(double radius, std::function<void(const Pickup&)> sink) {
    pickup_radius_ = radius;
    pickup_ = std::move(sink);
  }

  /// The world's obstacles (null: none), owned by the trial: moves stop at them or reflect
  /// off them, and with line of sight a reward is detected only while the line to it is
  /// free.
  void set_obstacles(const ObstacleQuery* obstacles) { obstacles_ = obstacles; }

  /// True when a flight from p along the unit vector d would end at once at obstacle k,
  /// where the last move stopped (MoveResult::obstacle): under truncate the policy draws
  /// such a direction again. The idealized searcher: d runs into the surface it stands on
  /// (within 1e-9 m). A flown vehicle: d takes it closer to an obstacle it keeps clear of.
  virtual bool blocked_at_once(int k, const Vec3& p, const Vec3& d) const;
  /// True when the agent may stand near an obstacle after any move, not only after one
  /// that ended at it (a flown vehicle keeping clearance, after an approach or a flight
  /// stopped close by): then every new direction is checked with blocked_at_once.
  virtual bool keeps_clearance() const { return false; }

  /// Moves end early (LegEnd::Stopped, before t_limit) once `cancel` is raised, checked
  /// within moves too: one flight can wrap or reflect for a very long time.
  void set_cancel(const std::atomic<bool>* cancel) { cancel_ = cancel; }
  /// Called within moves too (every 4096 pieces of a flight, every 1024 physics steps):
  /// the trial hands the rows logged so far to its sink there, and answers true when the
  /// logs have reached their limit (the move then ends Stopped).
  void set_log_check(std::function<bool()> check) { log_check_ = std::move(check); }
  /// A flown vehicle of a team asks this after every physics step: true ends the move
  /// there, LegEnd::Stopped (the trial stopped, or another member collected the target of
  /// this approach). The idealized searcher's moves are never flown in steps and ignore it.
  void set_abort(std::function<bool()> abort) { abort_ = std::move(abort); }

 protected:
  bool aborted() const { return abort_ && abort_(); }
  bool cancelled() const { return cancel_ && cancel_->load(std::memory_order_relaxed); }
  bool log_at_limit() { return log_check_ && log_check_(); }
  const std::atomic<bool>* cancel_ = nullptr;
  const ObstacleQuery* obstacles_ = nullptr;
  /// Reports the pick-ups along the straight segment p0 + u d, u in [0, length], flown
  /// from time t0 and distance dist0 at `speed` (m/s): ordered by the entry point
  /// u_in = max(0, along - sqrt(r^2 - perp^2)), ties by id.
  void pick_up_along(const RewardField& field, const Vec3& p0, const Vec3& d, double length,
                     double t0, double dist0, double speed, RewardId except = kNone);
  bool picking_up() const { return pickup_radius_ > 0; }
  /// The first detection along the segment p0 + u d, u in [0, length] (d a unit vector):
  /// the first reward entering radius r (RewardField::first_entry, `hidden` not before
  /// their `until`), or, with obstacles and line of sight, the first moment one is both
  /// within r and visible (first_visible, to kSightTolerance).
  /// `among`, when given, holds every reward the segment can reach (first_entry_among).
  Hit sighting(const RewardField& field, const Vec3& p0, const Vec3& d, double length, double r,
               const std::vector<Hidden>& hidden, bool line_of_sight,
               const std::vector<RewardId>* among = nullptr);
  /// Among obstacles: the first u in [from, min(length, where the segment p0 + u d leaves
  /// reward id's ball of radius r)] from which the line to the reward is free
  /// (first_visible, to kSightTolerance); +inf when there is none.
  double visible_in_ball(const RewardField& field, const Vec3& p0, const Vec3& d, double from,
                         double length, double r, RewardId id);
  /// Fills `out` with the rewards of sense.hidden (ball r_o) and sense.passed (ball pass_distance)
  /// with the distance along the segment from p along unit d at which the searcher leaves
  /// each ball, and drops from `sense` those it is already outside of.
  static void gather_hidden(const RewardField& field, const Vec3& p, const Vec3& d, Sensing& sense,
                            std::vector<Hidden>& out);
  /// Drops from `sense` every reward of `h` whose ball the segment left before `along` m.
  static void release_hidden(Sensing& sense, const std::vector<Hidden>& h, double along);
  /// Drops from `sense` every reward whose ball does not hold the point p.
  static void release_outside(const RewardField& field, const Vec3& p, Sensing& sense);

 private:
  std::function<bool()> log_check_;
  std::function<bool()> abort_;
  double pickup_radius_ = 0;
  std::function<void(const Pickup&)> pickup_;
  std::vector<std::pair<double, RewardId>> order_;
  std::vector<Hidden> skip_;  // sighting's scratch
  std::vector<int> sight_candidates_;
};

/// Makes the agent for a validated world; `seed` is the trial's (an agent's own random
/// streams derive from it).
using AgentFactory = std::unique_ptr<Agent> (*)(const World& world, std::uint64_t seed);

/// Registers the factory for an agent type (AgentType::Kinematic is built in). Call it
/// before running trials; it is safe to call from several threads, and again (the last
/// call wins).
void register_agent(AgentType type, AgentFactory make);
/// True when trials of this agent type can run in this build.
bool agent_available(AgentType type);
/// The agent for world.agent.type. Throws std::invalid_argument when that type is not
/// registered (validate() reports it first, at the key agent.type).
std::unique_ptr<Agent> make_agent(const World& world, std::uint64_t seed);

/// The vehicles of one team in one physical world (every member of a team of quadrotors
/// is a rigid body in one Bullet world, so that they can touch). The trial makes the
/// members' agents through it, in index order, and flies them in lockstep: each member's
/// physics step hands over to `sync` (given to the factory) between applying its forces and
/// reading its new state; the trial calls step() once all have.
class Fleet {
 public:
  virtual ~Fleet() = default;
  /// Member k's agent (k = 0, 1, ... in order), flying `member_world` (the world with the
  /// member's own search keys) from `start` (m, search coordinates), drawing from `seed`.
  virtual std::unique_ptr<Agent> member(const World& member_world, std::uint64_t seed, int k,
                                        const Vec3& start) = 0;
  /// Advances every body one physics step.
  virtual void step() = 0;
};
/// Makes the fleet for a validated world with team.size > 1; `sync` waits for the common
/// step (true: taken; false: the trial ended, no step was taken).
using FleetFactory = std::unique_ptr<Fleet> (*)(const World& world, std::function<bool()> sync);
/// Registers the fleet for an agent type whose members share one physical world (the
/// quadrotor). Types without a fleet fly teams as independent agents (the idealized
/// searcher, event by event).
void register_fleet(AgentType type, FleetFactory make);
/// True when teams of this agent type fly as a fleet in this build.
bool fleet_available(AgentType type);
/// The fleet for world.agent.type, or null when that type has none.
std::unique_ptr<Fleet> make_fleet(const World& world, std::function<bool()> sync);

}  // namespace levysim

#pragma once
/// @file agent_kinematic.hpp
/// The idealized searcher: a point that moves on exact straight segments at constant
/// speed (time = distance / speed), with no time step. Walls follow the arena's boundary
/// rule; sensing is continuous along every segment.

#include <algorithm>
#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include "levysim/rewards.hpp"
#include "levysim/world.hpp"

namespace levysim {

enum class Mode { Forage, Collect };
const char* to_string(Mode m);

/// How a straight move ended.
enum class LegEnd {
  Completed,  ///< the commanded length was flown
  Detection,  ///< a reward came within the sensing radius
  Boundary,   ///< a truncate wall cut it
  Stopped,    ///< the trial's time limit cut it
  Failed,     ///< the vehicle lost control or crashed (see Agent::failure)
};
const char* to_string(LegEnd e);

/// One row of trajectory.csv: a vertex of the flown polyline. Two consecutive vertices
/// with the same t and different positions mark a periodic wrap (no line between them).
struct TrajectoryPoint {
  double t;   ///< s
  Vec3 p;     ///< m
  Mode mode;  ///< the mode in which the searcher travelled to this vertex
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
};

struct MoveResult {
  LegEnd end = LegEnd::Completed;
  double executed = 0;               ///< m flown
  Hit hit;                           ///< the detection, with end == Detection
  Vec3 displacement = Vec3::Zero();  ///< true ground displacement, m (unwrapped)
  Vec3 believed = Vec3::Zero();      ///< displacement in the searcher's own frame, m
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

/// What carries the searcher: the exact point (KinematicAgent) or a flown vehicle
/// (QuadrotorAgent, agent_quadrotor.hpp). The trial drives either through this.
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

  /// Why the last Failed move failed ("crashed: ...", "lost_control: ...").
  virtual std::string failure() const { return {}; }

  /// Every move and approach from now on reports, through `sink` and in the order they
  /// are met, the alive rewards whose ball of `radius` its path enters (the sink may
  /// remove them from the field; removed ones are not reported). radius <= 0: none.
  void set_pickup(double radius, std::function<void(const Pickup&)> sink) {
    pickup_radius_ = radius;
    pickup_ = std::move(sink);
  }

  /// Moves end early (LegEnd::Stopped, before t_limit) once `cancel` is raised, checked
  /// within moves too: one flight can wrap or reflect for a very long time.
  void set_cancel(const std::atomic<bool>* cancel) { cancel_ = cancel; }
  /// Called within moves too (every 4096 pieces of a flight, every 1024 physics steps):
  /// the trial hands the rows logged so far to its sink there, and answers true when the
  /// logs have reached their limit (the move then ends Stopped).
  void set_log_check(std::function<bool()> check) { log_check_ = std::move(check); }

 protected:
  bool cancelled() const { return cancel_ && cancel_->load(std::memory_order_relaxed); }
  bool log_at_limit() { return log_check_ && log_check_(); }
  const std::atomic<bool>* cancel_ = nullptr;
  /// Reports the pick-ups along the straight segment p0 + u d, u in [0, length], flown
  /// from time t0 and distance dist0 at `speed` (m/s): ordered by the entry point
  /// u_in = max(0, along - sqrt(r^2 - perp^2)), ties by id.
  void pick_up_along(const RewardField& field, const Vec3& p0, const Vec3& d, double length,
                     double t0, double dist0, double speed, RewardId except = kNone);
  bool picking_up() const { return pickup_radius_ > 0; }

 private:
  std::function<bool()> log_check_;
  double pickup_radius_ = 0;
  std::function<void(const Pickup&)> pickup_;
  std::vector<std::pair<double, RewardId>> order_;
};

class KinematicAgent final : public Agent {
 public:
  explicit KinematicAgent(const World& world) : world_(world), speed_(world.search.speed) {}

  /// The ground speed of the next moves (m/s): search.speed unless a drift changes it.
  void set_ground_speed(double v) { speed_ = v; }

  MoveResult move(AgentState& s, Vec3 d, double length, const RewardField& field, Sensing& sense,
                  double t_limit, Mode mode, std::vector<TrajectoryPoint>* trajectory) override;

  /// Straight to `radius` short of the point: exact, no sensing on the way.
  MoveResult approach(AgentState& s, const Vec3& offset, double radius, const RewardField& field,
                      Sensing& sense, double t_limit,
                      std::vector<TrajectoryPoint>* trajectory) override;

 private:
  const World& world_;
  double speed_;
  std::vector<Hidden> hidden_;  // scratch, reused across moves
};

}  // namespace levysim

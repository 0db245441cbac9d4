#pragma once
/// @file agent_quadrotor.hpp
/// The searcher carried by a simulated quadrotor (quadrotor.hpp): every flight and Mode B
/// approach becomes a leg reference at cruise speed, flown by the cascaded controller in
/// Bullet. Detection and collection use the true flown path: each physics step's segment
/// is checked, so no reward is skipped between steps, and Mode switches happen when the
/// vehicle detects, not when the reference does.
///
/// 2D worlds are flown at arena.altitude and searched in the (x, y) projection; 3D worlds
/// use the full arena. Walls: truncate ends the leg at the wall, reflect turns there;
/// periodic arenas are refused (a vehicle cannot wrap around). Among obstacles and
/// terrain, legs keep agent.obstacle_margin and contacts are judged as crashes
/// (docs/model.md 2a).

#include <atomic>
#include <optional>
#include <string>
#include <vector>

#include "levysim/core/agent.hpp"
#include "levysim/physics/quadrotor.hpp"
#include "levysim/vehicle/reference.hpp"
#include "levysim/vehicle/wind.hpp"

namespace levysim {

class QuadrotorAgent final : public Agent {
 public:
  /// `seed` is the trial's: wind and sensor noise draw from its Wind and Sensors streams.
  QuadrotorAgent(const World& world, std::uint64_t seed);
  /// A team member: a body of the team's shared world (which holds the ground and the
  /// obstacles), starting at `start` (search coordinates; 2D worlds fly at
  /// arena.altitude), stepped through `sync` (QuadrotorSim's shared constructor). `seed`
  /// is the member's: its turbulence, sensor and motor noise are its own.
  QuadrotorAgent(const World& world, std::uint64_t seed, const Vec3& start, PhysicsWorld& shared,
                 std::function<bool()> sync);
  /// One of the two above: `shared` null, a world of its own.
  QuadrotorAgent(const World& world, std::uint64_t seed, const Vec3& start, PhysicsWorld* shared,
                 std::function<bool()> sync);

  MoveResult move(AgentState& s, Vec3 d, double length, const RewardField& field, Sensing& sense,
                  double t_limit, Mode mode, std::vector<TrajectoryPoint>* trajectory) override;
  MoveResult approach(AgentState& s, const Vec3& offset, double radius, const RewardField& field,
                      Sensing& sense, double t_limit,
                      std::vector<TrajectoryPoint>* trajectory) override;
  Failure failure() const override { return failure_; }
  /// True when d takes the vehicle closer to an obstacle it is within its clearance of.
  bool blocked_at_once(int k, const Vec3& p, const Vec3& d) const override;
  bool keeps_clearance() const override { return obstacles_ != nullptr; }
  /// m: how close the vehicle's centre comes to an obstacle on a leg:
  /// vehicle.collision_radius + agent.obstacle_margin.
  double clearance() const {
    return world_.agent.vehicle.collision_radius + world_.agent.obstacle_margin;
  }
  /// m: the clearance cut's accuracy along a leg (clearance_cut's bisection).
  static constexpr double kClearanceTolerance = 1e-6;

  void set_vehicle_log(std::vector<VehicleSample>* log) override { samples_ = log; }
  /// Logs the start row: where the vehicle is (at arena.altitude in 2D worlds).
  void begin(const AgentState& s, std::vector<TrajectoryPoint>* trajectory) override;
  std::optional<QuadrotorMetrics> vehicle_metrics() const override { return metrics(); }
  QuadrotorMetrics metrics() const;
  const QuadrotorSim& sim() const { return sim_; }

 private:
  enum class LegOutcome { Done, Stopped, Failed, Interrupted };
  // Flies one straight leg of length L along d from where the vehicle is; after each
  // physics step, stop(prev, now) may end it early (Interrupted).
  // truth: plan and control on the true state (Mode B's relative sensing); otherwise on
  // what navigation believes.
  template <class Stop>
  LegOutcome fly_leg(AgentState& s, const Vec3& d, double L, double t_limit, Mode mode,
                     std::vector<TrajectoryPoint>* traj, Stop&& stop, bool truth = false,
                     double cruise = 0);  // m/s; 0: search.speed
  void update_navigation(const Vec3& wind_W);
  Vec3 believed_search_position() const { return search_position(nav_.p_W); }
  Vec3 search_position(const Vec3& p_W) const;
  bool healthy(const Reference& ref, bool believed);
  // A step after which a team's move ended (Agent::set_abort): its attitude, tilt and
  // tracking error join the metrics, as healthy() adds every other step's.
  void measure_stopped_step(const Reference& ref, bool believed);
  void log(std::vector<TrajectoryPoint>* traj, const AgentState& s, Mode mode);
  double last_error_ = 0;
  double last_logged_t_ = -1;  // s: the time of the last trajectory row

  const World& world_;
  QuadrotorSim sim_;
  int log_every_;
  double yaw_ = 0;
  Failure failure_;
  bool fail(FailureKind kind, std::string why);  // sets failure_; false
  std::vector<VehicleSample>* samples_ = nullptr;
  std::vector<Hidden> hidden_;
  const RewardField* field_ = nullptr;  // the trial's, for pick-ups on every step
  RewardId step_hit_ = kNone;           // the reward detected on the current step, if any
  std::vector<RewardId> candidates_;    // rewards near the current leg
  mutable std::vector<int> near_;       // clearance_cut's scratch
  std::optional<WindField> wind_;
  BodyState nav_;             // the believed state (position, velocity)
  Vec3 bias_ = Vec3::Zero();  // odometry velocity bias, m/s
  Rng nav_rng_;
  double nav_error_sum_ = 0;
  double cos_lost_tilt_ = 0, min_cos_tilt_ = 1;
  double sum_error_ = 0, max_error_ = 0;
  double sum_attitude_error_ = 0, max_attitude_error_ = 0;
};

/// Adds the quadrotor to the agents trials can fly, and its fleet (a team's vehicles in one
/// Bullet world) to the fleets (core/agent.hpp's registry). levysim's
/// CLI calls it at start; a program linking levysim::physics calls it once, before
/// loading worlds (validate() refuses agent.type quadrotor until then).
void register_quadrotor_agent();

}  // namespace levysim

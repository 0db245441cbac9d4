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
/// periodic arenas are refused (a vehicle cannot wrap around).

#include <atomic>
#include <optional>
#include <string>
#include <vector>

#include "levysim/agent_kinematic.hpp"
#include "levysim/quadrotor.hpp"
#include "levysim/reference.hpp"
#include "levysim/wind.hpp"

namespace levysim {

/// The vehicle's state at one trajectory row.
struct VehicleSample {
  Eigen::Quaterniond q_WB;
  Vec3 v_W;
  Vec4 rotor_speeds;      ///< rad/s
  double tracking_error;  ///< m, |p - p_ref| at this row
  Vec3 believed_W;        ///< m, where the controller believes the vehicle is
};

struct QuadrotorMetrics {
  double energy = 0;               ///< J, rotor mechanical work
  double mean_tracking_error = 0;  ///< m, |p - p_ref| over physics steps
  double max_tracking_error = 0;   ///< m
  double max_tilt = 0;             ///< rad
  std::int64_t physics_steps = 0;
  double mean_navigation_error = 0;  ///< m, |believed - true| over physics steps
};

class QuadrotorAgent final : public Agent {
 public:
  /// `seed` is the trial's: wind and sensor noise draw from its Wind and Sensors streams.
  QuadrotorAgent(const World& world, std::uint64_t seed);

  MoveResult move(AgentState& s, Vec3 d, double length, const RewardField& field, Sensing& sense,
                  double t_limit, Mode mode, std::vector<TrajectoryPoint>* trajectory) override;
  MoveResult approach(AgentState& s, const Vec3& offset, double radius, const RewardField& field,
                      Sensing& sense, double t_limit,
                      std::vector<TrajectoryPoint>* trajectory) override;
  std::string failure() const override { return failure_; }

  /// Where to keep one VehicleSample per trajectory row (null: none).
  void set_vehicle_log(std::vector<VehicleSample>* log) { samples_ = log; }
  /// Logs the start row.
  void begin(std::vector<TrajectoryPoint>* trajectory);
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
                     std::vector<TrajectoryPoint>* traj, Stop&& stop, bool truth = false);
  void update_navigation(const Vec3& wind_W);
  Vec3 believed_search_position() const { return search_position(nav_.p_W); }
  Vec3 search_position(const Vec3& p_W) const;
  bool healthy(const Reference& ref, bool believed);
  void log(std::vector<TrajectoryPoint>* traj, const AgentState& s, Mode mode);
  double last_error_ = 0;

  const World& world_;
  QuadrotorSim sim_;
  int log_every_;
  double yaw_ = 0;
  std::string failure_;
  std::vector<VehicleSample>* samples_ = nullptr;
  std::vector<Hidden> hidden_;
  const RewardField* field_ = nullptr;  // the trial's, for pick-ups on every step
  RewardId step_hit_ = kNone;           // the reward detected on the current step, if any
  std::vector<RewardId> candidates_;    // rewards near the current leg
  std::optional<WindField> wind_;
  BodyState nav_;             // the believed state (position, velocity)
  Vec3 bias_ = Vec3::Zero();  // odometry velocity bias, m/s
  Rng nav_rng_;
  double nav_error_sum_ = 0;
  double cos_lost_tilt_ = 0, min_cos_tilt_ = 1;
  double sum_error_ = 0, max_error_ = 0;
};

}  // namespace levysim

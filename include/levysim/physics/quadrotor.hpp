#pragma once
/// @file quadrotor.hpp
/// One simulated quadrotor: the controller cascade, motors, drag and a Bullet rigid body,
/// advanced one fixed physics step at a time. The search agent (agent_quadrotor.hpp) and
/// the benchmark drive it.

#include <functional>
#include <memory>
#include <optional>

#include "levysim/physics/physics.hpp"
#include "levysim/vehicle/controller.hpp"
#include "levysim/vehicle/vehicle.hpp"

namespace levysim {

struct QuadrotorConfig {
  VehicleParams vehicle = crazyflie();
  ControllerGains gains;
  double physics_rate = 1000;      ///< Hz: Bullet, motors and the inner (attitude) loop
  double control_rate = 500;       ///< Hz: the outer (position) loop; divides physics_rate
  double gravity = 9.81;           ///< m/s^2
  std::optional<double> ground_z;  ///< m: a ground plane, or none
  /// The battery the rotors draw from (agent.battery), or none: then nothing runs out.
  std::optional<BatteryParams> battery;
  /// true (navigation.attitude: imu): the inner loop flies on the Mahony filter's attitude
  /// and bias-corrected gyro rates from vehicle.imu; false: on the true attitude and rates.
  bool attitude_from_imu = false;
  MahonyGains estimator;
  /// The trial's seed: the IMU (Stream::Imu) and the rotor-speed noise (Stream::Motors)
  /// draw from its streams.
  std::uint64_t seed = 0;
  /// Static obstacles the body collides with (solids: 2D footprints already extruded).
  std::vector<Obstacle> obstacles;
};

class QuadrotorSim {
 public:
  /// Starts at rest at p_W, level, rotors at hover speed, in a Bullet world of its own
  /// (with the config's ground and obstacles).
  QuadrotorSim(const QuadrotorConfig& config, const Vec3& p_W);
  /// The same, as a new body of `shared` (a team's world, which holds the ground and the
  /// obstacles already): each physics step applies this body's forces, then hands over to
  /// `sync`, which returns once the shared world has stepped (true) or the trial ended
  /// without stepping (false: halted() turns true, and the state stays as it was).
  QuadrotorSim(const QuadrotorConfig& config, const Vec3& p_W, PhysicsWorld& shared,
               std::function<bool()> sync);
  /// One of the two above: `shared` null, a world of its own.
  QuadrotorSim(const QuadrotorConfig& config, const Vec3& p_W, PhysicsWorld* shared,
               std::function<bool()> sync);
  /// True once a step was not taken: the team's trial ended.
  bool halted() const { return halted_; }
  /// This body's index in its world (a team member's index in a shared one).
  int body() const { return body_; }

  /// One physics step towards `ref`: the outer loop runs every
  /// physics_rate / control_rate steps, the inner loop, motors, drag and Bullet every
  /// step. wind_W is the air's velocity (drag acts on the air-relative velocity).
  /// `nav`, when given, is what the controller believes (position and velocity; attitude
  /// and rates come from the true state, as from an IMU).
  /// A non-finite force or torque (a diverged controller, a NaN reference) is never
  /// handed to Bullet: the step is refused and diverged() turns true.
  void step(const Reference& ref, const Vec3& wind_W = Vec3::Zero(),
            const BodyState* nav = nullptr);
  bool diverged() const { return diverged_; }
  /// One physics step in open loop: the rotors are commanded to w_cmd (rad/s; the motor
  /// lag and speed limits apply), with no controller. For tests against other simulators.
  void step_rotors(const Vec4& w_cmd, const Vec3& wind_W = Vec3::Zero());

  const BodyState& state() const { return state_; }
  const Vec4& rotor_speeds() const { return w_; }
  double dt() const { return dt_; }
  double time() const { return static_cast<double>(steps_) * dt_; }
  std::int64_t steps() const { return steps_; }
  double energy() const { return energy_; }  ///< J of rotor mechanical work
  /// The battery, when the config has one; battery_depleted() once it has run out (the
  /// step that depletes it is the last the battery powers: the agent ends the trial).
  const std::optional<Battery>& battery() const { return battery_; }
  bool battery_depleted() const { return battery_ && battery_->depleted(); }
  /// What the flight computer believes: the Mahony attitude (or the true one without an
  /// IMU) and the body rates the inner loop uses.
  const Eigen::Quaterniond& estimated_attitude() const {
    return estimator_ ? estimator_->attitude() : state_.q_WB;
  }
  /// rad: the angle between the estimated and the true attitude (0 without an IMU).
  double attitude_error() const;
  bool touching_ground() const { return physics_->touching_ground(body_); }
  /// m/s: the speed into the ground (downward, -v_z) just before the last step. Bullet's
  /// contact step removes that component, so after a touch the state no longer shows it:
  /// an impact is judged by this.
  double descent_before_step() const { return descent_before_; }
  /// The obstacle the body touched during the last step (lowest index), with the speed it
  /// had into that obstacle's surface just before the step (m/s, along the contact normal:
  /// Bullet's contact step removes it from the state, as for the ground).
  struct ObstacleImpact {
    int obstacle;
    double speed;
  };
  std::optional<ObstacleImpact> obstacle_impact() const;
  /// The other vehicles of the team (their body indices, in increasing order) this one
  /// touched during the last step, with each closing speed before it (m/s).
  std::vector<PhysicsWorld::BodyContact> vehicle_impacts() const;
  const QuadrotorConfig& config() const { return cfg_; }

 private:
  void advance(const Vec4& w_cmd, const Vec3& wind_W);  // motors, forces, Bullet
  QuadrotorConfig cfg_;
  Mixer mixer_;

  std::unique_ptr<PhysicsWorld> own_;  // null in a shared world
  PhysicsWorld* physics_;
  std::function<bool()> sync_;  // a shared world's hand-over; empty in a world of its own
  bool halted_ = false;
  int body_ = -1;
  double dt_;
  int outer_every_;
  std::int64_t steps_ = 0;
  BodyState state_;
  ControllerState ctrl_;
  AttitudeTarget target_;
  Vec4 w_;
  double energy_ = 0;
  double descent_before_ = 0;
  Vec3 v_before_ = Vec3::Zero();  // m/s, the velocity before the last step
  bool diverged_ = false;
  double motor_factor_ = 1;
  Vec3 drag_ff_ = Vec3::Zero();
  std::optional<Battery> battery_;
  std::optional<Imu> imu_;
  std::optional<MahonyFilter> estimator_;
  int imu_every_ = 1;
  Vec3 rates_ = Vec3::Zero();                              // the bias-corrected gyro rates, rad/s
  Vec3 specific_force_ = Vec3::Zero();                     // m/s^2, body axes, after the last step
  Vec3 nav_v_ = Vec3::Zero(), imu_v_prev_ = Vec3::Zero();  // navigation velocity, m/s
  bool nav_given_ = false;
  std::array<Vec3, 4> rotor_pos_;  // body axes, m
  Rng motor_rng_;
  Vec4 motor_dev_ = Vec4::Zero();  // rotor-speed noise, rad/s
  Vec4 w_model_;                   // the motor model's speeds, before the noise
  double motor_decay_ = 0, motor_kick_ = 0;
};

}  // namespace levysim

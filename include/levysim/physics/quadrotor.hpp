#pragma once
/// @file quadrotor.hpp
/// One simulated quadrotor: the controller cascade, motors, drag and a Bullet rigid body,
/// advanced one fixed physics step at a time. The search agent (agent_quadrotor.hpp) and
/// the benchmark drive it.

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
};

class QuadrotorSim {
 public:
  /// Starts at rest at p_W, level, rotors at hover speed.
  QuadrotorSim(const QuadrotorConfig& config, const Vec3& p_W);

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
  bool touching_ground() const { return physics_.touching_ground(body_); }
  /// m/s: the speed into the ground (downward, -v_z) just before the last step. Bullet's
  /// contact step removes that component, so after a touch the state no longer shows it:
  /// an impact is judged by this.
  double descent_before_step() const { return descent_before_; }
  const QuadrotorConfig& config() const { return cfg_; }

 private:
  void advance(const Vec4& w_cmd, const Vec3& wind_W);  // motors, forces, Bullet
  QuadrotorConfig cfg_;
  Mixer mixer_;
  PhysicsWorld physics_;
  int body_;
  double dt_;
  int outer_every_;
  std::int64_t steps_ = 0;
  BodyState state_;
  ControllerState ctrl_;
  AttitudeTarget target_;
  Vec4 w_;
  double energy_ = 0;
  double descent_before_ = 0;
  bool diverged_ = false;
  double motor_factor_ = 1;
  Vec3 drag_ff_ = Vec3::Zero();
};

}  // namespace levysim

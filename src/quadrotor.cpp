#include "levysim/quadrotor.hpp"

#include <cmath>

namespace levysim {

QuadrotorSim::QuadrotorSim(const QuadrotorConfig& c, const Vec3& p)
    : cfg_(c),
      mixer_(c.vehicle),
      physics_(c.gravity, c.ground_z),
      dt_(1.0 / c.physics_rate),
      outer_every_(std::max(1, static_cast<int>(std::lround(c.physics_rate / c.control_rate)))) {
  state_.p_W = p;
  body_ = physics_.add_body(c.vehicle.mass, c.vehicle.inertia, c.vehicle.collision_radius, state_);
  w_ = Vec4::Constant(c.vehicle.hover_speed(c.gravity));
  motor_factor_ = motor_factor(dt_, c.vehicle);
  target_.force_W = Vec3(0, 0, c.vehicle.mass * c.gravity);
}

void QuadrotorSim::step(const Reference& ref, const Vec3& wind_W) {
  const auto& v = cfg_.vehicle;
  const Eigen::Matrix3d R = state_.q_WB.toRotationMatrix();
  // Outer loop: position -> acceleration -> thrust vector and attitude.
  if (steps_ % outer_every_ == 0) {
    const Vec3 a = desired_acceleration(ref, state_, cfg_.gains, ctrl_, dt_ * outer_every_);
    target_ = thrust_and_attitude(a, ref.yaw, v.mass, cfg_.gravity, cfg_.gains.max_tilt);
  }
  // Inner loop: attitude -> body rates -> torque -> rotor speeds.
  const Vec3 rates = desired_body_rates(R, target_.R_des, cfg_.gains.k_att);
  const Wrench want{collective_thrust(target_, R),
                    body_torque(state_.omega_B, rates, v.inertia, cfg_.gains.k_rate)};
  w_ = motor_step_with(w_, mixer_.rotor_speeds(want), motor_factor_, v);
  const Wrench got = mixer_.wrench_from_speeds(w_);
  const Vec3 drag_W = R * body_drag(R.transpose() * (state_.v_W - wind_W), v);
  physics_.apply(body_, R.col(2) * got.thrust + drag_W, got.torque_B);
  physics_.step(dt_);
  energy_ += rotor_power(w_, v) * dt_;
  ++steps_;
  state_ = physics_.state(body_);
}

}  // namespace levysim

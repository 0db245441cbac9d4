#include "levysim/physics/quadrotor.hpp"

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
  // Rotor drag linearised at hover, per unit mass (1/s): the controller's feed-forward.
  drag_ff_ = 4 * c.vehicle.hover_speed(c.gravity) * c.vehicle.rotor_drag / c.vehicle.mass;
  target_.force_W = Vec3(0, 0, c.vehicle.mass * c.gravity);
}

void QuadrotorSim::step(const Reference& ref, const Vec3& wind_W, const BodyState* nav) {
  const auto& v = cfg_.vehicle;
  const Eigen::Matrix3d R = state_.q_WB.toRotationMatrix();
  // Outer loop: position -> acceleration -> thrust vector and attitude.
  if (steps_ % outer_every_ == 0) {
    // Feed-forward of the vehicle's own (linearised) rotor drag at the reference velocity.
    Reference r = ref;
    r.a += drag_ff_.cwiseProduct(ref.v);
    const Vec3 a =
        desired_acceleration(r, nav ? *nav : state_, cfg_.gains, ctrl_, dt_ * outer_every_);
    target_ = thrust_and_attitude(a, ref.yaw, v.mass, cfg_.gravity, cfg_.gains.max_tilt);
  }
  // Inner loop: attitude -> body rates -> torque -> rotor speeds.
  const Vec3 rates = desired_body_rates(R, target_.R_des, cfg_.gains.k_att);
  const Wrench want{collective_thrust(target_, R),
                    body_torque(state_.omega_B, rates, v.inertia, cfg_.gains.k_rate)};
  advance(mixer_.rotor_speeds(want), wind_W);
}

void QuadrotorSim::step_rotors(const Vec4& w_cmd, const Vec3& wind_W) {
  advance(w_cmd, wind_W);
}

void QuadrotorSim::advance(const Vec4& w_cmd, const Vec3& wind_W) {
  const auto& v = cfg_.vehicle;
  const Eigen::Matrix3d R = state_.q_WB.toRotationMatrix();
  w_ = motor_step_with(w_, w_cmd, motor_factor_, v);
  const Wrench got = mixer_.wrench_from_speeds(w_);
  // Wind acts only through the air-relative velocity: body drag and rotor drag (at each
  // hub, so it also damps rotations; VehicleParams::rotor_drag_at_hubs).
  const Vec3 v_air_B = R.transpose() * (state_.v_W - wind_W);
  const DragWrench rotor = rotor_drag_wrench(w_, v_air_B, state_.omega_B, v);
  const Vec3 force_W = R.col(2) * got.thrust + R * (body_drag(v_air_B, v) + rotor.force_B);
  const Vec3 torque_B = got.torque_B + rotor.torque_B;
  if (diverged_ || !force_W.allFinite() || !torque_B.allFinite()) {
    diverged_ = true;  // NaN or inf must never reach Bullet
    return;
  }
  physics_.apply(body_, force_W, torque_B);
  descent_before_ = -state_.v_W.z();
  physics_.step(dt_);
  energy_ += rotor_power(w_, v) * dt_;
  ++steps_;
  state_ = physics_.state(body_);
}

}  // namespace levysim

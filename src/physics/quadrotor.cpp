#include "levysim/physics/quadrotor.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace levysim {

QuadrotorSim::QuadrotorSim(const QuadrotorConfig& c, const Vec3& p)
    : QuadrotorSim(c, p, nullptr, {}) {}

QuadrotorSim::QuadrotorSim(const QuadrotorConfig& c, const Vec3& p, PhysicsWorld& shared,
                           std::function<bool()> sync)
    : QuadrotorSim(c, p, &shared, std::move(sync)) {}

QuadrotorSim::QuadrotorSim(const QuadrotorConfig& c, const Vec3& p, PhysicsWorld* shared,
                           std::function<bool()> sync)
    : cfg_(c),
      mixer_(c.vehicle),
      own_(shared ? nullptr : std::make_unique<PhysicsWorld>(c.gravity, c.ground_z)),
      physics_(shared ? shared : own_.get()),
      sync_(std::move(sync)),
      dt_(1.0 / c.physics_rate),
      outer_every_(std::max(1, static_cast<int>(std::lround(c.physics_rate / c.control_rate)))),
      motor_rng_(c.seed, Stream::Motors) {
  state_.p_W = p;
  body_ = physics_->add_body(c.vehicle.mass, c.vehicle.inertia, c.vehicle.collision_radius, state_);
  // A world of its own holds the obstacles; a shared one has them already.
  if (own_ && !c.obstacles.empty()) physics_->add_obstacles(c.obstacles);
  w_ = w_model_ = Vec4::Constant(c.vehicle.hover_speed(c.gravity));
  motor_factor_ = motor_factor(dt_, c.vehicle);
  // Rotor drag linearised at hover, per unit mass (1/s): the controller's feed-forward.
  drag_ff_ = 4 * c.vehicle.hover_speed(c.gravity) * c.vehicle.rotor_drag / c.vehicle.mass;
  target_.force_W = Vec3(0, 0, c.vehicle.mass * c.gravity);
  specific_force_ = Vec3(0, 0, c.gravity);  // in hover
  rotor_pos_ = c.vehicle.rotor_positions();
  if (c.battery) battery_.emplace(*c.battery);
  if (c.attitude_from_imu) {
    if (!c.vehicle.imu)
      throw std::invalid_argument("attitude from the IMU, but the vehicle has no IMU");
    imu_.emplace(*c.vehicle.imu, Rng(c.seed, Stream::Imu));
    estimator_.emplace(c.estimator, state_.q_WB);
    imu_every_ = std::max(1, static_cast<int>(std::lround(c.physics_rate / c.vehicle.imu->rate)));
  }
  if (c.vehicle.motor_noise > 0) {
    // Exact discretisation of an OU process with the motor's time constant: stationary
    // standard deviation motor_noise at any step.
    motor_decay_ = 1 - motor_factor_;
    motor_kick_ = c.vehicle.motor_noise * std::sqrt(1 - motor_decay_ * motor_decay_);
  }
}

std::optional<QuadrotorSim::ObstacleImpact> QuadrotorSim::obstacle_impact() const {
  if (cfg_.obstacles.empty()) return std::nullopt;
  // The fastest impact among every contact point (a corner, a seam of the terrain, a stale
  // point of a sliding contact): ties go to the lower index.
  std::vector<PhysicsWorld::Contact> all;
  physics_->contacts(body_, all);
  std::optional<ObstacleImpact> best;
  for (const auto& c : all) {
    const double v = std::max(0.0, -v_before_.dot(c.normal));
    if (!best || v > best->speed || (v == best->speed && c.obstacle < best->obstacle))
      best = ObstacleImpact{c.obstacle, v};
  }
  return best;
}

std::vector<PhysicsWorld::BodyContact> QuadrotorSim::vehicle_impacts() const {
  std::vector<PhysicsWorld::BodyContact> all;
  if (!sync_) return all;
  physics_->body_contacts(body_, all);
  std::sort(all.begin(), all.end(), [](const auto& a, const auto& b) { return a.other < b.other; });
  return all;
}

double QuadrotorSim::attitude_error() const {
  return estimator_ ? estimator_->attitude().angularDistance(state_.q_WB) : 0.0;
}

void QuadrotorSim::step(const Reference& ref, const Vec3& wind_W, const BodyState* nav) {
  const auto& v = cfg_.vehicle;
  // A believed velocity is the last step's; without one the true velocity after this step
  // is used (ground truth, as the position source says).
  nav_given_ = nav != nullptr;
  if (nav) nav_v_ = nav->v_W;
  // The inner loop flies on what the flight computer believes (the true state without IMU).
  const Eigen::Matrix3d R = estimated_attitude().toRotationMatrix();
  const Vec3& omega = estimator_ ? rates_ : state_.omega_B;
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
                    body_torque(omega, rates, v.inertia, cfg_.gains.k_rate)};
  advance(mixer_.rotor_speeds(want), wind_W);
}

void QuadrotorSim::step_rotors(const Vec4& w_cmd, const Vec3& wind_W) {
  nav_given_ = false;
  advance(w_cmd, wind_W);
}

void QuadrotorSim::advance(const Vec4& w_cmd, const Vec3& wind_W) {
  const auto& v = cfg_.vehicle;
  const Eigen::Matrix3d R = state_.q_WB.toRotationMatrix();
  if (motor_kick_ > 0) {
    // The deviation rides on the motor model's speed (kept apart, so the noise does not
    // feed the lag), within the speed limits.
    w_model_ = motor_step_with(w_model_, w_cmd, motor_factor_, v);
    double n[4];
    motor_rng_.normals(n, 4);
    for (int i = 0; i < 4; ++i) motor_dev_[i] = motor_decay_ * motor_dev_[i] + motor_kick_ * n[i];
    w_ = (w_model_ + motor_dev_).cwiseMax(v.rotor_speed_min).cwiseMin(v.rotor_speed_max);
  } else {
    w_ = motor_step_with(w_, w_cmd, motor_factor_, v);
  }
  const Wrench got = mixer_.wrench_from_speeds(w_);
  // Wind acts only through the air-relative velocity: body drag and rotor drag (at each
  // hub, so it also damps rotations; VehicleParams::rotor_drag_at_hubs).
  const Vec3 v_air_B = R.transpose() * (state_.v_W - wind_W);
  const DragWrench rotor = rotor_drag_wrench(w_, v_air_B, state_.omega_B, v, &rotor_pos_);
  const Vec3 force_W = R.col(2) * got.thrust + R * (body_drag(v_air_B, v) + rotor.force_B);
  const Vec3 torque_B = got.torque_B + rotor.torque_B;
  if (diverged_ || !force_W.allFinite() || !torque_B.allFinite()) {
    diverged_ = true;  // NaN or inf must never reach Bullet
    return;
  }
  physics_->apply(body_, force_W, torque_B);
  descent_before_ = -state_.v_W.z();
  v_before_ = state_.v_W;
  if (!sync_) {
    physics_->step(dt_);
  } else if (!sync_()) {
    halted_ = true;  // the team's trial ended: this step is not taken
    return;
  }
  const double shaft = rotor_power(w_, v);
  energy_ += shaft * dt_;
  if (battery_) battery_->draw(shaft, dt_);
  ++steps_;
  state_ = physics_->state(body_);
  if (estimator_ && steps_ % imu_every_ == 0) {
    // The accelerometer feels thrust and drag (not gravity, not ground contact).
    specific_force_ = state_.q_WB.conjugate() * (force_W / v.mass);
    // The navigation velocity's change over the IMU interval: the acceleration to expect.
    const double dt_imu = dt_ * imu_every_;
    Vec3 vertical = Vec3::UnitZ();
    if (!nav_given_) nav_v_ = state_.v_W;
    if (cfg_.estimator.compensate) {
      const Vec3 up = (nav_v_ - imu_v_prev_) / dt_imu + Vec3(0, 0, cfg_.gravity);
      if (up.norm() > 1e-3) vertical = up.normalized();
    }
    imu_v_prev_ = nav_v_;
    rates_ = estimator_->update(imu_->measure(state_.omega_B, specific_force_), dt_imu, vertical);
  }
}

}  // namespace levysim

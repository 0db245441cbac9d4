#include "levysim/vehicle/vehicle.hpp"

#include <cmath>
#include <numbers>

#include <Eigen/LU>

namespace levysim {

std::array<double, 4> VehicleParams::yaw_signs() const {
  // levysim's order 0..3 at 45, 135, 225, 315 degrees; RotorPy's spins are the mirror.
  return spin_rotorpy ? std::array<double, 4>{1, -1, 1, -1} : std::array<double, 4>{-1, 1, -1, 1};
}

Vec4 rotorpy_order(const Vec4& w) {
  // RotorPy's r1..r4 sit at (+,+), (+,-), (-,-), (-,+): levysim's rotors 0, 3, 2, 1.
  return Vec4(w[0], w[3], w[2], w[1]);
}

double VehicleParams::hover_speed(double g) const {
  return std::sqrt(mass * g / (4 * kf));
}

std::array<Vec3, 4> VehicleParams::rotor_positions() const {
  std::array<Vec3, 4> p;
  for (int i = 0; i < 4; ++i) {
    const double a = std::numbers::pi / 4 + std::numbers::pi / 2 * i;
    p[static_cast<std::size_t>(i)] = Vec3(arm * std::cos(a), arm * std::sin(a), 0);
  }
  return p;
}

VehicleParams crazyflie() {
  // gym-pybullet-drones' Crazyflie 2.x: kf = 3.16e-10 N/rpm^2 and km = 7.94e-12 N m/rpm^2,
  // converted to rad/s by (60 / 2 pi)^2; maximum speed from thrust-to-weight 2.25.
  VehicleParams v;
  v.name = "crazyflie";
  const double rpm2 = std::pow(60.0 / (2 * std::numbers::pi), 2);
  v.kf = 3.16e-10 * rpm2;
  // Yaw torque: Bitcraze's firmware and Foerster's system identification (ETH Zurich,
  // 2015) give Q = 0.005964552 m x T. gym-pybullet-drones' km = 7.94e-12 N m/rpm^2 is 4.2
  // times that and made the hover power 10.1 W, above the ~7.9 W a Crazyflie draws from
  // its battery (250 mAh at 3.7 V for about 7 minutes); with this ratio it is 2.4 W.
  v.km = 0.005964552 * v.kf;
  // Motor time constant: RotorPy's Crazyflie (after Foerster 2015), 72 ms.
  v.motor_time_constant = 0.072;
  v.rotor_speed_max = std::sqrt(2.25 * v.mass * 9.81 / (4 * v.kf));
  // gym-pybullet-drones' DRAG_COEFF, which multiplies the sum of rotor speeds in rad/s.
  v.rotor_drag = {9.1785e-7, 9.1785e-7, 10.311e-7};
  v.imu = bmi088();
  v.battery = crazyflie_battery();
  return v;
}

VehicleParams hummingbird() {
  // RotorPy's Hummingbird-class 0.5 kg quadrotor.
  VehicleParams v;
  v.name = "hummingbird";
  v.mass = 0.5;
  v.inertia = {3.65e-3, 3.68e-3, 7.03e-3};
  v.arm = 0.17;
  v.kf = 5.57e-6;
  v.km = 1.36e-7;
  v.motor_time_constant = 0.005;
  v.rotor_speed_min = 0;
  v.rotor_speed_max = 1500;
  v.drag = {5e-3, 5e-3, 1e-2};
  v.rotor_drag = {1.19e-4, 1.19e-4, 2.32e-4};  // RotorPy's k_d and k_z
  v.collision_radius = 0.22;
  v.imu = mpu6000();
  v.battery = hummingbird_battery();
  return v;
}

Mixer::Mixer(const VehicleParams& v) : kf_(v.kf) {
  const auto r = v.rotor_positions();
  for (int i = 0; i < 4; ++i) {
    A_(0, i) = 1;
    A_(1, i) = r[static_cast<std::size_t>(i)].y();
    A_(2, i) = -r[static_cast<std::size_t>(i)].x();
    A_(3, i) = v.km / v.kf * v.yaw_signs()[static_cast<std::size_t>(i)];
  }
  A_inv_ = A_.inverse();
  t_min_ = v.kf * v.rotor_speed_min * v.rotor_speed_min;
  t_max_ = v.kf * v.rotor_speed_max * v.rotor_speed_max;
}

Wrench Mixer::wrench(const Vec4& t) const {
  const Vec4 w = A_ * t;
  return {w[0], Vec3(w[1], w[2], w[3])};
}

Wrench Mixer::wrench_from_speeds(const Vec4& w) const {
  return wrench(kf_ * w.cwiseProduct(w));
}

bool Mixer::feasible(const Vec4& t) const {
  return t.minCoeff() >= t_min_ - 1e-12 && t.maxCoeff() <= t_max_ + 1e-12;
}

Vec4 Mixer::thrusts(double F, const Vec3& tau) const {
  return A_inv_ * Vec4(F, tau.x(), tau.y(), tau.z());
}

Vec4 Mixer::rotor_speeds(const Wrench& want) const {
  const double F = std::clamp(want.thrust, 4 * t_min_, 4 * t_max_);
  Vec4 t = thrusts(F, want.torque_B);
  if (!feasible(t)) {
    // Thrusts are affine in a scale k of a torque part: t(k) = t(0) + k dt. The largest
    // feasible k in [0, 1] is exact, rotor by rotor (t(0) is feasible: the collective
    // thrust alone is split evenly and clamped above).
    auto largest = [&](const Vec4& t0, const Vec4& t1) {
      double k = 1;
      for (int i = 0; i < 4; ++i) {
        const double dt = t1[i] - t0[i];
        if (dt > 0) k = std::min(k, (t_max_ - t0[i]) / dt);
        if (dt < 0) k = std::min(k, (t_min_ - t0[i]) / dt);
      }
      return std::max(0.0, k);
    };
    const Vec3 rp(want.torque_B.x(), want.torque_B.y(), 0);
    const Vec4 t_f = thrusts(F, Vec3::Zero()), t_rp = thrusts(F, rp);
    const double k_rp = largest(t_f, t_rp);
    if (k_rp < 1) {
      t = thrusts(F, k_rp * rp);  // roll/pitch scaled, no yaw
    } else {
      const double k_yaw = largest(t_rp, t);
      t = thrusts(F, rp + Vec3(0, 0, k_yaw * want.torque_B.z()));
    }
  }
  Vec4 w;
  for (int i = 0; i < 4; ++i) w[i] = std::sqrt(std::clamp(t[i], t_min_, t_max_) / kf_);
  return w;
}

double motor_factor(double dt, const VehicleParams& v) {
  return v.motor_time_constant > 0 ? -std::expm1(-dt / v.motor_time_constant) : 1.0;
}

Vec4 motor_step(const Vec4& w, const Vec4& w_cmd, double dt, const VehicleParams& v) {
  return motor_step_with(w, w_cmd, motor_factor(dt, v), v);
}

Vec4 motor_step_with(const Vec4& w, const Vec4& w_cmd, double f, const VehicleParams& v) {
  Vec4 out = w + (w_cmd - w) * f;
  for (int i = 0; i < 4; ++i) out[i] = std::clamp(out[i], v.rotor_speed_min, v.rotor_speed_max);
  return out;
}

Vec3 body_drag(const Vec3& v_air_B, const VehicleParams& v) {
  return -v.drag.cwiseProduct(v_air_B) * v_air_B.norm();
}

Vec3 rotor_drag_force(const Vec4& w, const Vec3& v_air_B, const VehicleParams& v) {
  return -w.sum() * v.rotor_drag.cwiseProduct(v_air_B);
}

DragWrench rotor_drag_wrench(const Vec4& w, const Vec3& v_air_B, const Vec3& omega_B,
                             const VehicleParams& v, const std::array<Vec3, 4>* positions) {
  DragWrench d;
  const bool lift = v.k_h != 0, flap = v.k_flap != 0;
  if (!v.rotor_drag_at_hubs) {
    d.force_B = rotor_drag_force(w, v_air_B, v);
    if (!lift && !flap) return d;
  }
  const std::array<Vec3, 4> r = positions ? *positions : v.rotor_positions();
  for (int i = 0; i < 4; ++i) {
    const Vec3& ri = r[static_cast<std::size_t>(i)];
    const Vec3 vi = v.rotor_drag_at_hubs ? Vec3(v_air_B + omega_B.cross(ri)) : v_air_B;
    Vec3 f = Vec3::Zero();
    if (v.rotor_drag_at_hubs) f = -w[i] * v.rotor_drag.cwiseProduct(vi);
    if (lift) f.z() += v.k_h * (vi.x() * vi.x() + vi.y() * vi.y());
    d.force_B += f;
    d.torque_B += ri.cross(f);
    if (flap) d.torque_B += -v.k_flap * w[i] * Vec3(vi.y(), -vi.x(), 0);
  }
  return d;
}

double rotor_power(const Vec4& w, const VehicleParams& v) {
  return v.km * (w.array() * w.array() * w.array()).sum();
}

}  // namespace levysim

#include "levysim/vehicle/imu.hpp"

#include <cmath>
#include <numbers>

namespace levysim {
namespace {
constexpr double kDeg = std::numbers::pi / 180;
constexpr double kMicroG = 9.80665e-6;
// A bias walk that reaches the datasheet's bias stability in one hour (docs/model.md).
constexpr double per_hour(double stability) {
  return stability / 60.0;
}  // / sqrt(3600 s)
}  // namespace

ImuParams bmi088() {
  ImuParams p;
  p.name = "bmi088";
  p.rate = 500;
  p.gyro_noise = 0.014 * kDeg;                     // 2.44e-4 rad/s/sqrt(Hz)
  p.accel_noise = 175 * kMicroG;                   // 1.72e-3 m/s^2/sqrt(Hz)
  p.gyro_bias_walk = per_hour(2.0 * kDeg / 3600);  // bias stability 2 deg/h
  p.accel_bias_walk = per_hour(40 * kMicroG);      // assumed 40 ug in-run stability
  return p;
}

ImuParams mpu6000() {
  ImuParams p;
  p.name = "mpu6000";
  p.rate = 500;
  p.gyro_noise = 0.005 * kDeg;                      // 8.7e-5 rad/s/sqrt(Hz)
  p.accel_noise = 400 * kMicroG;                    // 3.9e-3 m/s^2/sqrt(Hz)
  p.gyro_bias_walk = per_hour(20.0 * kDeg / 3600);  // assumed 20 deg/h in-run stability
  p.accel_bias_walk = per_hour(100 * kMicroG);      // assumed 100 ug
  return p;
}

ImuSample Imu::measure(const Vec3& omega_B, const Vec3& f_B) {
  const double sr = std::sqrt(p_.rate), sdt = 1 / std::sqrt(p_.rate);
  ImuSample s;
  // Twelve normals a sample in a fixed order (gyro bias walk, gyro noise, accel bias walk,
  // accel noise; x, y, z), so a seed gives the same draws whatever the noise levels.
  double n[12];
  rng_.normals(n, 12);
  for (int i = 0; i < 3; ++i) {
    b_g_[i] += p_.gyro_bias_walk * sdt * n[i];
    s.gyro[i] = omega_B[i] + b_g_[i] + p_.gyro_noise * sr * n[3 + i];
    b_a_[i] += p_.accel_bias_walk * sdt * n[6 + i];
    s.accel[i] = f_B[i] + b_a_[i] + p_.accel_noise * sr * n[9 + i];
  }
  return s;
}

Vec3 MahonyFilter::update(const ImuSample& s, double dt, const Vec3& vertical_W) {
  Vec3 e = Vec3::Zero();
  const double n = s.accel.norm();
  // Free fall (or a tumble) carries no direction: then the gyro alone propagates.
  if (n > 1e-3) e = (s.accel / n).cross(q_.conjugate() * vertical_W);
  b_ -= g_.ki * e * dt;
  const Vec3 omega = s.gyro - b_;
  const Vec3 w = omega + g_.kp * e;
  const double angle = w.norm() * dt;
  if (angle > 0) q_ = q_ * Eigen::Quaterniond(Eigen::AngleAxisd(angle, w.normalized()));
  q_.normalize();
  return omega;
}

}  // namespace levysim

#pragma once
/// @file imu.hpp
/// An inertial measurement unit and the attitude estimator that reads it
/// (docs/model.md, "Sensors and estimation").
///
/// IMU: every 1/rate s the gyroscope reads omega_B + b_g + n_g and the accelerometer the
/// specific force f_B = R^T (F_W / m) + b_a + n_a (F_W the non-gravitational force: thrust
/// and drag). The white noises are N(0, sigma^2) per axis and sample with sigma = N sqrt(rate)
/// for a noise density N (units per sqrt(Hz)); each bias is a random walk,
/// b += B sqrt(1 / rate) N(0, 1) per sample, for a bias-walk density B.
///
/// Estimator: Mahony's explicit complementary filter on SO(3) (Mahony, Hamel and Pflimlin,
/// IEEE TAC 2008), gravity as its one reference direction:
///   e = a_m / |a_m| x R_hat^T v,   omega = g_m - b_hat + k_p e,   db_hat/dt = -k_i e,
///   q_hat <- q_hat (x) exp(omega dt / 2).
/// with v = e_z (or, compensated, the direction of a + g e_z; MahonyGains).
/// Yaw has no reference (no magnetometer): its error is the integrated gyro noise and bias.
/// Small tilt errors are an Ornstein-Uhlenbeck process; with k_i = 0 and no bias walk,
/// each has the stationary variance (N_g^2 + k_p^2 N_a^2 / g^2) / (2 k_p).

#include <string>

#include <Eigen/Geometry>

#include "levysim/core/rng.hpp"
#include "levysim/core/types.hpp"

namespace levysim {

struct ImuParams {
  std::string name = "imu";
  double rate = 500;           ///< Hz; divides the physics rate
  double gyro_noise = 0;       ///< rad/s per sqrt(Hz)
  double gyro_bias_walk = 0;   ///< rad/s per sqrt(s)
  double accel_noise = 0;      ///< m/s^2 per sqrt(Hz)
  double accel_bias_walk = 0;  ///< m/s^2 per sqrt(s)
};

/// Bosch BMI088 (the Crazyflie 2.1's IMU), from its datasheet: gyro 0.014 deg/s/sqrt(Hz),
/// accelerometer 175 ug/sqrt(Hz); bias walks from its bias stabilities (docs/model.md).
ImuParams bmi088();
/// InvenSense MPU-6000 (Pixhawk-class autopilots), from its datasheet: gyro 0.005
/// deg/s/sqrt(Hz), accelerometer 400 ug/sqrt(Hz).
ImuParams mpu6000();

struct ImuSample {
  Vec3 gyro = Vec3::Zero();   ///< rad/s, body axes
  Vec3 accel = Vec3::Zero();  ///< m/s^2, specific force in body axes
};

/// The sensor: its biases and its own noise stream.
class Imu {
 public:
  Imu(const ImuParams& p, Rng rng) : p_(p), rng_(rng) {}
  ImuSample measure(const Vec3& omega_B, const Vec3& specific_force_B);
  const Vec3& gyro_bias() const { return b_g_; }
  const Vec3& accel_bias() const { return b_a_; }
  const ImuParams& params() const { return p_; }

 private:
  ImuParams p_;
  Rng rng_;
  Vec3 b_g_ = Vec3::Zero(), b_a_ = Vec3::Zero();
};

struct MahonyGains {
  double kp = 1.0;   ///< 1/s: how fast gravity pulls the tilt estimate
  double ki = 0.05;  ///< 1/s^2: gyro bias learning
  /// true (navigation.estimator.compensate: velocity): the accelerometer is compared with
  /// the direction of a + g e_z, a the acceleration of the navigation velocity (its change
  /// over the IMU interval), so the vehicle's own accelerations do not tilt the estimate;
  /// false (none): with the vertical e_z, the textbook filter. (The commanded force is no
  /// substitute: the estimate would then always agree with the command.)
  bool compensate = true;
};

class MahonyFilter {
 public:
  explicit MahonyFilter(const MahonyGains& g,
                        const Eigen::Quaterniond& q0 = Eigen::Quaterniond::Identity())
      : g_(g), q_(q0) {}
  /// One sample over dt (s). Returns the bias-corrected body rate (rad/s). `vertical_W` is
  /// the world direction the accelerometer should read (its unit vector): e_z at rest; with
  /// acceleration compensation the direction of a + g e_z for an expected acceleration a.
  Vec3 update(const ImuSample& s, double dt, const Vec3& vertical_W = Vec3::UnitZ());
  const Eigen::Quaterniond& attitude() const { return q_; }
  const Vec3& gyro_bias() const { return b_; }

 private:
  MahonyGains g_;
  Eigen::Quaterniond q_;
  Vec3 b_ = Vec3::Zero();
};

}  // namespace levysim

#pragma once
/// @file controller.hpp
/// The cascaded position/attitude controller, a pure library (no Bullet): each stage is
/// a named function, integrator memory lives in ControllerState.
///
///   position error -> desired acceleration (PID, anti-windup, feed-forward)   outer loop
///   -> thrust vector and attitude (tilt-limited, yaw held or along the flight)
///   -> attitude error on SO(3) -> desired body rates                         inner loop
///   -> body torque -> Mixer (vehicle.hpp) -> rotor speeds
///
/// The geometric attitude error is Lee, Leok and McClamroch (2010):
/// e_R = 1/2 vee(R_d^T R - R^T R_d). Gains are normalised by mass and inertia, so one
/// set serves vehicles of any size whose motors are fast enough.

#include <numbers>

#include <Eigen/Geometry>

#include "levysim/core/types.hpp"
#include "levysim/vehicle/body.hpp"

namespace levysim {

struct ControllerGains {
  Vec3 kp{4.0, 4.0, 6.0};                         ///< position, 1/s^2
  Vec3 kd{3.2, 3.2, 4.0};                         ///< velocity, 1/s
  Vec3 ki{0.5, 0.5, 1.0};                         ///< integral, 1/s^3
  double integral_limit = 2.0;                    ///< m/s^2, cap on the integral term
  double integral_band = 0.5;                     ///< m: integrate only while |e_p| is below this
  Vec3 k_att{9.0, 9.0, 3.0};                      ///< attitude error to body rate, 1/s
  Vec3 k_rate{22.0, 22.0, 8.0};                   ///< rate error to angular acceleration, 1/s
  double max_tilt = 35 * std::numbers::pi / 180;  ///< rad (35 degrees exactly)
  double max_acceleration = 6.0;                  ///< m/s^2, horizontal and vertical command limit
};

/// What the vehicle should do now, in the world frame.
struct Reference {
  Vec3 p = Vec3::Zero();  ///< m
  Vec3 v = Vec3::Zero();  ///< m/s (feed-forward)
  Vec3 a = Vec3::Zero();  ///< m/s^2 (feed-forward)
  double yaw = 0;         ///< rad
};

struct ControllerState {
  Vec3 integral = Vec3::Zero();  ///< of the position error, m s
};

/// Stage 1. a = a_ref + kp e_p + kd e_v + ki int(e_p), e = reference - state. Anti-windup:
/// the integral grows only while the command is unsaturated and |e_p| < integral_band
/// (large errors are the proportional term's job), and its term is capped at
/// integral_limit. The result is limited to max_acceleration.
Vec3 desired_acceleration(const Reference& ref, const BodyState& s, const ControllerGains& g,
                          ControllerState& cs, double dt);

struct AttitudeTarget {
  Eigen::Matrix3d R_des = Eigen::Matrix3d::Identity();  ///< desired attitude, body to world
  Vec3 force_W = Vec3::Zero();                          ///< desired total force, N
};

/// Stage 2. Force m (a + g e_z), tilted at most max_tilt from vertical (the horizontal
/// part is shortened, the vertical kept), then body z along it and body x towards yaw.
AttitudeTarget thrust_and_attitude(const Vec3& a_des, double yaw, double mass, double gravity,
                                   double max_tilt);

/// Stage 2b. Collective thrust: the desired force projected on the current body z.
double collective_thrust(const AttitudeTarget& t, const Eigen::Matrix3d& R_WB);

/// Stage 3. omega_des = -k_att e_R with e_R = 1/2 vee(R_d^T R - R^T R_d).
Vec3 desired_body_rates(const Eigen::Matrix3d& R_WB, const Eigen::Matrix3d& R_des,
                        const Vec3& k_att);

/// Stage 4. tau = J k_rate (omega_des - omega) + omega x J omega.
Vec3 body_torque(const Vec3& omega_B, const Vec3& omega_des_B, const Vec3& inertia,
                 const Vec3& k_rate);

}  // namespace levysim

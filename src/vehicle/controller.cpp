#include "levysim/vehicle/controller.hpp"

#include <cmath>

namespace levysim {

Vec3 desired_acceleration(const Reference& ref, const BodyState& s, const ControllerGains& g,
                          ControllerState& cs, double dt) {
  const Vec3 e_p = ref.p - s.p_W;
  const Vec3 e_v = ref.v - s.v_W;
  const Vec3 i_term = g.ki.cwiseProduct(cs.integral);
  Vec3 a = ref.a + g.kp.cwiseProduct(e_p) + g.kd.cwiseProduct(e_v) + i_term;
  const double n = a.norm();
  const bool saturated = n > g.max_acceleration;
  if (saturated) a *= g.max_acceleration / n;
  // Anti-windup: integrate only near the reference and inside the command limits.
  if (!saturated && e_p.norm() < g.integral_band) {
    cs.integral += e_p * dt;
    for (int i = 0; i < 3; ++i) {
      if (g.ki[i] <= 0) continue;
      const double cap = g.integral_limit / g.ki[i];
      cs.integral[i] = std::clamp(cs.integral[i], -cap, cap);
    }
  }
  return a;
}

AttitudeTarget thrust_and_attitude(const Vec3& a_des, double yaw, double mass, double gravity,
                                   double max_tilt) {
  Vec3 f = mass * (a_des + Vec3(0, 0, gravity));
  // Never ask for downward or zero thrust: a quadrotor cannot push down.
  f.z() = std::max(f.z(), 0.05 * mass * gravity);
  const double horizontal = std::hypot(f.x(), f.y());
  const double limit = f.z() * std::tan(max_tilt);
  if (horizontal > limit) {
    f.x() *= limit / horizontal;
    f.y() *= limit / horizontal;
  }
  AttitudeTarget t;
  t.force_W = f;
  const Vec3 zb = f.normalized();
  const Vec3 xc(std::cos(yaw), std::sin(yaw), 0);
  const Vec3 yb = zb.cross(xc).normalized();
  const Vec3 xb = yb.cross(zb);
  t.R_des.col(0) = xb;
  t.R_des.col(1) = yb;
  t.R_des.col(2) = zb;
  return t;
}

double collective_thrust(const AttitudeTarget& t, const Eigen::Matrix3d& R) {
  return std::max(0.0, t.force_W.dot(R.col(2)));
}

Vec3 desired_body_rates(const Eigen::Matrix3d& R, const Eigen::Matrix3d& R_des, const Vec3& k_att) {
  const Eigen::Matrix3d E = 0.5 * (R_des.transpose() * R - R.transpose() * R_des);
  const Vec3 e_R(E(2, 1), E(0, 2), E(1, 0));  // vee of a skew matrix
  return -k_att.cwiseProduct(e_R);
}

Vec3 body_torque(const Vec3& omega, const Vec3& omega_des, const Vec3& J, const Vec3& k_rate) {
  const Vec3 alpha = k_rate.cwiseProduct(omega_des - omega);
  return J.cwiseProduct(alpha) + omega.cross(J.cwiseProduct(omega));
}

}  // namespace levysim

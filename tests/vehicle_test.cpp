#include "levysim/vehicle/vehicle.hpp"

#include <gtest/gtest.h>

namespace levysim {
namespace {

TEST(Vehicle, PresetsMatchThePublishedFacts) {
  const VehicleParams cf = crazyflie();
  EXPECT_NEAR(cf.kf, 3.16e-10 * std::pow(60 / (2 * M_PI), 2), 1e-15);
  EXPECT_NEAR(cf.max_thrust() / (cf.mass * 9.81), 2.25, 1e-9);
  // Hover: sqrt(m g / (4 kf)) = sqrt(0.027 * 9.81 / (4 * 3.16e-10)) = 14476 rpm.
  EXPECT_NEAR(cf.hover_speed(9.81) * 60 / (2 * M_PI), 14476, 1);
  // Yaw torque per thrust 0.005964552 m (Bitcraze firmware, Foerster 2015), so the hover
  // shaft power is 0.005964552 m g w_hover = 2.40 W: below the ~7.9 W a Crazyflie draws
  // electrically (250 mAh at 3.7 V in about 7 minutes), as it must be.
  EXPECT_NEAR(cf.km / cf.kf, 0.005964552, 1e-15);
  const double p_hover = rotor_power(Vec4::Constant(cf.hover_speed(9.81)), cf);
  EXPECT_NEAR(p_hover, 0.005964552 * cf.mass * 9.81 * cf.hover_speed(9.81), 1e-12);
  EXPECT_NEAR(p_hover, 2.40, 0.01);
  EXPECT_LT(p_hover, 0.925 * 3600 / 420);
  EXPECT_DOUBLE_EQ(cf.motor_time_constant, 0.072);
  const VehicleParams hb = hummingbird();
  EXPECT_NEAR(hb.hover_speed(9.81), std::sqrt(0.5 * 9.81 / (4 * 5.57e-6)), 1e-9);
}

TEST(Mixer, InvertsTheAllocation) {
  for (const auto& v : {crazyflie(), hummingbird()}) {
    const Mixer m(v);
    const double hover = v.mass * 9.81;
    for (const Vec3& tau : {Vec3(0, 0, 0), Vec3(1e-4, -2e-4, 1e-5), Vec3(-3e-5, 1e-5, -2e-6)}) {
      const Wrench want{hover, tau * (v.mass / 0.027)};
      const Wrench got = m.wrench_from_speeds(m.rotor_speeds(want));
      EXPECT_NEAR(got.thrust, want.thrust, 1e-9 * hover);
      EXPECT_LT((got.torque_B - want.torque_B).norm(), 1e-9 * hover) << v.name;
    }
  }
}

TEST(Mixer, SaturationKeepsThrustAndRollPitchBeforeYaw) {
  const VehicleParams v = crazyflie();
  const Mixer m(v);
  const double hover = v.mass * 9.81;
  // A yaw demand far beyond the rotors: thrust and roll/pitch survive, yaw is cut.
  const Wrench want{hover, Vec3(2e-4, 0, 1.0)};
  const Wrench got = m.wrench_from_speeds(m.rotor_speeds(want));
  EXPECT_NEAR(got.thrust, hover, 1e-9);
  EXPECT_NEAR(got.torque_B.x(), 2e-4, 1e-9);
  EXPECT_GT(got.torque_B.z(), 0);
  // Speeds always within limits.
  const Vec4 w = m.rotor_speeds({10 * hover, Vec3(1, 1, 1)});
  EXPECT_LE(w.maxCoeff(), v.rotor_speed_max + 1e-9);
  EXPECT_GE(w.minCoeff(), v.rotor_speed_min - 1e-9);
}

TEST(Mixer, SaturatedYawIsTheFeasibleMaximumNotZero) {
  // For the X layout, rotor i's thrust is t_i = F/4 + tau_x / (4 y_i) - tau_y / (4 x_i)
  // + s_i tau_z / (4 c), with c = km / kf and yaw signs s_i. With F and the roll/pitch
  // torque kept, the largest deliverable |tau_z| is 4 c times the smallest headroom:
  // t_max - t_i(0) on the rotors whose thrust the yaw raises, t_i(0) - t_min on the others.
  for (const auto& v : {crazyflie(), hummingbird()}) {
    const Mixer m(v);
    const double c = v.km / v.kf, F = v.mass * 9.81;
    const double t_max = v.kf * v.rotor_speed_max * v.rotor_speed_max;
    const double t_min = v.kf * v.rotor_speed_min * v.rotor_speed_min;
    const auto r = v.rotor_positions();
    const double s[4] = {-1, 1, -1, 1};
    for (const Vec3& rp : {Vec3(0, 0, 0), Vec3(0.05, -0.02, 0), Vec3(-0.03, 0.04, 0)}) {
      const Vec3 tau_rp = rp * F * v.arm;  // well inside the roll/pitch authority
      for (double sign : {1.0, -1.0}) {
        double headroom = 1e300;
        for (std::size_t i = 0; i < 4; ++i) {
          const double t0 = F / 4 + tau_rp.x() / (4 * r[i].y()) - tau_rp.y() / (4 * r[i].x());
          headroom = std::min(headroom, s[i] * sign > 0 ? t_max - t0 : t0 - t_min);
        }
        const double expected = sign * 4 * c * headroom;
        const Wrench got = m.wrench_from_speeds(
            m.rotor_speeds({F, Vec3(tau_rp.x(), tau_rp.y(), sign * 100 * std::abs(expected))}));
        EXPECT_NEAR(got.thrust, F, 1e-9 * F) << v.name;
        EXPECT_NEAR(got.torque_B.x(), tau_rp.x(), 1e-9 * F * v.arm) << v.name;
        EXPECT_NEAR(got.torque_B.y(), tau_rp.y(), 1e-9 * F * v.arm) << v.name;
        EXPECT_NEAR(got.torque_B.z(), expected, 1e-9 * std::abs(expected)) << v.name;
      }
    }
  }
}

TEST(Mixer, PositiveYawTorqueComesFromTheCounterClockwiseReaction) {
  // Speeding up the clockwise rotors (1, 3) gives a positive (counter-clockwise) body
  // yaw torque; the signs of the layout documented in vehicle.hpp.
  const VehicleParams v = crazyflie();
  const Mixer m(v);
  const double h = v.hover_speed(9.81);
  const Wrench w = m.wrench_from_speeds(Vec4(h, h * 1.1, h, h * 1.1));
  EXPECT_GT(w.torque_B.z(), 0);
  EXPECT_NEAR(w.torque_B.x(), 0, 1e-12);
  EXPECT_NEAR(w.torque_B.y(), 0, 1e-12);
}

TEST(Motor, FirstOrderLagIsExact) {
  const VehicleParams v = hummingbird();  // tau = 5 ms
  Vec4 w = Vec4::Zero();
  const Vec4 cmd = Vec4::Constant(1000);
  for (int i = 0; i < 5; ++i) w = motor_step(w, cmd, 1e-3, v);
  EXPECT_NEAR(w[0], 1000 * (1 - std::exp(-1.0)), 1e-9);  // one time constant: 63.2%
  EXPECT_EQ(motor_step(w, Vec4::Constant(1e6), 1.0, v)[0], v.rotor_speed_max);
}

TEST(Vehicle, DragAndPower) {
  const VehicleParams v = hummingbird();
  const Vec3 d = body_drag(Vec3(2, 0, 0), v);
  EXPECT_NEAR(d.x(), -5e-3 * 4, 1e-15);
  EXPECT_NEAR(rotor_power(Vec4::Constant(400), v), 4 * 1.36e-7 * 400 * 400 * 400, 1e-9);
}

}  // namespace
}  // namespace levysim

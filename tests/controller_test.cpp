#include "levysim/vehicle/controller.hpp"

#include <gtest/gtest.h>

#include <limits>

#include "levysim/core/world.hpp"
#include "levysim/physics/quadrotor.hpp"
#include "levysim/vehicle/reference.hpp"

namespace levysim {
namespace {

QuadrotorConfig config(const VehicleParams& v) {
  QuadrotorConfig c;
  c.vehicle = v;
  return c;
}

TEST(Controller, TiltLimitsDefaultToExactDegrees) {
  EXPECT_DOUBLE_EQ(ControllerGains{}.max_tilt, 35 * M_PI / 180);
  EXPECT_DOUBLE_EQ(AgentDef{}.lost_tilt, 80 * M_PI / 180);
}

TEST(Controller, ImpactSpeedIsTheDescentBeforeContact) {
  // Pulled down from 5 m towards a reference deep below the ground: at the first step
  // that touches, Bullet's contact solve has already taken the downward speed out of the
  // state, so the impact is read from the step before.
  QuadrotorConfig c = config(crazyflie());
  c.ground_z = 0.0;
  QuadrotorSim q(c, Vec3(0, 0, 5));
  Reference down;
  down.p = Vec3(0, 0, -50);
  int i = 0;
  while (!q.touching_ground() && i++ < 5000) q.step(down);
  ASSERT_TRUE(q.touching_ground());
  EXPECT_GT(q.descent_before_step(), 4.5);  // at least a 1.05 m free fall's speed
  EXPECT_LT(std::abs(q.state().v_W.z()), 0.5 * q.descent_before_step());
}

TEST(Controller, HoverHoldsAtTheAnalyticRotorSpeed) {
  for (const auto& v : {crazyflie(), hummingbird()}) {
    QuadrotorSim q(config(v), Vec3(0, 0, 2));
    Reference hold;
    hold.p = Vec3(0, 0, 2);
    for (int i = 0; i < 10000; ++i) q.step(hold);  // 10 s
    const double hover = v.hover_speed(9.81);
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(q.rotor_speeds()[i], hover, 1e-3 * hover) << v.name;
    EXPECT_LT((q.state().p_W - hold.p).norm(), 1e-3) << v.name;
    EXPECT_LT(q.state().v_W.norm(), 1e-3);
  }
}

struct StepStats {
  double overshoot, settle_time;
};

// A 1 m step along `axis` from hover; settle: within 5 cm for good.
StepStats step_response(const VehicleParams& v, int axis) {
  QuadrotorSim q(config(v), Vec3::Zero());
  Reference ref;
  ref.p[axis] = 1.0;
  double peak = 0, settle = 0;
  for (int i = 0; i < 8000; ++i) {
    q.step(ref);
    const double x = q.state().p_W[axis];
    peak = std::max(peak, x);
    if (std::abs(x - 1.0) > 0.05) settle = q.time();
  }
  return {peak - 1.0, settle};
}

TEST(Controller, StepResponsesSettleWithSmallOvershoot) {
  // Stated limits: settle within 5 cm of a 1 m step in under 2 s, overshoot under 8%,
  // horizontally and vertically, for both presets (measured: 1.4-1.5 s, 2.6-3.8%).
  for (const auto& v : {crazyflie(), hummingbird()}) {
    for (int axis : {0, 2}) {
      const StepStats s = step_response(v, axis);
      EXPECT_LT(s.settle_time, 2.0) << v.name << " axis " << axis;
      EXPECT_LT(s.overshoot, 0.08) << v.name << " axis " << axis;
    }
  }
}

TEST(Controller, YawTorqueTurnsTheBodyCounterClockwise) {
  QuadrotorSim q(config(hummingbird()), Vec3::Zero());
  Reference ref;
  ref.yaw = 0.5;
  for (int i = 0; i < 4000; ++i) q.step(ref);
  const Eigen::Matrix3d R = q.state().q_WB.toRotationMatrix();
  EXPECT_NEAR(std::atan2(R(1, 0), R(0, 0)), 0.5, 0.02);
}

TEST(Controller, StraightLegAtCruiseSpeedStaysOnTrack) {
  // 30 m along a diagonal at 2 m/s, accelerating at 2 m/s^2: cross-track error stays
  // under 5 cm, and the vehicle cruises at the commanded speed.
  for (const auto& v : {crazyflie(), hummingbird()}) {
    QuadrotorSim q(config(v), Vec3(0, 0, 2));
    const Vec3 d = Vec3(1, 2, 0).normalized();
    const LegReference leg(Vec3(0, 0, 2), d, 30.0, 0.0, 2.0, 2.0);
    double max_cross = 0, speed_mid = 0;
    while (q.time() < leg.duration() + 2) {
      q.step(leg.at(q.time(), 0.0));
      const Vec3 rel = q.state().p_W - leg.start();
      max_cross = std::max(max_cross, (rel - rel.dot(d) * d).norm());
      if (std::abs(q.time() - leg.duration() / 2) < 5e-4) speed_mid = q.state().v_W.norm();
    }
    EXPECT_LT(max_cross, 0.05) << v.name;
    EXPECT_NEAR(speed_mid, 2.0, 0.02) << v.name;
    EXPECT_LT((q.state().p_W - (leg.start() + 30 * d)).norm(), 0.05) << v.name;
  }
}

TEST(Controller, IntegralRemovesASteadyDisturbance) {
  // A steady 3 m/s wind pushes through rotor and body drag (1.4 m/s^2 on the
  // Hummingbird): the offset starts near 1.4 / kp = 0.36 m and the integral removes it
  // with a time constant near kp / ki = 8 s; after 60 s it is below 5 mm.
  QuadrotorSim q(config(hummingbird()), Vec3::Zero());
  Reference ref;
  for (int i = 0; i < 60000; ++i) q.step(ref, Vec3(3, 0, 0));
  EXPECT_LT(q.state().p_W.norm(), 5e-3);
}

TEST(Reference, TrapezoidHitsItsEndsAndSpeeds) {
  const LegReference leg(Vec3::Zero(), Vec3::UnitX(), 10.0, 0.0, 2.0, 1.0);
  EXPECT_NEAR(leg.duration(), 2 + 3 + 2, 1e-12);  // 2 s up, 6 m at 2 m/s, 2 s down
  EXPECT_NEAR(leg.at(3.5, 0).v.x(), 2.0, 1e-12);
  EXPECT_NEAR(leg.at(leg.duration(), 0).p.x(), 10.0, 1e-12);
  EXPECT_NEAR(leg.at(leg.duration(), 0).v.x(), 0.0, 1e-12);
  const LegReference tri(Vec3::Zero(), Vec3::UnitX(), 1.0, 0.0, 2.0, 1.0);  // never cruises
  EXPECT_NEAR(tri.at(1.0, 0).v.x(), 1.0, 1e-12);
  EXPECT_NEAR(tri.at(tri.duration(), 0).p.x(), 1.0, 1e-12);
  const LegReference moving(Vec3::Zero(), Vec3::UnitX(), 10.0, 2.0, 2.0, 1.0);  // already at speed
  EXPECT_NEAR(moving.at(0.0, 0).v.x(), 2.0, 1e-12);
  EXPECT_NEAR(moving.at(moving.duration(), 0).p.x(), 10.0, 1e-12);
}

TEST(Controller, NonFiniteCommandsNeverReachBullet) {
  // A NaN reference makes every command NaN: the step is refused, the state stays the
  // last finite one, and diverged() says so (the agent then ends lost_control).
  QuadrotorSim q(config(crazyflie()), Vec3(0, 0, 2));
  Reference ref;
  ref.p = Vec3(0, 0, 2);
  for (int i = 0; i < 10; ++i) q.step(ref);
  EXPECT_FALSE(q.diverged());
  ref.p.x() = std::numeric_limits<double>::quiet_NaN();
  for (int i = 0; i < 20 && !q.diverged(); ++i) q.step(ref);  // at the next outer-loop step
  ASSERT_TRUE(q.diverged());
  const BodyState before = q.state();
  const auto steps = q.steps();
  for (int i = 0; i < 10; ++i) q.step(ref);
  EXPECT_EQ(q.steps(), steps);
  EXPECT_TRUE(q.state().p_W.allFinite() && q.state().q_WB.coeffs().allFinite());
  EXPECT_EQ(q.state().p_W, before.p_W);
}

}  // namespace
}  // namespace levysim

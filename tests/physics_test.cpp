#include "levysim/physics/physics.hpp"

#include <gtest/gtest.h>

namespace levysim {
namespace {

constexpr double g = 9.81, dt = 1e-3;

TEST(Physics, FreeFallMatchesTheAnalyticAnswer) {
  // Bullet integrates semi-implicitly (v then x), so after n steps
  // z = z0 - g dt^2 n (n + 1) / 2: within g dt t of the continuous answer g t^2 / 2.
  PhysicsWorld w(g);
  const int b = w.add_body(1.0, Vec3(0.1, 0.1, 0.1), 0.1, BodyState{});
  const int n = 1000;
  for (int i = 0; i < n; ++i) w.step(dt);
  const double t = n * dt;
  const BodyState s = w.state(b);
  EXPECT_NEAR(s.p_W.z(), -0.5 * g * t * t, g * dt * t);
  EXPECT_NEAR(s.p_W.z(), -g * dt * dt * n * (n + 1) / 2.0, 1e-9);  // exactly the scheme
  EXPECT_NEAR(s.v_W.z(), -g * t, 1e-9);
}

TEST(Physics, ProjectileAndNoDefaultDamping) {
  PhysicsWorld w(g);
  BodyState s0;
  s0.v_W = Vec3(3, 0, 4);
  const int b = w.add_body(0.5, Vec3(1e-3, 1e-3, 1e-3), 0.05, s0);
  const int n = 2000;  // 2 s, long enough for Bullet's sleeping and damping to show
  for (int i = 0; i < n; ++i) w.step(dt);
  const BodyState s = w.state(b);
  EXPECT_NEAR(s.p_W.x(), 3.0 * n * dt, 1e-9);  // no drag, no damping
  EXPECT_NEAR(s.v_W.x(), 3.0, 1e-12);
  EXPECT_NEAR(s.p_W.z(), 4.0 * n * dt - 0.5 * g * (n * dt) * (n * dt), g * dt * n * dt);
}

TEST(Physics, SpinKeepsItsRateAndTorqueAcceleratesAboutTheRightAxis) {
  PhysicsWorld w(0.0);
  BodyState s0;
  s0.omega_B = Vec3(0, 0, 2.0);
  const int b = w.add_body(1.0, Vec3(0.01, 0.01, 0.02), 0.1, s0);
  for (int i = 0; i < 3000; ++i) w.step(dt);  // 3 s: would fall asleep with deactivation
  EXPECT_NEAR(w.state(b).omega_B.z(), 2.0, 1e-9);
  // A body-z torque of 0.02 N m on Izz = 0.02 kg m^2: 1 rad/s^2.
  for (int i = 0; i < 1000; ++i) {
    w.apply(b, Vec3::Zero(), Vec3(0, 0, 0.02));
    w.step(dt);
  }
  EXPECT_NEAR(w.state(b).omega_B.z(), 3.0, 1e-6);
}

TEST(Physics, AttitudeIntegrationIsExactOnlyBelowAQuarterPiPerStep) {
  // Bullet clamps |omega| to (pi/2) / dt, but integrates the attitude exactly only while
  // |omega| dt stays below pi/4 (btTransformUtil's ANGULAR_MOTION_THRESHOLD): 785 rad/s
  // at 1 kHz. Above it the angle is clamped inside the quaternion update: a body at
  // 1000 rad/s (1 rad a step) turns 0.971 rad, and its rate is left at 1000.
  auto turn = [](double rate) {
    PhysicsWorld w(0.0);
    BodyState s0;
    s0.omega_B = Vec3(0, 0, rate);
    const int b = w.add_body(1.0, Vec3(0.01, 0.01, 0.02), 0.1, s0);
    w.step(dt);
    EXPECT_NEAR(w.state(b).omega_B.z(), rate, 1e-9);
    return w.state(b).q_WB.angularDistance(Eigen::Quaterniond::Identity());
  };
  EXPECT_NEAR(turn(700.0), 0.7, 1e-9);
  EXPECT_NEAR(turn(780.0), 0.78, 1e-9);
  EXPECT_GT(std::abs(turn(800.0) - 0.8), 1e-3);
  EXPECT_NEAR(turn(1000.0), 0.9706, 1e-4);
}

TEST(Physics, ForcesLastOneStep) {
  PhysicsWorld w(0.0);
  const int b = w.add_body(2.0, Vec3(0.1, 0.1, 0.1), 0.1, BodyState{});
  w.apply(b, Vec3(4, 0, 0), Vec3::Zero());  // 2 m/s^2 for one step
  w.step(dt);
  w.step(dt);
  EXPECT_NEAR(w.state(b).v_W.x(), 2.0 * dt, 1e-12);
}

TEST(Physics, GroundContactIsReported) {
  PhysicsWorld w(g, 0.0);
  BodyState s0;
  s0.p_W = Vec3(0, 0, 0.5);
  const int b = w.add_body(1.0, Vec3(0.1, 0.1, 0.1), 0.1, s0);
  bool touched = false;
  for (int i = 0; i < 1000 && !touched; ++i) {
    w.step(dt);
    touched = w.touching_ground(b);
  }
  EXPECT_TRUE(touched);
  EXPECT_GT(w.state(b).p_W.z(), 0.05);  // resting on the plane, not through it
}

}  // namespace
}  // namespace levysim

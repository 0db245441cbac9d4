// Rotor drag at the hubs (RotorPy's aerodynamics): the damping moments against their
// analytic values, and an open-loop flight of levysim (Bullet) against an independent
// integrator of RotorPy's rigid-body equations, written here from the published model
// with none of levysim's vehicle code, agreeing within levysim's own integration error
// (measured by halving its step).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "levysim/io/world_io.hpp"
#include "levysim/physics/quadrotor.hpp"
#include "levysim/vehicle/vehicle.hpp"

namespace levysim {
namespace {

VehicleParams at_hubs(VehicleParams v) {
  v.rotor_drag_at_hubs = true;
  return v;
}

TEST(RotorDrag, DampsRotationsAsTheAnalyticModelSays) {
  for (const VehicleParams& v : {at_hubs(crazyflie()), at_hubs(hummingbird())}) {
    const double w = v.hover_speed(9.81), a2 = v.arm * v.arm;
    const Vec4 ws = Vec4::Constant(w);
    const double k_d = v.rotor_drag.x(), k_z = v.rotor_drag.z();
    // Roll and pitch: each hub moves along the rotor axis at p y_i (or -q x_i).
    const DragWrench roll = rotor_drag_wrench(ws, Vec3::Zero(), Vec3(1, 0, 0), v);
    EXPECT_NEAR(roll.torque_B.x(), -2 * k_z * w * a2, 1e-12 * std::abs(k_z * w));
    EXPECT_NEAR(roll.torque_B.y(), 0, 1e-15);
    EXPECT_NEAR(roll.force_B.norm(), 0, 1e-15);  // symmetric: the forces cancel
    const DragWrench pitch = rotor_drag_wrench(ws, Vec3::Zero(), Vec3(0, 1, 0), v);
    EXPECT_NEAR(pitch.torque_B.y(), -2 * k_z * w * a2, 1e-12 * std::abs(k_z * w));
    // Yaw: each hub moves in the rotor plane at r arm.
    const DragWrench yaw = rotor_drag_wrench(ws, Vec3::Zero(), Vec3(0, 0, 1), v);
    EXPECT_NEAR(yaw.torque_B.z(), -4 * k_d * w * a2, 1e-12 * std::abs(k_d * w));
    // Translation alone: the centre model's force, no moment.
    const Vec3 air(3, -2, 1);
    const DragWrench slide = rotor_drag_wrench(ws, air, Vec3::Zero(), v);
    EXPECT_LT((slide.force_B - rotor_drag_force(ws, air, v)).norm(), 1e-15);
    EXPECT_LT(slide.torque_B.norm(), 1e-12 * slide.force_B.norm() * v.arm);
    VehicleParams centre = v;
    centre.rotor_drag_at_hubs = false;
    EXPECT_EQ(rotor_drag_wrench(ws, air, Vec3(1, 2, 3), centre).torque_B, Vec3::Zero());
  }
  // The figure: the Hummingbird's roll damping at hover, about 6.3e-3 N m s/rad.
  const VehicleParams h = at_hubs(hummingbird());
  const double damping =
      -rotor_drag_wrench(Vec4::Constant(h.hover_speed(9.81)), Vec3::Zero(), Vec3(1, 0, 0), h)
           .torque_B.x();
  EXPECT_NEAR(damping, 6.3e-3, 0.05e-3);
}

// RotorPy's multirotor model, from its paper and documentation: per rotor i at r_i,
// thrust k_eta w_i^2 along body z, yaw moment k_m w_i^2 by spin direction, rotor drag
// -w_i diag(k_d, k_d, k_z) v_i at the hub (v_i the hub's air velocity), parasitic drag
// -|v| diag(c) v; Newton-Euler in the body frame; first-order motors. RK4, fine step.
struct Ref {
  Vec3 p = Vec3::Zero(), v = Vec3::Zero(), omega = Vec3::Zero();
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  Vec4 w = Vec4::Zero();
};

struct RefModel {
  double mass, kf, km, arm, tau, g = 9.81;
  Vec3 inertia, c_d, k_rotor;
  bool hubs = true;
  double k_h = 0, k_flap = 0;                // translational lift and flapping, RotorPy's names
  std::array<double, 4> spin{-1, 1, -1, 1};  // rotors 0 and 2 counter-clockwise from above
  // Rotor positions in units of arm: levysim's X (0 front-left, then counter-clockwise).
  std::array<Vec3, 4> at{Vec3(M_SQRT1_2, M_SQRT1_2, 0), Vec3(-M_SQRT1_2, M_SQRT1_2, 0),
                         Vec3(-M_SQRT1_2, -M_SQRT1_2, 0), Vec3(M_SQRT1_2, -M_SQRT1_2, 0)};

  struct D {
    Vec3 dp, dv, domega;
    Eigen::Vector4d dq;
    Vec4 dw;
  };
  D deriv(const Ref& s, const Vec4& w_cmd, const Vec3& wind) const {
    const Eigen::Matrix3d R = s.q.normalized().toRotationMatrix();
    const Vec3 air = R.transpose() * (s.v - wind);
    Vec3 F = -c_d.cwiseProduct(air) * air.norm(), M = Vec3::Zero();
    for (int i = 0; i < 4; ++i) {
      const Vec3 r = arm * at[static_cast<std::size_t>(i)];
      const Vec3 hub_air = hubs ? Vec3(air + s.omega.cross(r)) : air;
      // Translational lift: more thrust with the hub's in-plane air speed squared.
      const double lift = k_h * (hub_air.x() * hub_air.x() + hub_air.y() * hub_air.y());
      const Vec3 thrust(0, 0, kf * s.w[i] * s.w[i] + lift);
      const Vec3 drag = -s.w[i] * k_rotor.cwiseProduct(hub_air);
      F += thrust + drag;
      // At the hubs each drag force has its moment; the centre model has none.
      M +=
          r.cross(hubs ? Vec3(thrust + drag) : thrust) + Vec3(0, 0, spin[i] * km * s.w[i] * s.w[i]);
      // Flapping: -k_flap w_i (v_i x e_z), RotorPy's hat(v_i) e_z.
      M += -k_flap * s.w[i] * hub_air.cross(Vec3::UnitZ());
    }
    D d;
    d.dp = s.v;
    d.dv = R * F / mass - Vec3(0, 0, g);
    const Vec3 Jw = inertia.cwiseProduct(s.omega);
    d.domega = (M - s.omega.cross(Jw)).cwiseQuotient(inertia);
    const Eigen::Quaterniond dq =
        s.q * Eigen::Quaterniond(0, s.omega.x(), s.omega.y(), s.omega.z());
    d.dq = 0.5 * dq.coeffs();
    d.dw = (w_cmd - s.w) / tau;
    return d;
  }
  static Ref add(const Ref& s, const D& d, double h) {
    Ref o = s;
    o.p += h * d.dp, o.v += h * d.dv, o.omega += h * d.domega, o.w += h * d.dw;
    o.q.coeffs() += h * d.dq;
    return o;
  }
  void step(Ref& s, const Vec4& w_cmd, const Vec3& wind, double h) const {
    const D k1 = deriv(s, w_cmd, wind), k2 = deriv(add(s, k1, h / 2), w_cmd, wind),
            k3 = deriv(add(s, k2, h / 2), w_cmd, wind), k4 = deriv(add(s, k3, h), w_cmd, wind);
    s.p += h / 6 * (k1.dp + 2 * k2.dp + 2 * k3.dp + k4.dp);
    s.v += h / 6 * (k1.dv + 2 * k2.dv + 2 * k3.dv + k4.dv);
    s.omega += h / 6 * (k1.domega + 2 * k2.domega + 2 * k3.domega + k4.domega);
    s.w += h / 6 * (k1.dw + 2 * k2.dw + 2 * k3.dw + k4.dw);
    s.q.coeffs() += h / 6 * (k1.dq + 2 * k2.dq + 2 * k3.dq + k4.dq);
    s.q.normalize();
  }
};

// The open-loop profile: differential thrust around hover (roll, pitch and yaw at once),
// in a 2 m/s wind, for 1.5 s. Commands change every 1 ms (held between).
Vec4 command(double t, double w_h) {
  Vec4 c;
  for (int i = 0; i < 4; ++i)
    c[i] = w_h * (1 + 0.03 * std::sin(2 * std::numbers::pi * (1.5 + 0.4 * i) * t + 1.1 * i));
  return c;
}
const Vec3 kWind(2.0, -1.0, 0.0);

struct Final {
  Vec3 p;
  Eigen::Quaterniond q;
};

// rotorpy: the commands are RotorPy's r1..r4 and reach levysim through rotorpy_order.
Final fly_levysim(const VehicleParams& v, double rate, bool rotorpy = false) {
  QuadrotorConfig c;
  c.vehicle = v;
  c.physics_rate = rate;
  c.control_rate = rate;
  QuadrotorSim sim(c, Vec3::Zero());
  const double w_h = v.hover_speed(9.81);
  const int n = static_cast<int>(std::lround(1.5 * rate)), hold = static_cast<int>(rate / 1000);
  for (int k = 0; k < n; ++k) {
    const Vec4 c = command((k / hold) * 1e-3, w_h);
    sim.step_rotors(rotorpy ? rotorpy_order(c) : c, kWind);
  }
  return {sim.state().p_W, sim.state().q_WB};
}

Final fly_reference(const VehicleParams& v, bool hubs, bool rotorpy_layout = false) {
  RefModel m{v.mass,       v.kf, v.km,  v.arm,   v.motor_time_constant, 9.81, v.inertia, v.drag,
             v.rotor_drag, hubs, v.k_h, v.k_flap};
  if (rotorpy_layout) {
    // RotorPy's hummingbird_params: r1..r4 = d (+-0.70710678118, ...) and
    // rotor_directions [1, -1, 1, -1] (the sign of each rotor's yaw moment).
    m.at = {Vec3(M_SQRT1_2, M_SQRT1_2, 0), Vec3(M_SQRT1_2, -M_SQRT1_2, 0),
            Vec3(-M_SQRT1_2, -M_SQRT1_2, 0), Vec3(-M_SQRT1_2, M_SQRT1_2, 0)};
    m.spin = {1, -1, 1, -1};
  }
  Ref s;
  const double w_h = v.hover_speed(9.81), h = 1e-5;  // 100 RK4 steps per command
  s.w = Vec4::Constant(w_h);
  for (int k = 0; k < 150000; ++k) m.step(s, command((k / 100) * 1e-3, w_h), kWind, h);
  return {s.p, s.q};
}

double angle(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return a.angularDistance(b);
}

TEST(RotorDrag, OpenLoopFlightAgreesWithAnIndependentRotorPyIntegrator) {
  for (const VehicleParams& v : {at_hubs(crazyflie()), at_hubs(hummingbird())}) {
    const Final ref = fly_reference(v, true), centre = fly_reference(v, false);
    const Final l1 = fly_levysim(v, 1000), l2 = fly_levysim(v, 2000);
    const double e1 = (l1.p - ref.p).norm(), e2 = (l2.p - ref.p).norm();
    const double halving = (l1.p - l2.p).norm();
    const double a1 = angle(l1.q, ref.q), a_halving = angle(l1.q, l2.q);
    // First order: the 1 kHz error is about twice the change from halving the step.
    EXPECT_LT(e1, 3 * halving + 1e-6) << v.name << ": " << e1 << " m vs halving " << halving;
    EXPECT_LT(a1, 3 * a_halving + 1e-6) << v.name << ": " << a1 << " rad vs " << a_halving;
    EXPECT_LT(e2, e1) << v.name;
    // And the test can tell the models apart: the hub moments move the flight by far more.
    const double model = (ref.p - centre.p).norm();
    EXPECT_GT(model, 5 * e1) << v.name << ": hub vs centre " << model << " m, error " << e1;
    // levysim's centre model against the reference's, the same way.
    VehicleParams c = v;
    c.rotor_drag_at_hubs = false;
    const Final c1 = fly_levysim(c, 1000), c2 = fly_levysim(c, 2000);
    EXPECT_LT((c1.p - centre.p).norm(), 3 * (c1.p - c2.p).norm() + 1e-6) << v.name;
    std::printf(
        "%s: |levysim - reference| %.3g m and %.3g rad at 1 kHz, %.3g m at 2 kHz; "
        "halving moves it %.3g m; hubs vs centre %.3g m, %.3g rad\n",
        v.name.c_str(), e1, a1, e2, halving, model, angle(ref.q, centre.q));
  }
}

TEST(RotorSpin, RotorPysOrderAndSpinsFlyAsRotorPyDoes) {
  // The Hummingbird as RotorPy lays it out: its rotor numbering and mirrored spins.
  VehicleParams v = at_hubs(hummingbird());
  v.spin_rotorpy = true;
  const Final ref = fly_reference(v, true, true);
  const Final l1 = fly_levysim(v, 1000, true), l2 = fly_levysim(v, 2000, true);
  const double e1 = (l1.p - ref.p).norm(), halving = (l1.p - l2.p).norm();
  EXPECT_LT(e1, 3 * halving + 1e-6) << e1 << " m vs halving " << halving;
  EXPECT_LT(angle(l1.q, ref.q), 3 * angle(l1.q, l2.q) + 1e-6);
  // levysim's own spins with the same commands fly a mirrored yaw: far off.
  VehicleParams own = v;
  own.spin_rotorpy = false;
  const Final mirrored = fly_levysim(own, 1000, true);
  EXPECT_GT(angle(mirrored.q, ref.q), 20 * angle(l1.q, ref.q));
  // The order map is its own inverse.
  const Vec4 w(1, 2, 3, 4);
  EXPECT_EQ(rotorpy_order(rotorpy_order(w)), w);
  EXPECT_EQ(rotorpy_order(w), Vec4(1, 4, 3, 2));
}

TEST(RotorLift, TranslationalLiftAndFlappingHaveTheirAnalyticWrench) {
  VehicleParams v = at_hubs(hummingbird());
  v.k_h = 3.39e-3;  // a translational-lift coefficient of the Hummingbird's order
  v.k_flap = 2e-5;
  const double w = v.hover_speed(9.81);
  const Vec4 ws = Vec4::Constant(w);
  // Pure translation at (3, -1, 0.5) m/s: each hub adds k_h (9 + 1) of thrust; no net
  // moment from the lift (symmetric), and the flapping moment -k_flap 4 w (v_y, -v_x, 0).
  const Vec3 air(3, -1, 0.5);
  VehicleParams drag_only = v;
  drag_only.k_h = drag_only.k_flap = 0;
  const DragWrench all = rotor_drag_wrench(ws, air, Vec3::Zero(), v);
  const DragWrench base = rotor_drag_wrench(ws, air, Vec3::Zero(), drag_only);
  EXPECT_NEAR(all.force_B.z() - base.force_B.z(), 4 * v.k_h * 10, 1e-12);
  EXPECT_NEAR((all.force_B - base.force_B).head<2>().norm(), 0, 1e-15);
  const Vec3 flap = -v.k_flap * 4 * w * Vec3(air.y(), -air.x(), 0);
  EXPECT_LT((all.torque_B - base.torque_B - flap).norm(), 1e-12 * flap.norm());
  // Without hubs, the same lift and flapping on the body's air velocity.
  VehicleParams centre = v;
  centre.rotor_drag_at_hubs = false;
  const DragWrench c = rotor_drag_wrench(ws, air, Vec3::Zero(), centre);
  EXPECT_NEAR(c.force_B.z() - rotor_drag_force(ws, air, centre).z(), 4 * v.k_h * 10, 1e-12);
  EXPECT_LT((c.torque_B - flap).norm(), 1e-12 * flap.norm());
}

TEST(RotorLift, OpenLoopFlightWithLiftAndFlappingAgreesWithTheReference) {
  VehicleParams v = at_hubs(hummingbird());
  v.k_h = 3.39e-3;
  v.k_flap = 2e-5;
  const Final ref = fly_reference(v, true);
  const Final l1 = fly_levysim(v, 1000), l2 = fly_levysim(v, 2000);
  const double e1 = (l1.p - ref.p).norm(), halving = (l1.p - l2.p).norm();
  EXPECT_LT(e1, 3 * halving + 1e-6) << e1 << " m vs halving " << halving;
  EXPECT_LT(angle(l1.q, ref.q), 3 * angle(l1.q, l2.q) + 1e-6);
  // The terms matter at this wind: without them the flight ends far from the reference.
  VehicleParams off = v;
  off.k_h = off.k_flap = 0;
  const Final without = fly_levysim(off, 1000);
  EXPECT_GT((without.p - ref.p).norm(), 5 * e1);
  std::printf(
      "lift and flapping: |levysim - reference| %.3g m, halving %.3g m, without them %.3g m\n", e1,
      halving, (without.p - ref.p).norm());
}

TEST(RotorNoise, RotorSpeedsDeviateWithTheirStatedStandardDeviation) {
  // Open loop at the hover command: the speed is the motor model's (constant) plus an OU
  // deviation of standard deviation motor_noise and correlation time tau (5 ms). Over 40 s,
  // about 40 / (2 tau) = 4000 independent samples per rotor, 4 rotors: the standard
  // deviation's relative SE is 1 / sqrt(2 * 16000) = 0.6%; 4% is over 6 SE.
  VehicleParams v = hummingbird();
  v.motor_noise = 20;
  QuadrotorConfig c;
  c.vehicle = v;
  c.seed = 9;
  QuadrotorSim sim(c, Vec3::Zero());
  const double w_h = v.hover_speed(9.81);
  double s2 = 0, s1 = 0;
  const int n = 40000;
  for (int k = 0; k < n; ++k) {
    sim.step_rotors(Vec4::Constant(w_h));
    const Vec4 d = sim.rotor_speeds() - Vec4::Constant(w_h);
    s1 += d.sum();
    s2 += d.squaredNorm();
  }
  EXPECT_NEAR(std::sqrt(s2 / (4 * n)), 20.0, 0.8);
  EXPECT_NEAR(s1 / (4 * n), 0.0, 1.0);  // mean SE about 0.16 rad/s
  // Off by default: the speeds stay exactly the motor model's.
  QuadrotorConfig quiet = c;
  quiet.vehicle.motor_noise = 0;
  QuadrotorSim q(quiet, Vec3::Zero());
  for (int k = 0; k < 100; ++k) q.step_rotors(Vec4::Constant(w_h));
  EXPECT_EQ(q.rotor_speeds(), Vec4::Constant(w_h));
}

TEST(RotorDrag, TheWorldKeyChoosesTheModel) {
  // Default: the centre model (levysim's so far); `hubs` on request; anything else refused.
  const std::string path = std::string(LEVYSIM_SOURCE_DIR) + "/worlds/quadrotor_two_clusters.yaml";
  EXPECT_FALSE(load_world(path).agent.vehicle.rotor_drag_at_hubs);
  const World hubs = load_world(path, {"agent.vehicle={preset: hummingbird, rotor_drag_at: hubs}"});
  EXPECT_TRUE(hubs.agent.vehicle.rotor_drag_at_hubs);
  EXPECT_EQ(hubs.agent.vehicle.name, "hummingbird");
  EXPECT_EQ(world_to_json(hubs)["agent"]["vehicle"]["rotor_drag_at"], "hubs");
  EXPECT_EQ(world_to_json(hubs)["agent"]["vehicle"]["spin"], "levysim");
  EXPECT_TRUE(load_world(path, {"agent.vehicle={preset: hummingbird, spin: rotorpy}"})
                  .agent.vehicle.spin_rotorpy);
  EXPECT_THROW(load_world(path, {"agent.vehicle={preset: hummingbird, spin: left}"}), WorldError);
  try {
    load_world(path, {"agent.vehicle={preset: crazyflie, rotor_drag_at: sideways}"});
    FAIL() << "rotor_drag_at: sideways loaded";
  } catch (const WorldError& e) {
    EXPECT_NE(std::string(e.what()).find("agent.vehicle.rotor_drag_at: must be hubs or centre"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace levysim

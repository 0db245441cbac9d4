#pragma once
/// @file vehicle.hpp
/// A quadrotor's parameters and the maps between rotor speeds and the body wrench.
///
/// Rotors in an X: rotor i sits at angle 45 + 90 i degrees from the body +x axis, at
/// distance `arm`: 0 front-left, 1 rear-left, 2 rear-right, 3 front-right. Thrust
/// T_i = kf w_i^2 along body +z; reaction torque about body z is km w_i^2 times
/// yaw_sign_i, with rotors 0 and 2 spinning counter-clockwise seen from above
/// (yaw_sign -1) and 1 and 3 clockwise (+1). RotorPy numbers its rotors r1..r4 at
/// front-left, front-right, rear-right, rear-left (levysim's 0, 3, 2, 1: rotorpy_order)
/// and gives them the mirrored spins (torque signs +1, -1, +1, -1): each convention is
/// self-consistent; `agent.vehicle.spin: rotorpy` takes RotorPy's.
/// Wrench from thrusts: F = sum T_i; tau_x = sum y_i T_i; tau_y = -sum x_i T_i;
/// tau_z = (km/kf) sum yaw_sign_i T_i.

#include <array>
#include <optional>
#include <string>

#include "levysim/core/types.hpp"
#include "levysim/vehicle/battery.hpp"
#include "levysim/vehicle/imu.hpp"

namespace levysim {

struct VehicleParams {
  std::string name = "crazyflie";
  double mass = 0.027;                    ///< kg
  Vec3 inertia{1.4e-5, 1.4e-5, 2.17e-5};  ///< principal moments, kg m^2
  double arm = 0.0397;                    ///< centre to rotor, m
  double kf = 2.88e-8;                    ///< thrust, N / (rad/s)^2
  double km = 1.71873e-10;                ///< yaw torque, N m / (rad/s)^2 (0.005964552 m x kf)
  double motor_time_constant = 0.072;     ///< first-order lag, s
  double rotor_speed_min = 0;             ///< rad/s
  double rotor_speed_max = 2274;          ///< rad/s
  Vec3 drag{3e-4, 3e-4, 6e-4};            ///< quadratic body drag, N / (m/s)^2, body axes
  double collision_radius = 0.06;         ///< m, for ground contact
  /// Rotor (induced) drag coefficients K = (k_d, k_d, k_z): in the rotor plane (x, y) and
  /// along the axis (z); N / ((rad/s) (m/s)). See rotor_drag_wrench.
  Vec3 rotor_drag{9.1785e-7, 9.1785e-7, 10.311e-7};
  /// Where rotor drag acts (agent.vehicle.rotor_drag_at): true, `hubs` (RotorPy's model):
  /// each rotor on its own air velocity, so rotations are damped; false, `centre` (the
  /// default for now, levysim's model so far): one force on the body's air velocity, no
  /// moment. README, "The quadrotor", says why the default has not moved yet.
  bool rotor_drag_at_hubs = false;
  /// Spin directions (agent.vehicle.spin): false, `levysim` (the default): yaw signs
  /// -1, +1, -1, +1 for rotors 0..3; true, `rotorpy`: the mirror, RotorPy's, so that
  /// rotor speeds exchanged with RotorPy (in rotorpy_order) give the same flight.
  bool spin_rotorpy = false;
  /// Translational lift (RotorPy's k_h), N / (m/s)^2: each rotor's thrust grows by
  /// k_h (v_ix^2 + v_iy^2) with its hub's in-plane air speed. Both presets: 0, as RotorPy's.
  double k_h = 0;
  /// Blade flapping (RotorPy's k_flap), N m / ((rad/s) (m/s)): a moment
  /// -k_flap w_i (v_iy, -v_ix, 0) at each hub. Both presets: 0, as RotorPy's.
  double k_flap = 0;
  /// Rotor-speed noise, rad/s: each rotor's speed deviates from the motor model by an
  /// Ornstein-Uhlenbeck process with this standard deviation and the motor's time
  /// constant (so the figure does not depend on the physics rate). 0: none.
  double motor_noise = 0;
  /// The vehicle's IMU (used when navigation.attitude is imu), if it has one. Only the
  /// presets (crazyflie(), hummingbird()) carry one: a vehicle file without `imu:` has none,
  /// and navigation.attitude: imu is then refused rather than given someone else's.
  std::optional<ImuParams> imu;
  /// The vehicle's own battery (agent.battery: preset), if it has one; likewise.
  std::optional<BatteryParams> battery;
  /// The yaw sign of each rotor (0..3) under `spin`.
  std::array<double, 4> yaw_signs() const;

  /// Rotor speed that holds the vehicle in hover: sqrt(m g / (4 kf)).
  double hover_speed(double g) const;
  double max_thrust() const { return 4 * kf * rotor_speed_max * rotor_speed_max; }
  /// Rotor positions in body axes, m.
  std::array<Vec3, 4> rotor_positions() const;
};

/// The presets shipped in worlds/vehicles/ (docs/model.md, section 7), also built in.
VehicleParams crazyflie();
VehicleParams hummingbird();

/// Rotor speeds (or anything per rotor) between levysim's order and RotorPy's r1..r4; the
/// map is its own inverse.
Vec4 rotorpy_order(const Vec4& w);

/// Collective thrust (N) and body torque (N m).
struct Wrench {
  double thrust = 0;
  Vec3 torque_B = Vec3::Zero();
};

/// Allocation: the wrench of four rotor thrusts, and its inverse with saturation.
class Mixer {
 public:
  explicit Mixer(const VehicleParams& v);

  /// A * T (thrusts in N).
  Wrench wrench(const Vec4& thrusts) const;
  Wrench wrench_from_speeds(const Vec4& w) const;

  /// Rotor speeds (rad/s) that produce `want` if the rotors can; otherwise the closest
  /// wrench in this order of priority: collective thrust (clamped to the feasible
  /// range), then roll and pitch torque, then yaw torque, each scaled down only as far
  /// as needed.
  Vec4 rotor_speeds(const Wrench& want) const;

  const Eigen::Matrix4d& allocation() const { return A_; }

 private:
  bool feasible(const Vec4& t) const;
  Vec4 thrusts(double F, const Vec3& tau) const;
  Eigen::Matrix4d A_, A_inv_;
  double kf_, t_min_, t_max_;
};

/// First-order motor lag over dt, exact: w += (w_cmd - w)(1 - exp(-dt / tau)),
/// clamped to the speed limits.
Vec4 motor_step(const Vec4& w, const Vec4& w_cmd, double dt, const VehicleParams& v);
/// The same with the factor 1 - exp(-dt / tau) computed once (motor_factor).
Vec4 motor_step_with(const Vec4& w, const Vec4& w_cmd, double factor, const VehicleParams& v);
double motor_factor(double dt, const VehicleParams& v);

/// Quadratic parasitic drag in body axes: -c_i v_i |v| for air-relative velocity v_B.
Vec3 body_drag(const Vec3& v_air_B, const VehicleParams& v);

/// Rotor drag at the centre: -(sum w_i) K (.) v_air_B, N (body axes; no moment).
Vec3 rotor_drag_force(const Vec4& w, const Vec3& v_air_B, const VehicleParams& v);

/// Rotor aerodynamics as a wrench in body axes (RotorPy's model): rotor drag, and, when
/// k_h or k_flap is set, translational lift and flapping. Rotor i at r_i (rotor_positions)
/// moves through the air at v_i = v_air_B + omega_B x r_i and feels F_i = -w_i K (.) v_i;
/// the wrench is F = sum F_i and tau = sum r_i x F_i. With rotor_drag_at_hubs false, F =
/// rotor_drag_force(w, v_air_B) and tau = 0. At equal speeds w and roll rate p the moment
/// damps the roll: tau_x = -2 k_z w arm^2 p (Hummingbird at hover: 6.3e-3 N m per rad/s).
/// Translational lift adds L_i = k_h (v_ix^2 + v_iy^2) along body z at r_i (force and
/// moment r_i x L_i); flapping adds the moment -k_flap w_i (v_iy, -v_ix, 0). Without hubs,
/// v_i = v_air_B for every rotor.
struct DragWrench {
  Vec3 force_B = Vec3::Zero();   ///< N
  Vec3 torque_B = Vec3::Zero();  ///< N m
};
/// `r`, when given, is v.rotor_positions() computed once (the physics step passes it).
DragWrench rotor_drag_wrench(const Vec4& w, const Vec3& v_air_B, const Vec3& omega_B,
                             const VehicleParams& v, const std::array<Vec3, 4>* r = nullptr);

/// Rotor mechanical (shaft) power sum(Q_i w_i) = km sum(w_i^3), W. A battery supplies more:
/// this is before motor, driver and electronics losses, which levysim does not model.
double rotor_power(const Vec4& w, const VehicleParams& v);

}  // namespace levysim

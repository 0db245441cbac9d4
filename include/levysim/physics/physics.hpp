#pragma once
/// @file physics.hpp
/// Rigid bodies in Bullet (double precision), behind a wrapper: the rest of levysim sees
/// Eigen types only. One PhysicsWorld per trial, so trials are independent.
///
/// Bullet traps handled here (each one tested in tests/physics_test.cpp):
/// - bodies fall asleep when slow: deactivation is disabled;
/// - bodies get default damping: set to zero (drag is modelled by the vehicle);
/// - stepSimulation subdivides and interpolates: each call to step() advances exactly one
///   step of dt (maxSubSteps = 0), and state() reads the body's own transform, never an
///   interpolated motion state;
/// - forces are cleared after every step: they are applied again before each step;
/// - applyForce's offset is in world axes: levysim applies central forces and world
///   torques only;
/// - Bullet clamps |omega| dt to pi/2 per step (1571 rad/s at 1 kHz), and integrates the
///   attitude exactly only while |omega| dt < pi/4 (785 rad/s at 1 kHz): above that it
///   clamps the angle inside the quaternion update (1000 rad/s turns 0.971 rad in a 1 ms
///   step, not 1). Both lie far above any rate a vehicle in control reaches; the
///   quadrotor declares lost control at 35 rad/s.

#include <memory>
#include <optional>
#include <vector>

#include <Eigen/Geometry>

#include "levysim/core/obstacles.hpp"
#include "levysim/core/types.hpp"
#include "levysim/vehicle/body.hpp"

namespace levysim {

class PhysicsWorld {
 public:
  /// gravity: m/s^2 along -z. ground_z: a static plane at that height, or none.
  explicit PhysicsWorld(double gravity = 9.81, std::optional<double> ground_z = std::nullopt);
  ~PhysicsWorld();
  PhysicsWorld(const PhysicsWorld&) = delete;
  PhysicsWorld& operator=(const PhysicsWorld&) = delete;

  /// Adds a body (a sphere of `radius` for contacts) with the given mass (kg) and
  /// principal moments of inertia (kg m^2, body axes); returns its index.
  int add_body(double mass, const Vec3& inertia_B, double radius, const BodyState& initial);

  /// Force at the centre of mass (N, world axes) and torque (N m, body axes) for the next
  /// step only.
  void apply(int body, const Vec3& F_W, const Vec3& tau_B);

  /// Advances exactly one step of dt seconds.
  void step(double dt);

  BodyState state(int body) const;
  /// True when the body touched the ground plane during the last step.
  bool touching_ground(int body) const;

  /// Adds static obstacles (boxes and upright cylinders, core/obstacles.hpp) that bodies
  /// collide with; obstacle i is reported as i by contact().
  void add_obstacles(const std::vector<Obstacle>& solids);
  struct Contact {
    int obstacle;  ///< its index in add_obstacles' list
    Vec3 normal;   ///< unit, world axes, out of the obstacle towards the body
  };
  /// The obstacle the body touched during the last step (the lowest index when several),
  /// or none.
  std::optional<Contact> contact(int body) const;
  /// Every contact point of the body with obstacles during the last step.
  void contacts(int body, std::vector<Contact>& out) const;
  struct BodyContact {
    int other;     ///< the other body's index (add_body's)
    double speed;  ///< m/s: how fast the two closed along the normal just before the step
  };
  /// Every other body (another vehicle of a team) whose sphere overlaps this one's after
  /// the last step, in index order, with the speed at which they closed along the line of
  /// centres just before it.
  void body_contacts(int body, std::vector<BodyContact>& out) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace levysim

#pragma once
/// @file reference.hpp
/// Turns a straight leg into a smooth reference: accelerate at a_max from the initial
/// speed v0 to the cruise speed, cruise, decelerate at a_max to rest at the end, so the
/// vehicle flies legs at constant speed as the Lévy walk assumes. A leg too short to
/// reach cruise speed peaks at sqrt((2 a L + v0^2) / 2); one too short to stop from v0
/// decelerates at v0^2 / (2 L) (the controller's limits then decide).

#include "levysim/vehicle/controller.hpp"

namespace levysim {

class LegReference {
 public:
  LegReference() = default;
  /// From p0 along unit d for L m; speeds m/s, acceleration m/s^2.
  LegReference(const Vec3& p0, const Vec3& d, double length, double v0, double cruise,
               double a_max);

  /// The reference tau seconds into the leg (held at the end point after duration()).
  Reference at(double tau, double yaw) const;
  double duration() const { return t3_; }

  const Vec3& start() const { return p0_; }

 private:
  Vec3 p0_ = Vec3::Zero(), d_ = Vec3::UnitX();
  double length_ = 0, v0_ = 0, vp_ = 0, a1_ = 0, a3_ = 0;
  double t1_ = 0, t2_ = 0, t3_ = 0, s1_ = 0, s2_ = 0;
};

}  // namespace levysim

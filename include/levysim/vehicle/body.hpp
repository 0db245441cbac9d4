#pragma once
/// @file body.hpp
/// The state of a rigid body, as the vehicle models, the controller and the physics
/// engine exchange it.

#include <Eigen/Geometry>

#include "levysim/core/types.hpp"

namespace levysim {

/// State of a rigid body. W: world frame (z up); B: body frame.
struct BodyState {
  Vec3 p_W = Vec3::Zero();                                   ///< position of the centre of mass, m
  Eigen::Quaterniond q_WB = Eigen::Quaterniond::Identity();  ///< attitude, body to world
  Vec3 v_W = Vec3::Zero();                                   ///< velocity, m/s
  Vec3 omega_B = Vec3::Zero();  ///< angular velocity in body axes, rad/s
};

}  // namespace levysim

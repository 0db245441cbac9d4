#pragma once
/// @file types.hpp
/// Small vocabulary types shared by every module. Positions are metres in the world
/// frame W (x east, y north, z up); 2D worlds keep z = 0.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <limits>

namespace levysim {

using Vec3 = Eigen::Vector3d;
using Vec4 = Eigen::Vector4d;  ///< one value per rotor

/// Index of a reward in a RewardField; kNone when there is none.
using RewardId = std::int32_t;
inline constexpr RewardId kNone = -1;

inline constexpr double kInf = std::numeric_limits<double>::infinity();
inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

}  // namespace levysim

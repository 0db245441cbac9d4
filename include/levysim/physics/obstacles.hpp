#pragma once
/// @file obstacles.hpp
/// Static obstacles (issue 16, first slice): boxes and upright cylinders in one Bullet
/// collision world, the one place obstacle geometry is queried. Queries: where a straight
/// segment first meets an obstacle (a flight cut short, a leg planned short of one),
/// whether the straight line between two points is free (line of sight), and whether a
/// point lies inside one (rewards and starts are refused there).
///
/// Not yet used by the searchers: world files do not accept `obstacles:` yet (README,
/// "Cluttered worlds"); this is the layer they will query.
///
/// Geometry, in metres, world axes:
/// - a box: centre c, full sizes (sx, sy, sz), turned yaw (rad, counter-clockwise about
///   +z); inside when |R(-yaw)(p - c)| <= s/2 on every axis;
/// - a cylinder: axis along +z through (cx, cy), radius r, from z = cz - h/2 to cz + h/2;
///   inside when (x - cx)^2 + (y - cy)^2 <= r^2 and |z - cz| <= h/2.
/// 2D worlds give every obstacle the height of the whole arena, so a plane z = 0 sees
/// rectangles and discs.
///
/// How: the shapes live in a btCollisionWorld (no collision margin: Bullet's default
/// 0.04 m would round a box's corners), whose dynamic AABB tree finds the obstacles a
/// segment or point can touch; each candidate is then intersected exactly (slabs for a
/// box; a quadratic and two caps for a cylinder). Bullet's own convex-cast ray test stops
/// within about 1e-4 m of the surface; this is exact to rounding (tests/obstacles_test.cpp
/// checks kHitTolerance against brute force).

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "levysim/core/types.hpp"

namespace levysim {

struct Obstacle {
  enum class Kind { Box, Cylinder } kind = Kind::Box;
  Vec3 center = Vec3::Zero();  ///< m
  Vec3 size = Vec3::Ones();    ///< box: full extents along its own axes, m
  double yaw = 0;              ///< box: rad, about +z
  double radius = 1;           ///< cylinder, m
  double height = 1;           ///< cylinder, m
  std::string name;            ///< how errors and failures name it ("obstacles[3]")
};

/// Where a segment first meets an obstacle.
struct ObstacleHit {
  double fraction;  ///< along the segment, in [0, 1]
  Vec3 point;       ///< m
  Vec3 normal;      ///< unit, out of the obstacle
  int obstacle;     ///< its index
};

/// m: how far a reported hit may lie from the true surface crossing.
inline constexpr double kHitTolerance = 1e-6;

class ObstacleWorld {
 public:
  /// Throws std::invalid_argument naming the obstacle for a size or radius that is not a
  /// positive finite number, or a centre or yaw that is not finite.
  explicit ObstacleWorld(const std::vector<Obstacle>& obstacles);
  ~ObstacleWorld();
  ObstacleWorld(const ObstacleWorld&) = delete;
  ObstacleWorld& operator=(const ObstacleWorld&) = delete;

  /// The first obstacle surface the segment from `a` to `b` crosses going in (a segment
  /// that starts inside an obstacle reports where it would enter the next one, not the
  /// one it is leaving), or none.
  std::optional<ObstacleHit> first_hit(const Vec3& a, const Vec3& b) const;
  /// True when the segment from a to b crosses no obstacle.
  bool visible(const Vec3& a, const Vec3& b) const { return !first_hit(a, b); }
  /// The obstacle p lies inside (or on), or -1.
  int inside(const Vec3& p) const;
  std::size_t size() const;
  const Obstacle& operator[](std::size_t i) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace levysim

#pragma once
/// @file obstacles.hpp
/// The physics layer's answer to core's obstacle queries (core/obstacles.hpp): boxes and
/// upright cylinders in one Bullet collision world, the one place obstacle geometry is
/// queried.
///
/// How: the shapes live in a btCollisionWorld (no collision margin: Bullet's default
/// 0.04 m would round a box's corners), whose dynamic AABB tree finds the obstacles a
/// segment, box or point can touch; each candidate is then intersected exactly (slabs for
/// a box; a quadratic and two caps for a cylinder). Bullet's own convex-cast ray test stops
/// within about 1e-4 m of the surface; this is exact to rounding (tests/obstacles_test.cpp
/// checks kHitTolerance against brute force).

#include <memory>
#include <vector>

#include "levysim/core/obstacles.hpp"

namespace levysim {

class ObstacleWorld final : public ObstacleQuery {
 public:
  /// Throws std::invalid_argument naming the obstacle for a size or radius that is not a
  /// positive finite number, or a centre, base or yaw that is not finite.
  explicit ObstacleWorld(const std::vector<Obstacle>& solids);
  ~ObstacleWorld() override;
  ObstacleWorld(const ObstacleWorld&) = delete;
  ObstacleWorld& operator=(const ObstacleWorld&) = delete;

  std::optional<ObstacleHit> first_hit(const Vec3& a, const Vec3& b) const override;
  std::optional<ObstacleHit> first_hit_near(int k, const Vec3& a, const Vec3& b) const override;
  bool blocks(int k, const Vec3& a, const Vec3& b) const override;
  void overlapping(const Vec3& lo, const Vec3& hi, std::vector<int>& out) const override;
  int inside(const Vec3& p) const override;
  std::size_t size() const override;
  const Obstacle& operator[](std::size_t i) const override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Registers ObstacleWorld as core's obstacle query (register_obstacle_query): call it
/// once before running trials, as the CLI and the Python module do.
void register_obstacle_world();

}  // namespace levysim

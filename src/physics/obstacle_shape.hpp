#pragma once
// The Bullet shape of one obstacle (core/obstacles.hpp) and its pose, shared by the query
// world (physics/obstacles.cpp) and the vehicle's dynamics world (physics.cpp). Private to
// the physics layer: the only other files that include Bullet.

#include <btBulletCollisionCommon.h>

#include <memory>

#include "levysim/core/obstacles.hpp"

namespace levysim::detail {

// A box or a cylinder about its centre (pose `tr`), or a terrain prism as the convex hull
// of its six corners in world axes (identity pose). A hull's margin lies outside its
// points (a box's and a cylinder's inside): it is always 0, so the ground is where the
// prisms say. zero_margin: the boxes' and cylinders' too (Bullet's default 0.04 m rounds
// a box's corners in the exact query world; the dynamics world keeps it, for its contacts).
inline std::unique_ptr<btCollisionShape> obstacle_shape(const Obstacle& o, btTransform& tr,
                                                        bool zero_margin) {
  tr.setIdentity();
  if (o.kind == Obstacle::Kind::Prism) {
    auto hull = std::make_unique<btConvexHullShape>();
    for (const auto& v : o.corners) {
      hull->addPoint(btVector3(v.x(), v.y(), v.z()), false);
      hull->addPoint(btVector3(v.x(), v.y(), o.base), false);
    }
    hull->recalcLocalAabb();
    hull->setMargin(0);
    return hull;
  }
  std::unique_ptr<btCollisionShape> shape;
  if (o.kind == Obstacle::Kind::Box)
    shape = std::make_unique<btBoxShape>(btVector3(o.size.x() / 2, o.size.y() / 2, o.size.z() / 2));
  else
    shape = std::make_unique<btCylinderShapeZ>(btVector3(o.radius, o.radius, o.height / 2));
  const Vec3 c = o.kind == Obstacle::Kind::Box
                     ? o.center
                     : Vec3(o.center.x(), o.center.y(), o.base + o.height / 2);
  tr.setOrigin(btVector3(c.x(), c.y(), c.z()));
  if (o.kind == Obstacle::Kind::Box) tr.setRotation(btQuaternion(btVector3(0, 0, 1), o.yaw));
  if (zero_margin) shape->setMargin(0);
  return shape;
}

}  // namespace levysim::detail

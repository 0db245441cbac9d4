// ObstacleWorld (obstacles.hpp): Bullet's collision world holds the shapes, and its
// dynamic AABB tree finds the obstacles a segment or a point can touch; each candidate is
// then intersected exactly (slabs for a box, a quadratic and two caps for a cylinder),
// so a hit is exact to rounding, not to a convex cast's iteration tolerance (1e-4 m).
#include "levysim/physics/obstacles.hpp"

#include <btBulletCollisionCommon.h>
#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <stdexcept>

namespace levysim {

namespace {

btVector3 bt(const Vec3& v) {
  return {v.x(), v.y(), v.z()};
}

// An obstacle in its own frame: p -> R(-yaw)(p - c) for a box, p - c for a cylinder.
Vec3 to_local(const Obstacle& o, const Vec3& p) {
  const Vec3 d = p - o.center;
  if (o.kind == Obstacle::Kind::Cylinder) return d;
  const double c = std::cos(o.yaw), s = std::sin(o.yaw);
  return {c * d.x() + s * d.y(), -s * d.x() + c * d.y(), d.z()};
}
Vec3 to_world_dir(const Obstacle& o, const Vec3& v) {
  if (o.kind == Obstacle::Kind::Cylinder) return v;
  const double c = std::cos(o.yaw), s = std::sin(o.yaw);
  return {c * v.x() - s * v.y(), s * v.x() + c * v.y(), v.z()};
}

bool inside_one(const Obstacle& o, const Vec3& p) {
  const Vec3 q = to_local(o, p);
  if (o.kind == Obstacle::Kind::Box)
    return std::abs(q.x()) <= o.size.x() / 2 && std::abs(q.y()) <= o.size.y() / 2 &&
           std::abs(q.z()) <= o.size.z() / 2;
  return q.x() * q.x() + q.y() * q.y() <= o.radius * o.radius && std::abs(q.z()) <= o.height / 2;
}

// The parameter interval [lo, hi] of the line a + t d inside the slab |x| <= h, narrowed
// into (enter, exit) with the axis and side of the entry.
bool slab(double a, double d, double h, double& enter, double& exit, int axis, int& enter_axis,
          double& enter_sign) {
  if (d == 0) return std::abs(a) <= h;
  double t0 = (-h - a) / d, t1 = (h - a) / d;
  double sign = -1;  // entering through the -h face
  if (t0 > t1) std::swap(t0, t1), sign = 1;
  if (t0 > enter) enter = t0, enter_axis = axis, enter_sign = sign;
  exit = std::min(exit, t1);
  return enter <= exit;
}

// Where the segment a -> a + d (t in [0, 1]) enters the obstacle, for a segment starting
// outside it: t and the outward normal.
std::optional<std::pair<double, Vec3>> enter_one(const Obstacle& o, const Vec3& a, const Vec3& b) {
  const Vec3 p = to_local(o, a), d = to_local(o, b) - p;
  double enter = -std::numeric_limits<double>::infinity(),
         exit = std::numeric_limits<double>::infinity();
  int axis = -1;
  double sign = 0;
  Vec3 n = Vec3::Zero();
  if (o.kind == Obstacle::Kind::Box) {
    for (int k = 0; k < 3; ++k)
      if (!slab(p[k], d[k], o.size[k] / 2, enter, exit, k, axis, sign)) return std::nullopt;
    if (axis < 0) return std::nullopt;
    n[axis] = sign;
  } else {
    // The side: |p_xy + t d_xy|^2 = r^2.
    const double A = d.x() * d.x() + d.y() * d.y(), B = 2 * (p.x() * d.x() + p.y() * d.y()),
                 C = p.x() * p.x() + p.y() * p.y() - o.radius * o.radius;
    bool side = false;
    if (A == 0) {
      if (C > 0) return std::nullopt;  // moving along z, outside the disc
    } else {
      const double disc = B * B - 4 * A * C;
      if (disc < 0) return std::nullopt;
      const double r = std::sqrt(disc);
      // The stable pair of roots.
      const double q = -0.5 * (B + std::copysign(r, B));
      double t0 = q / A, t1 = q != 0 ? C / q : -B / (2 * A);
      if (t0 > t1) std::swap(t0, t1);
      enter = t0, exit = t1, side = true;
    }
    int cap_axis = -1;
    double cap_sign = 0;
    double cap_enter = -std::numeric_limits<double>::infinity();
    double cap_exit = std::numeric_limits<double>::infinity();
    if (!slab(p.z(), d.z(), o.height / 2, cap_enter, cap_exit, 2, cap_axis, cap_sign))
      return std::nullopt;
    if (cap_enter > enter || !side) {
      enter = cap_enter;
      if (cap_axis < 0) return std::nullopt;
      n = Vec3(0, 0, cap_sign);
    } else {
      const Vec3 h = p + enter * d;
      n = Vec3(h.x(), h.y(), 0).normalized();
    }
    exit = std::min(exit, cap_exit);
    if (enter > exit) return std::nullopt;
  }
  if (enter < 0 || enter > 1) return std::nullopt;
  return std::pair{enter, to_world_dir(o, n)};
}

void check(const Obstacle& o) {
  auto finite_pos = [](double v) { return std::isfinite(v) && v > 0; };
  if (!o.center.allFinite() || !std::isfinite(o.yaw))
    throw std::invalid_argument(fmt::format("{}: its centre and yaw must be finite", o.name));
  if (o.kind == Obstacle::Kind::Box &&
      !(finite_pos(o.size.x()) && finite_pos(o.size.y()) && finite_pos(o.size.z())))
    throw std::invalid_argument(fmt::format("{}: a box's sizes must be > 0 m", o.name));
  if (o.kind == Obstacle::Kind::Cylinder && !(finite_pos(o.radius) && finite_pos(o.height)))
    throw std::invalid_argument(
        fmt::format("{}: a cylinder's radius and height must be > 0 m", o.name));
}

}  // namespace

struct ObstacleWorld::Impl {
  std::vector<Obstacle> obstacles;
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  btCollisionWorld world{&dispatcher, &broadphase, &config};
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<std::unique_ptr<btCollisionObject>> objects;

  ~Impl() {
    for (auto& o : objects) world.removeCollisionObject(o.get());
  }
};

ObstacleWorld::ObstacleWorld(const std::vector<Obstacle>& obstacles)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.obstacles = obstacles;
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    const Obstacle& o = obstacles[i];
    check(o);
    std::unique_ptr<btCollisionShape> shape;
    if (o.kind == Obstacle::Kind::Box)
      shape = std::make_unique<btBoxShape>(bt(o.size / 2));
    else
      shape = std::make_unique<btCylinderShapeZ>(btVector3(o.radius, o.radius, o.height / 2));
    // No margin: Bullet's default 0.04 m would round a box's corners and grow its AABB.
    shape->setMargin(0);
    auto obj = std::make_unique<btCollisionObject>();
    obj->setCollisionShape(shape.get());
    btTransform tr;
    tr.setIdentity();
    tr.setOrigin(bt(o.center));
    if (o.kind == Obstacle::Kind::Box) tr.setRotation(btQuaternion(btVector3(0, 0, 1), o.yaw));
    obj->setWorldTransform(tr);
    obj->setUserIndex(static_cast<int>(i));
    m.world.addCollisionObject(obj.get());
    m.shapes.push_back(std::move(shape));
    m.objects.push_back(std::move(obj));
  }
  m.world.updateAabbs();
}

ObstacleWorld::~ObstacleWorld() = default;

std::size_t ObstacleWorld::size() const {
  return impl_->obstacles.size();
}
const Obstacle& ObstacleWorld::operator[](std::size_t i) const {
  return impl_->obstacles.at(i);
}

namespace {

// Bullet's ray traversal of its AABB tree hands each candidate to needsCollision: the
// exact intersection is done there, and Bullet's own (approximate) narrow phase never runs.
struct ExactRay : btCollisionWorld::RayResultCallback {
  const std::vector<Obstacle>* obstacles = nullptr;
  Vec3 a, b;
  mutable std::optional<ObstacleHit> best;
  bool needsCollision(btBroadphaseProxy* proxy) const override {
    const auto* obj = static_cast<const btCollisionObject*>(proxy->m_clientObject);
    const int i = obj->getUserIndex();
    const Obstacle& o = (*obstacles)[static_cast<std::size_t>(i)];
    if (inside_one(o, a)) return false;  // leaving it: the next one counts
    if (const auto e = enter_one(o, a, b)) {
      const double f = e->first;
      if (!best || f < best->fraction || (f == best->fraction && i < best->obstacle))
        best = ObstacleHit{f, a + f * (b - a), e->second, i};
    }
    return false;
  }
  btScalar addSingleResult(btCollisionWorld::LocalRayResult&, bool) override { return 1; }
};

struct PointQuery : btBroadphaseAabbCallback {
  const std::vector<Obstacle>* obstacles = nullptr;
  Vec3 p;
  int found = -1;
  bool process(const btBroadphaseProxy* proxy) override {
    const auto* obj = static_cast<const btCollisionObject*>(proxy->m_clientObject);
    const int i = obj->getUserIndex();
    if ((found < 0 || i < found) && inside_one((*obstacles)[static_cast<std::size_t>(i)], p))
      found = i;
    return true;
  }
};

}  // namespace

std::optional<ObstacleHit> ObstacleWorld::first_hit(const Vec3& a, const Vec3& b) const {
  if (impl_->obstacles.empty()) return std::nullopt;
  ExactRay cb;
  cb.obstacles = &impl_->obstacles;
  cb.a = a, cb.b = b;
  if (a == b) {
    // Bullet's ray traversal needs a direction; a point crosses nothing.
    return std::nullopt;
  }
  impl_->world.rayTest(bt(a), bt(b), cb);
  return cb.best;
}

int ObstacleWorld::inside(const Vec3& p) const {
  if (impl_->obstacles.empty()) return -1;
  PointQuery q;
  q.obstacles = &impl_->obstacles;
  q.p = p;
  const btVector3 e(1e-9, 1e-9, 1e-9);
  impl_->broadphase.aabbTest(bt(p) - e, bt(p) + e, q);
  return q.found;
}

}  // namespace levysim

// ObstacleWorld (obstacles.hpp): Bullet's collision world holds the shapes, and its
// dynamic AABB tree finds the obstacles a segment or a point can touch; each candidate is
// then intersected exactly (slabs for a box, a quadratic and two caps for a cylinder),
// so a hit is exact to rounding, not to a convex cast's iteration tolerance (1e-4 m).
#include "levysim/physics/obstacles.hpp"

#include "obstacle_shape.hpp"

#include <btBulletCollisionCommon.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace levysim {

namespace {

btVector3 bt(const Vec3& v) {
  return {v.x(), v.y(), v.z()};
}

// An obstacle in its own frame, centred: p -> R(-yaw)(p - c) for a box, p minus the
// middle of its axis for a cylinder.
Vec3 to_local(const Obstacle& o, const Vec3& p) {
  if (o.kind == Obstacle::Kind::Cylinder)
    return p - Vec3(o.center.x(), o.center.y(), o.base + o.height / 2);
  const Vec3 d = p - o.center;
  const double c = std::cos(o.yaw), s = std::sin(o.yaw);
  return {c * d.x() + s * d.y(), -s * d.x() + c * d.y(), d.z()};
}
Vec3 to_world_dir(const Obstacle& o, const Vec3& v) {
  if (o.kind == Obstacle::Kind::Cylinder) return v;
  const double c = std::cos(o.yaw), s = std::sin(o.yaw);
  return {c * v.x() - s * v.y(), s * v.x() + c * v.y(), v.z()};
}

bool inside_prism(const Obstacle& o, const Vec3& p) {
  for (const auto& pl : prism_planes(o))
    if (pl.n.dot(p) > pl.c) return false;
  return true;
}

bool inside_one(const Obstacle& o, const Vec3& p) {
  if (o.kind == Obstacle::Kind::Prism) return inside_prism(o, p);
  const Vec3 q = to_local(o, p);
  if (o.kind == Obstacle::Kind::Box)
    return std::abs(q.x()) <= o.size.x() / 2 && std::abs(q.y()) <= o.size.y() / 2 &&
           std::abs(q.z()) <= o.size.z() / 2;
  return q.x() * q.x() + q.y() * q.y() <= o.radius * o.radius && std::abs(q.z()) <= o.height / 2;
}

// Narrows [enter, exit] to the parameters of the line a + t d inside the slab |x| <= h,
// remembering the axis and side of the latest entry. False when the line misses it.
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

// The line a + t (b - a) inside the obstacle: t in [enter, exit], entering through the face
// with outward normal n (world axes). None when the line misses it or a == b.
struct Span {
  double enter, exit;
  Vec3 normal;
};
// m: a start this close to a surface counts as on it (a hit's position, rounded, can lie a
// hair inside).
constexpr double kOnSurface = 1e-9;

// True when a segment from p (local) along d starts on (or a hair inside) a face of the
// obstacle and leaves through that face's plane, or runs along it: the obstacle lies
// behind that plane (it is convex), so the segment never enters it.
bool leaves_from_surface(const Obstacle& o, const Vec3& p, const Vec3& d) {
  constexpr double e = kOnSurface;
  if (o.kind == Obstacle::Kind::Box) {
    for (int k = 0; k < 3; ++k)
      if (std::abs(p[k]) > o.size[k] / 2 + e) return false;  // not on it
    for (int k = 0; k < 3; ++k)
      if (std::abs(p[k]) >= o.size[k] / 2 - e && std::copysign(1.0, p[k]) * d[k] >= 0) return true;
    return false;
  }
  const double rho = std::hypot(p.x(), p.y()), h = o.height / 2;
  if (rho > o.radius + e || std::abs(p.z()) > h + e) return false;
  if (rho >= o.radius - e && p.x() * d.x() + p.y() * d.y() >= 0) return true;
  return std::abs(p.z()) >= h - e && std::copysign(1.0, p.z()) * d.z() >= 0;
}

// A prism (a convex polytope): the line a + t (b - a) against its planes (Cyrus-Beck),
// with the same surface rule as a box's: a start on a face (within kOnSurface of its plane,
// and of the solid) leaving through or along that plane is not blocked.
std::optional<Span> prism_span(const Obstacle& o, const Vec3& a, const Vec3& b) {
  const auto planes = prism_planes(o);
  const Vec3 d = b - a;
  if (d == Vec3::Zero()) return std::nullopt;
  bool near = true;
  for (const auto& pl : planes) near = near && pl.n.dot(a) <= pl.c + 1e-9;
  if (near)
    for (const auto& pl : planes)
      if (pl.n.dot(a) >= pl.c - 1e-9 && pl.n.dot(d) >= 0) return std::nullopt;
  constexpr double inf = std::numeric_limits<double>::infinity();
  double enter = -inf, exit = inf;
  Vec3 n = Vec3::Zero();
  for (const auto& pl : planes) {
    const double num = pl.c - pl.n.dot(a), den = pl.n.dot(d);
    if (den == 0) {
      if (num < 0) return std::nullopt;  // parallel, outside this plane
      continue;
    }
    const double t = num / den;
    if (den < 0) {
      if (t > enter) enter = t, n = pl.n;
    } else {
      exit = std::min(exit, t);
    }
  }
  if (enter > exit || n == Vec3::Zero()) return std::nullopt;
  return Span{enter, exit, n};
}

std::optional<Span> line_span(const Obstacle& o, const Vec3& a, const Vec3& b) {
  if (o.kind == Obstacle::Kind::Prism) return prism_span(o, a, b);
  const Vec3 p = to_local(o, a), d = to_local(o, b) - p;
  if (leaves_from_surface(o, p, d)) return std::nullopt;
  constexpr double inf = std::numeric_limits<double>::infinity();
  double enter = -inf, exit = inf;
  int axis = -1;
  double sign = 0;
  Vec3 n = Vec3::Zero();
  if (o.kind == Obstacle::Kind::Box) {
    for (int k = 0; k < 3; ++k)
      if (!slab(p[k], d[k], o.size[k] / 2, enter, exit, k, axis, sign)) return std::nullopt;
    if (axis < 0) return std::nullopt;  // a == b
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
    double cap_sign = 0, cap_enter = -inf, cap_exit = inf;
    if (!slab(p.z(), d.z(), o.height / 2, cap_enter, cap_exit, 2, cap_axis, cap_sign))
      return std::nullopt;
    if (!side && cap_axis < 0) return std::nullopt;  // a == b
    if (cap_axis >= 0 && (!side || cap_enter > enter)) {
      enter = cap_enter;
      n = Vec3(0, 0, cap_sign);
    } else {
      const Vec3 h = p + enter * d;
      n = Vec3(h.x(), h.y(), 0).normalized();
    }
    exit = std::min(exit, cap_exit);
    if (enter > exit) return std::nullopt;
  }
  return Span{enter, exit, to_world_dir(o, n)};
}

// Where obstacle o blocks the segment a -> b (obstacles.hpp): the fraction at which the
// segment's run through it begins, when that run is longer than kGrazeLength.
std::optional<std::pair<double, Vec3>> block_one(const Obstacle& o, const Vec3& a, const Vec3& b) {
  const auto s = line_span(o, a, b);
  if (!s) return std::nullopt;
  const double from = std::max(s->enter, 0.0), to = std::min(s->exit, 1.0);
  if (!((to - from) * (b - a).norm() > kGrazeLength)) return std::nullopt;
  return std::pair{from, s->normal};
}

void check(const Obstacle& o) {
  auto finite_pos = [](double v) { return std::isfinite(v) && v > 0; };
  if (!o.center.allFinite() || !std::isfinite(o.yaw) || !std::isfinite(o.base))
    throw std::invalid_argument(fmt::format("{}: its centre, base and yaw must be finite", o.name));
  if (o.kind == Obstacle::Kind::Box &&
      !(finite_pos(o.size.x()) && finite_pos(o.size.y()) && finite_pos(o.size.z())))
    throw std::invalid_argument(fmt::format("{}: a box's sizes must be > 0 m", o.name));
  if (o.kind == Obstacle::Kind::Cylinder && !(finite_pos(o.radius) && finite_pos(o.height)))
    throw std::invalid_argument(
        fmt::format("{}: a cylinder's radius and height must be > 0 m", o.name));
  if (o.kind == Obstacle::Kind::Prism) {
    const auto& c = o.corners;
    if (!c[0].allFinite() || !c[1].allFinite() || !c[2].allFinite() ||
        !((c[1] - c[0]).cross(c[2] - c[0]).z() > 0))
      throw std::invalid_argument(fmt::format(
          "{}: a terrain triangle must be finite and counter-clockwise seen from above", o.name));
    for (const auto& v : c)
      if (!(v.z() > o.base))
        throw std::invalid_argument(fmt::format("{}: the terrain must lie above its base", o.name));
  }
}

}  // namespace

struct ObstacleWorld::Impl {
  std::vector<Obstacle> obstacles;
  // Only the broadphase's tree is queried: the narrow phase's pools (4096 manifolds and
  // algorithms by default, allocated and cleared for each trial's world) go unused, since
  // static objects pair with nothing. Bullet allocates past a pool when one runs out.
  static btDefaultCollisionConstructionInfo small_pools() {
    btDefaultCollisionConstructionInfo info;
    info.m_defaultMaxPersistentManifoldPoolSize = 16;
    info.m_defaultMaxCollisionAlgorithmPoolSize = 16;
    return info;
  }
  btDefaultCollisionConfiguration config{small_pools()};
  btCollisionDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  btCollisionWorld world{&dispatcher, &broadphase, &config};
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<std::unique_ptr<btCollisionObject>> objects;
  // Traversal stacks kept across queries: btDbvtBroadphase's own ray and box tests allocate
  // one per call (in a thread-safe Bullet build), which cost more than the walk itself.
  mutable std::vector<const btDbvtNode*> box_stack;
  mutable std::vector<std::pair<const btDbvtNode*, double>> hit_stack;
  std::vector<std::vector<int>> near;  // per obstacle: itself and those within 1e-6 m

  // A leaf of the tree: the index of its obstacle.
  static int leaf_index(const btDbvtNode* n) {
    return static_cast<const btCollisionObject*>(
               static_cast<const btBroadphaseProxy*>(n->data)->m_clientObject)
        ->getUserIndex();
  }

  // Every obstacle whose bounding box meets [lo, hi], by index, to `leaf` (in no order).
  template <class F>
  void walk_box(const btVector3& lo, const btVector3& hi, F&& leaf) const {
    const btDbvtVolume box = btDbvtVolume::FromMM(lo, hi);
    for (const btDbvt& set : broadphase.m_sets) {
      if (!set.m_root) continue;
      box_stack.assign(1, set.m_root);
      while (!box_stack.empty()) {
        const btDbvtNode* n = box_stack.back();
        box_stack.pop_back();
        if (!Intersect(n->volume, box)) continue;
        if (n->isinternal()) {
          box_stack.push_back(n->childs[0]);
          box_stack.push_back(n->childs[1]);
        } else {
          leaf(leaf_index(n));
        }
      }
    }
  }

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
    btTransform tr;
    // A shape with the obstacle's bounding box, for Bullet's tree (the queries are exact).
    std::unique_ptr<btCollisionShape> shape = detail::obstacle_shape(o, tr, true);
    auto obj = std::make_unique<btCollisionObject>();
    obj->setCollisionShape(shape.get());
    obj->setWorldTransform(tr);
    obj->setUserIndex(static_cast<int>(i));
    m.world.addCollisionObject(obj.get());
    m.shapes.push_back(std::move(shape));
    m.objects.push_back(std::move(obj));
  }
  m.world.updateAabbs();
  // Added one by one, the tree is lopsided: rebuild it top-down once (the obstacles never
  // move).
  m.broadphase.optimize();
  m.near.resize(m.objects.size());
  for (std::size_t i = 0; i < m.objects.size(); ++i) {
    btVector3 lo, hi;
    m.objects[i]->getCollisionShape()->getAabb(m.objects[i]->getWorldTransform(), lo, hi);
    const btVector3 e(1e-6, 1e-6, 1e-6);
    m.walk_box(lo - e, hi + e, [&](int j) { m.near[i].push_back(j); });
    std::sort(m.near[i].begin(), m.near[i].end());
  }
}

ObstacleWorld::~ObstacleWorld() = default;

std::size_t ObstacleWorld::size() const {
  return impl_->obstacles.size();
}
const Obstacle& ObstacleWorld::operator[](std::size_t i) const {
  return impl_->obstacles.at(i);
}

std::optional<ObstacleHit> ObstacleWorld::first_hit(const Vec3& a, const Vec3& b) const {
  if (impl_->obstacles.empty() || a == b) return std::nullopt;  // a point crosses nothing
  // Bullet's AABB tree, walked nearest box first: a node whose box the segment enters
  // after the best hit so far cannot hold a better one (each shape lies in its box, so its
  // hit is no earlier than the box's entry) and is skipped. A long flight across a town
  // then tests the first buildings on its way, not every one its line passes.
  const Vec3 d = b - a;
  constexpr double inf = std::numeric_limits<double>::infinity();
  Vec3 inv;
  for (int k = 0; k < 3; ++k) inv[k] = d[k] != 0 ? 1 / d[k] : inf;
  // The fraction where the segment enters a box grown by 1e-7 m (so rounding never loses a
  // candidate), or inf when it misses it.
  auto entry = [&](const btDbvtVolume& v) {
    double lo = 0, hi = 1;
    for (int k = 0; k < 3; ++k) {
      const double mn = v.Mins()[k] - 1e-7, mx = v.Maxs()[k] + 1e-7;
      if (d[k] == 0) {
        if (a[k] < mn || a[k] > mx) return inf;
        continue;
      }
      double t0 = (mn - a[k]) * inv[k], t1 = (mx - a[k]) * inv[k];
      if (t0 > t1) std::swap(t0, t1);
      lo = std::max(lo, t0), hi = std::min(hi, t1);
      if (lo > hi) return inf;
    }
    return lo;
  };
  std::optional<ObstacleHit> best;
  double best_f = inf;
  auto& stack = impl_->hit_stack;
  stack.clear();
  for (const btDbvt& set : impl_->broadphase.m_sets)
    if (set.m_root)
      if (const double t = entry(set.m_root->volume); t < inf) stack.emplace_back(set.m_root, t);
  while (!stack.empty()) {
    const auto [n, t] = stack.back();
    stack.pop_back();
    if (t > best_f) continue;
    if (n->isinternal()) {
      const double t0 = entry(n->childs[0]->volume), t1 = entry(n->childs[1]->volume);
      const int near = t1 < t0;  // pushed last, popped first
      const double tn = near ? t1 : t0, tf = near ? t0 : t1;
      if (tf < inf && tf <= best_f) stack.emplace_back(n->childs[1 - near], tf);
      if (tn < inf && tn <= best_f) stack.emplace_back(n->childs[near], tn);
      continue;
    }
    const int i = Impl::leaf_index(n);
    if (const auto e = block_one(impl_->obstacles[static_cast<std::size_t>(i)], a, b)) {
      const double f = e->first;
      if (f < best_f || (f == best_f && i < best->obstacle)) {  // best_f is inf until a hit
        best = ObstacleHit{f, a + f * d, e->second, i};
        best_f = f;
      }
    }
  }
  return best;
}

int ObstacleWorld::inside(const Vec3& p) const {
  if (impl_->obstacles.empty()) return -1;
  const btVector3 e(1e-9, 1e-9, 1e-9);
  int found = -1;
  impl_->walk_box(bt(p) - e, bt(p) + e, [&](int i) {
    if ((found < 0 || i < found) && inside_one(impl_->obstacles[static_cast<std::size_t>(i)], p))
      found = i;
  });
  return found;
}

}  // namespace levysim

namespace levysim {

std::optional<ObstacleHit> ObstacleWorld::first_hit_near(int k, const Vec3& a,
                                                         const Vec3& b) const {
  std::optional<ObstacleHit> best;
  for (int i : impl_->near.at(static_cast<std::size_t>(k)))
    if (const auto e = block_one(impl_->obstacles[static_cast<std::size_t>(i)], a, b))
      if (!best || e->first < best->fraction)  // indices ascend: ties keep the lower
        best = ObstacleHit{e->first, a + e->first * (b - a), e->second, i};
  return best;
}

bool ObstacleWorld::blocks(int k, const Vec3& a, const Vec3& b) const {
  return block_one(impl_->obstacles.at(static_cast<std::size_t>(k)), a, b).has_value();
}

namespace {
std::unique_ptr<ObstacleQuery> make_world(const std::vector<Obstacle>& solids) {
  return std::make_unique<ObstacleWorld>(solids);
}
}  // namespace

void ObstacleWorld::overlapping(const Vec3& lo, const Vec3& hi, std::vector<int>& out) const {
  out.clear();
  if (impl_->obstacles.empty()) return;
  const btVector3 e(1e-9, 1e-9, 1e-9);
  impl_->walk_box(bt(lo) - e, bt(hi) + e, [&](int i) { out.push_back(i); });
  std::sort(out.begin(), out.end());
}

void register_obstacle_world() {
  register_obstacle_query(make_world);
}

}  // namespace levysim

// With obstacles.cpp (and obstacle_shape.hpp), the only files that include Bullet.
#include "levysim/physics/physics.hpp"

#include <btBulletDynamicsCommon.h>

#include "obstacle_shape.hpp"

#include <vector>

namespace levysim {
namespace {

// User indices of the obstacle tiles' bodies start here (the ground is -2); the vehicles'
// bodies are kBody + their index.
constexpr int kObstacleTile = 1 << 20;
constexpr int kBody = 1 << 28;

btVector3 bt(const Vec3& v) {
  return {v.x(), v.y(), v.z()};
}
Vec3 eig(const btVector3& v) {
  return {v.x(), v.y(), v.z()};
}

}  // namespace

struct PhysicsWorld::Impl {
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  btDiscreteDynamicsWorld world{&dispatcher, &broadphase, &solver, &config};
  std::unique_ptr<btStaticPlaneShape> ground_shape;
  std::unique_ptr<btRigidBody> ground;
  std::vector<std::unique_ptr<btSphereShape>> shapes;
  std::vector<std::unique_ptr<btRigidBody>> bodies;
  std::vector<std::unique_ptr<btCollisionShape>> obstacle_shapes;
  std::vector<std::unique_ptr<btRigidBody>> obstacles;  // one per tile
  std::vector<std::vector<int>> tiles;                  // per tile: its obstacles
  std::vector<Vec3> v_before;  // with several bodies: their velocities before the last step

  // f(other body, normal out of the other body towards b, the other's compound child or
  // -1) for each of b's contact points this step.
  template <class F>
  void contacts_of(const btRigidBody* b, F&& f) const {
    for (int m = 0; m < dispatcher.getNumManifolds(); ++m) {
      const btPersistentManifold* pm = dispatcher.getManifoldByIndexInternal(m);
      if (pm->getBody0() != b && pm->getBody1() != b) continue;
      const bool first = pm->getBody0() == b;
      const btCollisionObject* other = first ? pm->getBody1() : pm->getBody0();
      for (int c = 0; c < pm->getNumContacts(); ++c) {
        const btManifoldPoint& cp = pm->getContactPoint(c);
        // Bullet's normal is on body 1, pointing towards body 0; the other body's compound
        // child is its index in the point.
        if (cp.getDistance() <= 1e-3)
          f(other, first ? cp.m_normalWorldOnB : -cp.m_normalWorldOnB,
            first ? cp.m_index1 : cp.m_index0);
      }
    }
  }

  ~Impl() {
    for (auto& b : bodies) world.removeRigidBody(b.get());
    for (auto& b : obstacles) world.removeRigidBody(b.get());
    if (ground) world.removeRigidBody(ground.get());
  }
};

PhysicsWorld::PhysicsWorld(double gravity, std::optional<double> ground_z)
    : impl_(std::make_unique<Impl>()) {
  impl_->world.setGravity(btVector3(0, 0, -gravity));
  if (ground_z) {
    impl_->ground_shape = std::make_unique<btStaticPlaneShape>(btVector3(0, 0, 1), *ground_z);
    btRigidBody::btRigidBodyConstructionInfo info(0.0, nullptr, impl_->ground_shape.get());
    impl_->ground = std::make_unique<btRigidBody>(info);
    impl_->ground->setUserIndex(-2);
    impl_->world.addRigidBody(impl_->ground.get());
  }
}

PhysicsWorld::~PhysicsWorld() = default;

int PhysicsWorld::add_body(double mass, const Vec3& inertia_B, double radius, const BodyState& s) {
  auto shape = std::make_unique<btSphereShape>(radius);
  btRigidBody::btRigidBodyConstructionInfo info(mass, nullptr, shape.get(), bt(inertia_B));
  info.m_linearDamping = 0;
  info.m_angularDamping = 0;
  info.m_friction = 0.5;
  info.m_restitution = 0;
  btTransform tf;
  tf.setOrigin(bt(s.p_W));
  tf.setRotation(btQuaternion(s.q_WB.x(), s.q_WB.y(), s.q_WB.z(), s.q_WB.w()));
  info.m_startWorldTransform = tf;
  auto body = std::make_unique<btRigidBody>(info);
  body->setActivationState(DISABLE_DEACTIVATION);
  body->setSleepingThresholds(0, 0);
  body->setUserIndex(kBody + static_cast<int>(impl_->bodies.size()));
  body->setLinearVelocity(bt(s.v_W));
  body->setAngularVelocity(tf.getBasis() * bt(s.omega_B));
  impl_->world.addRigidBody(body.get());
  impl_->shapes.push_back(std::move(shape));
  impl_->bodies.push_back(std::move(body));
  return static_cast<int>(impl_->bodies.size()) - 1;
}

void PhysicsWorld::apply(int i, const Vec3& F_W, const Vec3& tau_B) {
  btRigidBody& b = *impl_->bodies[static_cast<std::size_t>(i)];
  b.applyCentralForce(bt(F_W));
  b.applyTorque(b.getWorldTransform().getBasis() * bt(tau_B));
}

void PhysicsWorld::step(double dt) {
  // Bodies that touch report how fast they closed, from the velocities before the step.
  if (impl_->bodies.size() > 1) {
    impl_->v_before.resize(impl_->bodies.size());
    for (std::size_t i = 0; i < impl_->bodies.size(); ++i)
      impl_->v_before[i] = eig(impl_->bodies[i]->getLinearVelocity());
  }
  // maxSubSteps = 0: one step of exactly dt, no fixed-step accumulator, no interpolation.
  impl_->world.stepSimulation(dt, 0, dt);
}

BodyState PhysicsWorld::state(int i) const {
  const btRigidBody& b = *impl_->bodies[static_cast<std::size_t>(i)];
  const btTransform& tf = b.getWorldTransform();
  const btQuaternion q = tf.getRotation();
  BodyState s;
  s.p_W = eig(tf.getOrigin());
  s.q_WB = Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z());
  s.v_W = eig(b.getLinearVelocity());
  s.omega_B = eig(tf.getBasis().transpose() * b.getAngularVelocity());
  return s;
}

bool PhysicsWorld::touching_ground(int i) const {
  if (!impl_->ground) return false;
  bool touching = false;
  impl_->contacts_of(impl_->bodies[static_cast<std::size_t>(i)].get(),
                     [&](const btCollisionObject* other, const btVector3&, int) {
                       touching = touching || other == impl_->ground.get();
                     });
  return touching;
}

void PhysicsWorld::add_obstacles(const std::vector<Obstacle>& solids) {
  // Static bodies holding compound shapes, one per tile of a grid over the obstacles
  // (about 32 obstacles each). Bullet's dynamics world walks all its collision objects on
  // every step (activation, bounding boxes, kinematic state), and a compound's collision
  // walks all its children whenever the vehicle is inside its bounding box: thousands of
  // terrain prisms as bodies, or as one compound, cost more than the vehicle. Child c of
  // tile t is obstacle tiles[t][c] (contact() reads it back from the contact point).
  if (solids.empty()) return;
  // They never move: their bounding boxes are computed once, when added, not on every
  // step (Bullet's default updates every object's).
  impl_->world.setForceUpdateAllAabbs(false);
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<btTransform> poses;
  btVector3 lo(BT_LARGE_FLOAT, BT_LARGE_FLOAT, BT_LARGE_FLOAT), hi = -lo;
  std::vector<btVector3> mids;
  for (const Obstacle& o : solids) {
    btTransform tf;
    std::unique_ptr<btCollisionShape> shape = detail::obstacle_shape(o, tf, false);
    btVector3 a, b;
    shape->getAabb(tf, a, b);
    lo.setMin(a), hi.setMax(b);
    mids.push_back((a + b) / 2);
    shapes.push_back(std::move(shape));
    poses.push_back(tf);
  }
  const int side = std::max(1, static_cast<int>(std::ceil(std::sqrt(solids.size() / 32.0))));
  auto cell = [&](double v, double a, double b) {
    return std::clamp(static_cast<int>((v - a) / std::max(b - a, 1e-9) * side), 0, side - 1);
  };
  std::vector<std::vector<int>> members(static_cast<std::size_t>(side * side));
  for (std::size_t k = 0; k < solids.size(); ++k)
    members[static_cast<std::size_t>(cell(mids[k].x(), lo.x(), hi.x()) * side +
                                     cell(mids[k].y(), lo.y(), hi.y()))]
        .push_back(static_cast<int>(k));
  for (auto& m : members) {
    if (m.empty()) continue;
    auto compound = std::make_unique<btCompoundShape>(true, static_cast<int>(m.size()));
    for (int k : m)
      compound->addChildShape(poses[static_cast<std::size_t>(k)],
                              shapes[static_cast<std::size_t>(k)].get());
    btRigidBody::btRigidBodyConstructionInfo info(0.0, nullptr, compound.get());
    info.m_friction = 0.5;
    info.m_restitution = 0;
    auto body = std::make_unique<btRigidBody>(info);
    body->setUserIndex(kObstacleTile + static_cast<int>(impl_->tiles.size()));
    impl_->world.addRigidBody(body.get());
    impl_->obstacle_shapes.push_back(std::move(compound));
    impl_->obstacles.push_back(std::move(body));
    impl_->tiles.push_back(std::move(m));
  }
  for (auto& sh : shapes) impl_->obstacle_shapes.push_back(std::move(sh));
}

void PhysicsWorld::contacts(int i, std::vector<Contact>& out) const {
  out.clear();
  impl_->contacts_of(impl_->bodies[static_cast<std::size_t>(i)].get(),
                     [&](const btCollisionObject* other, const btVector3& n, int child) {
                       const int t = other->getUserIndex() - kObstacleTile;
                       if (t < 0 || static_cast<std::size_t>(t) >= impl_->tiles.size()) return;
                       const auto& m = impl_->tiles[static_cast<std::size_t>(t)];
                       if (child < 0 || static_cast<std::size_t>(child) >= m.size()) return;
                       out.push_back({m[static_cast<std::size_t>(child)], eig(n).normalized()});
                     });
}

void PhysicsWorld::body_contacts(int i, std::vector<BodyContact>& out) const {
  // Judged on the spheres where they are after the step, not on Bullet's contact points:
  // those come from its collision phase, before it integrates, so a step late.
  out.clear();
  const std::size_t n = impl_->bodies.size();
  if (n < 2) return;
  const auto ui = static_cast<std::size_t>(i);
  const Vec3 p = eig(impl_->bodies[ui]->getWorldTransform().getOrigin());
  const double r = impl_->shapes[ui]->getRadius();
  for (std::size_t j = 0; j < n; ++j) {
    if (j == ui) continue;
    const Vec3 d = p - eig(impl_->bodies[j]->getWorldTransform().getOrigin());
    const double reach = r + impl_->shapes[j]->getRadius();
    if (!(d.squaredNorm() <= reach * reach)) continue;
    // The normal points from the other body towards this one: closing is the other's
    // velocity relative to this one, along it.
    const double len = d.norm();
    const Vec3 normal = len > 0 ? Vec3(d / len) : Vec3::UnitZ();
    const Vec3 rel = impl_->v_before[j] - impl_->v_before[ui];
    out.push_back({static_cast<int>(j), std::max(0.0, rel.dot(normal))});
  }
}

std::optional<PhysicsWorld::Contact> PhysicsWorld::contact(int i) const {
  std::vector<Contact> all;
  contacts(i, all);
  std::optional<Contact> best;
  for (const auto& c : all)
    if (!best || c.obstacle < best->obstacle) best = c;
  return best;
}

}  // namespace levysim

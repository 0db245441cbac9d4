// The only file that includes Bullet.
#include "levysim/physics/physics.hpp"

#include <btBulletDynamicsCommon.h>

#include <vector>

namespace levysim {
namespace {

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
  std::vector<std::unique_ptr<btRigidBody>> obstacles;

  // f(other body, normal out of the other body towards b) for each of b's contact points
  // this step.
  template <class F>
  void contacts_of(const btRigidBody* b, F&& f) const {
    for (int m = 0; m < dispatcher.getNumManifolds(); ++m) {
      const btPersistentManifold* pm = dispatcher.getManifoldByIndexInternal(m);
      if (pm->getBody0() != b && pm->getBody1() != b) continue;
      const bool first = pm->getBody0() == b;
      const btCollisionObject* other = first ? pm->getBody1() : pm->getBody0();
      for (int c = 0; c < pm->getNumContacts(); ++c) {
        const btManifoldPoint& cp = pm->getContactPoint(c);
        // Bullet's normal is on body 1, pointing towards body 0.
        if (cp.getDistance() <= 1e-3) f(other, first ? cp.m_normalWorldOnB : -cp.m_normalWorldOnB);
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
                     [&](const btCollisionObject* other, const btVector3&) {
                       touching = touching || other == impl_->ground.get();
                     });
  return touching;
}

void PhysicsWorld::add_obstacles(const std::vector<Obstacle>& solids) {
  // Static bodies never move: their bounding boxes are computed once, when added, not on
  // every step (Bullet's default updates every object's).
  impl_->world.setForceUpdateAllAabbs(false);
  for (const Obstacle& o : solids) {
    std::unique_ptr<btCollisionShape> shape;
    if (o.kind == Obstacle::Kind::Box)
      shape = std::make_unique<btBoxShape>(bt(o.size / 2));
    else
      shape = std::make_unique<btCylinderShapeZ>(btVector3(o.radius, o.radius, o.height / 2));
    btTransform tf;
    tf.setIdentity();
    tf.setOrigin(bt(o.kind == Obstacle::Kind::Box
                        ? o.center
                        : Vec3(o.center.x(), o.center.y(), o.base + o.height / 2)));
    if (o.kind == Obstacle::Kind::Box) tf.setRotation(btQuaternion(btVector3(0, 0, 1), o.yaw));
    btRigidBody::btRigidBodyConstructionInfo info(0.0, nullptr, shape.get());
    info.m_startWorldTransform = tf;
    info.m_friction = 0.5;
    info.m_restitution = 0;
    auto body = std::make_unique<btRigidBody>(info);
    body->setUserIndex(static_cast<int>(impl_->obstacles.size()));
    impl_->world.addRigidBody(body.get());
    impl_->obstacle_shapes.push_back(std::move(shape));
    impl_->obstacles.push_back(std::move(body));
  }
}

std::optional<PhysicsWorld::Contact> PhysicsWorld::contact(int i) const {
  std::optional<Contact> best;
  impl_->contacts_of(impl_->bodies[static_cast<std::size_t>(i)].get(),
                     [&](const btCollisionObject* other, const btVector3& n) {
                       const int k = other->getUserIndex();
                       if (k >= 0 && other->isStaticObject() && (!best || k < best->obstacle))
                         best = Contact{k, eig(n).normalized()};
                     });
  return best;
}

}  // namespace levysim

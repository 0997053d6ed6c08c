#include "bench/bare_bullet.h"

#include <btBulletDynamicsCommon.h>

namespace brakelab::bench {

struct BareBulletWorld::Impl {
  double h;
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  btDiscreteDynamicsWorld world{&dispatcher, &broadphase, &solver, &config};
  btStaticPlaneShape ground_shape{btVector3(0, 0, 1), 0};
  btSphereShape wheel_shape{0.33};
  btBoxShape chassis_shape{btVector3(0.6, 0.3, 0.2)};
  std::unique_ptr<btRigidBody> ground, wheel, chassis;
  std::unique_ptr<btHingeConstraint> hinge;
};

BareBulletWorld::BareBulletWorld(double step_s, int solver_iterations)
    : impl_(std::make_unique<Impl>()) {
  Impl& w = *impl_;
  w.h = step_s;
  w.world.setGravity(btVector3(0, 0, -9.8));
  w.world.getSolverInfo().m_numIterations = solver_iterations;
  w.ground = std::make_unique<btRigidBody>(
      btRigidBody::btRigidBodyConstructionInfo(0, nullptr, &w.ground_shape));
  w.world.addRigidBody(w.ground.get());
  btRigidBody::btRigidBodyConstructionInfo wci(20.0, nullptr, &w.wheel_shape,
                                               btVector3(0.325, 0.65, 0.325));
  wci.m_startWorldTransform.setIdentity();
  wci.m_startWorldTransform.setOrigin(btVector3(0, 0, 0.33));
  w.wheel = std::make_unique<btRigidBody>(wci);
  btVector3 ci;
  w.chassis_shape.calculateLocalInertia(322.0, ci);
  btRigidBody::btRigidBodyConstructionInfo cci(322.0, nullptr, &w.chassis_shape, ci);
  cci.m_startWorldTransform.setIdentity();
  cci.m_startWorldTransform.setOrigin(btVector3(0, 0, 0.83));
  w.chassis = std::make_unique<btRigidBody>(cci);
  for (btRigidBody* b : {w.wheel.get(), w.chassis.get()}) {
    b->setFriction(0);
    b->setRollingFriction(0);
    b->setSpinningFriction(0);
    b->setActivationState(DISABLE_DEACTIVATION);
    b->setLinearVelocity(btVector3(20, 0, 0));
    b->setFlags(0);
  }
  w.wheel->setAngularVelocity(btVector3(0, 20 / 0.33, 0));
  w.chassis->setAngularFactor(0.0);
  w.chassis->setLinearFactor(btVector3(1, 0, 1));
  w.hinge = std::make_unique<btHingeConstraint>(*w.chassis, *w.wheel, btVector3(0, 0, -0.5),
                                                btVector3(0, 0, 0), btVector3(0, 1, 0),
                                                btVector3(0, 1, 0));
  w.hinge->enableAngularMotor(true, 0.0, 1000.0 * step_s);
  w.world.addRigidBody(w.chassis.get(), btBroadphaseProxy::DefaultFilter, 0);
  w.world.addRigidBody(w.wheel.get());
  w.world.addConstraint(w.hinge.get(), true);
}

BareBulletWorld::~BareBulletWorld() {
  Impl& w = *impl_;
  w.world.removeConstraint(w.hinge.get());
  w.world.removeRigidBody(w.chassis.get());
  w.world.removeRigidBody(w.wheel.get());
  w.world.removeRigidBody(w.ground.get());
}

void BareBulletWorld::Step() { impl_->world.stepSimulation(impl_->h, 1, impl_->h); }

}  // namespace brakelab::bench

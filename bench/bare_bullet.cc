#include "brakelab/bench/bare_bullet.h"

#include <btBulletDynamicsCommon.h>

#include <functional>
#include <memory>

namespace brakelab::bench {

struct BareBulletWorld::Impl : GroundWorld {
  Impl(double step_s, int solver_iterations) : GroundWorld(9.8, solver_iterations), h(step_s) {}
  double h;
  btSphereShape wheel_shape{0.33};
  btBoxShape chassis_shape{btVector3(0.6, 0.3, 0.2)};
  std::unique_ptr<btRigidBody> wheel, chassis;
  std::unique_ptr<btHingeConstraint> hinge;
};

BareBulletWorld::BareBulletWorld(double step_s, int solver_iterations)
    : impl_(std::make_unique<Impl>(step_s, solver_iterations)) {
  Impl& w = *impl_;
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
}

void BareBulletWorld::Step() { impl_->world.stepSimulation(impl_->h, 1, impl_->h); }

}  // namespace brakelab::bench

namespace brakelab::bench {
namespace {

// The bodies and joints of plugin/bullet_car.cc at CarDef's defaults (the CommonRoad BMW 320i),
// written out here so that the baseline holds no brakelab code: a 1013.3 kg chassis box with
// principal inertias (207.3, 1565.8, 1791.6) kg·m², four 20 kg spheres of radius 0.344 m with
// spin inertia 1.7 kg·m², each on a btHinge2Constraint (hub x, y and camber held, steer held
// at 0, travel free, spin free with its motor as a 400 N·m brake), nothing colliding, Bullet's
// implicit gyroscopic solve on every body. No action, no tire or spring force: the car falls
// freely, which costs Bullet the same (it has no contacts either way).
struct BareCar : GroundWorld {
  double h;
  btBoxShape chassis_shape{btVector3(1.789, 0.6935, 0.25)};
  btSphereShape wheel_shape{0.344};
  std::unique_ptr<btRigidBody> chassis;
  std::unique_ptr<btRigidBody> wheels[4];
  std::unique_ptr<btHinge2Constraint> joints[4];

  BareCar(double step_s, int solver_iterations) : GroundWorld(9.81, solver_iterations), h(step_s) {
    const double v0 = 100.0 / 3.6;
    btRigidBody::btRigidBodyConstructionInfo cci(1013.3, nullptr, &chassis_shape,
                                                 btVector3(207.3, 1565.8, 1791.6));
    cci.m_startWorldTransform.setIdentity();
    cci.m_startWorldTransform.setOrigin(btVector3(0.0105, 0, 0.5922));  // chassis CG
    chassis = std::make_unique<btRigidBody>(cci);
    Prepare(*chassis, v0);
    world.addRigidBody(chassis.get(), btBroadphaseProxy::DefaultFilter, 0);
    const double xs[4] = {1.156, 1.156, -1.422, -1.422}, ys[4] = {0.6935, -0.6935, 0.6935, -0.6935};
    for (int i = 0; i < 4; ++i) {
      btRigidBody::btRigidBodyConstructionInfo wci(20.0, nullptr, &wheel_shape,
                                                   btVector3(0.85, 1.7, 0.85));
      btVector3 hub(xs[i], ys[i], 0.344);
      wci.m_startWorldTransform.setIdentity();
      wci.m_startWorldTransform.setOrigin(hub);
      wheels[i] = std::make_unique<btRigidBody>(wci);
      Prepare(*wheels[i], v0);
      wheels[i]->setAngularVelocity(btVector3(0, v0 / 0.344, 0));
      world.addRigidBody(wheels[i].get(), btBroadphaseProxy::DefaultFilter, 0);
      btVector3 steer(0, 0, 1), spin(0, 1, 0);
      joints[i] = std::make_unique<btHinge2Constraint>(*chassis, *wheels[i], hub, steer, spin);
      joints[i]->setLinearLowerLimit(btVector3(0, 0, 1));
      joints[i]->setLinearUpperLimit(btVector3(0, 0, -1));
      joints[i]->enableSpring(2, false);
      joints[i]->setLowerLimit(0.0);
      joints[i]->setUpperLimit(0.0);
      joints[i]->enableMotor(3, true);
      joints[i]->setTargetVelocity(3, 0.0);
      joints[i]->setMaxMotorForce(3, 400.0);
      world.addConstraint(joints[i].get(), true);
    }
  }
  static void Prepare(btRigidBody& b, double v0) {
    b.setFriction(0);
    b.setRollingFriction(0);
    b.setSpinningFriction(0);
    b.setDamping(0, 0);
    b.setActivationState(DISABLE_DEACTIVATION);
    b.setFlags(BT_ENABLE_GYROSCOPIC_FORCE_IMPLICIT_BODY);
    b.setLinearVelocity(btVector3(v0, 0, 0));
  }
  ~BareCar() {
    for (auto& j : joints) world.removeConstraint(j.get());
    for (auto& w : wheels) world.removeRigidBody(w.get());
    world.removeRigidBody(chassis.get());
  }
};

// btRaycastVehicle at the same CarDef defaults: the whole 1093.3 kg on one chassis body (its
// wheels are rays, without mass), CG 0.574 m above the road, hubs at x = +1.156 / -1.422 m and
// y = +-0.6935 m, radius 0.344 m, corner springs of 22 000 N/m and dampers of 1700 N·s/m (Bullet
// scales its per-corner stiffness and damping by the chassis mass: k/m, c/m), rest length at
// the static deflection, a 400 N·m brake on each wheel (setBrake takes the impulse at the
// contact per step: T h / R). The ground is a plane the rays hit; the chassis collides with
// nothing.
struct RaycastCar : GroundWorld {
  static constexpr double kMassKg = 1093.3, kRadiusM = 0.344, kCgHeightM = 0.574;
  static constexpr double kStiffnessNpm = 22000.0, kDampingNspm = 1700.0, kGravity = 9.81;
  double h;
  btBoxShape chassis_shape{btVector3(1.789, 0.6935, 0.25)};
  std::unique_ptr<btRigidBody> chassis;
  btDefaultVehicleRaycaster raycaster{&world};
  btRaycastVehicle::btVehicleTuning tuning;
  std::unique_ptr<btRaycastVehicle> vehicle;

  RaycastCar(double step_s, int solver_iterations)
      : GroundWorld(kGravity, solver_iterations), h(step_s) {
    const double v0 = 100.0 / 3.6;
    btRigidBody::btRigidBodyConstructionInfo cci(kMassKg, nullptr, &chassis_shape,
                                                 btVector3(207.3, 1565.8, 1791.6));
    cci.m_startWorldTransform.setIdentity();
    cci.m_startWorldTransform.setOrigin(btVector3(0, 0, kCgHeightM));
    chassis = std::make_unique<btRigidBody>(cci);
    chassis->setActivationState(DISABLE_DEACTIVATION);
    chassis->setLinearVelocity(btVector3(v0, 0, 0));
    world.addRigidBody(chassis.get(), btBroadphaseProxy::DefaultFilter, 0);
    tuning.m_suspensionStiffness = kStiffnessNpm / kMassKg;
    tuning.m_suspensionCompression = kDampingNspm / kMassKg;
    tuning.m_suspensionDamping = kDampingNspm / kMassKg;
    tuning.m_frictionSlip = 1.0;
    tuning.m_maxSuspensionTravelCm = 30.0;
    tuning.m_maxSuspensionForce = 1e5;
    vehicle = std::make_unique<btRaycastVehicle>(tuning, chassis.get(), &raycaster);
    vehicle->setCoordinateSystem(1, 2, 0);  // right y, up z, forward x
    world.addAction(vehicle.get());
    const double xs[4] = {1.156, 1.156, -1.422, -1.422}, ys[4] = {0.6935, -0.6935, 0.6935, -0.6935};
    const double static_deflection_m = kMassKg * kGravity / 4 / kStiffnessNpm;
    const double rest_m = 0.3;  // from the hub's ride height up to the mount at rest
    for (int i = 0; i < 4; ++i) {
      // Mount point in the chassis frame: rest length + deflection above the hub at rest.
      const btVector3 mount(xs[i], ys[i], kRadiusM + rest_m - kCgHeightM);
      btWheelInfo& w = vehicle->addWheel(mount, btVector3(0, 0, -1), btVector3(0, -1, 0),
                                         rest_m + static_deflection_m, kRadiusM, tuning, i < 2);
      w.m_deltaRotation = 0;
      vehicle->setBrake(400.0 / kRadiusM * h, i);  // the most rolling impulse a step: T h / R
    }
  }
  ~RaycastCar() {
    world.removeAction(vehicle.get());
    world.removeRigidBody(chassis.get());
  }
};

}  // namespace

std::function<void()> MakeRaycastCarStepper(double step_s, int solver_iterations) {
  auto car = std::make_shared<RaycastCar>(step_s, solver_iterations);
  return [car] { car->world.stepSimulation(car->h, 1, car->h); };
}

std::function<void()> MakeBareBulletCarStepper(double step_s, int solver_iterations) {
  auto car = std::make_shared<BareCar>(step_s, solver_iterations);
  return [car] { car->world.stepSimulation(car->h, 1, car->h); };
}

}  // namespace brakelab::bench

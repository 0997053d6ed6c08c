#include "brakelab/plugin/bullet_quarter_car.h"

#include "brakelab/common/config_error.h"

namespace brakelab {
namespace {

// Chassis box half extents [m]: visual size only (its collision is filtered out, see Attach).
const btVector3 kChassisHalfExtents(0.6, 0.3, 0.2);

}  // namespace

std::unique_ptr<BulletQuarterCar> BulletQuarterCar::Attach(btDiscreteDynamicsWorld& world,
                                                           const QuarterCarDef& def, Road road,
                                                           const BulletQuarterCarPlacement& place) {
  ValidateQuarterCarDef(def);
  RequireFinite(place.start_x_m, "start_x_m");
  RequireFinite(place.ground_z_m, "ground_z_m");
  RequirePositive(place.chassis_height_m, "chassis_height_m");
  ValidateWheelDef(WheelDefOf(def, place.wheel_substeps));
  return std::unique_ptr<BulletQuarterCar>(
      new BulletQuarterCar(world, def, std::move(road), place));
}

BulletQuarterCar::BulletQuarterCar(btDiscreteDynamicsWorld& world, const QuarterCarDef& def,
                                   Road road, const BulletQuarterCarPlacement& place)
    : world_(world), def_(def) {
  const double v0 = def.initial_speed_mps;
  const btVector3 hub(place.start_x_m, 0.0, place.ground_z_m + def.wheel_radius_m);

  // Chassis: the rest of the quarter mass. A quarter car has no pitch or roll: angular factor 0
  // (infinite rotational inertia); it moves in the x–z plane only.
  chassis_shape_ = std::make_unique<btBoxShape>(kChassisHalfExtents);
  const double chassis_mass = def.mass_kg - def.wheel_mass_kg;
  btVector3 chassis_inertia;
  chassis_shape_->calculateLocalInertia(chassis_mass, chassis_inertia);
  btRigidBody::btRigidBodyConstructionInfo cci(chassis_mass, nullptr, chassis_shape_.get(),
                                               chassis_inertia);
  cci.m_startWorldTransform.setIdentity();
  cci.m_startWorldTransform.setOrigin(hub + btVector3(0.0, 0.0, place.chassis_height_m));
  chassis_ = std::make_unique<btRigidBody>(cci);
  MakeFrictionlessMover(*chassis_);
  chassis_->setAngularFactor(0.0);
  chassis_->setLinearFactor(btVector3(1.0, 0.0, 1.0));
  chassis_->setLinearVelocity(btVector3(v0, 0.0, 0.0));
  // The chassis is a visual/massive body only: it collides with nothing.
  world_.addRigidBody(chassis_.get(), btBroadphaseProxy::DefaultFilter, 0);

  // The wheel: hub below the chassis centre, rolling freely with it.
  wheel_ =
      BulletWheel::Attach(world_, *chassis_, btVector3(0.0, 0.0, -place.chassis_height_m),
                          WheelDefOf(def, place.wheel_substeps), std::move(road), place.start_x_m);
}

BulletQuarterCar::~BulletQuarterCar() {
  wheel_.reset();  // its hinge refers to the chassis
  world_.removeRigidBody(chassis_.get());
}

PlantState BulletQuarterCar::State() const {
  const WheelState w = wheel_->State();
  PlantState s;
  s.t_s = w.t_s;
  s.x_m = w.x_m;
  // Vehicle speed: the quarter car's centre of mass, from the same solved instant as the wheel.
  const double m_w = def_.wheel_mass_kg, m_c = def_.mass_kg - def_.wheel_mass_kg;
  s.v_mps = (m_c * w.chassis_speed_mps + m_w * w.hub_speed_mps) / (m_c + m_w);
  s.omega_radps = w.omega_radps;
  s.rolling_speed_mps = w.omega_radps * def_.wheel_radius_m;
  s.slip = w.slip;
  s.mu = w.mu;
  const TireModel& tire = wheel_->road().TireAt(w.x_m);
  s.theta = tire.theta();
  s.optimal_slip = tire.OptimalSlip();
  s.fx_n = w.fx_n;
  s.fz_n = w.fz_n;
  s.brake_torque_nm = w.brake_torque_nm;
  return s;
}

PlantLedger BulletQuarterCar::Ledger() const {
  const WheelLedger& wl = wheel_->Ledger();
  PlantLedger l;
  l.brake_work_j = wl.brake_work_j;
  l.tire_impulse_ns = wl.tire_impulse_ns;
  l.slip_work_j = wl.slip_work_j;
  const double g = def_.gravity_mps2;
  double e = 0.0, p = 0.0;
  for (const btRigidBody* b : {static_cast<const btRigidBody*>(chassis_.get()), &wheel_->body()}) {
    const double m = 1.0 / b->getInvMass();
    const btVector3& v = b->getLinearVelocity();
    const btVector3& w = b->getAngularVelocity();
    const btVector3 iw = b->getInvInertiaTensorWorld().inverse() * w;
    e += 0.5 * m * v.length2() + 0.5 * w.dot(iw) + m * g * b->getCenterOfMassPosition().z();
    p += m * v.x();
  }
  l.mechanical_energy_j = e;
  l.momentum_nsx = p;
  return l;
}

}  // namespace brakelab

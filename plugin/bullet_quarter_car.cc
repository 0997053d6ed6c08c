#include "plugin/bullet_quarter_car.h"

#include <cmath>
#include <sstream>

#include "controller/slip.h"
#include "controller/validate.h"

namespace brakelab {
namespace {

// Chassis box half extents [m]: visual size only (its collision is filtered out, see Attach).
const btVector3 kChassisHalfExtents(0.6, 0.3, 0.2);

void MakeFrictionlessMover(btRigidBody& body) {
  // The tire force is ours: Bullet's own contact friction must not add a second one.
  body.setFriction(0.0);
  body.setRollingFriction(0.0);
  body.setSpinningFriction(0.0);
  body.setRestitution(0.0);
  body.setDamping(0.0, 0.0);
  // DESIGN §4: never let Bullet put a moving body to sleep.
  body.setActivationState(DISABLE_DEACTIVATION);
  // No gyroscopic term: the wheel spins about a principal axis (ω × Jω = 0) that the hinge holds,
  // and the chassis does not rotate, so Bullet's implicit gyroscopic solve would be wasted work.
  // Revisit for the 4-wheel car, where chassis yaw tilts the wheel's ω off its axis.
  body.setFlags(body.getFlags() &
                ~(BT_ENABLE_GYROSCOPIC_FORCE_EXPLICIT | BT_ENABLE_GYROSCOPIC_FORCE_IMPLICIT_WORLD |
                  BT_ENABLE_GYROSCOPIC_FORCE_IMPLICIT_BODY));
}

}  // namespace

std::unique_ptr<BulletQuarterCar> BulletQuarterCar::Attach(btDiscreteDynamicsWorld& world,
                                                           const QuarterCarDef& def, Road road,
                                                           const BulletQuarterCarPlacement& place) {
  ValidateQuarterCarDef(def);
  RequireFinite(place.start_x_m, "start_x_m");
  RequireFinite(place.ground_z_m, "ground_z_m");
  RequirePositive(place.chassis_height_m, "chassis_height_m");
  return std::unique_ptr<BulletQuarterCar>(
      new BulletQuarterCar(world, def, std::move(road), place));
}

BulletQuarterCar::BulletQuarterCar(btDiscreteDynamicsWorld& world, const QuarterCarDef& def,
                                   Road road, const BulletQuarterCarPlacement& place)
    : world_(world), def_(def), road_(std::move(road)), place_(place) {
  const double r = def.wheel_radius_m;
  const double v0 = def.initial_speed_mps;
  const btVector3 hub(place.start_x_m, 0.0, place.ground_z_m + r);

  // Wheel: a sphere, so the contact point is straight below the hub at any spin angle. Its spin
  // inertia is J about y (set explicitly, not from the shape); the other two axes are held by the
  // hinge and only need to be positive.
  wheel_shape_ = std::make_unique<btSphereShape>(r);
  const btVector3 wheel_inertia(0.5 * def.wheel_inertia_kgm2, def.wheel_inertia_kgm2,
                                0.5 * def.wheel_inertia_kgm2);
  btRigidBody::btRigidBodyConstructionInfo wci(def.wheel_mass_kg, nullptr, wheel_shape_.get(),
                                               wheel_inertia);
  wci.m_startWorldTransform.setIdentity();
  wci.m_startWorldTransform.setOrigin(hub);
  wheel_ = std::make_unique<btRigidBody>(wci);
  MakeFrictionlessMover(*wheel_);
  wheel_->setLinearVelocity(btVector3(v0, 0.0, 0.0));
  wheel_->setAngularVelocity(btVector3(0.0, v0 / r, 0.0));  // rolling freely: λ = 0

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

  // Hinge at the hub, axis y in both frames.
  hinge_ = std::make_unique<btHingeConstraint>(
      *chassis_, *wheel_, btVector3(0.0, 0.0, -place.chassis_height_m), btVector3(0.0, 0.0, 0.0),
      btVector3(0.0, 1.0, 0.0), btVector3(0.0, 1.0, 0.0));
  hinge_->setJointFeedback(&feedback_);
  hinge_->enableFeedback(true);
  hinge_->enableAngularMotor(true, 0.0, 0.0);

  // The chassis is a visual/massive body only: it collides with nothing.
  world_.addRigidBody(chassis_.get(), btBroadphaseProxy::DefaultFilter, 0);
  world_.addRigidBody(wheel_.get());
  world_.addConstraint(hinge_.get(), /*disableCollisionsBetweenLinkedBodies=*/true);
  world_.addAction(this);
  solved_ = Capture();
}

BulletQuarterCar::Solved BulletQuarterCar::Capture() const {
  Solved s;
  s.x_m = wheel_->getCenterOfMassPosition().x() - place_.start_x_m;
  const double m_c = 1.0 / chassis_->getInvMass();
  const double m_w = 1.0 / wheel_->getInvMass();
  s.v_mps = (m_c * chassis_->getLinearVelocity().x() + m_w * wheel_->getLinearVelocity().x()) /
            (m_c + m_w);
  s.v_hub_mps = wheel_->getLinearVelocity().x();
  s.omega_radps = wheel_->getAngularVelocity().y() - chassis_->getAngularVelocity().y();
  return s;
}

BulletQuarterCar::~BulletQuarterCar() {
  world_.removeAction(this);
  world_.removeConstraint(hinge_.get());
  world_.removeRigidBody(wheel_.get());
  world_.removeRigidBody(chassis_.get());
}

void BulletQuarterCar::SetBrakeTorque(double torque_nm) {
  brake_torque_nm_ = std::isfinite(torque_nm) ? std::max(torque_nm, 0.0) : 0.0;
}

void BulletQuarterCar::SetControlLoop(std::unique_ptr<ControlLoop> loop,
                                      const SlipReferenceDef& reference) {
  ValidateSlipReferenceDef(reference);
  reference_ = reference;
  loop_ = std::move(loop);
  if (loop_) loop_->Reset();
}

double BulletQuarterCar::NormalLoadFromContacts(btScalar step_s) const {
  // Sum of the normal impulses the contact solver applied to the wheel in this substep.
  btDispatcher* dispatcher = world_.getDispatcher();
  double impulse = 0.0;
  for (int i = 0; i < dispatcher->getNumManifolds(); ++i) {
    const btPersistentManifold* mf = dispatcher->getManifoldByIndexInternal(i);
    if (mf->getBody0() != wheel_.get() && mf->getBody1() != wheel_.get()) continue;
    for (int j = 0; j < mf->getNumContacts(); ++j)
      impulse += mf->getContactPoint(j).getAppliedImpulse();
  }
  return impulse / step_s;
}

void BulletQuarterCar::updateAction(btCollisionWorld*, btScalar step_s) {
  const double h = step_s;
  time_s_ += h;
  if (!fault_.empty()) return;
  const double r = def_.wheel_radius_m;
  solved_ = Capture();
  const double omega = solved_.omega_radps;

  // 1. Ledger for the substep just solved: the brake torque the hinge motor actually delivered
  //    (joint feedback, torque on the wheel about y; the point rows act at the hub and add none).
  const double brake_applied_nm = -feedback_.m_appliedTorqueBodyB.y();
  ledger_.brake_work_j += brake_applied_nm * omega * h;

  // 2. Control (optional, zero-order hold inside the loop) for the next substep.
  if (loop_) {
    BrakeMeasurement m;
    m.t_s = time_s_;
    m.omega_radps = omega;
    m.v_mps = solved_.v_mps;
    const TireModel& here = road_.TireAt(solved_.x_m);
    const SlipReferenceValue ref = EvaluateSlipReference(reference_, time_s_, here.OptimalSlip());
    m.slip_ref = ref.value;
    m.slip_ref_rate = ref.rate;
    m.slip_ref_accel = ref.accel;
    SetBrakeTorque(loop_->Advance(m));
  }

  // 3. Tire force from this substep's normal load, applied as an impulse F·h at the contact patch.
  //    An impulse changes the velocity at once, so it acts in exactly one substep however the
  //    caller steps the world (a force would persist over all substeps of one stepSimulation).
  const double fz = NormalLoadFromContacts(step_s);
  const double v_hub = solved_.v_hub_mps;
  const double x = solved_.x_m;
  const double slip = BrakingSlip(v_hub, omega, r, def_.slip_speed_floor_mps);
  const double mu = road_.TireAt(x).Mu(slip);
  const double fx = fz * mu;
  if (!std::isfinite(fx) || !std::isfinite(slip)) {
    std::ostringstream os;
    os << "tire callback: non-finite value at t = " << time_s_ << " s (Fz = " << fz
       << " N, slip = " << slip << ", v = " << v_hub << " m/s, omega = " << omega << " rad/s)";
    fault_ = os.str();
    return;
  }
  last_mu_ = mu;
  last_fx_n_ = fx;
  last_fz_n_ = fz;
  ledger_.tire_impulse_ns += fx * h;
  ledger_.slip_work_j += fx * (v_hub - omega * r) * h;
  // Braking force on the tire points along −x at the patch (r = −R ẑ from the hub): the torque
  // (−R ẑ) × (−Fx x̂) = +R Fx ŷ spins the wheel up (paper eq. 1).
  wheel_->applyImpulse(btVector3(-fx * h, 0.0, 0.0), btVector3(0.0, 0.0, -r));

  // 4. Friction brake for the next substep (DESIGN §4): motor to 0 rad/s, |impulse| ≤ C·h, with
  //    C = max(0, Tb + T_d) the capacity under the brake-torque ripple at the substep's midpoint.
  const double capacity = def_.disturbance.BrakeCapacity(brake_torque_nm_, time_s_ + 0.5 * h);
  hinge_->enableAngularMotor(true, 0.0, capacity * h);
}

PlantState BulletQuarterCar::State() const {
  PlantState s;
  s.t_s = time_s_;
  s.x_m = solved_.x_m;
  s.v_mps = solved_.v_mps;
  s.omega_radps = solved_.omega_radps;
  s.rolling_speed_mps = s.omega_radps * def_.wheel_radius_m;
  s.slip =
      BrakingSlip(solved_.v_hub_mps, s.omega_radps, def_.wheel_radius_m, def_.slip_speed_floor_mps);
  s.mu = last_mu_;
  const TireModel& tire = road_.TireAt(solved_.x_m);
  s.theta = tire.theta();
  s.optimal_slip = tire.OptimalSlip();
  s.fx_n = last_fx_n_;
  s.fz_n = last_fz_n_;
  s.brake_torque_nm = brake_torque_nm_;
  return s;
}

PlantLedger BulletQuarterCar::Ledger() const {
  PlantLedger l = ledger_;
  const double g = def_.gravity_mps2;
  double e = 0.0, p = 0.0;
  for (const btRigidBody* b : {chassis_.get(), wheel_.get()}) {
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

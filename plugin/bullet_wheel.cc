#include "brakelab/plugin/bullet_wheel.h"

#include <cmath>
#include <sstream>

#include "brakelab/controller/slip.h"
#include "brakelab/controller/validate.h"

namespace brakelab {
namespace {

const btVector3 kUp(0.0, 0.0, 1.0);  // the world's up: gravity points along −z

btVector3 Forward(const btRigidBody& chassis) {
  return chassis.getWorldTransform().getBasis().getColumn(0);
}
btVector3 Axle(const btRigidBody& chassis) {
  return chassis.getWorldTransform().getBasis().getColumn(1);
}

}  // namespace

void MakeFrictionlessMover(btRigidBody& body, GyroscopicTerm gyroscopic) {
  // The tire force is ours: Bullet's own contact friction must not add a second one.
  body.setFriction(0.0);
  body.setRollingFriction(0.0);
  body.setSpinningFriction(0.0);
  body.setRestitution(0.0);
  body.setDamping(0.0, 0.0);
  // docs/design.md §4: never let Bullet put a moving body to sleep.
  body.setActivationState(DISABLE_DEACTIVATION);
  // kOff: the quarter car's wheel spins about a principal axis (ω × Jω = 0) that the hinge holds,
  // and its chassis does not rotate, so Bullet's implicit gyroscopic solve would be wasted work.
  // kImplicitBody: on a yawing car the wheel's ω leaves its spin axis and ω × Iω ≠ 0
  // (plugin/README.md, "The car": without it the wheels carry half their gyroscopic moment).
  int flags = body.getFlags() &
              ~(BT_ENABLE_GYROSCOPIC_FORCE_EXPLICIT | BT_ENABLE_GYROSCOPIC_FORCE_IMPLICIT_WORLD |
                BT_ENABLE_GYROSCOPIC_FORCE_IMPLICIT_BODY);
  if (gyroscopic == GyroscopicTerm::kImplicitBody)
    flags |= BT_ENABLE_GYROSCOPIC_FORCE_IMPLICIT_BODY;
  body.setFlags(flags);
}

WheelDef WheelDefOf(const QuarterCarDef& car) {
  WheelDef w;
  w.mass_kg = car.wheel_mass_kg;
  w.inertia_kgm2 = car.wheel_inertia_kgm2;
  w.radius_m = car.wheel_radius_m;
  w.slip_speed_floor_mps = car.slip_speed_floor_mps;
  w.disturbance = car.disturbance;
  return w;
}

void ValidateWheelDef(const WheelDef& def) {
  RequirePositive(def.mass_kg, "vehicle.wheel_mass_kg");
  RequirePositive(def.inertia_kgm2, "vehicle.wheel_inertia_kgm2");
  RequirePositive(def.radius_m, "vehicle.wheel_radius_m");
  RequirePositive(def.slip_speed_floor_mps, "tire.slip_speed_floor_mps");
  ValidateDisturbanceDef(def.disturbance);
}

std::unique_ptr<BulletWheel> BulletWheel::Attach(btDiscreteDynamicsWorld& world,
                                                 btRigidBody& chassis,
                                                 const btVector3& hub_in_chassis,
                                                 const WheelDef& def, Road road,
                                                 double road_origin_x_m) {
  ValidateWheelDef(def);
  RequireFinite(road_origin_x_m, "road_origin_x_m");
  for (int i = 0; i < 3; ++i) RequireFinite(hub_in_chassis[i], "hub_in_chassis");
  return std::unique_ptr<BulletWheel>(
      new BulletWheel(world, chassis, hub_in_chassis, def, std::move(road), road_origin_x_m));
}

BulletWheel::BulletWheel(btDiscreteDynamicsWorld& world, btRigidBody& chassis,
                         const btVector3& hub_in_chassis, const WheelDef& def, Road road,
                         double road_origin_x_m)
    : world_(world),
      chassis_(chassis),
      def_(def),
      road_(std::move(road)),
      road_origin_x_m_(road_origin_x_m) {
  const double r = def.radius_m;
  const btTransform& chassis_pose = chassis.getWorldTransform();
  const btVector3 hub = chassis_pose * hub_in_chassis;

  // A sphere, so the contact point is straight below the hub at any spin angle. The spin inertia
  // is J about the axle (set explicitly, not from the shape); the other two axes are held by the
  // hinge and only need to be positive.
  shape_ = std::make_unique<btSphereShape>(r);
  const btVector3 inertia(0.5 * def.inertia_kgm2, def.inertia_kgm2, 0.5 * def.inertia_kgm2);
  btRigidBody::btRigidBodyConstructionInfo wci(def.mass_kg, nullptr, shape_.get(), inertia);
  wci.m_startWorldTransform = btTransform(chassis_pose.getBasis(), hub);
  wheel_ = std::make_unique<btRigidBody>(wci);
  MakeFrictionlessMover(*wheel_);
  // Rolling freely with the chassis: the chassis's velocity at the hub, and ω = v/R (λ = 0).
  const btVector3 v_hub = chassis.getVelocityInLocalPoint(hub - chassis.getCenterOfMassPosition());
  wheel_->setLinearVelocity(v_hub);
  wheel_->setAngularVelocity(chassis.getAngularVelocity() +
                             Axle(chassis) * (v_hub.dot(Forward(chassis)) / r));

  // Hinge at the hub about the axle (local y in both frames); its motor is the brake.
  hinge_ = std::make_unique<btHingeConstraint>(chassis, *wheel_, hub_in_chassis,
                                               btVector3(0.0, 0.0, 0.0), btVector3(0.0, 1.0, 0.0),
                                               btVector3(0.0, 1.0, 0.0));
  hinge_->setJointFeedback(&feedback_);
  hinge_->enableFeedback(true);
  hinge_->enableAngularMotor(true, 0.0, 0.0);

  world_.addRigidBody(wheel_.get());
  world_.addConstraint(hinge_.get(), /*disableCollisionsBetweenLinkedBodies=*/true);
  world_.addAction(this);
  solved_ = Capture();
}

BulletWheel::~BulletWheel() {
  world_.removeAction(this);
  world_.removeConstraint(hinge_.get());
  world_.removeRigidBody(wheel_.get());
}

BulletWheel::Solved BulletWheel::Capture() const {
  Solved s;
  s.x_m = wheel_->getCenterOfMassPosition().x() - road_origin_x_m_;
  s.hub_speed_mps = wheel_->getLinearVelocity().dot(Forward(chassis_));
  s.chassis_speed_mps = chassis_.getLinearVelocity().dot(Forward(chassis_));
  s.omega_radps =
      (wheel_->getAngularVelocity() - chassis_.getAngularVelocity()).dot(Axle(chassis_));
  return s;
}

void BulletWheel::SetBrakeTorque(double torque_nm) {
  brake_torque_nm_ = std::isfinite(torque_nm) ? std::max(torque_nm, 0.0) : 0.0;
}

void BulletWheel::SetControlLoop(std::unique_ptr<ControlLoop> loop,
                                 const SlipReferenceDef& reference) {
  ValidateSlipReferenceDef(reference);
  reference_ = reference;
  loop_ = std::move(loop);
  if (loop_) loop_->Reset();
}

double BulletWheel::NormalLoadFromContacts(btScalar step_s) const {
  // Sum of the normal impulses the contact solver applied to this wheel in this substep.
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

void BulletWheel::updateAction(btCollisionWorld*, btScalar step_s) {
  const double h = step_s;
  time_s_ += h;
  if (!fault_.empty()) return;
  const double r = def_.radius_m;
  solved_ = Capture();
  const double omega = solved_.omega_radps;
  const double v_hub = solved_.hub_speed_mps;

  // 1. Ledger for the substep just solved: the brake torque the hinge motor actually delivered
  //    (joint feedback, torque on the wheel about the axle; the point rows act at the hub and
  //    add none).
  const double brake_applied_nm = -feedback_.m_appliedTorqueBodyB.dot(Axle(chassis_));
  ledger_.brake_work_j += brake_applied_nm * omega * h;

  // 2. Control (optional, zero-order hold inside the loop) for the next substep.
  if (loop_) {
    BrakeMeasurement m;
    m.t_s = time_s_;
    m.omega_radps = omega;
    m.v_mps = v_hub;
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
  const double slip = BrakingSlip(v_hub, omega, r, def_.slip_speed_floor_mps);
  const double mu = road_.TireAt(solved_.x_m).Mu(slip);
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
  // The braking force on the tire points backwards at the patch (−R up from the hub): the torque
  // (−R up) × (−Fx forward) = +R Fx axle spins the wheel up (paper eq. 1).
  wheel_->applyImpulse(-Forward(chassis_) * (fx * h), -kUp * r);

  // 4. Friction brake for the next substep (docs/design.md §4): motor to 0 rad/s, |impulse| ≤ C·h,
  // with
  //    C = max(0, Tb + T_d) the capacity under the brake-torque ripple at the substep's midpoint.
  const double capacity = def_.disturbance.BrakeCapacity(brake_torque_nm_, time_s_ + 0.5 * h);
  hinge_->enableAngularMotor(true, 0.0, capacity * h);
}

WheelState BulletWheel::State() const {
  WheelState s;
  s.t_s = time_s_;
  s.x_m = solved_.x_m;
  s.hub_speed_mps = solved_.hub_speed_mps;
  s.chassis_speed_mps = solved_.chassis_speed_mps;
  s.omega_radps = solved_.omega_radps;
  s.slip = BrakingSlip(solved_.hub_speed_mps, solved_.omega_radps, def_.radius_m,
                       def_.slip_speed_floor_mps);
  s.mu = last_mu_;
  s.fx_n = last_fx_n_;
  s.fz_n = last_fz_n_;
  s.brake_torque_nm = brake_torque_nm_;
  return s;
}

}  // namespace brakelab

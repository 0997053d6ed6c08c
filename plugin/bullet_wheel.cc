#include "brakelab/plugin/bullet_wheel.h"

#include <cmath>
#include <sstream>

#include "brakelab/common/config_error.h"
#include "brakelab/vehicle/friction_brake.h"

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

WheelDef WheelDefOf(const QuarterCarDef& car, int substeps) {
  WheelDef w;
  w.relaxation = car.relaxation;
  w.substeps = substeps;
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
  ValidateRelaxationDef(def.relaxation);
  ValidateDisturbanceDef(def.disturbance);
  if (def.substeps < 1 || def.substeps > 1000) {
    throw ConfigError("sim.wheel_substeps", "an integer in [1, 1000]");
  }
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
      road_origin_x_m_(road_origin_x_m),
      relax_(def.relaxation) {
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
  solved_.x_m = wheel_->getCenterOfMassPosition().x() - road_origin_x_m_;
  solved_ = Capture(solved_, 0.0);
  last_slip_ = TireSlipRatio(solved_.hub_speed_mps, solved_.omega_radps * r, relax_.slip_ratio(),
                             def_.slip_speed_floor_mps);
}

BulletWheel::~BulletWheel() {
  world_.removeAction(this);
  world_.removeConstraint(hinge_.get());
  world_.removeRigidBody(wheel_.get());
}

BulletWheel::Solved BulletWheel::Capture(const Solved& previous, double step_s) const {
  Solved s;
  s.hub_speed_mps = wheel_->getLinearVelocity().dot(Forward(chassis_));
  s.x_m = previous.x_m + 0.5 * (previous.hub_speed_mps + s.hub_speed_mps) * step_s;
  s.chassis_speed_mps = chassis_.getLinearVelocity().dot(Forward(chassis_));
  s.omega_radps =
      (wheel_->getAngularVelocity() - chassis_.getAngularVelocity()).dot(Axle(chassis_));
  return s;
}

void BulletWheel::SetBrakeTorque(double torque_nm) {
  const double tb = std::isfinite(torque_nm) ? std::max(torque_nm, 0.0) : 0.0;
  const bool changed = tb != brake_torque_nm_;
  brake_torque_nm_ = tb;
  if (!changed || !plan_.valid || pending_ || loop_ || !fault_.empty()) return;
  // Take the planned tire impulse back and plan the substep again with the new torque.
  wheel_->applyImpulse(Forward(chassis_) * plan_.tire_impulse_ns, -kUp * def_.radius_m);
  ApplyPlan();
}

void BulletWheel::PlanFirstStep(double step_s) {
  RequirePositive(step_s, "sim.physics_step_s");
  if (plan_.valid) return;
  plan_ = {true, step_s, 0.0, 0.0, relax_, ledger_, 0.0};
  if (deferred_) {
    pending_ = true;
  } else {
    ApplyPlan();
  }
}

void BulletWheel::PlanPending() {
  if (!pending_) return;
  pending_ = false;
  ApplyPlan();
}

void BulletWheel::ApplyPlan() {
  relax_ = plan_.relax;
  ledger_ = plan_.ledger;
  double tire_impulse = 0.0, motor_impulse = 0.0;
  if (!WheelSubsteps(plan_.step_s, plan_.fz_n, plan_.accel_mps2, tire_impulse, motor_impulse)) {
    plan_.valid = false;
    return;
  }
  // The tire impulse at the contact patch. An impulse changes the velocity at once, so it acts in
  // exactly one substep however the caller steps the world (a force would persist over all
  // substeps of one stepSimulation). The braking force on the tire points backwards at the
  // patch (−R up from the hub): the torque (−R up) × (−Fx forward) = +R Fx axle spins the wheel
  // up (paper eq. 1).
  wheel_->applyImpulse(-Forward(chassis_) * tire_impulse, -kUp * def_.radius_m);
  plan_.tire_impulse_ns = tire_impulse;
  // Friction brake for the next solve (docs/design.md §4): motor to 0 rad/s, |impulse| at most
  // what the wheel substeps' brake delivered (WheelSubsteps).
  hinge_->enableAngularMotor(true, 0.0, motor_impulse);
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
  const Solved previous = solved_;
  solved_ = Capture(previous, h);
  const double omega = solved_.omega_radps;

  // 1. Ledger for the substep just solved: the brake torque the hinge motor actually delivered
  //    (joint feedback, torque on the wheel about the axle; the point rows act at the hub and
  //    add none).
  const double brake_applied_nm = -feedback_.m_appliedTorqueBodyB.dot(Axle(chassis_));
  ledger_.brake_work_j += brake_applied_nm * omega * h;

  // 2. The spin / tire / brake loop (and the ABS loop) over the coming substep in wheel substeps,
  //    with this substep's normal load and the hub's acceleration over the substep just solved.
  const double fz = NormalLoadFromContacts(step_s);
  const double accel = started_ ? (solved_.hub_speed_mps - previous.hub_speed_mps) / h : 0.0;
  started_ = true;
  plan_ = {true, h, fz, accel, relax_, ledger_, 0.0};
  if (deferred_) {
    // The owner plans once it has set the step's torque (PlanPending); what State() reports at
    // the solved state does not depend on that torque.
    const Instant now =
        InstantAt(road_.TireAt(solved_.x_m), solved_.omega_radps, solved_.hub_speed_mps, fz);
    if (std::isfinite(now.fx_n) && std::isfinite(now.slip)) Record(now, fz);
    pending_ = true;
    return;
  }
  ApplyPlan();
}

BulletWheel::Instant BulletWheel::InstantAt(const TireModel& tire, double omega_radps, double v_mps,
                                            double fz_n) const {
  const WheelVelocity wv{v_mps, 0.0, omega_radps * def_.radius_m};
  Instant i;
  i.slip = relax_.TireSlipRatioAt(wv, def_.slip_speed_floor_mps);
  i.mu = tire.Mu(i.slip);
  i.fx_n = fz_n * i.mu;
  return i;
}

void BulletWheel::Record(const Instant& now, double fz_n) {
  last_slip_ = now.slip;
  last_mu_ = now.mu;
  last_fx_n_ = now.fx_n;
  last_fz_n_ = fz_n;
}

bool BulletWheel::WheelSubsteps(double step_s, double fz, double accel_mps2,
                                double& tire_impulse_ns, double& motor_impulse_ns) {
  const int n = def_.substeps;
  const double h = step_s / n, r = def_.radius_m, j = def_.inertia_kgm2;
  const TireModel& tire = road_.TireAt(solved_.x_m);
  // The chassis's motion over the Bullet substep is extrapolated at its last solved acceleration
  // (v_k = v_0 + a k h; exact for n = 1, where only v_0 is used): this wheel cannot know the
  // other forces on its chassis, and a held v_0 would bias the slip by a h (1 − λ)/(2 v) per
  // step. ω is the wheel's own state: J ω' = R Fx − T_b with the friction brake of
  // docs/design.md §4 (opposes ω with at most T_b, holds ω = 0, never reverses it).
  double omega = solved_.omega_radps;
  double sum_fx = 0.0, capacity_impulse = 0.0, delivered = 0.0;
  for (int k = 0; k < n; ++k) {
    const double t = time_s_ + k * h;
    const double v = solved_.hub_speed_mps + accel_mps2 * (k * h);
    if (loop_) {
      BrakeMeasurement m;
      m.t_s = t;
      m.omega_radps = omega;
      m.v_mps = v;
      const SlipReferenceValue ref = EvaluateSlipReference(reference_, t, tire.OptimalSlip());
      m.slip_ref = ref.value;
      m.slip_ref_rate = ref.rate;
      m.slip_ref_accel = ref.accel;
      const double tb = loop_->Advance(m);
      brake_torque_nm_ = std::isfinite(tb) ? std::max(tb, 0.0) : 0.0;
    }
    const WheelVelocity wv{v, 0.0, omega * r};
    const Instant now = InstantAt(tire, omega, v, fz);
    const double slip = now.slip, fx = now.fx_n;
    if (!std::isfinite(fx) || !std::isfinite(slip)) {
      std::ostringstream os;
      os << "tire callback: non-finite value at t = " << t << " s (Fz = " << fz
         << " N, slip = " << slip << ", v = " << v << " m/s, omega = " << omega << " rad/s)";
      fault_ = os.str();
      return false;
    }
    if (k == 0) Record(now, fz);
    ledger_.tire_impulse_ns += fx * h;
    ledger_.slip_work_j += fx * (v - omega * r) * h;
    relax_.Track(wv, h, def_.slip_speed_floor_mps, tire);
    // The brake's capacity under the ripple, C = max(0, Tb + T_d), at the wheel substep's middle.
    const double cap = def_.disturbance.BrakeCapacity(brake_torque_nm_, t + 0.5 * h);
    const double omega_free = omega + h * r * fx / j;
    const auto [brake_nm, omega_next] = StepFrictionBrake(omega_free, j, cap, h);
    sum_fx += fx;
    capacity_impulse += cap * h;
    delivered += std::abs(brake_nm) * h;
    omega = omega_next;
  }
  tire_impulse_ns = sum_fx * h;
  // Bullet's motor brakes the real spin DOF in the next solve. One substep (n = 1): the capacity,
  // the motor then delivering what it needs up to it. More: a wheel that ends locked gets the full
  // capacity (the motor holds it); a spinning one gets the impulse the substeps delivered, so the
  // motor saturates at it and Bullet's ω lands where the substeps' ω did (plugin/README.md,
  // "Wheel substeps"; the car's scheme, bullet_car.cc).
  motor_impulse_ns = (n == 1 || omega == 0.0) ? capacity_impulse : delivered;
  return true;
}

WheelState BulletWheel::State() const {
  WheelState s;
  s.t_s = time_s_;
  s.x_m = solved_.x_m;
  s.hub_speed_mps = solved_.hub_speed_mps;
  s.chassis_speed_mps = solved_.chassis_speed_mps;
  s.omega_radps = solved_.omega_radps;
  s.slip = last_slip_;
  s.mu = last_mu_;
  s.fx_n = last_fx_n_;
  s.fz_n = last_fz_n_;
  s.brake_torque_nm = brake_torque_nm_;
  return s;
}

}  // namespace brakelab

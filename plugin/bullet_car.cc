#include "brakelab/plugin/bullet_car.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "brakelab/common/config_error.h"
#include "brakelab/vehicle/friction_brake.h"

namespace brakelab {
namespace {

const btVector3 kUp(0.0, 0.0, 1.0);  // the world's up: gravity points along −z

// The joint's angular axes (btGeneric6DofSpring2Constraint, rotation order XYZ): 3 = spin,
// 4 = camber, 5 = steer; linear 2 = suspension travel.
constexpr int kSpinAxis = 3, kCamberAxis = 4, kSteerAxis = 5;
constexpr double kAngleErp = 0.8;

}  // namespace

void ValidateBulletCarOptions(const BulletCarOptions& o) {
  RequireFinite(o.start_x_m, "bullet_car.start_x_m");
  RequireFinite(o.start_y_m, "bullet_car.start_y_m");
  RequireFinite(o.ground_z_m, "bullet_car.ground_z_m");
  if (o.gyroscopic != GyroscopicTerm::kOff && o.gyroscopic != GyroscopicTerm::kImplicitBody) {
    throw ConfigError("bullet_car.gyroscopic", "off or implicit_body");
  }
  if (o.wheel_substeps < 1 || o.wheel_substeps > 1000) {
    throw ConfigError("bullet_car.wheel_substeps", "an integer in [1, 1000]");
  }
}

std::unique_ptr<BulletCar> BulletCar::Attach(btDiscreteDynamicsWorld& world, const CarDef& def,
                                             Road road, const BulletCarOptions& options) {
  ValidateCarDef(def);
  ValidateBulletCarOptions(options);
  // The static equilibrium the car starts in is computed with CarDef's g: the world must agree.
  const btVector3 g = world.getGravity();
  if (!(std::abs(g.z() + def.gravity_mps2) <= 1e-9 * def.gravity_mps2) || g.x() != 0.0 ||
      g.y() != 0.0) {
    throw ConfigError("sim.gravity_mps2", "the world's gravity (0, 0, -sim.gravity_mps2)");
  }
  return std::unique_ptr<BulletCar>(new BulletCar(world, def, std::move(road), options));
}

BulletCar::BulletCar(btDiscreteDynamicsWorld& world, const CarDef& def, Road road,
                     const BulletCarOptions& options)
    : world_(world),
      def_(def),
      props_(DeriveMassProperties(def)),
      road_(std::move(road)),
      options_(options) {
  const double g = def.gravity_mps2, v0 = def.initial_speed_mps, r = def.wheel_radius_m;
  const double kt = def.tire_vertical_stiffness_npm;
  const btVector3 cg(options.start_x_m, options.start_y_m, options.ground_z_m + def.cg_height_m);

  // Chassis: the sprung mass with CarDef's principal inertias, its own CG placed so that the
  // whole car's CG is at `cg` (DeriveMassProperties). Its box is visual only: it collides with
  // nothing, like the wheels (the tires' normal load comes from their deflection springs).
  const btVector3 chassis_com = cg + btVector3(props_.chassis_cg_x_m, 0.0, props_.chassis_cg_z_m);
  chassis_shape_ = std::make_unique<btBoxShape>(
      btVector3(0.5 * def.wheelbase_m + 0.5, 0.5 * def.track_width_m, 0.25));
  btRigidBody::btRigidBodyConstructionInfo cci(
      props_.chassis_mass_kg, nullptr, chassis_shape_.get(),
      btVector3(def.roll_inertia_kgm2, def.pitch_inertia_kgm2, def.yaw_inertia_kgm2));
  cci.m_startWorldTransform.setIdentity();
  cci.m_startWorldTransform.setOrigin(chassis_com);
  chassis_ = std::make_unique<btRigidBody>(cci);
  MakeFrictionlessMover(*chassis_, options.gyroscopic);
  chassis_->setLinearVelocity(btVector3(v0, 0.0, 0.0));
  world_.addRigidBody(chassis_.get(), btBroadphaseProxy::DefaultFilter, 0);

  for (int i = 0; i < kCarWheels; ++i) {
    Corner& c = corners_[i];
    btVector3 hub = cg + btVector3(props_.hub_x_m[i], props_.hub_y_m[i], props_.hub_z_m[i]);
    c.mount_in_chassis = hub - chassis_com;
    // Static equilibrium: the tire carries the static corner load at the loaded radius R (so the
    // hubs sit at R and the CG at cg_height_m), and the spring carries it less the wheel's weight.
    c.free_radius_m = r + props_.static_fz_n[i] / kt;
    c.relax = SlipRelaxation(def.relaxation);
    c.preload_n = props_.static_fz_n[i] - def.wheel_mass_kg * g;

    c.shape = std::make_unique<btSphereShape>(r);
    const double j = def.wheel_inertia_kgm2;
    btRigidBody::btRigidBodyConstructionInfo wci(def.wheel_mass_kg, nullptr, c.shape.get(),
                                                 btVector3(0.5 * j, j, 0.5 * j));
    wci.m_startWorldTransform.setIdentity();
    wci.m_startWorldTransform.setOrigin(hub);
    c.body = std::make_unique<btRigidBody>(wci);
    MakeFrictionlessMover(*c.body, options.gyroscopic);
    c.body->setLinearVelocity(btVector3(v0, 0.0, 0.0));
    c.body->setAngularVelocity(btVector3(0.0, v0 / r, 0.0));  // rolling freely: ω R = v0
    world_.addRigidBody(c.body.get(), btBroadphaseProxy::DefaultFilter, 0);

    // btHinge2Constraint (docs/design.md §9): axis 1 (its frame's z) is the chassis's z, the
    // steer and suspension axis; axis 2 (its frame's x) is the wheel's spin axis, the chassis's y.
    btVector3 steer_axis(0.0, 0.0, 1.0), spin_axis(0.0, 1.0, 0.0);
    c.joint = std::make_unique<btHinge2Constraint>(*chassis_, *c.body, hub, steer_axis, spin_axis);
    // Hub x and y held, travel along z free: the suspension force is brakelab's spring and
    // damper (updateAction), not the constraint's soft row, so it is exactly k_s and c_s.
    c.joint->setLinearLowerLimit(btVector3(0.0, 0.0, 1.0));
    c.joint->setLinearUpperLimit(btVector3(0.0, 0.0, -1.0));
    c.joint->enableSpring(2, false);
    // Spin free (lower > upper), camber held at 0, steer held at δ (here 0). Their position
    // error is corrected by 80 % per substep instead of the world's 20 % (ERP): a steering step
    // is then followed within ~3 substeps, and the drift Bullet's exponential-map integration of
    // a spinning, yawing wheel adds each substep (~ω r h²/2) leaves a 4× smaller error.
    c.joint->setLowerLimit(0.0);
    c.joint->setUpperLimit(0.0);
    c.joint->setParam(BT_CONSTRAINT_STOP_ERP, kAngleErp, kCamberAxis);
    c.joint->setParam(BT_CONSTRAINT_STOP_ERP, kAngleErp, kSteerAxis);
    // The brake: the spin axis's motor, target 0 rad/s, max impulse Tb·h (docs/design.md §4).
    c.joint->enableMotor(kSpinAxis, true);
    c.joint->setTargetVelocity(kSpinAxis, 0.0);
    c.joint->setMaxMotorForce(kSpinAxis, 0.0);
    world_.addConstraint(c.joint.get(), /*disableCollisionsBetweenLinkedBodies=*/true);
  }
  world_.addAction(this);

  CaptureChassis();
  for (Corner& c : corners_) c.solved = Capture(c);
  for (int i = 0; i < kCarWheels; ++i) {
    Applied& a = corners_[i].applied;
    a.fz_n = props_.static_fz_n[i];
    const TireModel& tire = road_.TireAt(corners_[i].solved.hub.x() - options_.start_x_m,
                                         corners_[i].solved.hub.y() - options_.start_y_m);
    a.optimal_slip = tire.OptimalSlip();
    a.mu_max = tire.MuMax() * GripScale(def_, i);
  }
}

BulletCar::~BulletCar() {
  world_.removeAction(this);
  for (Corner& c : corners_) world_.removeConstraint(c.joint.get());
  for (Corner& c : corners_) world_.removeRigidBody(c.body.get());
  world_.removeRigidBody(chassis_.get());
}

const BulletCar::Corner& BulletCar::corner(int i) const {
  if (i < 0 || i >= kCarWheels) throw std::out_of_range("BulletCar: wheel index out of range");
  return corners_[i];
}
BulletCar::Corner& BulletCar::corner(int i) {
  if (i < 0 || i >= kCarWheels) throw std::out_of_range("BulletCar: wheel index out of range");
  return corners_[i];
}

void BulletCar::SetSteering(double steer_rad) {
  steer_rad_ = std::isfinite(steer_rad) ? steer_rad : 0.0;
  for (int i = 0; i < kCarWheels; ++i) {
    if (!IsFrontWheel(i)) continue;
    // The 6-DOF joint's steer angle (its Euler angle about z, order XYZ) measures the chassis's
    // frame turned against the wheel's: a left turn of the wheel by δ reads −δ (tested).
    corners_[i].joint->setLowerLimit(-steer_rad_);
    corners_[i].joint->setUpperLimit(-steer_rad_);
  }
}

void BulletCar::SetBrakeTorque(int wheel, double torque_nm) {
  Corner& c = corner(wheel);
  const double tb = std::isfinite(torque_nm) ? std::max(torque_nm, 0.0) : 0.0;
  if (tb == c.brake_torque_nm) return;
  c.brake_torque_nm = tb;
  Replan(wheel);
}

void BulletCar::SetDriveTorque(int wheel, double torque_nm) {
  Corner& c = corner(wheel);
  const double td = std::isfinite(torque_nm) ? torque_nm : 0.0;
  if (td == c.drive_torque_nm) return;
  c.drive_torque_nm = td;
  Replan(wheel);
}

void BulletCar::DeferWheelPlans() { deferred_ = true; }

void BulletCar::PlanWheels() {
  if (!(pending_step_s_ > 0.0) || !fault_.empty()) return;
  const double h = pending_step_s_;
  pending_step_s_ = 0.0;
  for (int i = 0; i < kCarWheels; ++i) {
    if (!PlanWheel(i, h)) return;
  }
}

void BulletCar::Replan(int i) {
  // The last updateAction planned the coming substep with the old torque. A wheel run by its own
  // control loop (SetControlLoop) is not re-planned: its loop sets the brake inside its substeps,
  // and a drive torque set on it acts from the following step.
  Corner& c = corners_[i];
  if (!c.plan.valid || c.loop || !fault_.empty()) return;
  UnplanWheel(i);
  PlanWheel(i, c.plan.step_s);
}

void BulletCar::SetControlLoop(int wheel, std::unique_ptr<ControlLoop> loop,
                               const SlipReferenceDef& reference) {
  ValidateSlipReferenceDef(reference);
  Corner& c = corner(wheel);
  c.reference = reference;
  c.loop = std::move(loop);
  if (c.loop) c.loop->Reset();
}

void BulletCar::CaptureChassis() {
  btVector3 mx(0.0, 0.0, 0.0), mv(0.0, 0.0, 0.0);
  double m = 0.0;
  auto add = [&](const btRigidBody& b) {
    const double mb = 1.0 / b.getInvMass();
    mx += mb * b.getCenterOfMassPosition();
    mv += mb * b.getLinearVelocity();
    m += mb;
  };
  add(*chassis_);
  for (const Corner& c : corners_) add(*c.body);
  cg_ = mx / m;
  v_cg_ = mv / m;
  // Attitude as yaw ψ (about z), pitch θ (about the yawed y: > 0 nose down), roll φ (about the
  // body x: > 0 right side down), R = Rz(ψ) Ry(θ) Rx(φ). Yaw is unwrapped across ±π.
  btScalar yaw, pitch, roll;
  chassis_->getWorldTransform().getBasis().getEulerZYX(yaw, pitch, roll);
  yaw_rad_ += std::remainder(yaw - yaw_rad_, 2.0 * std::numbers::pi);
  pitch_rad_ = pitch;
  roll_rad_ = roll;
  yaw_rate_radps_ = chassis_->getAngularVelocity().z();
}

BulletCar::Solved BulletCar::Capture(const Corner& c) const {
  Solved s;
  const btRigidBody& w = *c.body;
  s.hub = w.getCenterOfMassPosition();
  s.v_hub = w.getLinearVelocity();
  // The wheel spins about its body y; its heading is that axle turned a quarter about the road's
  // normal, on the ground plane.
  const btVector3 axle = w.getWorldTransform().getBasis().getColumn(1);
  s.forward = axle.cross(kUp).normalized();
  s.left = kUp.cross(s.forward);
  s.omega_radps = (w.getAngularVelocity() - chassis_->getAngularVelocity()).dot(axle);
  s.vx_mps = s.v_hub.dot(s.forward);
  s.vy_mps = s.v_hub.dot(s.left);
  const btTransform& ct = chassis_->getWorldTransform();
  const btVector3 zc = ct.getBasis().getColumn(2);
  const btVector3 mount = ct * c.mount_in_chassis;
  s.travel_m = (s.hub - mount).dot(zc);
  const btVector3 v_mount =
      chassis_->getVelocityInLocalPoint(mount - chassis_->getCenterOfMassPosition());
  // d/dt[(hub − mount)·zc] = (v_hub − v_mount)·zc: hub − mount stays along zc (x, y held).
  s.travel_rate_mps = (s.v_hub - v_mount).dot(zc);
  s.loaded_radius_m = s.hub.z() - options_.ground_z_m;
  // c.relax is the relaxation state at this instant: Capture runs before the coming plan.
  const WheelVelocity wv{s.vx_mps, s.vy_mps, s.omega_radps * def_.wheel_radius_m};
  s.slip = c.relax.TireSlipRatioAt(wv, def_.slip_speed_floor_mps);
  s.slip_angle_rad = c.relax.TireSlipAngleAt(wv, def_.slip_speed_floor_mps);
  return s;
}

bool BulletCar::WheelSubsteps(int i, double step_s, btVector3& tire_impulse,
                              double& motor_impulse) {
  Corner& c = corners_[i];
  const Solved& s = c.solved;
  const double j = def_.wheel_inertia_kgm2, r = def_.wheel_radius_m;
  const double floor = def_.slip_speed_floor_mps;
  const int n = options_.wheel_substeps;
  const double h = step_s / n;

  // Normal load from the tire's deflection against the flat road (plugin/README.md, "The car"):
  // k_t (R_free − hub height) + c_t (−hub vertical speed), only while in contact, never < 0.
  const double deflection = c.free_radius_m - s.loaded_radius_m;
  double fz = 0.0;
  if (deflection > 0.0) {
    fz = std::max(0.0, def_.tire_vertical_stiffness_npm * deflection -
                           def_.tire_vertical_damping_nspm * s.v_hub.z());
  }
  const double contact_x = s.hub.x() - options_.start_x_m;
  const double contact_y = s.hub.y() - options_.start_y_m;
  const TireModel& tire = road_.TireAt(contact_x, contact_y);
  // The tire's slip angle (relaxation.h TireSlipAngle): at or above the floor the kinematic
  // atan2(vy, |vx|), constant over the wheel substeps (the hub's velocity is held); below it the
  // relaxed z enters and changes every wheel substep.
  const bool relaxed = std::abs(s.vx_mps) < floor;
  double alpha = 0.0;
  const double lever = s.loaded_radius_m;  // the force acts at the road, this far below the hub

  // The wheel's spin loop in n substeps of h, the chassis's motion held over the world step:
  // J ω' = r_l Fx − T_b with the friction brake of docs/design.md §4 (opposes ω with at most
  // T_b, holds ω = 0, never reverses it), the tire force from this substep's slip.
  double omega = s.omega_radps;
  double sum_fx = 0.0, sum_fy = 0.0, sum_tb = 0.0, capacity_impulse = 0.0, delivered = 0.0;
  // Rolling resistance: f_r Fz at the road's lever, a friction torque beside the brake's
  // (docs/design.md §9, "Driving resistances"); the drive torque spins the wheel forward.
  const double rolling_nm = def_.rolling_resistance_coefficient * fz * lever;
  const double drive_nm = c.drive_torque_nm;
  double rolling_impulse = 0.0;
  for (int k = 0; k < n; ++k) {
    const double t = time_s_ + k * h;
    if (c.loop) {
      BrakeMeasurement m;
      m.t_s = t;
      m.omega_radps = omega;
      m.v_mps = s.vx_mps;
      const SlipReferenceValue ref = EvaluateSlipReference(c.reference, t, tire.OptimalSlip());
      m.slip_ref = ref.value;
      m.slip_ref_rate = ref.rate;
      m.slip_ref_accel = ref.accel;
      const double tb = c.loop->Advance(m);
      c.brake_torque_nm = std::isfinite(tb) ? std::max(tb, 0.0) : 0.0;
    }
    // The scene's ripple is part of the brake's capacity (brake_disturbance.h), as on the
    // quarter car's wheel: evaluated at the middle of the substep.
    const double tb = def_.disturbance.BrakeCapacity(c.brake_torque_nm, t + 0.5 * h);
    const WheelVelocity wv{s.vx_mps, s.vy_mps, omega * r};
    if (k == 0 || relaxed) alpha = c.relax.TireSlipAngleAt(wv, floor);
    const double kappa = c.relax.TireSlipRatioAt(wv, floor);
    // The right-hand tires are the left's mirror image (tire_model.h MirroredForce).
    const TireSlip slip{kappa, alpha, fz};
    TireForce f = IsLeftWheel(i) ? tire.Force(slip) : tire.MirroredForce(slip);
    if (!IsFrontWheel(i)) f = ScaledForce(f, def_.rear_grip_scale);
    if (!std::isfinite(f.fx_n) || !std::isfinite(f.fy_n) || !std::isfinite(kappa) ||
        !std::isfinite(alpha) || !std::isfinite(fz)) {
      std::ostringstream os;
      os << "tire callback: non-finite value at t = " << t << " s on wheel " << kCarWheelNames[i]
         << " (Fz = " << fz << " N, slip = " << kappa << ", slip angle = " << alpha
         << " rad, v = " << s.vx_mps << " m/s, omega = " << omega << " rad/s)";
      fault_ = os.str();
      return false;
    }
    c.relax.Track(wv, h, floor, tire);
    const double omega_free = omega + h * lever * f.fx_n / j + h * drive_nm / j;
    const double resist = tb + rolling_nm;
    const auto [resist_nm, omega_next] = StepFrictionBrake(omega_free, j, resist, h);
    // The two friction torques share what they deliver in proportion to their capacities.
    const double brake_nm = resist > 0.0 ? resist_nm * (tb / resist) : 0.0;
    rolling_impulse += (resist_nm - brake_nm) * h;
    brake_work_j_ += brake_nm * 0.5 * (omega + omega_next) * h;
    sum_fx += f.fx_n;
    sum_fy += f.fy_n;
    sum_tb += c.brake_torque_nm;  // reported as commanded, as the analytic plant does
    capacity_impulse += tb * h;
    delivered += std::abs(brake_nm) * h;
    omega = omega_next;
  }
  // Bullet's motor brakes the real spin DOF in the next solve. A wheel that ends locked gets the
  // full capacity (the motor then holds it with what it needs, as with one substep); a spinning
  // one gets the brake impulse the substeps delivered, so the motor saturates at it and Bullet's
  // ω lands where the substeps' ω did (plugin/README.md, "Wheel substeps").
  motor_impulse = omega == 0.0 ? capacity_impulse : delivered;

  Applied& a = c.applied;
  a.fx_n = sum_fx / n;
  a.fy_n = sum_fy / n;
  a.fz_n = fz;
  a.brake_torque_nm = sum_tb / n;
  a.rolling_resistance_nms = rolling_impulse;
  a.optimal_slip = tire.OptimalSlip();
  a.mu_max = tire.MuMax() * GripScale(def_, i);
  // Fx brakes along −forward, Fy acts along +left, Fz up; all at the contact point.
  tire_impulse = (-a.fx_n * s.forward + a.fy_n * s.left) * step_s + kUp * (fz * step_s);
  return true;
}

void BulletCar::updateAction(btCollisionWorld*, btScalar step_s) {
  const double h = step_s;
  time_s_ += h;
  if (!fault_.empty()) return;

  // 1. The state Bullet solved in this substep (every constraint holds in it): what the sensors
  //    and State() report.
  CaptureChassis();
  for (Corner& c : corners_) c.solved = Capture(c);

  // 2. Each wheel's ABS loop, tire and brake over the coming substep (in wheel substeps),
  //    applied as impulses (they act in exactly one substep however the caller steps the world;
  //    a force would persist over every substep of one stepSimulation call, docs/design.md §4).
  for (Corner& c : corners_) c.plan.valid = false;
  if (deferred_) {
    if (pending_step_s_ > 0.0) {
      // The last step ran without its wheels' plans: its tire forces are missing.
      fault_ =
          "BulletCar: a step ran without PlanWheels (DeferWheelPlans asks for it before every "
          "step)";
      return;
    }
    pending_step_s_ = h;  // PlanWheels, once the owner has set this step's torques
  } else {
    for (int i = 0; i < kCarWheels; ++i) {
      if (!PlanWheel(i, h)) return;
    }
  }

  // 3. The suspension, which the brake does not change.
  const btVector3 chassis_com = chassis_->getCenterOfMassPosition();
  const btVector3 zc = chassis_->getWorldTransform().getBasis().getColumn(2);
  for (int i = 0; i < kCarWheels; ++i) {
    Corner& c = corners_[i];
    const Solved& s = c.solved;
    // Suspension: spring and damper along the chassis's z between the chassis and the hub,
    // pushing the wheel down and the chassis up, on the same line (no couple).
    const btVector3 spring = zc * ((c.preload_n + def_.suspension_stiffness_npm * s.travel_m +
                                    def_.suspension_damping_nspm * s.travel_rate_mps) *
                                   h);
    c.body->applyCentralImpulse(-spring);
    chassis_->applyImpulse(spring, s.hub - chassis_com);
    // The chassis side of the joint follows the hub along the suspension axis, so the rows that
    // hold the hub's x and y push both bodies at the hub: Bullet's 6-DOF joint applies them at
    // its frame origins, and a fixed origin would add a spurious couple travel × force.
    c.joint->getFrameOffsetA().setOrigin(c.mount_in_chassis + btVector3(0.0, 0.0, s.travel_m));
  }

  // Aerodynamic drag in still air, on the chassis at its CG, against the car's horizontal
  // velocity (docs/design.md §9, "Driving resistances").
  if (const double k = DragFactorKgpm(def_); k > 0.0) {
    const btVector3 v(v_cg_.x(), v_cg_.y(), 0.0);
    chassis_->applyCentralImpulse(-k * v.length() * h * v);
  }

  // 4. Start on the integrator's own static fixed point. Bullet adds −g h to every velocity
  //    before the solve and brakelab's spring impulses return +g h after it, so a car at rest
  //    carries +g h upwards between the two; started from 0, it would fall g h short once and
  //    bounce by g h / ω_body (1.3 mm at h = 1e-3 s). The first substep tops it up.
  if (!started_) {
    started_ = true;
    const btVector3 dv = kUp * (def_.gravity_mps2 * h);
    chassis_->setLinearVelocity(chassis_->getLinearVelocity() + dv);
    for (Corner& c : corners_) c.body->setLinearVelocity(c.body->getLinearVelocity() + dv);
  }
}

bool BulletCar::PlanWheel(int i, double step_s) {
  Corner& c = corners_[i];
  Plan& p = c.plan;
  p.step_s = step_s;
  p.relax = c.relax;
  p.applied = c.applied;
  const double work_before = brake_work_j_;
  btVector3 tire_impulse;
  double motor_impulse = 0.0;
  if (!WheelSubsteps(i, step_s, tire_impulse, motor_impulse)) return false;
  p.brake_work_j = brake_work_j_ - work_before;
  const Solved& s = c.solved;
  // Tire: the force acts at the contact point on the road, straight below the hub. Its couple
  // about the hub is split: the part about the spin axis spins the wheel; the rest (the
  // overturning and steer parts), which the joint's camber and steer rows pass to the chassis
  // in the same solve, goes to the chassis directly. Given to the wheel, it would be a
  // fictitious camber rate r_l Fy h / (J/2) that Bullet's gyroscopic step turns, by the spin,
  // into a steer rate before the joint removes it: a spurious yaw moment r_l Fy ω h per wheel
  // (−7 % of the steady yaw rate at h = 1e-3 s; plugin/README.md, "The car").
  const btVector3 contact(s.hub.x(), s.hub.y(), options_.ground_z_m);
  const btVector3 couple = (contact - s.hub).cross(tire_impulse);
  const btVector3 axle = c.body->getWorldTransform().getBasis().getColumn(1);
  const btVector3 spin = axle * couple.dot(axle);
  p.tire_impulse = tire_impulse;
  p.wheel_torque_impulse = spin;
  p.chassis_torque_impulse = couple - spin;
  // The drive shaft turns the wheel against the chassis (docs/design.md §9); the rolling
  // resistance turns the wheel alone.
  if (c.drive_torque_nm != 0.0 || c.applied.rolling_resistance_nms != 0.0) {
    const btVector3 drive = axle * (c.drive_torque_nm * step_s);
    p.wheel_torque_impulse += drive - axle * c.applied.rolling_resistance_nms;
    p.chassis_torque_impulse -= drive;
  }
  c.body->applyCentralImpulse(p.tire_impulse);
  c.body->applyTorqueImpulse(p.wheel_torque_impulse);
  chassis_->applyTorqueImpulse(p.chassis_torque_impulse);
  p.tire_angular_impulse = (contact - cg_).cross(tire_impulse);
  tire_impulse_ += btVector3(tire_impulse.x(), tire_impulse.y(), 0.0);
  tire_angular_impulse_ += p.tire_angular_impulse;
  // Brake for the next solve: btGeneric6DofSpring2Constraint divides the max force by 1/h.
  c.joint->setMaxMotorForce(kSpinAxis, motor_impulse / step_s);
  p.valid = true;
  return true;
}

void BulletCar::UnplanWheel(int i) {
  Corner& c = corners_[i];
  Plan& p = c.plan;
  c.body->applyCentralImpulse(-p.tire_impulse);
  c.body->applyTorqueImpulse(-p.wheel_torque_impulse);
  chassis_->applyTorqueImpulse(-p.chassis_torque_impulse);
  tire_impulse_ -= btVector3(p.tire_impulse.x(), p.tire_impulse.y(), 0.0);
  tire_angular_impulse_ -= p.tire_angular_impulse;
  brake_work_j_ -= p.brake_work_j;
  c.relax = p.relax;
  c.applied = p.applied;
  p.valid = false;
}

CarState BulletCar::State() const {
  CarState st;
  st.t_s = time_s_;
  st.x_m = cg_.x() - options_.start_x_m;
  st.y_m = cg_.y() - options_.start_y_m;
  st.yaw_rad = yaw_rad_;
  const btVector3 fh(std::cos(yaw_rad_), std::sin(yaw_rad_), 0.0);
  const btVector3 lh(-std::sin(yaw_rad_), std::cos(yaw_rad_), 0.0);
  st.vx_mps = v_cg_.dot(fh);
  st.vy_mps = v_cg_.dot(lh);
  st.speed_mps = v_cg_.length();
  st.yaw_rate_radps = yaw_rate_radps_;
  st.pitch_rad = pitch_rad_;
  st.roll_rad = roll_rad_;
  st.cg_height_m = cg_.z() - options_.ground_z_m;
  const btMatrix3x3& cb = chassis_->getWorldTransform().getBasis();
  const btVector3 fc = cb.getColumn(0), lc = cb.getColumn(1);
  for (int i = 0; i < kCarWheels; ++i) {
    const Corner& c = corners_[i];
    const Solved& s = c.solved;
    const Applied& a = c.applied;
    CarWheelState& w = st.wheels[i];
    // The road-wheel angle the joint holds now (relative to the chassis, about its z).
    w.steer_rad = std::atan2(s.forward.dot(lc), s.forward.dot(fc));
    w.omega_radps = s.omega_radps;
    w.hub_speed_mps = s.vx_mps;
    w.lateral_speed_mps = s.vy_mps;
    // The slips at the solved state; the forces are the means of the substep the last plan
    // covered.
    w.slip = s.slip;
    w.slip_angle_rad = s.slip_angle_rad;
    w.mu = a.fz_n > 0.0 ? std::hypot(a.fx_n, a.fy_n) / a.fz_n : 0.0;
    w.fx_n = a.fx_n;
    w.fy_n = a.fy_n;
    w.fz_n = a.fz_n;
    w.brake_torque_nm = a.brake_torque_nm;
    w.drive_torque_nm = c.drive_torque_nm;
    w.contact_x_m = s.hub.x() - options_.start_x_m;
    w.contact_y_m = s.hub.y() - options_.start_y_m;
    w.optimal_slip = a.optimal_slip;
    w.mu_max = a.mu_max;
  }
  return st;
}

CarLedger BulletCar::Ledger() const {
  CarLedger l;
  l.tire_impulse_x_ns = tire_impulse_.x();
  l.tire_impulse_y_ns = tire_impulse_.y();
  btVector3 p = chassis_->getLinearVelocity() / chassis_->getInvMass();
  for (const Corner& c : corners_) p += c.body->getLinearVelocity() / c.body->getInvMass();
  l.momentum_x_nsx = p.x();
  l.momentum_y_nsx = p.y();
  l.brake_work_j = brake_work_j_;
  return l;
}

btVector3 BulletCar::AngularMomentumAboutCg() const {
  std::array<const btRigidBody*, kCarWheels + 1> bodies{chassis_.get()};
  for (int i = 0; i < kCarWheels; ++i) bodies[i + 1] = corners_[i].body.get();
  btVector3 mx(0.0, 0.0, 0.0), mv(0.0, 0.0, 0.0);
  double m = 0.0;
  for (const btRigidBody* b : bodies) {
    const double mb = 1.0 / b->getInvMass();
    mx += mb * b->getCenterOfMassPosition();
    mv += mb * b->getLinearVelocity();
    m += mb;
  }
  const btVector3 cg = mx / m, v_cg = mv / m;
  btVector3 l(0.0, 0.0, 0.0);
  for (const btRigidBody* b : bodies) {
    const double mb = 1.0 / b->getInvMass();
    l += b->getInvInertiaTensorWorld().inverse() * b->getAngularVelocity();
    l += mb * (b->getCenterOfMassPosition() - cg).cross(b->getLinearVelocity() - v_cg);
  }
  return l;
}

}  // namespace brakelab

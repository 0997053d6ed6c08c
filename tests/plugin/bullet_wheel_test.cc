// BulletWheel is not tied to one wheel per vehicle: two wheels hinged to one chassis (a half car
// without pitch) must keep the quarter car's invariants for the vehicle as a whole.
#include "brakelab/plugin/bullet_wheel.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "brakelab/tests/support/braking_fixture.h"
#include "brakelab/tests/support/user_world.h"
#include "brakelab/tire/burckhardt_tire.h"

namespace brakelab {
namespace {

constexpr double kH = 1e-4;
constexpr double kV0 = 20.0;
constexpr double kWheelBaseHalfM = 1.2;

// A chassis (no rotation, x–z plane) with a front and a rear BulletWheel on dry asphalt.
struct HalfCar {
  testing::UserWorld w;
  btBoxShape shape{btVector3(1.5, 0.6, 0.2)};
  std::unique_ptr<btRigidBody> chassis;
  std::vector<std::unique_ptr<BulletWheel>> wheels;
  double chassis_mass_kg = 644.0;
  WheelDef wheel;

  HalfCar() {
    btVector3 inertia;
    shape.calculateLocalInertia(chassis_mass_kg, inertia);
    btRigidBody::btRigidBodyConstructionInfo ci(chassis_mass_kg, nullptr, &shape, inertia);
    ci.m_startWorldTransform.setIdentity();
    ci.m_startWorldTransform.setOrigin(btVector3(0, 0, wheel.radius_m + 0.5));
    chassis = std::make_unique<btRigidBody>(ci);
    MakeFrictionlessMover(*chassis);
    chassis->setAngularFactor(0.0);
    chassis->setLinearFactor(btVector3(1, 0, 1));
    chassis->setLinearVelocity(btVector3(kV0, 0, 0));
    w.world.addRigidBody(chassis.get(), btBroadphaseProxy::DefaultFilter, 0);
    for (double x : {kWheelBaseHalfM, -kWheelBaseHalfM}) {
      wheels.push_back(BulletWheel::Attach(w.world, *chassis, btVector3(x, 0, -0.5), wheel,
                                           testing::PresetRoad(), 0.0));
    }
  }
  ~HalfCar() {
    wheels.clear();
    w.world.removeRigidBody(chassis.get());
  }
  double TotalMassKg() const { return chassis_mass_kg + 2 * wheel.mass_kg; }
  double MomentumNs() const {
    double p = chassis_mass_kg * chassis->getLinearVelocity().x();
    for (const auto& wh : wheels) p += wheel.mass_kg * wh->body().getLinearVelocity().x();
    return p;
  }
  double SpeedMps() const { return MomentumNs() / TotalMassKg(); }
  void Step() { w.world.stepSimulation(kH, 1, kH); }
};

TEST(BulletWheel, TwoWheelsOnOneChassisCarryTheWholeWeightBetweenThem) {
  HalfCar car;
  double sum = 0.0;
  const int n = 2000;
  for (int i = 0; i < n; ++i) {
    car.Step();
    sum += car.wheels[0]->State().fz_n + car.wheels[1]->State().fz_n;
  }
  EXPECT_NEAR(sum / n, car.TotalMassKg() * 9.8, 1e-3 * car.TotalMassKg() * 9.8);
}

TEST(BulletWheel, BrakingOneWheelLeavesTheOtherRollingWithOnlyTheSlipItsSpinDownNeeds) {
  // The unbraked rear wheel must spin down with the decelerating car: J ω' = −a J/R must come from
  // a forward (driving, negative braking) tire force of J a / R², at a slip of −J a /(R² Fz μ'(0))
  // (ωR slightly above v): small, but not zero, and opposite to the braked wheel's.
  HalfCar car;
  car.wheels[0]->SetBrakeTorque(1000.0);
  for (int i = 0; i < 5000; ++i) car.Step();
  const double v1 = car.SpeedMps();
  car.Step();
  const double decel = (v1 - car.SpeedMps()) / kH;
  const WheelState front = car.wheels[0]->State(), rear = car.wheels[1]->State();
  EXPECT_GT(front.slip, 0.01);
  const double fx_rear = car.wheel.inertia_kgm2 * decel / (car.wheel.radius_m * car.wheel.radius_m);
  const double slope = car.wheels[1]->road().TireAt(rear.x_m).MuSlope(0.0);
  EXPECT_NEAR(rear.fx_n, -fx_rear, 0.01 * fx_rear);               // measured: 0.03 % off
  const double slip_rear = -fx_rear / (rear.fz_n * slope);        // linear tire: μ ≈ μ'(0) λ
  EXPECT_NEAR(rear.slip, slip_rear, 0.01 * std::abs(slip_rear));  // measured: 0.3 % off
  // The front wheel is ahead of the rear by the wheel base, on the road's own x.
  EXPECT_NEAR(front.x_m - rear.x_m, 2 * kWheelBaseHalfM, 1e-6);
}

TEST(BulletWheel, ChangesTheVehicleMomentumByTheSumOfTheTireImpulses) {
  HalfCar car;
  const double p0 = car.MomentumNs();
  car.wheels[0]->SetBrakeTorque(1500.0);
  car.wheels[1]->SetBrakeTorque(700.0);
  for (int i = 0; i < 10000; ++i) car.Step();
  const double impulse =
      car.wheels[0]->Ledger().tire_impulse_ns + car.wheels[1]->Ledger().tire_impulse_ns;
  EXPECT_GT(impulse, 1000.0);
  EXPECT_NEAR(p0 - car.MomentumNs(), impulse, 1e-9 * impulse);
}

TEST(BulletWheel, TwoLockedWheelsStopWhereTheLockedQuarterCarStops) {
  // Σ Fx = μ Σ Fz = μ m g however the (statically indeterminate) load splits between the wheels,
  // so the half car with both wheels locked must stop like the locked quarter car.
  HalfCar car;
  for (auto& wh : car.wheels) wh->SetBrakeTorque(3000.0);
  double x_prev = 0.0, v_prev = kV0, distance = 0.0;
  for (int i = 0; i < 100000; ++i) {
    car.Step();
    const double v = car.SpeedMps(), x = car.chassis->getCenterOfMassPosition().x();
    if (v <= 0.5) {  // interpolate the crossing of the stop speed, as RunBraking does
      distance = x_prev + (x - x_prev) * (v_prev - 0.5) / (v_prev - v);
      break;
    }
    x_prev = x;
    v_prev = v;
  }
  const auto quarter = testing::Brake(testing::Which::kBullet, MakeLockBrake({3000.0}));
  EXPECT_NEAR(distance, quarter.result.summary.stopping_distance_m,
              1e-3 * quarter.result.summary.stopping_distance_m);
}

TEST(BulletWheel, RemovesItsBodyHingeAndActionWhenDestroyed) {
  HalfCar car;
  const int bodies = car.w.world.getNumCollisionObjects();
  car.wheels.pop_back();
  EXPECT_EQ(car.w.world.getNumCollisionObjects(), bodies - 1);
  EXPECT_EQ(car.w.world.getNumConstraints(), 1);
  for (int i = 0; i < 10; ++i) car.Step();  // the remaining wheel still works
  EXPECT_GT(car.wheels[0]->State().fz_n, 0.0);
}

}  // namespace
}  // namespace brakelab

// A program of its own that uses installed brakelab (docs/embedding.md, "Use from your project"):
// it builds its own Bullet world, attaches the brakelab quarter car and the 4-wheel car, brakes
// both with a constant torque and checks the deceleration against the closed form. Exit code 0 when
// both agree. tests/package/ builds it against a fresh install prefix and runs it.
#include <btBulletDynamicsCommon.h>

#include <cmath>
#include <cstdio>
#include <memory>

#include "brakelab/controller/basic_controllers.h"
#include "brakelab/controller/control_loop.h"
#include "brakelab/plugin/bullet_car.h"
#include "brakelab/plugin/bullet_quarter_car.h"
#include "brakelab/tire/burckhardt_tire.h"

namespace {

// The user's world: gravity along −z and a ground plane to drive on.
struct World {
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  btDiscreteDynamicsWorld world{&dispatcher, &broadphase, &solver, &config};
  btStaticPlaneShape ground_shape{btVector3(0, 0, 1), 0};
  btRigidBody ground{btRigidBody::btRigidBodyConstructionInfo(0, nullptr, &ground_shape)};
  explicit World(double g_mps2) {
    world.setGravity(btVector3(0, 0, -g_mps2));
    world.addRigidBody(&ground);
  }
  ~World() { world.removeRigidBody(&ground); }
};

brakelab::Road DryRoad() {
  brakelab::BurckhardtDef dry;
  dry.c = *brakelab::BurckhardtPreset("dry_asphalt");
  return brakelab::Road::Uniform(std::make_shared<brakelab::BurckhardtTire>(dry));
}

bool Check(const char* what, double got, double expected, double rel_tol) {
  const double err = std::abs(got - expected) / std::abs(expected);
  std::printf("%-34s %9.4f  closed form %9.4f  (%.2f %%, tolerance %.1f %%)\n", what, got, expected,
              100.0 * err, 100.0 * rel_tol);
  return err <= rel_tol;
}

// Quarter car, constant brake torque Tb below the friction limit: the wheel rolls at a small,
// constant slip λ, so J ω' = R Fx − Tb with ω' = v'/R and m v' = −Fx (vehicle/README.md)
// give Fx = Tb / (R + J/(m R)) (part of Tb spins the wheel down), a constant deceleration, and
// x = (v0² − v²) m / (2 Fx). ω' = (1 − λ) v'/R exactly; dropping (1 − λ) costs 0.1 % here.
// Checked down to 1 m/s: below the slip speed floor the regularised slip lets the force fade.
bool QuarterCarStops() {
  const brakelab::QuarterCarDef def;
  World w(def.gravity_mps2);
  auto car = brakelab::BulletQuarterCar::Attach(w.world, def, DryRoad());
  const double h = 1e-4;
  const double tb_nm = 1000.0;
  brakelab::ControlLoopDef loop_def;
  loop_def.control_period_s = 1e-3;
  loop_def.physics_step_s = h;
  car->SetControlLoop(
      std::make_unique<brakelab::ControlLoop>(brakelab::MakeConstantBrake({tb_nm}), loop_def));
  auto frames_until = [&](double v_mps) {
    while (car->State().v_mps > v_mps && car->State().t_s < 10.0) {
      w.world.stepSimulation(1.0 / 60.0, 200, h);  // 1/60 s frames of fixed 1e-4 s substeps
    }
    return car->State();
  };
  const brakelab::PlantState s = frames_until(1.0);
  const double fx_n =
      tb_nm / (def.wheel_radius_m + def.wheel_inertia_kgm2 / (def.mass_kg * def.wheel_radius_m));
  const double v0 = def.initial_speed_mps;
  const double distance_m = (v0 * v0 - s.v_mps * s.v_mps) * def.mass_kg / (2.0 * fx_n);
  const brakelab::PlantState stop = frames_until(0.05);
  std::printf("quarter car: %.3f m/s at t = %.3f s, stopped (%.3f m/s) at t = %.3f s\n", s.v_mps,
              s.t_s, stop.v_mps, stop.t_s);
  return car->fault().empty() && stop.v_mps <= 0.05 &&
         Check("quarter car distance to v [m]", s.x_m, distance_m, 0.01);
}

// The 4-wheel car, the same torque Tb on every wheel, no wheel near its friction limit: summing
// the four wheels' J ω' = R Fx − Tb with ω' = v'/R gives the deceleration
// a = 4 Tb / R / (m + 4 J / R²). Measured from 0.5 s (after the pitch transient) to 2.5 s.
bool CarDecelerates() {
  const brakelab::CarDef def;
  World w(def.gravity_mps2);
  w.world.getSolverInfo().m_numIterations = 6;  // plugin/README.md, "The car"
  const double step_s = 2e-3;
  brakelab::BulletCarOptions options;
  options.wheel_substeps = 20;  // plugin/README.md, "Wheel substeps"
  auto car = brakelab::BulletCar::Attach(w.world, def, DryRoad(), options);
  const double tb_nm = 500.0;
  for (int i = 0; i < brakelab::kCarWheels; ++i) car->SetBrakeTorque(i, tb_nm);
  auto run_to = [&](double t_s) {
    while (car->State().t_s < t_s - 0.5 * step_s) w.world.stepSimulation(step_s, 1, step_s);
  };
  run_to(0.5);
  const brakelab::CarState a = car->State();
  run_to(2.5);
  const brakelab::CarState b = car->State();
  const double r = def.wheel_radius_m;
  const double expected = 4.0 * tb_nm / r / (def.mass_kg + 4.0 * def.wheel_inertia_kgm2 / (r * r));
  const double measured = (a.vx_mps - b.vx_mps) / (b.t_s - a.t_s);
  std::printf("car: v %.3f -> %.3f m/s, heading %.2e rad, lateral %.2e m\n", a.vx_mps, b.vx_mps,
              b.yaw_rad, b.y_m);
  // Equal torques on a symmetric car on a uniform road: it stays straight.
  const bool straight = std::abs(b.yaw_rad) < 1e-3 && std::abs(b.y_m) < 1e-2;
  return car->fault().empty() && straight &&
         Check("car deceleration [m/s^2]", measured, expected, 0.01);
}

}  // namespace

int main() {
  const bool quarter = QuarterCarStops();
  const bool car = CarDecelerates();
  std::printf("%s\n", quarter && car ? "consumer: OK" : "consumer: FAILED");
  return quarter && car ? 0 : 1;
}

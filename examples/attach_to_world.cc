// Attach the brakelab quarter car to your own Bullet world (docs/embedding.md's sample).
// Build: part of the default build (target attach_to_world). Run: ./build/attach_to_world
#include <btBulletDynamicsCommon.h>

#include <cstdio>
#include <memory>

#include "brakelab/controller/basic_controllers.h"
#include "brakelab/controller/control_loop.h"
#include "brakelab/plugin/bullet_quarter_car.h"
#include "brakelab/tire/burckhardt_tire.h"

int main() {
  // Your world: any btDiscreteDynamicsWorld with gravity along −z and a ground to drive on.
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher(&config);
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  btDiscreteDynamicsWorld world(&dispatcher, &broadphase, &solver, &config);
  world.setGravity(btVector3(0, 0, -9.8));
  btStaticPlaneShape ground_shape(btVector3(0, 0, 1), 0);
  btRigidBody ground(btRigidBody::btRigidBodyConstructionInfo(0, nullptr, &ground_shape));
  world.addRigidBody(&ground);

  // The plug-in: a quarter car on dry asphalt, braked by a constant 1000 N·m at 1 kHz.
  brakelab::BurckhardtDef dry;
  dry.c = *brakelab::BurckhardtPreset("dry_asphalt");
  auto car = brakelab::BulletQuarterCar::Attach(
      world, brakelab::QuarterCarDef{},
      brakelab::Road::Uniform(std::make_shared<brakelab::BurckhardtTire>(dry)));
  const double h = 1e-4;  // fixed substep: the tire force is applied once per substep
  brakelab::ControlLoopDef loop_def;
  loop_def.control_period_s = 1e-3;
  loop_def.physics_step_s = h;
  car->SetControlLoop(
      std::make_unique<brakelab::ControlLoop>(brakelab::MakeConstantBrake({1000.0}), loop_def));

  // Step your world as you like: here 1/60 s frames with fixed 1e-4 s substeps.
  for (int frame = 0; frame < 600 && car->State().v_mps > 0.5; ++frame) {
    world.stepSimulation(1.0 / 60.0, 200, h);
  }
  const brakelab::PlantState s = car->State();
  std::printf("t = %.3f s  x = %.3f m  v = %.3f m/s  slip = %.4f  Fz = %.1f N\n", s.t_s, s.x_m,
              s.v_mps, s.slip, s.fz_n);
  return car->fault().empty() ? 0 : 1;
}

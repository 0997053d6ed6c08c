// A bare Bullet world with the same bodies, shapes, masses, hinge and solver settings as
// BulletPlant, but no brakelab code: no action, no tire force, a fixed motor impulse.
#ifndef BRAKELAB_BENCH_BARE_BULLET_H_
#define BRAKELAB_BENCH_BARE_BULLET_H_

#include <btBulletDynamicsCommon.h>

#include <functional>
#include <memory>

namespace brakelab::bench {

class BareBulletWorld {
 public:
  BareBulletWorld(double step_s, int solver_iterations);
  ~BareBulletWorld();
  void Step();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// A Bullet world (sequential impulses) with gravity -g along z and a static ground plane z = 0:
// the world every car bench attaches its vehicle to. Bullet only, like the baselines.
struct GroundWorld {
  GroundWorld(double gravity_mps2, int solver_iterations) {
    world.setGravity(btVector3(0, 0, -gravity_mps2));
    world.getSolverInfo().m_numIterations = solver_iterations;
    world.addRigidBody(&ground);
  }
  ~GroundWorld() { world.removeRigidBody(&ground); }
  GroundWorld(const GroundWorld&) = delete;
  GroundWorld& operator=(const GroundWorld&) = delete;
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  btDiscreteDynamicsWorld world{&dispatcher, &broadphase, &solver, &config};
  btStaticPlaneShape ground_shape{btVector3(0, 0, 1), 0};
  btRigidBody ground{btRigidBody::btRigidBodyConstructionInfo(0, nullptr, &ground_shape)};
};

// The 4-wheel car's baselines, no brakelab code either (bare_bullet.cc), each a function that
// advances its world by one step of `step_s` with `solver_iterations` sequential-impulse
// iterations:
// - MakeBareBulletCarStepper: plugin/bullet_car.cc's five bodies and four btHinge2Constraints
//   (the car's bodies and joints, no tire or spring force);
// - MakeRaycastCarStepper: a btRaycastVehicle of the same mass, wheelbase, track, CG, wheel
//   radius and corner springs and dampers (Bullet's own reduced vehicle: one body, four
//   suspension rays, its friction model), braking at 400 N·m a wheel.
std::function<void()> MakeBareBulletCarStepper(double step_s, int solver_iterations);
std::function<void()> MakeRaycastCarStepper(double step_s, int solver_iterations);

}  // namespace brakelab::bench

#endif  // BRAKELAB_BENCH_BARE_BULLET_H_

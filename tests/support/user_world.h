// A user's own Bullet world, as the plug-in meets it: default collision set-up, gravity −z, and a
// static ground plane at z = 0 (Bullet's default friction on it: the plug-in must not rely on it).
#ifndef BRAKELAB_TESTS_SUPPORT_USER_WORLD_H_
#define BRAKELAB_TESTS_SUPPORT_USER_WORLD_H_

#include <btBulletDynamicsCommon.h>

namespace brakelab::testing {

struct UserWorld {
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  btDiscreteDynamicsWorld world{&dispatcher, &broadphase, &solver, &config};
  btStaticPlaneShape ground_shape{btVector3(0, 0, 1), 0};
  btRigidBody ground{btRigidBody::btRigidBodyConstructionInfo(0, nullptr, &ground_shape)};
  explicit UserWorld(double gravity_mps2 = 9.8) {
    world.setGravity(btVector3(0, 0, -gravity_mps2));
    world.addRigidBody(&ground);
  }
};

}  // namespace brakelab::testing

#endif  // BRAKELAB_TESTS_SUPPORT_USER_WORLD_H_

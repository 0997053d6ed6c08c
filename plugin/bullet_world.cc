#include "brakelab/plugin/bullet_world.h"

#include <stdexcept>
#include <string>

namespace brakelab {

BulletWorld::BulletWorld(double gravity_mps2, int solver_iterations) {
  world.setGravity(btVector3(0.0, 0.0, -gravity_mps2));
  world.getSolverInfo().m_numIterations = solver_iterations;
}

btDefaultCollisionConstructionInfo BulletWorld::SmallPools() {
  btDefaultCollisionConstructionInfo info;
  info.m_defaultMaxPersistentManifoldPoolSize = 16;
  info.m_defaultMaxCollisionAlgorithmPoolSize = 16;
  return info;
}

void BulletWorld::StepOnce(double step_s) {
  const btScalar h = step_s;
  const int substeps = world.stepSimulation(h, 1, h);
  if (substeps != 1) {
    throw std::runtime_error("Bullet took " + std::to_string(substeps) +
                             " substeps for one fixed step; expected 1");
  }
}

}  // namespace brakelab

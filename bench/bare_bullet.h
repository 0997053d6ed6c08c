// A bare Bullet world with the same bodies, shapes, masses, hinge and solver settings as
// BulletPlant, but no brakelab code: no action, no tire force, a fixed motor impulse.
#ifndef BRAKELAB_BENCH_BARE_BULLET_H_
#define BRAKELAB_BENCH_BARE_BULLET_H_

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

}  // namespace brakelab::bench

#endif  // BRAKELAB_BENCH_BARE_BULLET_H_

// One implicit step of a wheel's friction brake (docs/design.md §4, "The hinge motor is a friction
// brake"): the brake can resist with at most its capacity, and it never drives the wheel through ω
// = 0. Both Bullet wheels (BulletWheel of the quarter car and the car's wheels) step their spin
// with it in every wheel substep, after the tire's impulse has given the free spin ω_free = ω + h R
// Fx / J.
#ifndef BRAKELAB_VEHICLE_FRICTION_BRAKE_H_
#define BRAKELAB_VEHICLE_FRICTION_BRAKE_H_

#include <cmath>

namespace brakelab {

struct FrictionBrakeStep {
  double brake_nm;    // the torque the brake delivered over the step (signed like ω_free)
  double omega_next;  // the wheel's spin after the step [rad/s]
};

// ω_free [rad/s], J [kg·m²], capacity [N·m] ≥ 0, h [s] > 0. If the capacity can stop the wheel
// within the step (|ω_free| J ≤ C h) it holds it at ω = 0 with just the torque that takes;
// otherwise it delivers its whole capacity against the spin.
inline FrictionBrakeStep StepFrictionBrake(double omega_free, double inertia_kgm2,
                                           double capacity_nm, double h_s) {
  if (std::abs(omega_free) * inertia_kgm2 <= capacity_nm * h_s) {
    return {omega_free * inertia_kgm2 / h_s, 0.0};
  }
  const double brake_nm = std::copysign(capacity_nm, omega_free);
  return {brake_nm, omega_free - brake_nm * h_s / inertia_kgm2};
}

}  // namespace brakelab

#endif  // BRAKELAB_VEHICLE_FRICTION_BRAKE_H_

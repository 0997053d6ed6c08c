// What both full-vehicle plants (the Bullet car and the analytic double-track reference) report
// after a step, so the run loop, the trace and the tests read one shape. Frames as in
// car_def.h: road x forward at the start, y left; body x forward, y left, z up.
#ifndef BRAKELAB_VEHICLE_CAR_STATE_H_
#define BRAKELAB_VEHICLE_CAR_STATE_H_

#include <array>

#include "brakelab/vehicle/car_def.h"

namespace brakelab {

struct CarWheelState {
  double steer_rad = 0.0;          // road-wheel angle δ (front wheels; 0 at the rear)
  double omega_radps = 0.0;        // spin rate about the axle, > 0 rolling forward
  double hub_speed_mps = 0.0;      // hub velocity along the wheel's heading (v_x of the patch)
  double lateral_speed_mps = 0.0;  // hub velocity along the wheel's left (v_y of the patch)
  double slip = 0.0;               // braking slip κ given to the tire (braking-positive)
  double slip_angle_rad = 0.0;     // α given to the tire (> 0 sliding left)
  double mu = 0.0;                 // |F| / Fz: the friction used, θ included
  double fx_n = 0.0;               // tire force in the wheel's heading frame, braking-positive
  double fy_n = 0.0;               // ... lateral, + left
  double fz_n = 0.0;               // normal load (Bullet: from its solver; analytic: quasi-static)
  double brake_torque_nm = 0.0;    // brake capacity held over the last step
  double drive_torque_nm = 0.0;    // drive torque held over the last step (> 0 forward)
  double contact_x_m = 0.0, contact_y_m = 0.0;  // contact point on the road
  double optimal_slip = 0.0;  // λ* of the surface under this wheel (oracle reference)
  double mu_max = 0.0;        // μmax of that surface (θ included)
};

struct CarState {
  double t_s = 0.0;
  double x_m = 0.0, y_m = 0.0;             // CG on the road, from the start position
  double yaw_rad = 0.0;                    // heading ψ, > 0 turned left
  double vx_mps = 0.0, vy_mps = 0.0;       // CG velocity in the body frame (forward, left)
  double speed_mps = 0.0;                  // |CG velocity|
  double yaw_rate_radps = 0.0;             // r
  double pitch_rad = 0.0, roll_rad = 0.0;  // body attitude (> 0 nose down, > 0 right side down)
  double cg_height_m = 0.0;                // CG above the road
  // The analytic plant's quasi-static loads cannot balance the body on its wheels (the centre of
  // pressure left the wheels' rectangle): it would pitch or roll over from here
  // (double_track_plant.h SupportWheelLoads). The Bullet car follows the motion instead.
  bool support_lost = false;
  std::array<CarWheelState, kCarWheels> wheels{};
};

// Running totals for the physics-consistency tests.
struct CarLedger {
  double tire_impulse_x_ns = 0.0, tire_impulse_y_ns = 0.0;  // Σ ∫ F_tire dt, road frame
  double momentum_x_nsx = 0.0, momentum_y_nsx = 0.0;        // total linear momentum, now
  double brake_work_j = 0.0;                                // Σ ∫ T_brake ω dt
};

}  // namespace brakelab

#endif  // BRAKELAB_VEHICLE_CAR_STATE_H_

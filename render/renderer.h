// Renders braking runs from their traces (render/README.md). It reads snapshots only: the trace
// a run produced, never the plant, so rendering cannot change the physics (docs/design.md §1).
#ifndef BRAKELAB_RENDER_RENDERER_H_
#define BRAKELAB_RENDER_RENDERER_H_

#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "brakelab/render/gl_context.h"
#include "brakelab/sim/run.h"
#include "brakelab/vehicle/car_def.h"

namespace brakelab {

// A road segment along x: from start_m to the next segment's start (tire/road.h).
struct RoadStripe {
  double start_m = 0.0;
  std::string label;  // surface preset name ("custom", "tabulated" otherwise)
};

// A rectangle laid over the segments (a split-μ half, an ice patch); bounds may be infinite.
struct RoadPatchStripe {
  double x_min_m = -std::numeric_limits<double>::infinity();
  double x_max_m = std::numeric_limits<double>::infinity();
  double y_min_m = -std::numeric_limits<double>::infinity();
  double y_max_m = std::numeric_limits<double>::infinity();
  std::string label;  // surface preset name
};

// One vehicle on its own lane: its trace (RunResult::trace: the quarter car's columns, or the
// car's, sim/car_run.cc) and what the view derives from it. The 4-wheel car also sets `car`, from
// which the body is proportioned and the hubs placed (DeriveMassProperties).
struct RenderLane {
  std::string label;  // controller name, shown on the lane and in the HUD
  const TraceTable* trace = nullptr;
  double wheel_radius_m = 0.33;
  std::optional<CarDef> car;  // the car's lane; none for the quarter car
  bool is_car() const { return car.has_value(); }
};

// side: from the right, following; chase: behind, along the road; top: straight down
// (orthographic), the path drawn; orbit: circling the vehicle; fixed: frames the first 30 m.
enum class CameraMode { kSide, kChase, kFixed, kTop, kOrbit };
CameraMode ParseCameraMode(const std::string& name);  // side|chase|top|orbit|fixed; throws

struct RenderDef {
  int width = 1280, height = 720;
  CameraMode camera = CameraMode::kSide;
  std::vector<RoadStripe> road;
  std::string title;                     // scene name, top of the HUD
  bool hud = true;                       // text panel, strip charts and the surface legend
  std::vector<RoadPatchStripe> patches;  // in the scene's order (later ones on top)
  bool forces = true;   // tire force vectors at the car's contact patches (wheel frame)
  bool markers = true;  // distance posts, lines and labels
  // The quarter car's torque chart reaches the round number at or above this [N·m] (the brakes'
  // range, known before the run); 0: above the traces' peak, which only a finished trace has. A
  // trace drawn while its run goes on (TraceGrew) needs it given.
  double torque_range_nm = 0.0;
};

// The state of one lane at a frame time, interpolated from its trace (the quarter car).
struct LaneFrame {
  TraceRow row;
  double wheel_angle_rad = 0.0;
  bool stopped = false;
};

// The car's state at a frame time, interpolated from its table. Angles in radians.
struct CarWheelFrame {
  double omega_radps = 0, slip = 0, slip_ref = 0, slip_angle_rad = 0, mu = 0, fx_n = 0, fy_n = 0,
         fz_n = 0, brake_torque_nm = 0;
  double spin_angle_rad = 0;  // ∫ω dt
};
struct CarFrame {
  double t_s = 0, x_m = 0, y_m = 0, v_mps = 0, yaw_rad = 0, yaw_rate_radps = 0, pitch_rad = 0,
         roll_rad = 0, steer_rad = 0;
  std::array<CarWheelFrame, kCarWheels> wheels{};
  bool stopped = false;
};

class Renderer {
 public:
  // Creates the FBO, shaders, meshes and the HUD font; throws GlContextError on failure and
  // std::invalid_argument for an empty trace or a car table without the car's columns.
  Renderer(GlContext& context, const RenderDef& def, std::vector<RenderLane> lanes);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Draws the scene at time t and returns the image, RGBA, top row first.
  const std::vector<std::uint8_t>& Render(double t_s);

  // The lanes' state at t (used by Render; exposed for tests). Sample: the quarter car's lanes;
  // SampleCar: the car's.
  LaneFrame Sample(size_t lane, double t_s) const;
  CarFrame SampleCar(size_t lane, double t_s) const;
  double EndTime() const;  // latest trace time over all lanes

  // The quarter car's lanes' traces have grown (rows appended; the vectors may have moved): the
  // renderer rebuilds what it derives from them. A frame at t is then the frame the whole traces
  // give at t, once every lane's trace holds a row past t or is whole (tested), provided
  // RenderDef::torque_range_nm is given. Throws std::logic_error for the car or without the axis.
  void TraceGrew();

  // Where the world point (x, y, z) [m] of `lane`'s view landed in the last Render: pixel
  // column, pixel row (top row 0) and window depth in [0, 1]. For tests.
  std::array<double, 3> Project(size_t lane, double x_m, double y_m, double z_m) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace brakelab

#endif  // BRAKELAB_RENDER_RENDERER_H_

// Renders braking runs from their traces (render/README.md). It reads snapshots only: the trace
// a run produced, never the plant, so rendering cannot change the physics (docs/design.md §1).
#ifndef BRAKELAB_RENDER_RENDERER_H_
#define BRAKELAB_RENDER_RENDERER_H_

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "brakelab/plugin/core/run.h"
#include "brakelab/render/gl_context.h"

namespace brakelab {

struct RoadStripe {
  double start_m = 0.0;
  std::string label;  // surface preset name ("custom", "tabulated" otherwise)
};

// One vehicle on its own lane: its trace and what the view derives from it.
struct RenderLane {
  std::string label;  // controller name, shown on the lane and in the HUD
  const std::vector<TraceRow>* trace = nullptr;
  double wheel_radius_m = 0.33;
};

enum class CameraMode { kSide, kChase, kFixed };
CameraMode ParseCameraMode(const std::string& name);  // side | chase | fixed; throws

struct RenderDef {
  int width = 1280, height = 720;
  CameraMode camera = CameraMode::kSide;
  std::vector<RoadStripe> road;
  std::string title;  // scene name, top of the HUD
  bool hud = true;
};

// The state of one lane at a frame time, interpolated from its trace.
struct LaneFrame {
  TraceRow row;
  double wheel_angle_rad = 0.0;
  bool stopped = false;
};

class Renderer {
 public:
  // Creates the FBO, shaders, meshes and the HUD font; throws GlContextError on failure.
  Renderer(GlContext& context, const RenderDef& def, std::vector<RenderLane> lanes);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Draws the scene at time t and returns the image, RGBA, top row first.
  const std::vector<std::uint8_t>& Render(double t_s);

  // The lanes' state at t (used by Render; exposed for tests).
  LaneFrame Sample(size_t lane, double t_s) const;
  double EndTime() const;  // latest trace time over all lanes

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace brakelab

#endif  // BRAKELAB_RENDER_RENDERER_H_

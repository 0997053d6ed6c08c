// `brakelab render`: runs a scene (or several controllers on it) and renders the runs to MP4.
#ifndef BRAKELAB_APP_RENDER_COMMAND_H_
#define BRAKELAB_APP_RENDER_COMMAND_H_

#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

namespace brakelab {

struct RenderOptions {
  std::string scene_path;
  std::vector<std::string> overrides;
  std::optional<std::string> plant;
  std::vector<std::string> controllers;  // empty: the scene's own controller
  std::string out_dir = "out";
  int width = 1280, height = 720, fps = 60;
  bool frames = false;  // also write DIR/frames/frame_NNNNN.png
  std::string gl = "auto";
  std::string camera = "side";  // chase | side | top | orbit | fixed
  bool hud = true;              // text panel, strip charts, legend (--no-hud)
  bool forces = true;           // the car's tire force arrows (--no-forces)
  bool markers = true;          // distance posts and labels (--no-markers)
  double hold_s = 1.0;          // seconds of the final state after the last stop
  // The car's lanes' runs in parallel worker processes (0: one per core), before the frames; the
  // quarter car's run on threads of this process while the frames are drawn (render/README.md,
  // "Pipelined"), unless a lane runs a C plug-in.
  int jobs = 0;
};

int RenderCommand(const RenderOptions& opts, std::ostream& out, std::ostream& err);

}  // namespace brakelab

#endif  // BRAKELAB_APP_RENDER_COMMAND_H_

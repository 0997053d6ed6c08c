// Shared by the render tests: one scene through `brakelab run` and through `brakelab render`
// (160x90 at 10 fps), for the check that rendering leaves the trace as it was.
#ifndef BRAKELAB_TESTS_RENDER_RUN_AND_RENDER_H_
#define BRAKELAB_TESTS_RENDER_RUN_AND_RENDER_H_

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "brakelab/app/commands.h"
#include "brakelab/app/render_command.h"

namespace brakelab::testing {

struct RunAndRenderTraces {
  std::string run, render;  // the two trace.csv files' bytes
};

// Runs `scene_path` into base/run and renders it (camera `camera`) into base/render; a failing
// command fails the calling test.
inline RunAndRenderTraces RunAndRender(const std::string& scene_path, const std::string& camera,
                                       const std::filesystem::path& base) {
  std::filesystem::remove_all(base);
  RunOptions run;
  run.scene_path = scene_path;
  run.out_dir = (base / "run").string();
  std::ostringstream so, se;
  EXPECT_EQ(RunCommand(run, so, se), kExitOk) << se.str();
  RenderOptions r;
  r.scene_path = scene_path;
  r.out_dir = (base / "render").string();
  r.width = 160;
  r.height = 90;
  r.fps = 10;
  r.camera = camera;
  EXPECT_EQ(RenderCommand(r, so, se), kExitOk) << se.str();
  auto read = [](const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  };
  return {read(base / "run" / "trace.csv"), read(base / "render" / "trace.csv")};
}

}  // namespace brakelab::testing

#endif  // BRAKELAB_TESTS_RENDER_RUN_AND_RENDER_H_

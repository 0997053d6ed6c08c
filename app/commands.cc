#include "app/commands.h"

#include <filesystem>
#include <ostream>

#include "app/output.h"
#include "plugin/core/run.h"
#include "scenes/scene_loader.h"

namespace brakelab {
namespace {

std::optional<Scene> LoadOrReport(const std::string& path,
                                  const std::vector<std::string>& overrides, std::ostream& err) {
  try {
    return LoadScene(path, overrides);
  } catch (const SceneError& e) {
    err << "error: " << e.what() << "\n";
    return std::nullopt;
  }
}

}  // namespace

int RunCommand(const RunOptions& opts, std::ostream& out, std::ostream& err) {
  std::vector<std::string> overrides = opts.overrides;
  if (opts.plant) {
    if (*opts.plant != "bullet" && *opts.plant != "analytic") {
      err << "error: --plant: expected bullet or analytic, got '" << *opts.plant << "'\n";
      return kExitBadInput;
    }
    overrides.push_back("sim.plant=\"" + *opts.plant + "\"");
  }
  std::optional<Scene> scene = LoadOrReport(opts.scene_path, overrides, err);
  if (!scene) return kExitBadInput;

  RunResult result;
  try {
    auto plant = BuildPlant(*scene);
    auto loop = BuildControlLoop(*scene);
    result = RunBraking(*plant, *loop, BuildRoad(*scene), scene->run);
  } catch (const std::exception& e) {
    err << "error: run failed: " << e.what() << "\n";
    return kExitRunFailed;
  }

  try {
    const std::filesystem::path dir(opts.out_dir);
    std::filesystem::create_directories(dir);
    WriteFileAtomic(dir / "trace.csv", TraceCsv(result.trace));
    WriteFileAtomic(dir / "summary.json", SummaryJson(result, *scene));
  } catch (const std::exception& e) {
    err << "error: " << e.what() << "\n";
    return kExitRunFailed;
  }
  out << "scene                " << scene->source << "\n" << SummaryText(result);
  out << "wrote                " << (std::filesystem::path(opts.out_dir) / "trace.csv").string()
      << ", summary.json\n";
  return kExitOk;
}

int ValidateCommand(const std::string& path, const std::vector<std::string>& overrides,
                    std::ostream& out, std::ostream& err) {
  if (!LoadOrReport(path, overrides, err)) return kExitBadInput;
  out << "ok: " << path << "\n";
  return kExitOk;
}

}  // namespace brakelab

#include "brakelab/app/commands.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <ostream>
#include <sstream>

#include "brakelab/app/figures.h"
#include "brakelab/app/out_dir.h"
#include "brakelab/app/output.h"
#include "brakelab/app/parallel_runs.h"
#include "brakelab/app/publish.h"
#include "brakelab/app/regtest_command.h"
#include "brakelab/common/config_error.h"
#include "brakelab/config/registry.h"
#include "brakelab/config/scene_loader.h"
#include "brakelab/config/sweep.h"
#include "brakelab/sim/run.h"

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

// --plant picks the plant after the scene, its own sim.plant included, has been checked: as an
// override it would replace a bad sim.plant unseen, and the bad value would never be reported.
std::optional<Scene> LoadWithPlant(const std::string& path,
                                   const std::vector<std::string>& overrides,
                                   const std::optional<PlantKind>& plant, std::ostream& err) {
  std::optional<Scene> scene = LoadOrReport(path, overrides, err);
  if (scene && plant) scene->plant = *plant;
  return scene;
}

// The compare table's cell for metric `m`: right-aligned to its heading's width.
std::string TableCell(const std::string& text, size_t width) {
  return std::string(width > text.size() ? width - text.size() : 0, ' ') + text;
}

}  // namespace

bool ParsePlantFlag(const std::optional<std::string>& flag, std::optional<PlantKind>& plant,
                    std::ostream& err) {
  plant.reset();
  if (!flag) return true;
  plant = ParsePlantName(*flag);
  if (!plant) {
    err << "error: --plant: expected " << PlantNamesText() << ", got '" << *flag << "'\n";
    return false;
  }
  return true;
}

void WriteRunOutputs(const std::filesystem::path& dir, const RunResult& result,
                     const Scene& scene) {
  std::filesystem::create_directories(dir);
  Publication pub(dir, "summary.json");
  pub.Write(TraceFileName(scene.trace_format), TraceFile(result, scene.trace_format));
  for (const std::string& other : OtherTraceFileNames(scene.trace_format)) pub.Remove(other);
  pub.Write("summary.json", SummaryJson(result, scene));
  pub.Commit();
}

std::optional<std::vector<std::string>> RunFolders(const std::vector<std::string>& names,
                                                   std::ostream& err) {
  namespace fs = std::filesystem;
  const std::string prefix = "plugin:";
  std::vector<std::string> folders, identities;
  for (const std::string& name : names) {
    // "plugin:PATH" names the library by file name only: a path would nest folders under --out,
    // or (absolute) escape it. Two spellings of one library are one controller.
    const bool plugin = name.rfind(prefix, 0) == 0;
    const fs::path library = plugin ? fs::path(name.substr(prefix.size())) : fs::path();
    const std::string identity =
        plugin ? prefix + fs::absolute(library).lexically_normal().string() : name;
    if (std::find(identities.begin(), identities.end(), identity) != identities.end()) {
      err << "error: --controllers: '" << name
          << "': expected each controller once, got it again (its runs would be the same)\n";
      return std::nullopt;
    }
    identities.push_back(identity);
    const std::string label = plugin ? prefix + library.filename().string() : name;
    // Libraries of one file name in different folders: the later ones get -2, -3, ...
    std::string folder = label;
    for (int k = 2; std::find(folders.begin(), folders.end(), folder) != folders.end(); ++k) {
      folder = label + "-" + std::to_string(k);
    }
    folders.push_back(folder);
  }
  return folders;
}

std::optional<std::vector<Scene>> ControllerVariants(const Scene& base,
                                                     const std::vector<std::string>& names,
                                                     std::ostream& err) {
  std::vector<Scene> scenes;
  for (const std::string& name : names) {
    try {
      scenes.push_back(WithController(base, name));
      ValidateScene(scenes.back());
    } catch (const ConfigError& e) {
      // A bad name says what is expected; a bad controller parameter names its own key.
      err << "error: --controllers: '" << name << "': "
          << (e.key() == "--controllers" ? "expected " + e.expected() : std::string(e.what()))
          << "\n";
      return std::nullopt;
    }
  }
  return scenes;
}

int CompareCommand(const CompareOptions& opts, std::ostream& out, std::ostream& err) {
  std::optional<PlantKind> plant;
  if (!ParsePlantFlag(opts.plant, plant, err)) return kExitBadInput;
  if (opts.controllers.empty()) {
    err << "error: --controllers: expected at least one name\n";
    return kExitBadInput;
  }
  std::optional<Scene> base = LoadWithPlant(opts.scene_path, opts.overrides, plant, err);
  if (!base) return kExitBadInput;
  const auto variants = ControllerVariants(*base, opts.controllers, err);
  if (!variants) return kExitBadInput;
  const auto folders = RunFolders(opts.controllers, err);
  if (!folders) return kExitBadInput;
  const auto lock = ClaimOutDir(opts.out_dir, err);
  if (!lock) return kExitBadInput;
  const std::vector<Scene>& scenes = *variants;

  std::vector<RunResult> results;
  try {
    results = RunScenes(scenes, opts.jobs);
  } catch (const RunFailure& e) {
    err << "error: run failed for " << opts.controllers[e.index()] << ": " << e.what() << "\n";
    return kExitRunFailed;
  } catch (const std::exception& e) {
    err << "error: " << e.what() << "\n";
    return kExitRunFailed;
  }

  const std::filesystem::path dir(opts.out_dir);
  std::ostringstream csv;
  const bool car = base->is_car();
  csv << "controller," << MetricColumns(kInComparison, car) << "\n";
  // Columns of the comparison (csv and table) come from the metrics table (sim/metrics.h).
  std::vector<const MetricDef*> columns;
  std::string table = "controller";
  table.resize(12, ' ');
  for (const MetricDef& m : Metrics()) {
    if (!(m.uses & kInComparison) || !Reports(m, car)) continue;
    columns.push_back(&m);
    table += ' ';
    table += m.name;
  }
  table += "\n";
  std::vector<NamedRun> named;
  try {
    std::filesystem::create_directories(dir);
    for (size_t i = 0; i < scenes.size(); ++i) {
      const RunSummary& s = results[i].summary;
      const std::string& name = opts.controllers[i];
      WriteRunOutputs(dir / (*folders)[i], results[i], scenes[i]);
      std::string row = name;
      row.resize(std::max<size_t>(row.size(), 11), ' ');
      csv << name;
      for (const MetricDef* m : columns) {
        csv << "," << MetricCsvValue(*m, s);
        std::string text = MetricText(*m, s);
        if (!m->unit.empty() && m->unit != "-" && text.size() > m->unit.size() + 1) {
          text.resize(text.size() - m->unit.size() - 1);  // the heading names the unit
        }
        row += ' ';
        row += TableCell(text, m->name.size());
      }
      csv << "\n";
      table += row + "\n";
      named.push_back({(*folders)[i], &results[i], scenes[i].wheel_radius_m()});
    }
    WriteFileAtomic(dir / "comparison.csv", csv.str());
    const std::string title = std::filesystem::path(base->source).filename().string() + ", " +
                              PlantName(base->plant) + " plant";
    // The paper's Figures 2–6 are the quarter car's; the car's figures read its trace table.
    std::vector<std::string> figures =
        car ? WriteCarFigureSources(dir, named, title) : WriteFigureSources(dir, named, title);
    for (std::string& f : WriteEstimateFigureSources(dir, named, title)) figures.push_back(f);
    out << "scene " << base->source << " (" << PlantName(base->plant) << " plant)\n" << table;
    for (size_t i = 0; i < scenes.size(); ++i) {
      err << EnvelopeWarnings(results[i].summary, opts.controllers[i]);
    }
    if (opts.figures) {
      const std::string problem = RenderFigures(dir, figures);
      if (!problem.empty()) {
        err << "error: figures: " << problem << "\n";
        return kExitRunFailed;
      }
    }
    out << "wrote " << (dir / "comparison.csv").string() << ", " << figures.size()
        << " figures, and a trace per controller\n";
  } catch (const std::exception& e) {
    err << "error: " << e.what() << "\n";
    return kExitRunFailed;
  }
  return kExitOk;
}

int RunCommand(const RunOptions& opts, std::ostream& out, std::ostream& err) {
  std::optional<PlantKind> plant;
  if (!ParsePlantFlag(opts.plant, plant, err)) return kExitBadInput;
  std::optional<Scene> scene = LoadWithPlant(opts.scene_path, opts.overrides, plant, err);
  if (!scene) return kExitBadInput;
  // --out is checked and locked before the run: its problems cost no simulation.
  const auto lock = ClaimOutDir(opts.out_dir, err);
  if (!lock) return kExitBadInput;

  // The trace streams into its temporary file as the run goes (bounded memory, docs/design.md
  // §6 "Trace"); the trace (trace.csv or trace.npy) and summary.json are then published as one
  // unit (app/publish.h). A failed or interrupted run leaves the folder as it was.
  // A C plug-in runs in a worker process (app/parallel_runs.h), which streams the trace into the
  // same temporary file: a plug-in that crashes, aborts or calls exit() ends the worker, and this
  // process reports it and removes the file (controller/README.md, "C plug-ins").
  const std::string plugin = PluginLibraryPath(*scene);
  RunResult result;
  const std::string trace_name = TraceFileName(scene->trace_format);
  try {
    Publication pub(opts.out_dir, "summary.json");
    const std::filesystem::path trace_path = pub.TempPath(trace_name);
    for (const std::string& other : OtherTraceFileNames(scene->trace_format)) pub.Remove(other);
    const auto run = [&] {
      const std::unique_ptr<TraceFileWriter> trace =
          MakeTraceWriter(scene->trace_format, trace_path);
      RunResult r = RunScene(*scene, trace.get());
      trace->Close();
      return r;
    };
    try {
      result = plugin.empty() ? run() : RunInWorker(run);
    } catch (const std::exception& e) {
      err << "error: run failed: " << (plugin.empty() ? "" : "controller plug-in " + plugin + ": ")
          << e.what() << "\n";
      return kExitRunFailed;
    }
    pub.Write("summary.json", SummaryJson(result, *scene));
    pub.Commit();
  } catch (const std::exception& e) {
    err << "error: " << e.what() << "\n";
    return kExitRunFailed;
  }
  out << "scene                " << scene->source << "\n" << SummaryText(result);
  out << "wrote                " << (std::filesystem::path(opts.out_dir) / trace_name).string()
      << ", summary.json\n";
  err << EnvelopeWarnings(result.summary);
  return kExitOk;
}

int ValidateCommand(const std::string& path, const std::vector<std::string>& overrides,
                    std::ostream& out, std::ostream& err) {
  if (LooksLikeSweep(path)) {
    try {
      const Sweep sw = LoadSweep(path, overrides);
      // Every run's scene is built once (nothing runs); a bad run is reported, not fatal.
      long bad = 0;
      for (const SweepRun& r : sw.runs) {
        try {
          LoadSweepRunScene(sw, r);
        } catch (const SceneError& e) {
          if (bad++ < 5) err << "warning: run " << r.id << " will fail: " << e.what() << "\n";
        }
      }
      out << "ok: " << path << " (" << sw.runs.size() << " runs";
      if (bad) out << ", " << bad << " of them will fail";
      out << ")\n";
      return kExitOk;
    } catch (const SceneError& e) {
      err << "error: " << e.what() << "\n";
      return kExitBadInput;
    }
  }
  if (LooksLikeRegtestSuite(path)) {
    // A suite's every test scene is loaded with its overrides by the suite's own reader; --set
    // has no place in a suite (regtest takes none).
    if (!overrides.empty()) {
      err << "error: --set: a regtest suite takes no --set (each test has its own `set`)\n";
      return kExitBadInput;
    }
    try {
      const RegtestSuite suite = LoadRegtestSuite(path);
      out << "ok: " << path << " (regtest suite, " << suite.tests.size() << " tests)\n";
      return kExitOk;
    } catch (const SceneError& e) {
      err << "error: " << e.what() << "\n";
      return kExitBadInput;
    }
  }
  if (!LoadOrReport(path, overrides, err)) return kExitBadInput;
  out << "ok: " << path << "\n";
  return kExitOk;
}

}  // namespace brakelab

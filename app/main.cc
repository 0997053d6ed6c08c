// brakelab: the command-line tool. Sub-commands: run, compare, sweep, merge, render, validate,
// regtest.
// See README.md. Built twice from this file: `brakelab` without the renderer, which hands
// `render` to `brakelab-render` (BRAKELAB_WITH_RENDER) in its own folder; see app/CMakeLists.txt.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "brakelab/app/commands.h"
#include "brakelab/app/regtest_command.h"
#include "brakelab/app/render_command.h"  // options only in `brakelab`; RenderCommand in brakelab-render
#include "brakelab/app/sweep_command.h"
#include "brakelab/app/version.h"
#include "brakelab/config/registry.h"      // the compare names
#include "brakelab/config/scene_loader.h"  // EditDistance

namespace {

#ifndef BRAKELAB_WITH_RENDER
// Replaces this process with brakelab-render from this executable's folder, same arguments.
int ExecRenderer(char** argv) {
  std::error_code ec;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
  const std::filesystem::path renderer =
      (ec ? std::filesystem::path(argv[0]) : self).parent_path() / "brakelab-render";
  argv[0] = const_cast<char*>("brakelab");
  execv(renderer.c_str(), argv);
  std::cerr << "error: render: cannot start " << renderer.string() << ": " << std::strerror(errno)
            << " (it is built beside brakelab)\n";
  return 1;
}
#endif

}  // namespace

int main(int argc, char** argv) {
  using namespace brakelab;
  CLI::App app{"brakelab: ABS emergency-braking simulation on Bullet"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "brakelab " + BrakelabVersion());

  // A scene without sim.plant runs on Scene's default plant.
  const std::string plant_help =
      "Plant: " + PlantNamesText() + " (default " + PlantName(Scene{}.plant) + ")";

  RunOptions run;
  std::string plant;
  CLI::App* run_cmd = app.add_subcommand(
      "run", "Run one braking scene and write its trace (trace.csv or trace.npy) and summary.json");
  run_cmd->add_option("scene", run.scene_path, "Scene file (TOML)")->required();
  run_cmd->add_option("--plant", plant, plant_help);
  run_cmd
      ->add_option("--set", run.overrides, "Override a scene key: section.key=value (repeatable)")
      ->take_all()
      ->allow_extra_args(false);
  run_cmd->add_option("--out", run.out_dir, "Output folder (default: out)");

  CompareOptions cmp;
  std::string cmp_plant, cmp_list = "ndo,rbf,lock,bang_bang,pid";
  bool no_figures = false;
  CLI::App* compare_cmd = app.add_subcommand(
      "compare",
      "Run several controllers on one scene; write comparison.csv and the figures (the paper's "
      "Figures 2-6 for the quarter car; speed, slip per wheel, yaw rate and path for the car)");
  compare_cmd->add_option("scene", cmp.scene_path, "Scene file (TOML)")->required();
  // The names `compare` takes, from the controller registry (config/registry.h).
  std::string compare_names;
  for (const std::string& n : CompareNames()) compare_names += n + ", ";
  for (const std::string& n : CompareNamePatterns()) compare_names += n + ", ";
  compare_names.resize(compare_names.size() - 2);
  compare_cmd->add_option(
      "--controllers", cmp_list,
      "Comma-separated: " + compare_names + " (plugin:PATH: a C plug-in, controller/README.md)");
  compare_cmd->add_option("--plant", cmp_plant, plant_help);
  compare_cmd->add_option("--set", cmp.overrides, "Override a scene key: section.key=value")
      ->allow_extra_args(false);
  compare_cmd->add_option("--out", cmp.out_dir, "Output folder (default: out/compare)");
  compare_cmd->add_flag("--no-figures", no_figures, "Write figure data and scripts, skip gnuplot");
  compare_cmd
      ->add_option("--jobs", cmp.jobs,
                   "Controllers run at once, each in a worker process "
                   "(default: one per core)")
      ->check(CLI::Range(1, 1024));

  SweepOptions sweep;
  std::string shard = "1/1";
  CLI::App* sweep_cmd =
      app.add_subcommand("sweep", "Run a parameter sweep across cores (resumable)");
  sweep_cmd->add_option("sweep", sweep.sweep_path, "Sweep file (TOML)")->required();
  sweep_cmd->add_option("--jobs", sweep.jobs, "Worker processes (default: one per core)")
      ->check(CLI::Range(1, 1024));
  sweep_cmd->add_option("--shard", shard, "Run shard K of M (K in 1..M), e.g. for Slurm arrays");
  sweep_cmd->add_option("--set", sweep.overrides, "Override a base-scene key for every run")
      ->allow_extra_args(false);
  sweep_cmd->add_option("--out", sweep.out_dir, "Output folder (default: out/sweep)");
  std::string run_timeout;  // parsed by ParseRunTimeout: CLI11's range check let nan through
  sweep_cmd->add_option("--run-timeout", run_timeout,
                        "Wall seconds a run may take before it is killed and recorded as failed");
  sweep_cmd->add_flag("--retry-failed", sweep.retry_failed,
                      "On resume, run the runs recorded as failed again");

  std::string merge_out;
  std::vector<std::string> merge_dirs;
  CLI::App* merge_cmd =
      app.add_subcommand("merge", "Join sweep shard folders into one results.csv");
  merge_cmd->add_option("--out", merge_out, "Merged output folder")->required();
  merge_cmd->add_option("shards", merge_dirs, "Shard output folders")->required();

  RenderOptions rnd;
  std::string rnd_plant, rnd_list;
  CLI::App* render_cmd =
      app.add_subcommand("render", "Run a scene and render it off-screen to MP4");
  render_cmd->add_option("scene", rnd.scene_path, "Scene file (TOML)")->required();
  render_cmd->add_option("--plant", rnd_plant, plant_help);
  render_cmd->add_option("--set", rnd.overrides, "Override a scene key: section.key=value")
      ->allow_extra_args(false);
  render_cmd->add_option("--controllers", rnd_list, "Comma-separated: one vehicle per lane");
  render_cmd->add_option("--out", rnd.out_dir, "Output folder (default: out)");
  render_cmd->add_option("--width", rnd.width, "Frame width (even)");
  render_cmd->add_option("--height", rnd.height, "Frame height (even)");
  render_cmd->add_option("--fps", rnd.fps, "Frames per second");
  render_cmd->add_flag("--frames", rnd.frames, "Also write PNG frames to DIR/frames/");
  render_cmd->add_option("--gl", rnd.gl, "OpenGL backend: osmesa, egl or auto");
  render_cmd->add_option("--camera", rnd.camera,
                         "Camera: side (default), chase, top, orbit or fixed");
  render_cmd->add_flag("!--no-hud", rnd.hud, "No text panel, strip charts or legend");
  render_cmd->add_flag("!--no-forces", rnd.forces, "No tire force arrows (the car)");
  render_cmd->add_flag("!--no-markers", rnd.markers, "No distance posts and labels");
  render_cmd
      ->add_option("--jobs", rnd.jobs,
                   "The car's lanes' runs at once, each in a worker process "
                   "(default: one per core); the quarter car's run while drawn")
      ->check(CLI::Range(1, 1024));

  RegtestOptions reg;
  std::string reg_plant, reg_list;
  bool reg_no_figures = false;
  CLI::App* regtest_cmd = app.add_subcommand(
      "regtest",
      "Run a suite of regulation braking tests; pass/fail table, report.md, results.csv");
  regtest_cmd->add_option("suite", reg.suite,
                          "Suite name in scenes/regtests/ (car, quarter_car) or a suite file "
                          "(default: car)");
  regtest_cmd->add_option("--plant", reg_plant, plant_help);
  regtest_cmd->add_option("--controllers", reg_list,
                          "Comma-separated controllers under test (default: ndo), e.g. ndo,lock");
  regtest_cmd->add_option("--out", reg.out_dir, "Output folder (default: out/regtest)");
  regtest_cmd->add_flag("--no-figures", reg_no_figures,
                        "Write figure data and scripts, skip gnuplot");
  regtest_cmd->add_option("--jobs", reg.jobs, "Runs at once, each in a worker process")
      ->check(CLI::Range(1, 1024));

  std::string validate_path;
  std::vector<std::string> validate_sets;
  CLI::App* validate_cmd =
      app.add_subcommand("validate", "Check a scene, sweep or regtest suite without running it");
  validate_cmd->add_option("file", validate_path, "Scene, sweep or regtest suite file (TOML)")
      ->required();
  validate_cmd->add_option("--set", validate_sets, "Override a scene key: section.key=value")
      ->allow_extra_args(false);

  // CLI11 would answer a misspelt command with "A subcommand is required".
  if (argc > 1 && argv[1][0] != '-') {
    std::string names, suggestion;
    size_t best = 3;
    bool known = false;
    for (const CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) {
      const std::string& name = sub->get_name();
      known = known || name == argv[1];
      names += (names.empty() ? "" : ", ") + name;
      if (const size_t d = EditDistance(argv[1], name); d < best) {
        best = d;
        suggestion = "; did you mean '" + name + "'?";
      }
    }
    if (!known) {
      std::cerr << "error: unknown command '" << argv[1] << "'" << suggestion
                << " (commands: " << names << ")\n";
      return kExitBadInput;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : kExitBadInput;
  }
  if (*run_cmd) {
    if (!plant.empty()) run.plant = plant;
    return RunCommand(run, std::cout, std::cerr);
  }
  if (*compare_cmd) {
    if (!cmp_plant.empty()) cmp.plant = cmp_plant;
    cmp.figures = !no_figures;
    std::stringstream list(cmp_list);
    for (std::string name; std::getline(list, name, ',');) {
      if (!name.empty()) cmp.controllers.push_back(name);
    }
    return CompareCommand(cmp, std::cout, std::cerr);
  }
  if (*render_cmd) {
#ifndef BRAKELAB_WITH_RENDER
    return ExecRenderer(argv);
#else
    if (!rnd_plant.empty()) rnd.plant = rnd_plant;
    std::stringstream list(rnd_list);
    for (std::string name; std::getline(list, name, ',');) {
      if (!name.empty()) rnd.controllers.push_back(name);
    }
    return RenderCommand(rnd, std::cout, std::cerr);
#endif
  }
  if (*sweep_cmd) {
    std::string why;
    if (!ParseShard(shard, sweep.shard_k, sweep.shard_m, &why)) {
      std::cerr << "error: --shard: " << why << "\n";
      return kExitBadInput;
    }
    if (!run_timeout.empty() && !ParseRunTimeout(run_timeout, sweep.run_timeout_s, &why)) {
      std::cerr << "error: --run-timeout: " << why << "\n";
      return kExitBadInput;
    }
    return SweepCommand(sweep, std::cout, std::cerr);
  }
  if (*regtest_cmd) {
    if (!reg_plant.empty()) reg.plant = reg_plant;
    reg.figures = !reg_no_figures;
    std::stringstream list(reg_list);
    for (std::string name; std::getline(list, name, ',');) {
      if (!name.empty()) reg.controllers.push_back(name);
    }
    return RegtestCommand(reg, std::cout, std::cerr);
  }
  if (*merge_cmd) return MergeCommand(merge_out, merge_dirs, std::cout, std::cerr);
  if (*validate_cmd) return ValidateCommand(validate_path, validate_sets, std::cout, std::cerr);
  return kExitBadInput;
}

// brakelab: the command-line tool. Sub-commands: run, validate. See README.md.
#include <CLI/CLI.hpp>
#include <iostream>

#include "app/commands.h"

int main(int argc, char** argv) {
  using namespace brakelab;
  CLI::App app{"brakelab: ABS emergency-braking simulation on Bullet"};
  app.require_subcommand(1);

  RunOptions run;
  std::string plant;
  CLI::App* run_cmd =
      app.add_subcommand("run", "Run one braking scene and write trace.csv and summary.json");
  run_cmd->add_option("scene", run.scene_path, "Scene file (TOML)")->required();
  run_cmd->add_option("--plant", plant, "Plant: bullet (default) or analytic");
  run_cmd
      ->add_option("--set", run.overrides, "Override a scene key: section.key=value (repeatable)")
      ->take_all()
      ->allow_extra_args(false);
  run_cmd->add_option("--out", run.out_dir, "Output folder (default: out)");

  std::string validate_path;
  std::vector<std::string> validate_sets;
  CLI::App* validate_cmd = app.add_subcommand("validate", "Check a scene file without running it");
  validate_cmd->add_option("scene", validate_path, "Scene file (TOML)")->required();
  validate_cmd->add_option("--set", validate_sets, "Override a scene key: section.key=value")
      ->allow_extra_args(false);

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
  if (*validate_cmd) return ValidateCommand(validate_path, validate_sets, std::cout, std::cerr);
  return kExitBadInput;
}

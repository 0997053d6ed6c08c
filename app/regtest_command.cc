#include "brakelab/app/regtest_command.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <ostream>
#include <sstream>

#include "brakelab/app/commands.h"
#include "brakelab/app/figures.h"
#include "brakelab/app/out_dir.h"
#include "brakelab/app/output.h"
#include "brakelab/app/parallel_runs.h"
#include "brakelab/app/publish.h"
#include "brakelab/common/config_error.h"
#include "brakelab/config/registry.h"
#include "brakelab/config/scene_loader.h"

namespace brakelab {
namespace {

namespace fs = std::filesystem;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// ---- running ---------------------------------------------------------------------------------

bool AxleLocked(const RunSummary& s, int axle) {
  if (!s.is_car()) return s.wheel_locked;
  return s.wheels[axle == 0 ? kFrontLeft : kRearLeft].locked ||
         s.wheels[axle == 0 ? kFrontRight : kRearRight].locked;
}

double RunBrakingRate(const RunResult& r, double from_kmh, double to_kmh, double constant_s) {
  const auto t = TraceColumnValues(r, "t_s");
  const auto v = TraceColumnValues(r, "v_mps");
  if (!t || !v) return kNaN;
  return BrakingRate(*t, *v, from_kmh, to_kmh, constant_s);
}

// The best unlocked single-axle stop, by bisection on the brake torque: the highest torque whose
// axle does not lock, and among the unlocked stops the highest z_m (Annex 6 takes the best runs).
struct AxleSearch {
  size_t test = 0;
  int axle = 0;
  double max_torque_nm = 0, lo = 0, hi = 0;
  bool found_unlocked = false, done = false;
  int rounds = 0;
  double best_z = kNaN, best_torque_nm = kNaN;
  RunResult best;
  Scene best_scene;
  double Candidate() const { return found_unlocked ? 0.5 * (lo + hi) : 0.5 * hi; }
};

// One sine-with-dwell series: every run's numbers, or why the series has none.
struct SineWithDwellSeries {
  std::vector<SineWithDwellRun> runs;
  std::string error;  // a run of it failed
};

// The sine with dwell of one test (FMVSS 126): A from the two slowly increasing steers, then the
// series per controller, with ESC as the scene has it and (esc_off) without.
struct SineWithDwellResult {
  double a_left_deg = kNaN, a_right_deg = kNaN, a_deg = kNaN;
  std::string sis_error;                     // no A: why
  std::vector<SineWithDwellSeries> on, off;  // per controller
  // Per controller: the test's own scene without ESC, for its figures (esc_off).
  std::vector<std::optional<RunResult>> off_runs;
  std::vector<Scene> off_scenes;
};

// The step steer of one test (ISO 7401): the amplitude, and each controller's responses (a step
// to the left, then to the right).
struct StepSteerResult {
  double amplitude_deg = kNaN;  // steering wheel
  std::string error;            // no amplitude, or a run failed
  std::vector<std::vector<StepSteerResponse>> per_controller;
};

struct AdhesionResult {
  double z_front = kNaN, z_rear = kNaN, torque_front = kNaN, torque_rear = kNaN;
  double k_front = kNaN, k_rear = kNaN, mu_max = kNaN;
  double k_front_free = kNaN, k_rear_free = kNaN;  // without the annex's rolling resistance
  std::map<std::string, double> z_al, k_m, epsilon, epsilon_free;  // per controller
};

AxleLoads LoadsOf(const Scene& scene) {
  const CarDef& c = scene.car;
  AxleLoads l;
  l.mass_kg = c.mass_kg;
  l.gravity_mps2 = c.gravity_mps2;
  l.cg_height_m = c.cg_height_m;
  l.wheelbase_m = c.wheelbase_m;
  const double b = c.wheelbase_m - c.cg_to_front_axle_m;
  l.front_n = c.mass_kg * c.gravity_mps2 * b / c.wheelbase_m;
  l.rear_n = c.mass_kg * c.gravity_mps2 * c.cg_to_front_axle_m / c.wheelbase_m;
  return l;
}

std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::string Pad(std::string s, size_t width) {
  // Width in code points, so "≤" and "ε" count once.
  size_t n = 0;
  for (unsigned char c : s) n += (c & 0xC0) != 0x80;
  if (n < width) s.append(width - n, ' ');
  return s;
}

// report.md's adhesion section of one test: the procedure as run, and every quantity.
void AdhesionMarkdown(std::ostream& md, const AdhesionResult& a, const AdhesionProcedure& p,
                      bool car, const std::vector<std::string>& controllers) {
  md << "Adhesion utilisation (ECE R13-H Annex 6; the annex text is **paraphrased** here and "
        "in docs/design.md §10, not quoted):\n\n"
     << "- z_AL = " << p.abs_constant_s << "/t, t from " << p.abs_from_kmh << " to " << p.abs_to_kmh
     << " km/h in the stop from " << p.abs_start_kmh << " km/h with the controller under test.\n"
     << "- z_m = " << p.axle_constant_s << "/t, t from " << p.axle_from_kmh << " to "
     << p.axle_to_kmh << " km/h in a stop from " << p.axle_start_kmh
     << " km/h with one axle braked at a constant torque, no ABS, applied at a constant "
        "rate over "
     << p.axle_apply_time_s
     << " s. *Paraphrase:* the annex "
        "takes the mean of the best runs within 5 % of t_min; the simulation is "
        "deterministic, so the torque is bisected to the highest one that does not lock "
        "the axle (to "
     << FormatFixed(100 * p.torque_resolution, 1) << " %) and the best unlocked stop is used.\n";
  if (car) {
    md << "- k_f = (z_m P g − " << p.front_braked_resistance
       << " F_r) / (F_f + (h/E) z_m P g), k_r = (z_m P g − " << p.rear_braked_resistance
       << " F_f) / (F_r − (h/E) z_m P g), F_f, F_r static axle loads; the unbraked axle's "
          "rolling resistance is the annex's, although the plants model none (this lowers "
          "k, and so raises ε, most on low μ).\n"
       << "- k_M = (k_f F_f,dyn + k_r F_r,dyn)/(P g), F_f,dyn = F_f + (h/E) z_AL P g, "
          "F_r,dyn = F_r − (h/E) z_AL P g.\n\n"
       << "| quantity | value |\n|---|---|\n"
       << "| front axle: torque per wheel, z_m, k_f | " << FormatFixed(a.torque_front, 1)
       << " N·m, " << FormatFixed(a.z_front, 4) << ", " << FormatFixed(a.k_front, 4) << " |\n"
       << "| rear axle: torque per wheel, z_m, k_r | " << FormatFixed(a.torque_rear, 1) << " N·m, "
       << FormatFixed(a.z_rear, 4) << ", " << FormatFixed(a.k_rear, 4) << " |\n";
  } else {
    md << "- The quarter car has one wheel and no other axle: k = z_m.\n\n"
       << "| quantity | value |\n|---|---|\n"
       << "| wheel: torque, z_m = k | " << FormatFixed(a.torque_front, 1) << " N·m, "
       << FormatFixed(a.z_front, 4) << " |\n";
  }
  md << "| surface μmax at the start (the true k) | " << FormatFixed(a.mu_max, 4) << " |\n";
  // A controller whose run failed has no values (NaN).
  const auto at = [](const std::map<std::string, double>& m, const std::string& c) {
    const auto it = m.find(c);
    return it == m.end() ? kNaN : it->second;
  };
  for (const std::string& c : controllers) {
    md << "| " << c << ": z_AL, k_M, ε | " << FormatFixed(at(a.z_al, c), 4) << ", "
       << FormatFixed(at(a.k_m, c), 4) << ", " << FormatFixed(at(a.epsilon, c), 4) << " |\n";
    if (car) {
      md << "| " << c << ": ε without the rolling-resistance terms (for information) | "
         << FormatFixed(at(a.epsilon_free, c), 4) << " |\n";
    }
  }
  md << "\n";
}

// report.md's run table: each controller's comparison metrics (sim/metrics.h), distance,
// slip RMS, brake cycles and valve activity among them, side by side.
void RunMetricsMarkdown(std::ostream& md,
                        const std::vector<std::pair<std::string, const RunResult*>>& runs,
                        bool car) {
  if (runs.empty()) return;
  md << "| run |";
  std::string rule = "|---|";
  for (const MetricDef& m : Metrics()) {
    if (!(m.uses & kInComparison) || !Reports(m, car)) continue;
    md << " " << m.label << " |";  // MetricText carries the unit
    rule += "---|";
  }
  md << "\n" << rule << "\n";
  for (const auto& [label, run] : runs) {
    md << "| " << label << " |";
    for (const MetricDef& m : Metrics()) {
      if (!(m.uses & kInComparison) || !Reports(m, car)) continue;
      md << " " << MetricText(m, run->summary) << " |";
    }
    md << "\n";
  }
  md << "\n";
}

// report.md's strategy table: each run's stop, heading, yaw and offset.
void StrategyMarkdown(std::ostream& md,
                      const std::vector<std::pair<std::string, const RunResult*>>& runs) {
  md << "Axle strategies: the test's own runs, and the other strategies beside them (not judged; "
        "docs/design.md §10):\n\n"
     << "| run | stopping distance [m] | heading change [°] | max yaw rate [°/s] | max \\|y\\| [m] "
        "| a wheel locked |\n|---|---|---|---|---|---|\n";
  for (const auto& [label, run] : runs) {
    const RunSummary& r = run->summary;
    md << "| " << label << " | " << FormatFixed(r.stopping_distance_m, 2)
       << (r.stopped ? "" : " (not stopped)") << " | " << FormatFixed(r.heading_change_deg, 1)
       << " | " << FormatFixed(r.max_yaw_rate_degps, 1) << " | "
       << FormatFixed(MaxAbsLateralOffset(run->trace), 2) << " | "
       << (r.wheel_locked ? "yes" : "no") << " |\n";
  }
  md << "\n";
}

// report.md's sine-with-dwell section of one test: A, every run of every series, and the
// verdicts without ESC (not judged).
void SineWithDwellMarkdown(std::ostream& md, const SineWithDwellResult& w, const RegtestCase& t,
                           const std::vector<std::string>& controllers) {
  const SineWithDwellProcedure& p = t.sine_with_dwell;
  md << "Sine with dwell (FMVSS 126 S7.6, S7.9 and S5.2, **paraphrased** here and in "
        "docs/design.md §11): A is the steering-wheel angle at "
     << FormatFixed(p.sis_target_g, 2) << " g on the line fitted to slowly increasing steers at "
     << FormatFixed(p.sis_rate_degps, 1) << "°/s from " << FormatFixed(p.speed_kmh, 0)
     << " km/h; the series coasts from the same speed through a " << FormatFixed(p.frequency_hz, 2)
     << " Hz sine with a " << FormatFixed(p.dwell_s, 2) << " s dwell, in both directions, from "
     << FormatFixed(p.first_a, 1) << " A in steps of " << FormatFixed(p.step_a, 1)
     << " A to the greater of " << FormatFixed(p.last_a, 1) << " A and "
     << FormatFixed(p.min_last_deg, 0) << "° (" << FormatFixed(p.max_deg, 0) << "° at most).\n\n"
     << "| quantity | value |\n|---|---|\n"
     << "| A, to the left and to the right [°] | " << FormatFixed(w.a_left_deg, 1) << ", "
     << FormatFixed(w.a_right_deg, 1) << " |\n"
     << "| A, their mean [°] | " << FormatFixed(w.a_deg, 1) << " |\n\n";
  if (!w.sis_error.empty()) md << "No A: " << w.sis_error << "\n\n";
  auto series = [&](const std::string& label, const SineWithDwellSeries& s) {
    md << "**" << label << "**";
    if (!s.error.empty()) md << " (run error: " << s.error << ")";
    md << ":";
    for (const RegtestCheck& k : SineWithDwellChecks(s.runs, w.a_deg, p)) {
      md << " " << k.criterion << " " << (k.pass ? "PASS" : "**FAIL**") << " " << k.measured << " ("
         << k.limit << ");";
    }
    md << "\n\n| amplitude [°] | direction | peak yaw rate [°/s] | ratio at COS + 1 s | ratio at "
          "COS + 1.75 s | displacement [m] | pass |\n|---|---|---|---|---|---|---|\n";
    for (const SineWithDwellRun& r : s.runs) {
      md << "| " << FormatFixed(r.amplitude_deg, 1) << " | " << (r.direction > 0 ? "left" : "right")
         << " | " << FormatFixed(r.peak_yaw_rate_degps, 1) << " | " << FormatFixed(r.ratio_1s, 3)
         << " | " << FormatFixed(r.ratio_1_75s, 3) << " | " << FormatFixed(r.displacement_m, 2)
         << (r.displacement_judged ? "" : " (not judged)") << " | " << (r.pass ? "yes" : "**no**")
         << " |\n";
    }
    md << "\n";
  };
  for (size_t c = 0; c < w.on.size(); ++c)
    series(controllers[c] + ", ESC as the scene has it", w.on[c]);
  for (size_t c = 0; c < w.off.size(); ++c) {
    series(controllers[c] + ", ESC off (not judged)", w.off[c]);
  }
}

// report.md's step-steer section of one test: the amplitude and each run's response.
void StepSteerMarkdown(std::ostream& md, const StepSteerResult& w, const RegtestCase& t,
                       const std::vector<std::string>& controllers) {
  const StepSteerProcedure& p = t.step_steer;
  md << "Step steer (ISO 7401, **paraphrased** here and in docs/design.md §11): at "
     << FormatFixed(p.speed_kmh, 0) << " km/h the steering wheel steps over "
     << FormatFixed(p.steer_time_s, 2) << " s to the angle that slowly increasing steers read at "
     << FormatFixed(p.lateral_accel_mps2, 1) << " m/s², " << FormatFixed(w.amplitude_deg, 1)
     << "°, and holds it " << FormatFixed(p.hold_s, 1)
     << " s; times from 50 % of the steering input, the steady state the last "
     << FormatFixed(p.steady_window_s, 1) << " s.\n\n";
  if (!w.error.empty()) md << "Error: " << w.error << "\n\n";
  md << "| run | steady yaw rate [°/s] | steady a_y [m/s²] | yaw-rate response time [s] | "
        "peak time [s] | overshoot [%] | a_y response time [s] |\n"
        "|---|---|---|---|---|---|---|\n";
  for (size_t c = 0; c < w.per_controller.size(); ++c) {
    for (size_t k = 0; k < w.per_controller[c].size(); ++k) {
      const StepSteerResponse& r = w.per_controller[c][k];
      md << "| " << controllers[c] << ", " << (k == 0 ? "left" : "right") << " | "
         << FormatFixed(r.steady_yaw_rate_degps, 2) << " | "
         << FormatFixed(r.steady_lateral_accel_mps2, 2) << " | "
         << FormatFixed(r.yaw_rate_response_time_s, 3) << " | "
         << FormatFixed(r.yaw_rate_peak_time_s, 3) << " | "
         << FormatFixed(r.yaw_rate_overshoot_pct, 1) << " | "
         << FormatFixed(r.lateral_accel_response_time_s, 3) << " |\n";
    }
  }
  md << "\n";
}

// ---- the command -----------------------------------------------------------------------------

// The test folders an earlier regtest left in `dir` (the tests its results.csv lists) that this
// suite does not have: removed, so the folder holds this run's tests only. Only names a suite
// allows (a-z, 0-9, _ and -) are touched, so nothing outside `dir` is.
void RemoveOldTestFolders(const fs::path& dir, const RegtestSuite& suite) {
  std::ifstream in(dir / "results.csv");
  std::string line;
  if (!std::getline(in, line) || line.rfind("test,", 0) != 0) return;
  while (std::getline(in, line)) {
    const std::string name = line.substr(0, line.find(','));
    if (name.empty() ||
        name.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789_-") != std::string::npos) {
      continue;
    }
    const bool current = std::any_of(suite.tests.begin(), suite.tests.end(),
                                     [&](const RegtestCase& t) { return t.name == name; });
    std::error_code ec;
    if (!current && fs::is_directory(dir / name, ec)) fs::remove_all(dir / name, ec);
  }
}

// The strategy runs beside the judged ones (after them in Regtest::runs), for figures and a
// table.
struct StrategyRun {
  size_t test, controller;
  std::string strategy;
};

// One test's verdict for one controller.
struct Row {
  size_t test, controller;
  std::vector<RegtestCheck> checks;
  std::string error;  // the run failed: every check fails with "run error"
};

// What one `brakelab regtest` builds, runs and judges, handed from each stage to the next:
// PlanRegtest, RunRegtest, RunAxleSearches, JudgeRegtest, then the outputs.
struct Regtest {
  std::vector<std::string> controllers;  // compare's names
  std::vector<std::string> folders;      // each controller's run folder
  RegtestSuite suite;
  std::vector<Scene> bases;  // per test, the plant chosen
  std::vector<Scene> runs;   // test-major, controller-minor, then the strategy runs
  std::vector<StrategyRun> strategy_runs;
  std::vector<RunResult> results;                    // per run of `runs`
  std::vector<std::optional<std::string>> failures;  // per run of `runs`
  std::map<size_t, std::string> search_failures;     // per adhesion test: its axle run's error
  std::map<size_t, AdhesionResult> adhesion;
  std::vector<AxleSearch> searches;
  std::map<size_t, SineWithDwellResult> sine_with_dwell;  // per sine-with-dwell test
  std::map<size_t, StepSteerResult> step_steer;           // per step-steer test
  std::vector<Row> rows;                                  // test-major, controller-minor
  bool all_pass = true;
};

// Reads the suite and builds and validates every scene of every test and controller before
// anything runs. False (the message on `err`) for bad input.
bool PlanRegtest(const RegtestOptions& opts, Regtest& rt, std::ostream& err) {
  std::optional<PlantKind> plant;
  if (!ParsePlantFlag(opts.plant, plant, err)) return false;
  rt.controllers = opts.controllers.empty() ? std::vector<std::string>{"ndo"} : opts.controllers;
  const std::vector<std::string>& controllers = rt.controllers;
  // compare's names, plug-in paths included; each run's folder is derived from its name.
  const auto folder_names = RunFolders(controllers, err);
  if (!folder_names) return false;
  rt.folders = *folder_names;
  RegtestSuite& suite = rt.suite;
  const std::string suite_path = ResolveSuitePath(opts.suite);
  if (std::error_code ec; !fs::is_regular_file(suite_path, ec)) {
    err << "error: suite '" << opts.suite << "': no such file, and no scenes/regtests/"
        << opts.suite << ".toml here or beside the executable\n";
    return false;
  }
  try {
    suite = LoadRegtestSuite(suite_path);
  } catch (const SceneError& e) {
    err << "error: " << e.what() << "\n";
    return false;
  }

  // Every scene of every test and controller, built and validated before anything runs.
  std::vector<Scene>& bases = rt.bases;
  std::vector<Scene>& runs = rt.runs;
  for (const RegtestCase& t : suite.tests) {
    Scene base;
    try {
      base = LoadScene(t.scene_path, t.overrides);
    } catch (const SceneError& e) {
      err << "error: " << t.name << ": " << e.what() << "\n";
      return false;
    }
    if (plant) base.plant = *plant;
    const auto variants = ControllerVariants(AbsStopScene(base, t), controllers, err);
    if (!variants) return false;
    bases.push_back(base);
    runs.insert(runs.end(), variants->begin(), variants->end());
  }
  std::vector<StrategyRun>& strategy_runs = rt.strategy_runs;
  for (size_t i = 0; i < suite.tests.size(); ++i) {
    const RegtestCase& t = suite.tests[i];
    for (const std::string& strategy : t.strategies) {
      std::vector<std::string> overrides = t.overrides;
      overrides.push_back("abs.strategy=\"" + strategy + "\"");
      Scene base;
      try {
        base = LoadScene(t.scene_path, overrides);
      } catch (const SceneError& e) {
        err << "error: " << t.name << ": " << e.what() << "\n";
        return false;
      }
      base.plant = bases[i].plant;
      const auto variants = ControllerVariants(AbsStopScene(base, t), controllers, err);
      if (!variants) return false;
      for (size_t c = 0; c < variants->size(); ++c) {
        strategy_runs.push_back({i, c, strategy});
        runs.push_back((*variants)[c]);
      }
    }
  }
  return true;
}

// Every judged and strategy run, each failure reported on `err` and kept. Throws what the runs'
// workers throw.
void RunRegtest(Regtest& rt, int jobs, std::ostream& err) {
  const std::vector<std::string>& controllers = rt.controllers;
  const RegtestSuite& suite = rt.suite;
  const size_t nc = controllers.size();
  const size_t judged = suite.tests.size() * nc;
  const std::vector<Scene>& runs = rt.runs;
  const std::vector<StrategyRun>& strategy_runs = rt.strategy_runs;
  auto& failures = rt.failures;
  rt.results = RunScenesKeepGoing(runs, jobs, failures);
  for (size_t k = 0; k < runs.size(); ++k) {
    if (!failures[k]) continue;
    const std::string which = k < judged ? suite.tests[k / nc].name + ", " + controllers[k % nc]
                                         : suite.tests[strategy_runs[k - judged].test].name + ", " +
                                               controllers[strategy_runs[k - judged].controller] +
                                               ", " + strategy_runs[k - judged].strategy;
    err << "error: run failed: " << which << ": " << *failures[k] << "\n";
  }
}

// The single-axle stops of every adhesion test (Annex 6's reference k), bisected on the brake
// torque. Throws what the runs' workers throw.
void RunAxleSearches(Regtest& rt, int jobs, std::ostream& err) {
  const RegtestSuite& suite = rt.suite;
  const std::vector<Scene>& bases = rt.bases;
  auto& adhesion = rt.adhesion;
  auto& searches = rt.searches;
  auto& search_failures = rt.search_failures;
  // The single-axle searches of every adhesion test advance together, one round at a time.
  for (size_t i = 0; i < suite.tests.size(); ++i) {
    if (suite.tests[i].procedure != RegtestProcedure::kAdhesionUtilisation) continue;
    adhesion[i] = {};
    for (int axle = 0; axle < (bases[i].is_car() ? 2 : 1); ++axle) {
      AxleSearch s;
      s.test = i;
      s.axle = axle;
      s.max_torque_nm = bases[i].brake.max_torque_nm;
      s.hi = 2.0 * s.max_torque_nm;
      searches.push_back(std::move(s));
    }
  }
  for (;;) {
    std::vector<size_t> active;
    std::vector<Scene> round;
    for (size_t k = 0; k < searches.size(); ++k) {
      if (searches[k].done) continue;
      active.push_back(k);
      const AxleSearch& s = searches[k];
      round.push_back(AxleStopScene(bases[s.test], suite.tests[s.test], s.axle, s.Candidate()));
    }
    if (active.empty()) break;
    std::vector<std::optional<std::string>> round_failures;
    std::vector<RunResult> got = RunScenesKeepGoing(round, jobs, round_failures);
    for (size_t j = 0; j < active.size(); ++j) {
      AxleSearch& s = searches[active[j]];
      const AdhesionProcedure& a = suite.tests[s.test].adhesion;
      const double torque = s.Candidate();
      ++s.rounds;
      if (round_failures[j]) {
        // No reference k without this axle's stop: the test fails for every controller.
        const std::string axle =
            bases[s.test].is_car() ? (s.axle == 0 ? "axle_front" : "axle_rear") : "wheel";
        search_failures[s.test] = "the " + axle + " stop without ABS at " + FormatFixed(torque, 1) +
                                  " N·m: " + *round_failures[j];
        err << "error: run failed: " << suite.tests[s.test].name << ", " << search_failures[s.test]
            << "\n";
        s.done = true;
        continue;
      }
      if (AxleLocked(got[j].summary, s.axle)) {
        s.hi = torque;
      } else {
        s.lo = torque;
        s.found_unlocked = true;
        const double z = RunBrakingRate(got[j], a.axle_from_kmh, a.axle_to_kmh, a.axle_constant_s);
        if (std::isfinite(z) && !(z <= s.best_z)) {
          s.best_z = z;
          s.best_torque_nm = torque;
          s.best = std::move(got[j]);
          s.best_scene = round[j];
        }
      }
      s.done = s.rounds >= 30 || s.lo >= s.max_torque_nm ||
               (s.found_unlocked && s.hi - s.lo <= a.torque_resolution * s.lo);
    }
  }
  for (const AxleSearch& s : searches) {
    AdhesionResult& a = adhesion[s.test];
    (s.axle == 0 ? a.z_front : a.z_rear) = s.best_z;
    (s.axle == 0 ? a.torque_front : a.torque_rear) = s.best_torque_nm;
  }
}

// A test's slowly increasing steers to the left and the right: the steering-wheel angle each
// reads at its target (SteerReadingOf), or why it has none.
struct SteerReading {
  double left_deg = kNaN, right_deg = kNaN;
  std::string error;
  double mean_deg() const { return 0.5 * (left_deg + right_deg); }
};

// The readings of every test of `procedure`, the runs shared out over `jobs`.
std::map<size_t, SteerReading> ReadSlowlyIncreasingSteers(const Regtest& rt,
                                                          RegtestProcedure procedure, int jobs) {
  const RegtestSuite& suite = rt.suite;
  const size_t nc = rt.controllers.size();
  std::vector<size_t> tests;
  std::vector<Scene> sis;
  for (size_t i = 0; i < suite.tests.size(); ++i) {
    if (suite.tests[i].procedure != procedure) continue;
    tests.push_back(i);
    for (const int dir : {1, -1}) {
      sis.push_back(SlowlyIncreasingSteerScene(rt.runs[i * nc], suite.tests[i], dir));
    }
  }
  std::map<size_t, SteerReading> out;
  if (tests.empty()) return out;
  std::vector<std::optional<std::string>> failures;
  const std::vector<RunResult> runs = RunScenesKeepGoing(sis, jobs, failures);
  for (size_t k = 0; k < tests.size(); ++k) {
    SteerReading& r = out[tests[k]];
    double a[2] = {kNaN, kNaN};
    for (int d = 0; d < 2; ++d) {
      const Scene& s = sis[2 * k + d];
      if (failures[2 * k + d]) {
        r.error = "the slowly increasing steer: " + *failures[2 * k + d];
        continue;
      }
      const SineWithDwellProcedure p = SteerReadingOf(suite.tests[tests[k]], s.car.gravity_mps2);
      a[d] =
          SteeringAmplitudeAtTarget(runs[2 * k + d].trace, s.steering.ratio, s.car.gravity_mps2, p);
      if (!std::isfinite(a[d]) && r.error.empty()) {
        r.error = "the slowly increasing steer never reached " + FormatFixed(p.sis_fit_max_g, 2) +
                  " g through its window";
      }
    }
    r.left_deg = a[0];
    r.right_deg = a[1];
  }
  return out;
}

// Every sine-with-dwell test's slowly increasing steers, then its series for every controller
// (docs/design.md §11, "Sine with dwell"). Throws what the runs' workers throw.
void RunSineWithDwellTests(Regtest& rt, int jobs, std::ostream& err) {
  const RegtestSuite& suite = rt.suite;
  const size_t nc = rt.controllers.size();
  // The series' traces are read at 10 ms: the criteria interpolate between rows, and 200 runs at
  // 1 ms would hold half a gigabyte of rows.
  constexpr double kSeriesOutputS = 0.01;
  const std::map<size_t, SteerReading> readings =
      ReadSlowlyIncreasingSteers(rt, RegtestProcedure::kSineWithDwell, jobs);
  if (readings.empty()) return;
  // The series: test, controller, ESC on then off, amplitude, direction.
  struct Planned {
    size_t test, controller;
    bool off;
    double amplitude_deg;
    int direction;
  };
  std::vector<Planned> plan;
  std::vector<Scene> scenes;
  for (const auto& [i, reading] : readings) {
    const RegtestCase& t = suite.tests[i];
    SineWithDwellResult& r = rt.sine_with_dwell[i];
    r.on.resize(nc);
    r.off.resize(t.esc_off ? nc : 0);
    r.a_left_deg = reading.left_deg;
    r.a_right_deg = reading.right_deg;
    r.a_deg = reading.mean_deg();  // S7.6: the mean of both directions
    if (!std::isfinite(r.a_deg)) {
      r.sis_error = reading.error;
      err << "error: " << t.name << ": no A: " << r.sis_error << "\n";
      continue;
    }
    for (size_t c = 0; c < nc; ++c) {
      for (const bool off : {false, true}) {
        if (off && !t.esc_off) continue;
        Scene base = rt.runs[i * nc + c];
        if (off) base.esc.enabled = false;
        base.run.output_period_s = std::max(base.run.output_period_s, kSeriesOutputS);
        for (const double amp : SineWithDwellAmplitudes(r.a_deg, t.sine_with_dwell)) {
          for (const int dir : {1, -1}) {
            plan.push_back({i, c, off, amp, dir});
            scenes.push_back(SineWithDwellScene(base, t, amp, dir));
          }
        }
      }
      if (t.esc_off) {
        Scene off = rt.runs[i * nc + c];
        off.esc.enabled = false;
        r.off_scenes.push_back(off);
      }
    }
  }
  std::vector<std::optional<std::string>> failures;
  std::vector<RunResult> got = RunScenesKeepGoing(scenes, jobs, failures);
  for (size_t k = 0; k < plan.size(); ++k) {
    const Planned& q = plan[k];
    SineWithDwellResult& r = rt.sine_with_dwell[q.test];
    SineWithDwellSeries& series = q.off ? r.off[q.controller] : r.on[q.controller];
    if (failures[k]) {
      if (series.error.empty()) {
        series.error =
            "the sine with dwell at " + FormatFixed(q.amplitude_deg, 1) + "°: " + *failures[k];
        err << "error: run failed: " << suite.tests[q.test].name << ", "
            << rt.controllers[q.controller] << ": " << series.error << "\n";
      }
      continue;
    }
    const Scene& s = scenes[k];
    series.runs.push_back(EvaluateSineWithDwellRun(
        got[k].trace, s.steering.start_s, SineWithDwellEnd(s.steering), q.amplitude_deg,
        q.direction, r.a_deg, suite.tests[q.test].sine_with_dwell));
    got[k] = RunResult{};  // only its numbers are kept
  }
  // The tests' own scenes without ESC, for the figures beside the judged runs.
  std::vector<Scene> offs;
  std::vector<size_t> off_tests;
  for (auto& [i, r] : rt.sine_with_dwell) {
    for (const Scene& s : r.off_scenes) {
      offs.push_back(s);
      off_tests.push_back(i);
    }
  }
  std::vector<std::optional<std::string>> off_failures;
  std::vector<RunResult> off_runs = RunScenesKeepGoing(offs, jobs, off_failures);
  for (size_t k = 0; k < offs.size(); ++k) {
    auto& v = rt.sine_with_dwell[off_tests[k]].off_runs;
    if (off_failures[k]) {
      v.emplace_back();
    } else {
      v.emplace_back(std::move(off_runs[k]));
    }
  }
}

// Every step-steer test (ISO 7401): the amplitude from slowly increasing steers, then a step to
// each side for every controller. Throws what the runs' workers throw.
void RunStepSteerTests(Regtest& rt, int jobs, std::ostream& err) {
  const RegtestSuite& suite = rt.suite;
  const size_t nc = rt.controllers.size();
  const std::map<size_t, SteerReading> readings =
      ReadSlowlyIncreasingSteers(rt, RegtestProcedure::kStepSteer, jobs);
  struct Planned {
    size_t test, controller;
    int slot;  // 0 the step to the left, 1 to the right
  };
  std::vector<Planned> plan;
  std::vector<Scene> scenes;
  for (const auto& [i, reading] : readings) {
    const RegtestCase& t = suite.tests[i];
    StepSteerResult& r = rt.step_steer[i];
    r.amplitude_deg = reading.mean_deg();
    // A step that fails keeps its slot, unmeasured (NaN): the checks then fail on it.
    r.per_controller.assign(nc, std::vector<StepSteerResponse>(2));
    if (!std::isfinite(r.amplitude_deg)) {
      r.error = reading.error;
      err << "error: " << t.name << ": no step amplitude: " << r.error << "\n";
      continue;
    }
    for (size_t c = 0; c < nc; ++c) {
      for (const int slot : {0, 1}) {
        plan.push_back({i, c, slot});
        scenes.push_back(StepSteerScene(rt.runs[i * nc + c], t, r.amplitude_deg, 1 - 2 * slot));
      }
    }
  }
  std::vector<std::optional<std::string>> failures;
  const std::vector<RunResult> got = RunScenesKeepGoing(scenes, jobs, failures);
  for (size_t k = 0; k < plan.size(); ++k) {
    const Planned& q = plan[k];
    StepSteerResult& r = rt.step_steer[q.test];
    if (failures[k]) {
      if (r.error.empty()) r.error = "the step steer: " + *failures[k];
      continue;
    }
    r.per_controller[q.controller][q.slot] =
        EvaluateStepSteer(got[k].trace, scenes[k].steering.start_s, suite.tests[q.test].step_steer);
  }
}

// Every test's verdict for every controller (regulation/criteria.h), the adhesion procedure's
// coefficients with them.
void JudgeRegtest(Regtest& rt) {
  const std::vector<std::string>& controllers = rt.controllers;
  const RegtestSuite& suite = rt.suite;
  const size_t nc = controllers.size();
  const std::vector<Scene>& bases = rt.bases;
  const std::vector<RunResult>& results = rt.results;
  const auto& failures = rt.failures;
  auto& search_failures = rt.search_failures;
  auto& adhesion = rt.adhesion;
  std::vector<Row>& rows = rt.rows;
  bool& all_pass = rt.all_pass;
  for (size_t i = 0; i < suite.tests.size(); ++i) {
    const RegtestCase& t = suite.tests[i];
    const bool car = bases[i].is_car();
    if (auto it = adhesion.find(i); it != adhesion.end()) {
      AdhesionResult& a = it->second;
      try {
        a.mu_max = BuildRoad(bases[i]).TireAt(0.0, 0.0).MuMax();
      } catch (const std::exception&) {
        a.mu_max = kNaN;
      }
      if (car) {
        const AxleLoads l = LoadsOf(bases[i]);
        a.k_front = FrontAxleAdhesion(a.z_front, l, t.adhesion.front_braked_resistance);
        a.k_rear = RearAxleAdhesion(a.z_rear, l, t.adhesion.rear_braked_resistance);
        a.k_front_free = FrontAxleAdhesion(a.z_front, l, 0.0);
        a.k_rear_free = RearAxleAdhesion(a.z_rear, l, 0.0);
      } else {
        a.k_front = a.k_front_free = a.z_front;  // one wheel, no other axle: k = z_m
      }
    }
    for (size_t c = 0; c < nc; ++c) {
      const RunResult& r = results[i * nc + c];
      const std::optional<std::string>& failed = failures[i * nc + c];
      if (failed || search_failures.count(i)) {
        Row row{i, c,
                t.procedure == RegtestProcedure::kSineWithDwell
                    ? SineWithDwellChecks({}, kNaN, t.sine_with_dwell)
                : t.procedure == RegtestProcedure::kStepSteer
                    ? StepSteerChecks({}, t.step_criteria)
                    : EvaluateCriteria(t.criteria, RegtestMeasurement{}),
                failed ? *failed : search_failures[i]};
        for (RegtestCheck& k : row.checks) {
          k.measured = "run error";
          k.measured_value = kNaN;
          k.pass = false;
        }
        all_pass = false;
        rows.push_back(std::move(row));
        continue;
      }
      if (const auto it = rt.step_steer.find(i); it != rt.step_steer.end()) {
        const StepSteerResult& w = it->second;
        Row row{i, c, StepSteerChecks(w.per_controller[c], t.step_criteria), w.error};
        for (RegtestCheck& k : row.checks) {
          if (!w.error.empty()) k.pass = false;
          all_pass = all_pass && k.pass;
        }
        rows.push_back(std::move(row));
        continue;
      }
      if (const auto it = rt.sine_with_dwell.find(i); it != rt.sine_with_dwell.end()) {
        const SineWithDwellResult& w = it->second;
        const std::string& error = !w.sis_error.empty() ? w.sis_error : w.on[c].error;
        Row row{i, c, SineWithDwellChecks(w.on[c].runs, w.a_deg, t.sine_with_dwell), error};
        for (RegtestCheck& k : row.checks) {
          if (!error.empty()) k.pass = false;
          all_pass = all_pass && k.pass;
        }
        rows.push_back(std::move(row));
        continue;
      }
      RegtestMeasurement m;
      m.stopped = r.summary.stopped;
      m.stopping_distance_m = r.summary.stopping_distance_m;
      m.max_abs_lateral_offset_m = MaxAbsLateralOffset(r.trace);
      if (car) {
        m.end_reason = r.summary.end_reason;
        for (const WheelSummary& w : r.summary.wheels) {
          m.wheel_locked.emplace_back(w.name, w.locked);
          m.air_time_s.emplace_back(w.name, w.air_time_s);
        }
      } else {
        m.wheel_locked.emplace_back("wheel", r.summary.wheel_locked);
      }
      m.adhesion_utilisation = kNaN;
      if (auto it = adhesion.find(i); it != adhesion.end()) {
        AdhesionResult& a = it->second;
        const AdhesionProcedure& p = t.adhesion;
        const double z_al = RunBrakingRate(r, p.abs_from_kmh, p.abs_to_kmh, p.abs_constant_s);
        const double k_m =
            car ? WeightedAdhesion(a.k_front, a.k_rear, z_al, LoadsOf(bases[i])) : a.k_front;
        a.z_al[controllers[c]] = z_al;
        a.k_m[controllers[c]] = k_m;
        a.epsilon[controllers[c]] = m.adhesion_utilisation = z_al / k_m;
        a.epsilon_free[controllers[c]] =
            z_al / (car ? WeightedAdhesion(a.k_front_free, a.k_rear_free, z_al, LoadsOf(bases[i]))
                        : a.k_front_free);
      }
      Row row{i, c, EvaluateCriteria(t.criteria, m), ""};
      for (const RegtestCheck& k : row.checks) all_pass = all_pass && k.pass;
      rows.push_back(std::move(row));
    }
  }
}

// Each test's folder: its runs' outputs, the best single-axle stops and the figures' sources
// (rendered when `render_figures`; the first problem in `figure_problem`). Returns each test's
// figure names.
std::map<size_t, std::vector<std::string>> WriteTestFolders(const Regtest& rt, const fs::path& dir,
                                                            bool render_figures,
                                                            std::string& figure_problem) {
  const std::vector<std::string>& controllers = rt.controllers;
  const RegtestSuite& suite = rt.suite;
  const size_t nc = controllers.size();
  const size_t judged = suite.tests.size() * nc;
  const std::vector<std::string>& folders = rt.folders;
  const std::vector<Scene>& bases = rt.bases;
  const std::vector<Scene>& runs = rt.runs;
  const std::vector<RunResult>& results = rt.results;
  const auto& failures = rt.failures;
  const auto& strategy_runs = rt.strategy_runs;
  const auto& searches = rt.searches;
  std::map<size_t, std::vector<std::string>> figures;
  RemoveOldTestFolders(dir, suite);
  for (size_t i = 0; i < suite.tests.size(); ++i) {
    const fs::path tdir = dir / suite.tests[i].name;
    fs::remove_all(tdir);  // an earlier regtest's runs of this test, other controllers' too
    fs::create_directories(tdir);
    std::vector<NamedRun> named;
    for (size_t c = 0; c < nc; ++c) {
      if (failures[i * nc + c]) continue;
      WriteRunOutputs(tdir / folders[c], results[i * nc + c], runs[i * nc + c]);
      named.push_back({folders[c], &results[i * nc + c], bases[i].wheel_radius_m()});
    }
    for (size_t k = 0; k < strategy_runs.size(); ++k) {
      const StrategyRun& sr = strategy_runs[k];
      if (sr.test != i || failures[judged + k]) continue;
      const std::string label = folders[sr.controller] + "_" + sr.strategy;
      WriteRunOutputs(tdir / label, results[judged + k], runs[judged + k]);
      named.push_back({label, &results[judged + k], bases[i].wheel_radius_m()});
    }
    if (const auto it = rt.sine_with_dwell.find(i); it != rt.sine_with_dwell.end()) {
      const SineWithDwellResult& w = it->second;
      for (size_t c = 0; c < w.off_runs.size(); ++c) {
        if (!w.off_runs[c]) continue;
        const std::string label = folders[c] + "_esc_off";
        WriteRunOutputs(tdir / label, *w.off_runs[c], w.off_scenes[c]);
        named.push_back({label, &*w.off_runs[c], bases[i].wheel_radius_m()});
      }
    }
    for (const AxleSearch& s : searches) {
      if (s.test != i || !std::isfinite(s.best_z)) continue;
      WriteRunOutputs(tdir / (bases[i].is_car() ? (s.axle == 0 ? "axle_front" : "axle_rear")
                                                : "wheel_unlocked"),
                      s.best, s.best_scene);
    }
    const std::string title = suite.tests[i].name + ", " + PlantName(bases[i].plant) + " plant";
    std::vector<std::string> names = bases[i].is_car() ? WriteCarFigureSources(tdir, named, title)
                                                       : WriteFigureSources(tdir, named, title);
    for (const std::string& n : WriteEstimateFigureSources(tdir, named, title)) {
      names.push_back(n);
    }
    if (render_figures && figure_problem.empty()) figure_problem = RenderFigures(tdir, names);
    figures[i] = names;
  }

  return figures;
}

// results.csv: a line per test, controller and criterion.
std::string ResultsCsv(const Regtest& rt) {
  const std::vector<std::string>& controllers = rt.controllers;
  const RegtestSuite& suite = rt.suite;
  const std::vector<Row>& rows = rt.rows;
  std::ostringstream csv;
  // measured_value and limit_value come last, so a reader of the older columns reads on.
  csv << "test,procedure,controller,criterion,measured,limit,pass,measured_value,limit_value\n";
  for (const Row& row : rows) {
    const RegtestCase& t = suite.tests[row.test];
    for (const RegtestCheck& k : row.checks) {
      csv << CsvField(t.name) << "," << kRegtestProcedureNames[static_cast<int>(t.procedure)] << ","
          << CsvField(controllers[row.controller]) << "," << k.criterion << ","
          << CsvField(row.error.empty() ? k.measured : k.measured + ": " + row.error) << ","
          << CsvField(k.limit) << "," << (k.pass ? "true" : "false") << ","
          << FormatDouble(k.measured_value) << "," << FormatDouble(k.limit_value) << "\n";
    }
  }

  return csv.str();
}

// The verdicts as a table, a line per test and criterion and a column per controller: as text
// for stdout and as markdown for report.md.
void VerdictTables(const Regtest& rt, std::string& text, std::string& markdown) {
  const std::vector<std::string>& controllers = rt.controllers;
  const RegtestSuite& suite = rt.suite;
  const size_t nc = controllers.size();
  const std::vector<Row>& rows = rt.rows;
  // The table: one line per test and criterion, a column per controller.
  std::ostringstream table;
  table << Pad("test", 26) << Pad("criterion", 26);
  for (const std::string& c : controllers) table << Pad(c, 28);
  table << "\n";
  std::ostringstream md_table;
  md_table << "| test | criterion |";
  for (const std::string& c : controllers) md_table << " " << c << " |";
  md_table << "\n|---|---|";
  for (size_t c = 0; c < nc; ++c) md_table << "---|";
  md_table << "\n";
  for (size_t i = 0; i < suite.tests.size(); ++i) {
    const size_t nk = rows[i * nc].checks.size();
    for (size_t k = 0; k < nk; ++k) {
      const RegtestCheck& first = rows[i * nc].checks[k];
      table << Pad(k == 0 ? suite.tests[i].name : "", 26) << Pad(first.limit, 26);
      md_table << "| " << (k == 0 ? suite.tests[i].name : "") << " | " << first.limit << " |";
      for (size_t c = 0; c < nc; ++c) {
        const RegtestCheck& check = rows[i * nc + c].checks[k];
        const std::string cell = std::string(check.pass ? "PASS " : "FAIL ") + check.measured;
        table << Pad(cell, 28);
        md_table << " " << (check.pass ? "PASS" : "**FAIL**") << " " << check.measured << " |";
      }
      table << "\n";
      md_table << "\n";
    }
  }

  text = table.str();
  markdown = md_table.str();
}

// report.md: the verdicts, the failed runs, and per test its metrics, adhesion and strategy
// tables and its figures.
std::string ReportMarkdown(const Regtest& rt, const std::string& md_table,
                           const std::map<size_t, std::vector<std::string>>& figures) {
  const std::vector<std::string>& controllers = rt.controllers;
  const RegtestSuite& suite = rt.suite;
  const size_t nc = controllers.size();
  const size_t judged = suite.tests.size() * nc;
  const std::vector<Scene>& bases = rt.bases;
  const std::vector<RunResult>& results = rt.results;
  const auto& failures = rt.failures;
  const auto& strategy_runs = rt.strategy_runs;
  const auto& adhesion = rt.adhesion;
  const std::vector<Row>& rows = rt.rows;
  const bool all_pass = rt.all_pass;
  std::ostringstream md;
  md << "# brakelab regtest: " << fs::path(suite.source).filename().string() << "\n\n";
  if (!suite.description.empty()) md << suite.description << "\n\n";
  md << "Suite `" << suite.source << "`, controllers ";
  for (size_t c = 0; c < nc; ++c) md << (c ? ", " : "") << "`" << controllers[c] << "`";
  md << ". Verdict: **" << (all_pass ? "every test passed" : "a test failed") << "**.\n\n"
     << md_table << "\n";
  for (const Row& row : rows) {
    if (row.error.empty()) continue;
    md << "- **FAILED (run error)** " << suite.tests[row.test].name << ", `"
       << controllers[row.controller] << "`: " << row.error << "\n";
  }
  md << "\n";
  md << "## Tests\n\n";
  for (size_t i = 0; i < suite.tests.size(); ++i) {
    const RegtestCase& t = suite.tests[i];
    md << "### " << t.name << "\n\n";
    if (!t.regulation.empty()) md << t.regulation << "\n\n";
    md << "Scene `" << t.scene_path << "`, " << PlantName(bases[i].plant) << " plant";
    if (!t.overrides.empty()) {
      md << ", with";
      for (const std::string& o : t.overrides) md << " `--set " << o << "`";
    }
    md << ".\n\n";
    {
      std::vector<std::pair<std::string, const RunResult*>> judged_runs;
      for (size_t c = 0; c < nc; ++c) {
        if (!failures[i * nc + c]) judged_runs.emplace_back(controllers[c], &results[i * nc + c]);
      }
      // The handling manoeuvres brake nothing: their runs have no stop to rate.
      if (t.procedure != RegtestProcedure::kSineWithDwell &&
          t.procedure != RegtestProcedure::kStepSteer) {
        RunMetricsMarkdown(md, judged_runs, bases[i].is_car());
      }
    }
    if (auto it = adhesion.find(i); it != adhesion.end()) {
      AdhesionMarkdown(md, it->second, t.adhesion, bases[i].is_car(), controllers);
    }
    if (auto it = rt.sine_with_dwell.find(i); it != rt.sine_with_dwell.end()) {
      SineWithDwellMarkdown(md, it->second, t, controllers);
    }
    if (auto it = rt.step_steer.find(i); it != rt.step_steer.end()) {
      StepSteerMarkdown(md, it->second, t, controllers);
    }
    if (!t.strategies.empty()) {
      std::vector<std::pair<std::string, const RunResult*>> shown;
      for (size_t c = 0; c < nc; ++c) {
        if (failures[i * nc + c]) continue;
        shown.emplace_back(
            controllers[c] + ", " + AxleStrategyName(bases[i].strategy.type) + " (the test's)",
            &results[i * nc + c]);
      }
      for (size_t k = 0; k < strategy_runs.size(); ++k) {
        if (strategy_runs[k].test != i || failures[judged + k]) continue;
        shown.emplace_back(
            controllers[strategy_runs[k].controller] + ", " + strategy_runs[k].strategy,
            &results[judged + k]);
      }
      StrategyMarkdown(md, shown);
    }
    for (const std::string& f : figures.at(i)) {
      md << "![" << t.name << ": " << f << "](" << t.name << "/" << f << ".png)\n";
    }
    md << "\n";
  }
  return md.str();
}

}  // namespace

int RegtestCommand(const RegtestOptions& opts, std::ostream& out, std::ostream& err) {
  Regtest rt;
  if (!PlanRegtest(opts, rt, err)) return kExitBadInput;
  const auto lock = ClaimOutDir(opts.out_dir, err);
  if (!lock) return kExitBadInput;
  const fs::path dir(opts.out_dir);
  try {
    RunRegtest(rt, opts.jobs, err);
    RunAxleSearches(rt, opts.jobs, err);
    RunSineWithDwellTests(rt, opts.jobs, err);
    RunStepSteerTests(rt, opts.jobs, err);
  } catch (const std::exception& e) {
    err << "error: " << e.what() << "\n";
    return kExitRunFailed;
  }
  JudgeRegtest(rt);

  // Outputs: every run, the figures per test, results.csv and report.md (published last).
  std::string figure_problem;
  try {
    const auto figures = WriteTestFolders(rt, dir, opts.figures, figure_problem);
    std::string table, md_table;
    VerdictTables(rt, table, md_table);
    Publication pub(dir, "report.md");
    pub.Write("results.csv", ResultsCsv(rt));
    pub.Write("report.md", ReportMarkdown(rt, md_table, figures));
    pub.Commit();

    const RegtestSuite& suite = rt.suite;
    const std::vector<std::string>& controllers = rt.controllers;
    const bool all_pass = rt.all_pass;
    out << "suite " << suite.source << "\n" << table;
    for (const Row& row : rt.rows) {
      if (row.error.empty()) continue;
      out << "FAILED (run error): " << suite.tests[row.test].name << ", "
          << controllers[row.controller] << ": " << row.error << "\n";
    }
    for (const auto& [i, w] : rt.sine_with_dwell) {
      for (size_t c = 0; c < w.off.size(); ++c) {
        out << "not judged: " << suite.tests[i].name << ", " << controllers[c] << ", ESC off:";
        for (const RegtestCheck& k :
             SineWithDwellChecks(w.off[c].runs, w.a_deg, suite.tests[i].sine_with_dwell)) {
          out << " " << (k.pass ? "PASS " : "FAIL ") << k.criterion << " " << k.measured << ";";
        }
        out << "\n";
      }
    }
    out << (all_pass ? "every test passed" : "FAILED: a test did not pass") << "\n";
    out << "wrote " << (dir / "report.md").string() << ", results.csv and a trace per run\n";
  } catch (const std::exception& e) {
    err << "error: " << e.what() << "\n";
    return kExitRunFailed;
  }
  if (!figure_problem.empty()) {
    err << "error: figures: " << figure_problem << "\n";
    return kExitRunFailed;
  }
  return rt.all_pass ? kExitOk : kExitRunFailed;
}

}  // namespace brakelab

// A scene's run one control period at a time: the plant, the control loops and the road built
// from the scene, and the core session that steps them (BrakingSession, sim/run.h;
// CarBrakingSession, sim/car_run.h). RunScene (below) steps it with the
// scene's own controller until done; the Python module's Simulation steps it with commands from
// Python (python/README.md, "Controllers in the loop"). Both go through this one construction and
// the same loop, so a Python controller that computes what a built-in one computes gives the
// CLI's run bit for bit.
#ifndef BRAKELAB_CONFIG_SCENE_SESSION_H_
#define BRAKELAB_CONFIG_SCENE_SESSION_H_

#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "brakelab/config/scene.h"
#include "brakelab/controller/basic_controllers.h"
#include "brakelab/controller/brake_controller.h"
#include "brakelab/controller/control_loop.h"
#include "brakelab/sim/car_run.h"
#include "brakelab/sim/run.h"

namespace brakelab {

// Where each wheel's brake command comes from.
enum class CommandSource {
  kScene,     // the scene's controller, one instance per wheel
  kExternal,  // the caller's torques, passed to every Step (ExternalBrake on every wheel)
};

class SceneSession {
 public:
  // Builds the scene's plant, loops and road (ConfigError as RunScene) and the first trace row;
  // the rows go to `sink` if given (RunBraking's contract). The scene is copied.
  explicit SceneSession(const Scene& scene, CommandSource source = CommandSource::kScene,
                        TraceSink* sink = nullptr);
  SceneSession(const SceneSession&) = delete;
  SceneSession& operator=(const SceneSession&) = delete;
  ~SceneSession();

  const Scene& scene() const { return scene_; }
  int wheels() const { return scene_.wheel_count(); }  // fl, fr, rl, rr on the car
  bool done() const;
  double time_s() const;
  // What each wheel's controller is given at the control instant the next Step starts with.
  std::span<const BrakeMeasurement> measurements() const;
  const PlantState& quarter_state() const;  // the plant's true state; the quarter car only
  const CarState& car_state() const;        // ... the car only
  // Σ (λ − λd)² h over the active window so far, summed over the wheels.
  double slip_error_sq_s() const;
  const TraceTable& trace() const;  // the rows so far (only the columns if a sink takes them)

  // One control period with the scene's controllers (CommandSource::kScene).
  void Step();
  // One control period with these commands (CommandSource::kExternal), one per wheel in car
  // order: each the torque demand the wheel's brake actuator follows, as a built-in controller's
  // output is (the actuator's lag and rate limit apply, and on the car then the axle strategy),
  // held for the period. `diagnostics`, empty or one per wheel, are the controller's internal
  // signals for the trace. A command that is not finite or not in [0, brake.max_torque_nm]
  // throws std::invalid_argument naming the wheel, and nothing steps.
  void Step(std::span<const double> torque_nm,
            std::span<const ControllerDiagnostics> diagnostics = {});

  // Once done: the run's result, with the commands the controllers rejected counted into its
  // summary and warned about on stderr (RunScene's). std::logic_error before, or twice.
  RunResult TakeResult();

 private:
  Scene scene_;
  CommandSource source_;
  std::optional<Road> road_;  // built after the plant and loops, as RunScene always did
  std::unique_ptr<Plant> plant_;
  std::unique_ptr<CarPlant> car_plant_;
  std::vector<std::unique_ptr<ControlLoop>> loops_;
  std::vector<ExternalBrake*> external_;  // the loops' controllers under kExternal (not owned)
  std::unique_ptr<BrakingSession> quarter_;
  std::unique_ptr<CarBrakingSession> car_;
};

// Builds the scene's plant, control loop and road, and runs it (throws what RunBraking throws).
// The trace goes to `sink` if given, else into the result (RunBraking, sim/run.h). Every front end
// runs a scene through this: `brakelab run`, compare, sweep, render, regtest and Python.
RunResult RunScene(const Scene& scene, TraceSink* sink = nullptr);

}  // namespace brakelab

#endif  // BRAKELAB_CONFIG_SCENE_SESSION_H_

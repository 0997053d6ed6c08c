#include "brakelab/config/scene_session.h"

#include <cmath>
#include <cstdio>
#include <iostream>
#include <stdexcept>
#include <string>

#include "brakelab/common/text_format.h"
#include "brakelab/config/registry.h"

namespace brakelab {
namespace {

// Counts the commands the run's controllers rejected into its summary and, if there were any,
// warns once with the earliest (controller/README.md, "C plug-ins").
void CountRejectedOutputs(const Scene& scene,
                          const std::vector<std::unique_ptr<ControlLoop>>& loops,
                          RunSummary& summary) {
  RejectedOutputs first;
  long total = 0;
  for (const auto& loop : loops) {
    const RejectedOutputs r = loop->controller().Rejected();
    total += r.count;
    if (r.count > 0 && (first.count == 0 || r.first_t_s < first.first_t_s)) first = r;
  }
  summary.rejected_controller_outputs = total;
  if (total == 0) return;
  const std::string library = PluginLibraryPath(scene);
  char when[64];
  std::snprintf(when, sizeof when, "%.6g", first.first_t_s);
  std::cerr << "warning: controller " << (library.empty() ? "" : "plug-in " + library + " ")
            << "returned " << FormatDouble(first.first_value) << " N·m at t = " << when
            << " s, not a torque in [0, " << FormatDouble(scene.brake.max_torque_nm) << "]; "
            << total << (total == 1 ? " command" : " commands")
            << " rejected, the previous one held\n";
}

// The name a refusal gives a wheel's command: command[fl] on the car, command on the quarter car.
std::string CommandName(const Scene& scene, int wheel) {
  return scene.is_car() ? "command[" + std::string(kCarWheelNames[wheel]) + "]" : "command";
}

}  // namespace

SceneSession::SceneSession(const Scene& scene, CommandSource source, TraceSink* sink)
    : scene_(scene), source_(source) {
  auto controller = [&](int wheel) -> std::unique_ptr<ControlLoop> {
    if (source_ == CommandSource::kScene) return BuildControlLoop(scene_, wheel);
    auto external =
        std::make_unique<ExternalBrake>(BuildControlLoop(scene_, wheel)->controller().IsAbs());
    external_.push_back(external.get());
    return BuildControlLoop(scene_, std::move(external), wheel);
  };
  if (scene_.is_car()) {
    car_plant_ = BuildCarPlant(scene_);
    std::array<ControlLoop*, kCarWheels> loops{};
    for (int i = 0; i < kCarWheels; ++i) {
      loops_.push_back(controller(i));
      loops[i] = loops_.back().get();
    }
    road_.emplace(BuildRoad(scene_));
    car_ = std::make_unique<CarBrakingSession>(*car_plant_, loops, BuildCarRunDef(scene_),
                                               scene_.car, *road_, scene_.run, sink);
  } else {
    plant_ = BuildPlant(scene_);
    loops_.push_back(controller(0));
    road_.emplace(BuildRoad(scene_));
    quarter_ = std::make_unique<BrakingSession>(*plant_, *loops_[0], *road_, scene_.run, sink);
  }
}

SceneSession::~SceneSession() = default;

bool SceneSession::done() const { return car_ ? car_->done() : quarter_->done(); }

double SceneSession::time_s() const { return car_ ? car_->state().t_s : quarter_->state().t_s; }

std::span<const BrakeMeasurement> SceneSession::measurements() const {
  if (car_) return car_->measurements();
  return std::span<const BrakeMeasurement>(&quarter_->measurement(), 1);
}

const PlantState& SceneSession::quarter_state() const {
  if (!quarter_) throw std::logic_error("quarter_state: the scene's vehicle is the car");
  return quarter_->state();
}

const CarState& SceneSession::car_state() const {
  if (!car_) throw std::logic_error("car_state: the scene's vehicle is the quarter car");
  return car_->state();
}

double SceneSession::slip_error_sq_s() const {
  return car_ ? car_->slip_error_sq_s() : quarter_->slip_error_sq_s();
}

const TraceTable& SceneSession::trace() const { return car_ ? car_->trace() : quarter_->trace(); }

void SceneSession::Step() {
  if (source_ != CommandSource::kScene) {
    throw std::logic_error("this run's commands come from its caller: Step needs them");
  }
  if (car_) {
    car_->Step();
  } else {
    quarter_->Step();
  }
}

void SceneSession::Step(std::span<const double> torque_nm,
                        std::span<const ControllerDiagnostics> diagnostics) {
  if (source_ != CommandSource::kExternal) {
    throw std::logic_error("this run's commands come from the scene's controller");
  }
  const auto n = static_cast<size_t>(wheels());
  if (torque_nm.size() != n) {
    throw std::invalid_argument("command: expected " + std::to_string(n) +
                                (n == 1 ? " brake torque" : " brake torques (fl, fr, rl, rr)") +
                                ", got " + std::to_string(torque_nm.size()));
  }
  if (!diagnostics.empty() && diagnostics.size() != n) {
    throw std::invalid_argument("diagnostics: expected none or one per wheel (" +
                                std::to_string(n) + "), got " + std::to_string(diagnostics.size()));
  }
  // All or nothing: every command is checked before any reaches its loop.
  const double max_nm = scene_.brake.max_torque_nm;
  for (size_t i = 0; i < n; ++i) {
    const double t = torque_nm[i];
    if (!(t >= 0.0 && t <= max_nm)) {
      throw std::invalid_argument(CommandName(scene_, static_cast<int>(i)) +
                                  ": expected a brake torque in [0, " + FormatDouble(max_nm) +
                                  "] N·m (brake.max_torque_nm), got " + FormatDouble(t));
    }
  }
  for (size_t i = 0; i < n; ++i) {
    external_[i]->Command(torque_nm[i],
                          diagnostics.empty() ? ControllerDiagnostics{} : diagnostics[i]);
  }
  if (car_) {
    car_->Step();
  } else {
    quarter_->Step();
  }
}

RunResult SceneSession::TakeResult() {
  RunResult result = car_ ? car_->TakeResult() : quarter_->TakeResult();
  CountRejectedOutputs(scene_, loops_, result.summary);
  return result;
}

RunResult RunScene(const Scene& scene, TraceSink* sink) {
  SceneSession session(scene, CommandSource::kScene, sink);
  while (!session.done()) session.Step();
  return session.TakeResult();
}

}  // namespace brakelab

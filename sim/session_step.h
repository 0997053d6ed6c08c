// What BrakingSession (run.h) and CarBrakingSession (car_run.h) share: one control period over
// their state, and the refusals of a step or a result at the wrong time (sim/README.md,
// "The run, one control period at a time"). Internal to sim/'s run loops.
#ifndef BRAKELAB_SIM_SESSION_STEP_H_
#define BRAKELAB_SIM_SESSION_STEP_H_

#include <exception>
#include <stdexcept>
#include <string>
#include <utility>

#include "brakelab/sim/run.h"

namespace brakelab {

// `Impl` has done, taken, failure, control_every, result, PhysicsStep(), PrepareMeasurement()
// and Finish(). A step that throws leaves its message in `failure`: the run cannot go on.
template <typename Impl>
void StepOneControlPeriod(Impl& r) {
  if (!r.failure.empty()) throw std::logic_error("the run failed earlier: " + r.failure);
  if (r.done) throw std::logic_error("the run has ended: nothing is left to step");
  try {
    for (int k = 0; k < r.control_every && !r.done; ++k) r.PhysicsStep();
    if (r.done) {
      r.Finish();
    } else {
      r.PrepareMeasurement();
    }
  } catch (const std::exception& e) {
    r.failure = e.what();
    throw;
  }
}

template <typename Impl>
const RunResult& FinishedResult(const Impl& r) {
  if (!r.done) throw std::logic_error("the run has not ended: its result is not ready");
  if (r.taken) throw std::logic_error("the run's result was already taken");
  return r.result;
}

template <typename Impl>
RunResult TakeFinishedResult(Impl& r) {
  FinishedResult(r);
  r.taken = true;
  return std::move(r.result);
}

}  // namespace brakelab

#endif  // BRAKELAB_SIM_SESSION_STEP_H_

// Slip reference λd(t) and its first two derivatives (docs/design.md §3; scene [reference]).
#ifndef BRAKELAB_CONTROLLER_SLIP_REFERENCE_H_
#define BRAKELAB_CONTROLLER_SLIP_REFERENCE_H_

#include <string>

#include "brakelab/controller/surface_identifier.h"

namespace brakelab {

enum class SlipReferenceType {
  kStep,     // λd = slip from brake onset (the paper's step to 0.1)
  kRamp,     // λd = slip · min(t / ramp_time_s, 1)
  kOptimal,  // λd = λ* of the surface under the wheel: an oracle, the upper bound a perfect ABS
             // could reach, since a real controller does not know the surface
  kIdentified,  // λd = λ* the ECU identifies online (surface_identifier.h); `slip` until then
};

struct SlipReferenceDef {
  SlipReferenceType type = SlipReferenceType::kStep;
  double slip = 0.1;                // reference.slip
  double ramp_time_s = 0.1;         // reference.ramp_time_s
  SurfaceIdentifierDef identifier;  // kIdentified: reference.memory_s, filter_s, min_speed_mps
};

void ValidateSlipReferenceDef(const SlipReferenceDef& def);  // throws ConfigError
const char* SlipReferenceName(SlipReferenceType type);

struct SlipReferenceValue {
  double value = 0.0, rate = 0.0, accel = 0.0;
};

// `optimal_slip_here` is λ* of the surface under the wheel for kOptimal, the identifier's λ* for
// kIdentified (unused otherwise).
SlipReferenceValue EvaluateSlipReference(const SlipReferenceDef& def, double t_s,
                                         double optimal_slip_here);

}  // namespace brakelab

#endif  // BRAKELAB_CONTROLLER_SLIP_REFERENCE_H_

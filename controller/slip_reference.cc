#include "brakelab/controller/slip_reference.h"

#include <algorithm>

#include "brakelab/common/config_error.h"

namespace brakelab {

void ValidateSlipReferenceDef(const SlipReferenceDef& def) {
  RequireInRange(def.slip, 0.0, 1.0, "reference.slip");
  RequirePositive(def.ramp_time_s, "reference.ramp_time_s");
  if (def.type == SlipReferenceType::kIdentified) ValidateSurfaceIdentifierDef(def.identifier);
}

const char* SlipReferenceName(SlipReferenceType type) {
  switch (type) {
    case SlipReferenceType::kStep:
      return "step";
    case SlipReferenceType::kRamp:
      return "ramp";
    case SlipReferenceType::kOptimal:
      return "optimal";
    case SlipReferenceType::kIdentified:
      return "identified";
  }
  return "?";
}

SlipReferenceValue EvaluateSlipReference(const SlipReferenceDef& def, double t_s,
                                         double optimal_slip_here) {
  switch (def.type) {
    case SlipReferenceType::kStep:
      return {def.slip, 0.0, 0.0};
    case SlipReferenceType::kRamp:
      if (t_s < def.ramp_time_s)
        return {def.slip * t_s / def.ramp_time_s, def.slip / def.ramp_time_s, 0.0};
      return {def.slip, 0.0, 0.0};
    case SlipReferenceType::kOptimal:
    case SlipReferenceType::kIdentified:
      return {optimal_slip_here, 0.0, 0.0};
  }
  return {};
}

}  // namespace brakelab

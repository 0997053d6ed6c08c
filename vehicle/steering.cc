#include "brakelab/vehicle/steering.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

#include "brakelab/common/config_error.h"

namespace brakelab {

// A road-wheel angle beyond this is not a passenger car's (full lock is about 35–40°).
constexpr double kMaxRoadWheelAngleDeg = 45.0;

void ValidateSteeringDef(const SteeringDef& def, double sample_period_s) {
  RequireInRange(def.angle_deg, -kMaxRoadWheelAngleDeg, kMaxRoadWheelAngleDeg,
                 "steering.angle_deg");
  // With no steering the angle would be ignored, and the car would run straight unannounced.
  if (def.type == SteeringType::kNone && def.angle_deg != 0.0) {
    throw ConfigError("steering.angle_deg",
                      "no angle with steering.type = \"none\" (set a type: constant, step, ramp "
                      "or sine)");
  }
  RequireNonNegative(def.start_s, "steering.start_s");
  RequirePositive(def.ramp_time_s, "steering.ramp_time_s");
  RequireNonNegative(def.frequency_hz, "steering.frequency_hz");
  RequireNonNegative(def.dwell_s, "steering.dwell_s");
  RequireInRange(def.ratio, 1.0, 100.0, "steering.ratio");
  // A sine with dwell of frequency 0 would never reach its dwell.
  if (def.type == SteeringType::kSineWithDwell && !(def.frequency_hz > 0.0)) {
    throw ConfigError("steering.frequency_hz", "> 0 with steering.type = \"sine_with_dwell\"");
  }
  // δ(t) is read once per sample: a sine at or above half the sample rate aliases (at the
  // sample rate itself every sample reads the same phase, and the car does not steer at all).
  if ((def.type == SteeringType::kSine || def.type == SteeringType::kSineWithDwell) &&
      sample_period_s > 0.0 && !(def.frequency_hz < 0.5 / sample_period_s)) {
    std::ostringstream os;
    os << "a frequency below " << 0.5 / sample_period_s
       << " Hz, the Nyquist frequency of the control rate (1 / (2 sim.control_period_s))";
    throw ConfigError("steering.frequency_hz", os.str());
  }
}

const std::vector<std::string>& SteeringTypeNames() {
  static const std::vector<std::string> names = {"none", "constant", "step",
                                                 "ramp", "sine",     "sine_with_dwell"};
  return names;
}

std::string SteeringTypeName(SteeringType type) {
  return SteeringTypeNames()[static_cast<size_t>(type)];
}

double SteeringAngleAt(const SteeringDef& def, double t_s) {
  const double a = def.angle_deg * std::numbers::pi / 180.0;
  switch (def.type) {
    case SteeringType::kNone:
      return 0.0;
    case SteeringType::kConstant:
      return a;
    case SteeringType::kStep:
      return t_s >= def.start_s ? a : 0.0;
    case SteeringType::kRamp:
      return a * std::clamp((t_s - def.start_s) / def.ramp_time_s, 0.0, 1.0);
    case SteeringType::kSine:
      return t_s >= def.start_s
                 ? a * std::sin(2.0 * std::numbers::pi * def.frequency_hz * (t_s - def.start_s))
                 : 0.0;
    case SteeringType::kSineWithDwell: {
      const double tau = t_s - def.start_s, period = 1.0 / def.frequency_hz;
      const double w = 2.0 * std::numbers::pi * def.frequency_hz;
      if (tau < 0.0 || tau >= period + def.dwell_s) return 0.0;
      if (tau < 0.75 * period) return a * std::sin(w * tau);
      if (tau < 0.75 * period + def.dwell_s) return -a;
      return a * std::sin(w * (tau - def.dwell_s));
    }
  }
  return 0.0;
}

double SineWithDwellEnd(const SteeringDef& def) {
  return def.start_s + 1.0 / def.frequency_hz + def.dwell_s;
}

}  // namespace brakelab

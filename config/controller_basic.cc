// Registry entries of the open-loop brake inputs: constant, ramp and lock (controller/README.md).
#include "brakelab/common/config_error.h"
#include "brakelab/config/key_reader.h"
#include "brakelab/config/registry.h"
#include "brakelab/config/scene.h"
#include "brakelab/controller/basic_controllers.h"

namespace brakelab {

ControllerType ConstantControllerType() {
  return MakeControllerType<ConstantParams>(
      "constant",
      "a constant brake torque controller.torque_nm (car: front wheels; rear_torque_nm rear)",
      [](KeyReader& r, ConstantParams& p) {
        r.Number("torque_nm", p.torque_nm);
        r.OptionalNumber("rear_torque_nm", p.rear_torque_nm);
      },
      [](const ConstantParams& p, const Scene& s, int wheel) {
        if (p.rear_torque_nm && !s.is_car()) {
          throw ConfigError("controller.rear_torque_nm", "vehicle.type = \"car\" (a rear axle)");
        }
        const bool rear = s.is_car() && !IsFrontWheel(wheel);
        try {
          return MakeConstantBrake({rear ? p.rear_torque_nm.value_or(p.torque_nm) : p.torque_nm});
        } catch (const ConfigError& e) {
          // The factory knows one torque; a rear wheel's own is controller.rear_torque_nm.
          if (rear && p.rear_torque_nm)
            throw ConfigError("controller.rear_torque_nm", e.expected());
          throw;
        }
      },
      [](const ConstantParams& p, const Scene& s, JsonObject& o) {
        o.Number("torque_nm", p.torque_nm);
        if (s.is_car()) o.Number("rear_torque_nm", p.rear_torque_nm.value_or(p.torque_nm));
      });
}

ControllerType RampControllerType() {
  return MakeControllerType<RampBrakeDef>(
      "ramp", "a torque rising at controller.rate_nmps up to controller.torque_nm",
      [](KeyReader& r, RampBrakeDef& p) {
        r.Number("torque_nm", p.torque_nm);
        r.Number("rate_nmps", p.rate_nmps);
      },
      [](const RampBrakeDef& p, const Scene&, int) { return MakeRampBrake(p); },
      [](const RampBrakeDef& p, const Scene&, JsonObject& o) {
        o.Number("torque_nm", p.torque_nm);
        o.Number("rate_nmps", p.rate_nmps);
      });
}

// The lock brake has no keys of its own: it applies brake.max_torque_nm.
struct LockParams {};

ControllerType LockControllerType() {
  return MakeControllerType<LockParams>(
      "lock", "the brake at brake.max_torque_nm from the start (no ABS)",
      [](KeyReader&, LockParams&) {},
      [](const LockParams&, const Scene& s, int) { return MakeLockBrake({s.brake.max_torque_nm}); },
      [](const LockParams&, const Scene& s, JsonObject& o) {
        o.Number("max_torque_nm", s.brake.max_torque_nm);
      });
}

}  // namespace brakelab

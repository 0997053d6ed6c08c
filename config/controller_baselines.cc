// Registry entries of the ABS baselines: PID on slip and bang-bang (controller/README.md).
#include "brakelab/config/key_reader.h"
#include "brakelab/config/registry.h"
#include "brakelab/config/scene.h"
#include "brakelab/controller/baselines.h"

namespace brakelab {

ControllerType PidControllerType() {
  return MakeControllerType<PidDef>(
      "pid", "PID on the slip error, keys under [controller.pid]",
      [](KeyReader& r, PidDef& p) {
        if (const toml::table* t = r.Table("pid")) {
          KeyReader pr(*t, r.prefix() + "pid.", r.file(), r.positions());
          pr.Number("kp", p.kp);
          pr.Number("ki", p.ki);
          pr.Number("kd", p.kd);
          pr.Number("slip_rate_filter_s", p.slip_rate_filter_s);
          pr.Finish();
        }
      },
      [](const PidDef& p, const Scene& s, int wheel) {
        const NominalModel model = BuildNominalModel(s, wheel);
        PidDef def = p;
        def.wheel_radius_m = model.wheel_radius_m;
        def.slip_speed_floor_mps = model.slip_speed_floor_mps;
        def.max_torque_nm = s.brake.max_torque_nm;
        return MakePid(def);
      },
      [](const PidDef& p, const Scene&, JsonObject& o) {
        o.Number("kp", p.kp);
        o.Number("ki", p.ki);
        o.Number("kd", p.kd);
        o.Number("slip_rate_filter_s", p.slip_rate_filter_s);
      });
}

ControllerType BangBangControllerType() {
  return MakeControllerType<BangBangDef>(
      "bang_bang", "build/release the torque at a fixed rate around λd, [controller.bang_bang]",
      [](KeyReader& r, BangBangDef& p) {
        if (const toml::table* t = r.Table("bang_bang")) {
          KeyReader br(*t, r.prefix() + "bang_bang.", r.file(), r.positions());
          br.Number("rate_nmps", p.rate_nmps);
          br.Number("lag_s", p.lag_s);
          br.Finish();
        }
      },
      [](const BangBangDef& p, const Scene& s, int wheel) {
        const NominalModel model = BuildNominalModel(s, wheel);
        BangBangDef def = p;
        def.wheel_radius_m = model.wheel_radius_m;
        def.slip_speed_floor_mps = model.slip_speed_floor_mps;
        def.max_torque_nm = s.brake.max_torque_nm;
        return MakeBangBang(def);
      },
      [](const BangBangDef& p, const Scene&, JsonObject& o) {
        o.Number("rate_nmps", p.rate_nmps);
        o.Number("lag_s", p.lag_s);
      });
}

}  // namespace brakelab

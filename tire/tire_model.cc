#include "brakelab/tire/tire_model.h"

#include <cmath>

namespace brakelab {

// Resultant-slip combined force (tire/README.md, "Combined slip").
TireForce TireModel::Force(const TireSlip& in) const {
  TireForce f;
  if (!(in.fz_n > 0.0)) return f;
  const double cos_a = in.has_trig ? in.cos_slip_angle : std::cos(in.slip_angle_rad);
  const double s_long = in.slip_ratio * cos_a;
  const double s_side = in.has_trig ? in.sin_slip_angle : std::sin(in.slip_angle_rad);
  if (s_side == 0.0) {
    // Exactly the pure-longitudinal force μ(κ) Fz (no rounding through the resultant).
    f.fx_n = in.fz_n * Mu(in.slip_ratio);
    return f;
  }
  // Both parts are at most 1 in size: the square root needs no hypot's scaling.
  const double s =
      in.has_trig ? std::sqrt(s_long * s_long + s_side * s_side) : std::hypot(s_long, s_side);
  const double mu = Mu(s);  // s > 0 here
  f.fx_n = in.fz_n * mu * s_long / s;
  f.fy_n = -in.fz_n * mu * s_side / s;
  return f;
}

TireForce TireModel::MirroredForce(const TireSlip& slip) const {
  if (mirror_symmetric()) return Force(slip);
  TireSlip mirrored = slip;  // the mirror image slides the other way: −α, and −sin α with it
  mirrored.slip_angle_rad = -slip.slip_angle_rad;
  mirrored.sin_slip_angle = -slip.sin_slip_angle;
  TireForce f = Force(mirrored);
  f.fy_n = -f.fy_n;
  f.mz_nm = -f.mz_nm;
  return f;
}

}  // namespace brakelab

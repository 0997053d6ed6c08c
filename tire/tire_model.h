// TireModel: the tire-road friction of one surface (docs/design.md §2 and §9, paper eqs. 4–5).
// Two views of one model:
//   - the pure-longitudinal curve μ(λ): Fx = Fz · μ(λ), θ folded in; odd in slip, μ(−λ) = −μ(λ),
//     so a driven (negative-slip) wheel gets a traction force. The quarter car and the
//     controllers' nominal models use it;
//   - the combined-slip force Force(): {Fx, Fy, Mz} from the slip ratio, the slip angle and Fz,
//     for the full vehicle. At slip angle 0 it reduces exactly to Fx = Fz μ(λ), Fy = 0.
#ifndef BRAKELAB_TIRE_TIRE_MODEL_H_
#define BRAKELAB_TIRE_TIRE_MODEL_H_

#include <string>

namespace brakelab {

// Upper bound on the peak friction coefficient any tire model accepts (θ included), so that a typo
// in a coefficient is refused rather than simulated (tire/README.md, "Physical validity"):
// street tires peak at 1.0–1.2 on dry asphalt and racing slicks at about 1.8; 2.0 leaves margin
// above the slicks while rejecting a misplaced decimal point.
inline constexpr double kMaxPeakFriction = 2.0;

// The slip state of one contact patch, in the wheel's heading frame (x along the wheel's
// heading, y to its left, z up). The plant computes it (with its low-speed regularisation or
// relaxation lengths, plugin/README.md).
struct TireSlip {
  double slip_ratio = 0.0;  // κ, braking-positive: (v_x − ωR)/|v_x|, as λ of controller/slip.h
  double slip_angle_rad = 0.0;  // α = atan2(v_y, |v_x|): > 0 while the patch slides to the left
  double fz_n = 0.0;            // normal load, ≥ 0
  // cos α and sin α, where the caller has them in exact form from the velocities (the analytic
  // car does, tire/relaxation.h TireSlipAngleTrig): a model whose force reads only them
  // (TireModel::needs_slip_angle false) then takes no trigonometric function, and
  // slip_angle_rad need not be set. has_trig false: the model computes them from slip_angle_rad.
  bool has_trig = false;
  double cos_slip_angle = 1.0, sin_slip_angle = 0.0;
};

// The force the road puts on the tire at the patch, in the same heading frame.
struct TireForce {
  double fx_n = 0.0;   // braking-positive, as Fx everywhere: > 0 acts backwards (along −x)
  double fy_n = 0.0;   // along +y (left): opposes lateral sliding, so < 0 for α > 0
  double mz_nm = 0.0;  // self-aligning moment about +z (0 for models without one)
};

// The force of a tyre with `scale` times the friction: every component times it (a scale of 1
// returns f unchanged, to the bit).
inline TireForce ScaledForce(const TireForce& f, double scale) {
  return {f.fx_n * scale, f.fy_n * scale, f.mz_nm * scale};
}

class TireModel {
 public:
  virtual ~TireModel() = default;

  // Friction coefficient at braking slip λ (θ included). Odd in λ; λ is clamped to [−1, 1].
  virtual double Mu(double slip) const = 0;

  // dμ/dλ at λ (θ included).
  virtual double MuSlope(double slip) const = 0;

  // dμ/dλ at λ ≥ 0 where μ(λ) = mu is already known: a model whose slope follows from its μ
  // without another transcendental function overrides it (the Burckhardt curve).
  virtual double MuSlopeGivenMu(double slip, double /*mu*/) const { return MuSlope(slip); }

  // Peak of μ over λ in [0, 1] and the slip λ* where it is reached (θ included).
  virtual double MuMax() const = 0;
  virtual double OptimalSlip() const = 0;

  // Friction scale θ this model applies.
  virtual double theta() const = 0;

  // Surface label, e.g. "dry_asphalt" or "custom".
  virtual std::string label() const = 0;

  // Combined-slip force. The default applies the curve μ(·) to the resultant slip (Burckhardt and
  // Kiencke; tire/README.md, "Combined slip"): with sL = κ cos α and sS = sin α, the slip
  // velocity over the wheel-centre speed, s = √(sL² + sS²), Fx = Fz μ(s) sL/s and
  // Fy = −Fz μ(s) sS/s. At α = 0, s = |κ| and Fx = Fz μ(κ) exactly; a locked wheel (κ = 1) slides
  // with s = 1 at any α, its force opposite its sliding velocity.
  virtual TireForce Force(const TireSlip& slip) const;

  // The same tire mounted the other way round, as on a car's right-hand side (the left's mirror
  // image in the car's x–z plane): (Fx, Fy, Mz)(κ, α) → (Fx, −Fy, −Mz)(κ, −α). Ply-steer and
  // conicity then push both sides of an axle outward (or inward) alike, and cancel on the car
  // (tire/README.md, "Mirrored tires"). For a mirror-symmetric model this is Force.
  TireForce MirroredForce(const TireSlip& slip) const;
  // Whether Force reads slip_angle_rad itself even when TireSlip::has_trig: false for the μ(s)
  // curves (the resultant slip needs only cos α and sin α), true for the Pacejka table.
  virtual bool needs_slip_angle() const { return false; }
  // Whether Force is its own mirror image (Fx even and Fy, Mz odd in α): true for the μ(s) curves,
  // false for the Pacejka table with its asymmetries.
  virtual bool mirror_symmetric() const { return true; }
};

}  // namespace brakelab

#endif  // BRAKELAB_TIRE_TIRE_MODEL_H_

// Pacejka Magic Formula tire, 2002 form (Pac2002; Pacejka, Tire and Vehicle Dynamics, ch. 4),
// camber 0, no turn slip, ISO axes: load-dependent pure longitudinal and lateral slip and the
// combined-slip weighting functions Gxα, Gyκ with the κ-induced side force SVyκ.
// tire/README.md, "Pacejka Magic Formula", holds the equations and the sign conversion.
// The self-aligning moment is not modelled: Force() returns mz_nm = 0.
#ifndef BRAKELAB_TIRE_PACEJKA_TIRE_H_
#define BRAKELAB_TIRE_PACEJKA_TIRE_H_

#include <optional>
#include <string>
#include <string_view>

#include "brakelab/tire/tire_model.h"

namespace brakelab {

// Defaults: the 205/60R15 91V passenger-car tyre at 2.2 bar of Pacejka's Tire and Vehicle
// Dynamics, Table A3.1 (ISO signs: pDy1 and pKy1 negative). Coefficients the table does not list
// (pVx2, rEx1, rEx2, rEy1, rEy2, rHy2) are 0; the camber terms are unused at γ = 0.
struct PacejkaCoefficients {
  double fz0_n = 4000.0;  // tire.fz0_n: nominal load Fz0
  double r0_m = 0.313;    // tire.r0_m: unloaded radius R0 (for the vehicle; Mz is not modelled)
  // Pure longitudinal slip.
  double pcx1 = 1.685, pdx1 = 1.210, pdx2 = -0.037;
  double pex1 = 0.344, pex2 = 0.095, pex3 = -0.020, pex4 = 0.0;
  double pkx1 = 21.51, pkx2 = -0.163, pkx3 = 0.245;
  double phx1 = -0.002, phx2 = 0.002, pvx1 = 0.0, pvx2 = 0.0;
  // Combined slip, longitudinal.
  double rbx1 = 12.35, rbx2 = -10.77, rcx1 = 1.092, rex1 = 0.0, rex2 = 0.0, rhx1 = 0.007;
  // Pure lateral slip.
  double pcy1 = 1.193, pdy1 = -0.990, pdy2 = 0.145;
  double pey1 = -1.003, pey2 = -0.537, pey3 = -0.083;
  double pky1 = -14.95, pky2 = 2.130;
  double phy1 = 0.003, phy2 = -0.001, pvy1 = 0.045, pvy2 = -0.024;
  // Combined slip, lateral.
  double rby1 = 6.461, rby2 = 4.196, rby3 = -0.015, rcy1 = 1.081, rey1 = 0.0, rey2 = 0.0;
  double rhy1 = 0.009, rhy2 = 0.0;
  double rvy1 = 0.053, rvy2 = -0.073, rvy4 = 35.44, rvy5 = 1.9, rvy6 = -10.71;
};

struct PacejkaDef {
  PacejkaCoefficients c;
  // tire.mu_scale: λμ of the Magic Formula (both directions): the surface's friction relative to
  // the dry road the table was measured on, e.g. SurfaceMuScale("wet_asphalt"). Scales the peak
  // (D), not the slip stiffness, so a low-μ surface peaks at a smaller slip.
  double mu_scale = 1.0;
  double theta = 1.0;  // tire.theta: friction scale, multiplies λμ like mu_scale
  // tire.fz_max_n: loads above this are evaluated as fz_max_n and the forces scaled by Fz/fz_max_n
  // (μ held), so the load polynomials are never extrapolated far past the data.
  double fz_max_n = 12000.0;
  // tire.symmetric: drop the table's asymmetries (horizontal and vertical shifts, ply-steer,
  // conicity, pEy3, rBy3 and the κ-induced side force SVyκ), so that Fx is odd in κ, Fy odd in α,
  // and Force at α = 0, Fz = Fz0 is exactly Fz0 · Mu(κ).
  bool symmetric = false;
  // tire.mirrored: the tyre mounted the other way round (the right-hand side of a car whose left
  // tyres use the table): Fy(κ, α) → −Fy(κ, −α), so a left and a mirrored right tyre cancel their
  // residual side forces.
  bool mirrored = false;
  std::string label = "dry_asphalt";
};

// μmax of the Burckhardt preset `surface` over that of dry_asphalt (tire/README.md,
// Burckhardt table): the mu_scale that puts the Magic Formula tyre on that surface. nullopt for an
// unknown name.
std::optional<double> SurfaceMuScale(std::string_view surface);

class PacejkaTire final : public TireModel {
 public:
  explicit PacejkaTire(const PacejkaDef& def = {});  // validates; throws ConfigError

  // The pure-longitudinal curve at Fz = Fz0, α = 0, braking-positive, shift-free (the symmetric
  // curve: exactly odd, μ(0) = 0), λ clamped to [−1, 1]. With the table's shifts Force differs from
  // Fz0 · Mu by at most about pKx1 |pHx1| = 0.043 near zero slip (tire/README.md).
  double Mu(double slip) const override;
  double MuSlope(double slip) const override;  // analytic dμ/dλ of Mu
  double MuMax() const override { return mu_max_; }
  double OptimalSlip() const override { return slip_opt_; }
  double theta() const override { return def_.theta; }
  std::string label() const override { return def_.label; }

  // The Magic Formula force (mz_nm = 0). Load-dependent; ISO κ = −slip_ratio, Fx(ISO) = −fx_n.
  TireForce Force(const TireSlip& slip) const override;

  bool needs_slip_angle() const override { return true; }
  bool mirror_symmetric() const override { return def_.symmetric; }
  const PacejkaDef& def() const { return def_; }

 private:
  PacejkaDef def_;
  PacejkaCoefficients p_;  // def_.c, with the asymmetric terms zeroed when def_.symmetric
  double lambda_mu_ = 1.0;
  // Braking branch of the pure longitudinal curve at Fz0, per unit load: μ = D sin(C atan(φ)),
  // φ = Bλ − E(Bλ − atan Bλ).
  double nom_b_ = 0.0, nom_c_ = 0.0, nom_d_ = 0.0, nom_e_ = 0.0;
  double slip_opt_ = 0.0;
  double mu_max_ = 0.0;
};

}  // namespace brakelab

#endif  // BRAKELAB_TIRE_PACEJKA_TIRE_H_

#include "brakelab/tire/pacejka_tire.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "brakelab/common/config_error.h"
#include "brakelab/tire/burckhardt_tire.h"

namespace brakelab {
namespace {

double Sign(double x) { return x > 0.0 ? 1.0 : (x < 0.0 ? -1.0 : 0.0); }

// The Magic Formula y = D sin(C atan(B x − E (B x − atan(B x)))) (tire/README.md, "Pacejka
// Magic Formula", MF).
double MagicFormula(double b, double c, double d, double e, double x) {
  const double bx = b * x;
  return d * std::sin(c * std::atan(bx - e * (bx - std::atan(bx))));
}

// The cosine form of the combined-slip weights Gxα, Gyκ before normalisation
// (tire/README.md, C1–C8).
double CosineWeight(double b, double c, double e, double x) {
  const double bx = b * x;
  return std::cos(c * std::atan(bx - e * (bx - std::atan(bx))));
}

// Combined-slip weight G = cos(C atan(·x_s))/cos(C atan(·x_shift)), held at ≥ 0: with C > 1 (the
// table's rCx1 = 1.092, rCy1 = 1.081) the raw cosine turns negative once C atan(·) passes π/2
// (for Gxα at κ = 0.1: beyond |α| ≈ 0.89 rad), which would reverse the force; friction never
// pushes along the slide (tire/README.md, "Pacejka Magic Formula").
double CombinedWeight(double b, double c, double e, double x, double shift) {
  return std::max(0.0, CosineWeight(b, c, e, x + shift) / CosineWeight(b, c, e, shift));
}

std::string Num(double x) { return std::to_string(x); }

void Validate(const PacejkaDef& d) {
  const PacejkaCoefficients& c = d.c;
  const std::pair<const char*, double> all[] = {
      {"tire.pcx1", c.pcx1}, {"tire.pdx1", c.pdx1}, {"tire.pdx2", c.pdx2}, {"tire.pex1", c.pex1},
      {"tire.pex2", c.pex2}, {"tire.pex3", c.pex3}, {"tire.pex4", c.pex4}, {"tire.pkx1", c.pkx1},
      {"tire.pkx2", c.pkx2}, {"tire.pkx3", c.pkx3}, {"tire.phx1", c.phx1}, {"tire.phx2", c.phx2},
      {"tire.pvx1", c.pvx1}, {"tire.pvx2", c.pvx2}, {"tire.rbx1", c.rbx1}, {"tire.rbx2", c.rbx2},
      {"tire.rcx1", c.rcx1}, {"tire.rex1", c.rex1}, {"tire.rex2", c.rex2}, {"tire.rhx1", c.rhx1},
      {"tire.pcy1", c.pcy1}, {"tire.pdy1", c.pdy1}, {"tire.pdy2", c.pdy2}, {"tire.pey1", c.pey1},
      {"tire.pey2", c.pey2}, {"tire.pey3", c.pey3}, {"tire.pky1", c.pky1}, {"tire.pky2", c.pky2},
      {"tire.phy1", c.phy1}, {"tire.phy2", c.phy2}, {"tire.pvy1", c.pvy1}, {"tire.pvy2", c.pvy2},
      {"tire.rby1", c.rby1}, {"tire.rby2", c.rby2}, {"tire.rby3", c.rby3}, {"tire.rcy1", c.rcy1},
      {"tire.rey1", c.rey1}, {"tire.rey2", c.rey2}, {"tire.rhy1", c.rhy1}, {"tire.rhy2", c.rhy2},
      {"tire.rvy1", c.rvy1}, {"tire.rvy2", c.rvy2}, {"tire.rvy4", c.rvy4}, {"tire.rvy5", c.rvy5},
      {"tire.rvy6", c.rvy6}};
  for (const auto& [key, value] : all) RequireFinite(value, key);
  RequirePositive(c.fz0_n, "tire.fz0_n");
  RequirePositive(c.r0_m, "tire.r0_m");
  RequirePositive(d.fz_max_n, "tire.fz_max_n");
  if (d.fz_max_n < c.fz0_n) throw ConfigError("tire.fz_max_n", "a load >= tire.fz0_n");
  RequirePositive(d.mu_scale, "tire.mu_scale");
  RequirePositive(d.theta, "tire.theta");
  // Shape factors in (0, 2]: C atan(·) stays in [0, π) on each side, so sin(C atan(·)) never
  // changes sign and the pure-slip force always opposes the slip (tire/README.md, "Physical
  // validity").
  if (!(c.pcx1 > 0.0 && c.pcx1 <= 2.0)) throw ConfigError("tire.pcx1", "a number in (0, 2]");
  if (!(c.pcy1 > 0.0 && c.pcy1 <= 2.0)) throw ConfigError("tire.pcy1", "a number in (0, 2]");
  if (!(c.rcx1 > 0.0)) throw ConfigError("tire.rcx1", "a number > 0");
  if (!(c.rcy1 > 0.0)) throw ConfigError("tire.rcy1", "a number > 0");
  // The load polynomials, linear in dfz, must keep their sign over 0 < Fz ≤ fz_max_n: it suffices
  // to check both ends, dfz = −1 and dfz_max.
  const double dfz_max = (d.fz_max_n - c.fz0_n) / c.fz0_n;
  for (const double dfz : {-1.0, dfz_max}) {
    const std::string at = " at dfz = " + Num(dfz) + " (loads 0 to tire.fz_max_n)";
    if (!(c.pdx1 + c.pdx2 * dfz > 0.0)) {
      throw ConfigError("tire.pdx1", "pdx1 + pdx2 dfz > 0, a positive longitudinal friction" + at);
    }
    if (!(c.pkx1 + c.pkx2 * dfz > 0.0)) {
      throw ConfigError("tire.pkx1", "pkx1 + pkx2 dfz > 0, a positive slip stiffness" + at);
    }
    if (!(Sign(c.pdy1 + c.pdy2 * dfz) == Sign(c.pdy1) && c.pdy1 != 0.0)) {
      throw ConfigError("tire.pdy1", "pdy1 + pdy2 dfz nonzero and of one sign" + at);
    }
  }
  // ISO: a positive slip angle gives a negative side force, so the cornering stiffness
  // Kyα = pKy1 Fz0 sin(2 atan(Fz/(pKy2 Fz0))) is negative (Table A3.1: pKy1 = −14.95).
  if (!(c.pky1 < 0.0)) {
    throw ConfigError("tire.pky1", "a number < 0 (ISO: the side force opposes the slip angle)");
  }
  if (!(c.pky2 > 0.0)) throw ConfigError("tire.pky2", "a number > 0");
  // Peak friction bound (kMaxPeakFriction): the peak of D sin(C atan(·)) is |D| = |μ| Fz, largest
  // at one end of the load range since μ is linear in dfz.
  double peak = 0.0;
  for (const double dfz : {-1.0, dfz_max}) {
    peak = std::max({peak, c.pdx1 + c.pdx2 * dfz, std::abs(c.pdy1 + c.pdy2 * dfz)});
  }
  if (!(peak <= kMaxPeakFriction)) {
    throw ConfigError("tire.pdx1",
                      "coefficients whose peak friction (max of pdx1 + pdx2 dfz, "
                      "|pdy1 + pdy2 dfz| over the load range) <= " +
                          Num(kMaxPeakFriction) + "; these reach " + Num(peak));
  }
  if (!(peak * d.mu_scale <= kMaxPeakFriction)) {
    throw ConfigError("tire.mu_scale", "mu_scale * peak friction <= " + Num(kMaxPeakFriction) +
                                           "; it is " + Num(peak * d.mu_scale));
  }
  if (!(peak * d.mu_scale * d.theta <= kMaxPeakFriction)) {
    throw ConfigError("tire.theta", "theta * mu_scale * peak friction <= " + Num(kMaxPeakFriction) +
                                        "; it is " + Num(peak * d.mu_scale * d.theta));
  }
}

}  // namespace

std::optional<double> SurfaceMuScale(std::string_view surface) {
  const auto c = BurckhardtPreset(surface);
  if (!c) return std::nullopt;
  BurckhardtDef on, dry;
  on.c = *c;
  dry.c = *BurckhardtPreset("dry_asphalt");
  return BurckhardtTire(on).MuMax() / BurckhardtTire(dry).MuMax();
}

PacejkaTire::PacejkaTire(const PacejkaDef& def) : def_(def), p_(def.c) {
  Validate(def);
  if (def.symmetric) {
    p_.pex4 = p_.phx1 = p_.phx2 = p_.pvx1 = p_.pvx2 = p_.rhx1 = 0.0;
    p_.pey3 = p_.phy1 = p_.phy2 = p_.pvy1 = p_.pvy2 = 0.0;
    p_.rby3 = p_.rhy1 = p_.rhy2 = p_.rvy1 = p_.rvy2 = 0.0;
  }
  lambda_mu_ = def.mu_scale * def.theta;
  // Nominal braking curve (dfz = 0, shifts dropped, ISO κ < 0 so sgn κ = −1 in Ex).
  nom_c_ = p_.pcx1;
  nom_d_ = p_.pdx1 * lambda_mu_;
  nom_b_ = p_.pkx1 / (nom_c_ * nom_d_);
  nom_e_ = std::min(p_.pex1 * (1.0 + p_.pex4), 1.0);
  // Peak on [0, 1]: a grid brackets it, golden-section search refines it (μ is unimodal there:
  // C ≤ 2 and φ increasing for E ≤ 1).
  constexpr int kGrid = 2000;
  int best = 0;
  for (int i = 1; i <= kGrid; ++i) {
    if (Mu(static_cast<double>(i) / kGrid) > Mu(static_cast<double>(best) / kGrid)) best = i;
  }
  double lo = std::max(best - 1, 0) / static_cast<double>(kGrid);
  double hi = std::min(best + 1, kGrid) / static_cast<double>(kGrid);
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  for (int it = 0; it < 200 && hi - lo > 1e-14; ++it) {
    const double a = hi - g * (hi - lo), b = lo + g * (hi - lo);
    if (Mu(a) < Mu(b)) {
      lo = a;
    } else {
      hi = b;
    }
  }
  slip_opt_ = 0.5 * (lo + hi);
  mu_max_ = Mu(slip_opt_);
}

double PacejkaTire::Mu(double slip) const {
  const double a = std::min(std::abs(slip), 1.0);
  const double mu = MagicFormula(nom_b_, nom_c_, nom_d_, nom_e_, a);
  return slip < 0.0 ? -mu : mu;
}

double PacejkaTire::MuSlope(double slip) const {
  const double a = std::abs(slip);
  if (a > 1.0) return 0.0;
  // μ = D sin(C atan φ), φ = Bλ − E(Bλ − atan Bλ), φ' = B (1 − E + E/(1 + (Bλ)²)); even in λ.
  const double bx = nom_b_ * a;
  const double phi = bx - nom_e_ * (bx - std::atan(bx));
  const double dphi = nom_b_ * (1.0 - nom_e_ + nom_e_ / (1.0 + bx * bx));
  return nom_d_ * nom_c_ * std::cos(nom_c_ * std::atan(phi)) * dphi / (1.0 + phi * phi);
}

TireForce PacejkaTire::Force(const TireSlip& in) const {
  TireForce f;
  if (!(in.fz_n > 0.0)) return f;
  const PacejkaCoefficients& p = p_;
  const double fz = std::min(in.fz_n, def_.fz_max_n);
  const double load_scale = in.fz_n / fz;
  const double dfz = (fz - p.fz0_n) / p.fz0_n;
  const double kappa = -in.slip_ratio;  // ISO: driving-positive
  const double alpha = def_.mirrored ? -in.slip_angle_rad : in.slip_angle_rad;

  // Pure longitudinal slip (tire/README.md, X1–X8).
  const double shx = p.phx1 + p.phx2 * dfz;
  const double kappa_x = kappa + shx;
  const double cx = p.pcx1;
  const double dx = (p.pdx1 + p.pdx2 * dfz) * lambda_mu_ * fz;
  const double ex =
      std::min((p.pex1 + p.pex2 * dfz + p.pex3 * dfz * dfz) * (1.0 - p.pex4 * Sign(kappa_x)), 1.0);
  const double kxk = fz * (p.pkx1 + p.pkx2 * dfz) * std::exp(p.pkx3 * dfz);
  const double bx = kxk / (cx * dx);
  const double svx = fz * (p.pvx1 + p.pvx2 * dfz) * lambda_mu_;
  const double fx0 = MagicFormula(bx, cx, dx, ex, kappa_x) + svx;

  // Pure lateral slip (tire/README.md, Y1–Y8).
  const double shy = p.phy1 + p.phy2 * dfz;
  const double alpha_y = alpha + shy;
  const double cy = p.pcy1;
  const double muy = (p.pdy1 + p.pdy2 * dfz) * lambda_mu_;
  const double dy = muy * fz;
  const double ey = std::min((p.pey1 + p.pey2 * dfz) * (1.0 - p.pey3 * Sign(alpha_y)), 1.0);
  const double kya = p.pky1 * p.fz0_n * std::sin(2.0 * std::atan(fz / (p.pky2 * p.fz0_n)));
  const double by = kya / (cy * dy);
  const double svy = fz * (p.pvy1 + p.pvy2 * dfz) * lambda_mu_;
  const double fy0 = MagicFormula(by, cy, dy, ey, alpha_y) + svy;

  // Combined slip (tire/README.md, C1–C8).
  const double bxa = p.rbx1 * std::cos(std::atan(p.rbx2 * kappa));
  const double exa = std::min(p.rex1 + p.rex2 * dfz, 1.0);
  const double gxa = CombinedWeight(bxa, p.rcx1, exa, alpha, p.rhx1);
  const double byk = p.rby1 * std::cos(std::atan(p.rby2 * (alpha - p.rby3)));
  const double eyk = std::min(p.rey1 + p.rey2 * dfz, 1.0);
  const double gyk = CombinedWeight(byk, p.rcy1, eyk, kappa, p.rhy1 + p.rhy2 * dfz);
  const double dvyk = muy * fz * (p.rvy1 + p.rvy2 * dfz) * std::cos(std::atan(p.rvy4 * alpha));
  const double svyk = dvyk * std::sin(p.rvy5 * std::atan(p.rvy6 * kappa));

  const double fy = load_scale * (gyk * fy0 + svyk);
  f.fx_n = -load_scale * gxa * fx0;  // braking-positive
  f.fy_n = def_.mirrored ? -fy : fy;
  return f;
}

}  // namespace brakelab

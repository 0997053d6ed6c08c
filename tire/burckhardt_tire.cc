#include "brakelab/tire/burckhardt_tire.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "brakelab/common/config_error.h"

namespace brakelab {
namespace {

struct Preset {
  const char* name;
  BurckhardtCoefficients c;
};

// docs/design.md §2 table (Kiencke & Nielsen).
constexpr Preset kPresets[] = {
    {"dry_asphalt", {1.2801, 23.99, 0.52}},
    {"wet_asphalt", {0.857, 33.822, 0.347}},
    {"dry_concrete", {1.1973, 25.168, 0.5373}},
    {"cobblestone_dry", {1.3713, 6.4565, 0.6691}},
    {"cobblestone_wet", {0.4004, 33.708, 0.1204}},
    {"snow", {0.1946, 94.129, 0.0646}},
    {"ice", {0.05, 306.39, 0.001}},
};

}  // namespace

std::optional<BurckhardtCoefficients> BurckhardtPreset(std::string_view name) {
  for (const auto& p : kPresets) {
    if (name == p.name) return p.c;
  }
  return std::nullopt;
}

const std::vector<std::string>& BurckhardtPresetNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const auto& p : kPresets) v.emplace_back(p.name);
    return v;
  }();
  return names;
}

BurckhardtTire::BurckhardtTire(const BurckhardtDef& def) : def_(def) {
  RequirePositive(def.c.c1, "c1");
  RequirePositive(def.c.c2, "c2");
  RequireNonNegative(def.c.c3, "c3");
  RequirePositive(def.theta, "tire.theta");
  const auto& c = def.c;
  // No friction that pushes along the slide (tire/README.md, "Physical validity"): μ is
  // concave (μ'' = −c1 c2² e^(−c2 λ) < 0) with μ(0) = 0, so it lies above its chord on [0, 1] and
  // μ ≥ 0 there exactly when μ(1) = c1 (1 − e^(−c2)) − c3 ≥ 0. c3 is the term that pulls it down.
  const double mu_at_one = c.c1 * -std::expm1(-c.c2) - c.c3;
  if (!(mu_at_one >= 0.0)) {
    throw ConfigError(
        "c3", "c3 <= c1 (1 - exp(-c2)) = " + std::to_string(c.c3 + mu_at_one) +
                  " so that mu >= 0 on slip [0, 1] (mu(1) = " + std::to_string(mu_at_one) + ")");
  }
  // λ* from dμ/dλ = c1 c2 e^(−c2 λ) − c3 = 0. With c3 = 0 or c1 c2 ≤ c3 the curve has no
  // interior peak on (0, 1]; the maximum is then at λ = 1.
  double s = 1.0;
  if (c.c3 > 0.0 && c.c1 * c.c2 > c.c3) s = std::log(c.c1 * c.c2 / c.c3) / c.c2;
  slip_opt_ = std::clamp(s, 0.0, 1.0);
  mu_max_ = Mu(slip_opt_);
  // Peak bound, first on the curve itself (θ = 1), then with θ.
  const double curve_peak = mu_max_ / def.theta;
  if (!(curve_peak <= kMaxPeakFriction)) {
    throw ConfigError(
        "c1", "coefficients whose peak friction mu_max <= " + std::to_string(kMaxPeakFriction) +
                  " (tire/README.md, Physical validity); these peak at " +
                  std::to_string(curve_peak));
  }
  if (!(mu_max_ <= kMaxPeakFriction)) {
    throw ConfigError("tire.theta", "theta * mu_max <= " + std::to_string(kMaxPeakFriction) +
                                        "; theta = " + std::to_string(def.theta) + " gives " +
                                        std::to_string(mu_max_));
  }
}

double BurckhardtTire::Mu(double slip) const {
  const double a = std::min(std::abs(slip), 1.0);
  const auto& c = def_.c;
  const double mu = def_.theta * (c.c1 * (1.0 - std::exp(-c.c2 * a)) - c.c3 * a);
  return slip < 0.0 ? -mu : mu;
}

double BurckhardtTire::MuSlope(double slip) const {
  const double a = std::abs(slip);
  if (a > 1.0) return 0.0;
  const auto& c = def_.c;
  // Even function: d/dλ of an odd function.
  return def_.theta * (c.c1 * c.c2 * std::exp(-c.c2 * a) - c.c3);
}

double BurckhardtTire::MuSlopeGivenMu(double slip, double mu) const {
  if (slip < 0.0 || slip > 1.0) return MuSlope(slip);
  const auto& c = def_.c;
  const double theta_c3 = def_.theta * c.c3;
  return c.c2 * (def_.theta * c.c1 - theta_c3 * slip - mu) - theta_c3;
}

}  // namespace brakelab

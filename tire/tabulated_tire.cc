#include "brakelab/tire/tabulated_tire.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "brakelab/common/config_error.h"

namespace brakelab {

TabulatedTire::TabulatedTire(const TabulatedDef& def) : def_(def) {
  RequirePositive(def.theta, "tire.theta");
  if (def.slip.size() < 2) throw ConfigError("tire.slip", "at least 2 slip points");
  if (def.slip.size() != def.mu.size()) {
    throw ConfigError("tire.mu", "as many values as tire.slip");
  }
  if (def.slip.front() != 0.0) throw ConfigError("tire.slip", "a first point of 0");
  if (def.mu.front() != 0.0) throw ConfigError("tire.mu", "a first value of 0 (mu(0) = 0)");
  for (size_t i = 0; i < def.slip.size(); ++i) {
    RequireInRange(def.slip[i], 0.0, 1.0, "tire.slip");
    RequireFinite(def.mu[i], "tire.mu");
    // A negative μ would push the wheel along its slide (tire/README.md, "Physical
    // validity"). Between knots μ is a chord, so non-negative knots suffice.
    if (def.mu[i] < 0.0) throw ConfigError("tire.mu", "values >= 0 (friction opposes sliding)");
    if (i > 0 && !(def.slip[i] > def.slip[i - 1])) {
      throw ConfigError("tire.slip", "strictly increasing slip points");
    }
  }
  // Peak of a piecewise-linear curve is at a knot.
  size_t k = 0;
  for (size_t i = 1; i < def.mu.size(); ++i) {
    if (def.mu[i] > def.mu[k]) k = i;
  }
  slip_opt_ = def.slip[k];
  mu_max_ = def.theta * def.mu[k];
  if (!(def.mu[k] <= kMaxPeakFriction)) {
    throw ConfigError("tire.mu", "a peak friction <= " + std::to_string(kMaxPeakFriction) +
                                     " (tire/README.md, Physical validity)");
  }
  if (!(mu_max_ <= kMaxPeakFriction)) {
    throw ConfigError("tire.theta", "theta * mu_max <= " + std::to_string(kMaxPeakFriction) +
                                        "; theta = " + std::to_string(def.theta) + " gives " +
                                        std::to_string(mu_max_));
  }
}

size_t TabulatedTire::Interval(double a) const {
  const auto it = std::upper_bound(def_.slip.begin(), def_.slip.end(), a);
  return static_cast<size_t>(std::max<std::ptrdiff_t>(it - def_.slip.begin() - 1, 0));
}

double TabulatedTire::Mu(double slip) const {
  const double a = std::min(std::abs(slip), 1.0);
  double mu;
  if (a >= def_.slip.back()) {
    mu = def_.mu.back();
  } else {
    const size_t i = Interval(a);
    const double w = (a - def_.slip[i]) / (def_.slip[i + 1] - def_.slip[i]);
    mu = def_.mu[i] + w * (def_.mu[i + 1] - def_.mu[i]);
  }
  mu *= def_.theta;
  return slip < 0.0 ? -mu : mu;
}

double TabulatedTire::MuSlope(double slip) const {
  const double a = std::abs(slip);
  if (a >= def_.slip.back()) return 0.0;
  const size_t i = Interval(a);
  return def_.theta * (def_.mu[i + 1] - def_.mu[i]) / (def_.slip[i + 1] - def_.slip[i]);
}

}  // namespace brakelab

#include "brakelab/regulation/adhesion.h"

#include <cmath>
#include <limits>

namespace brakelab {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kKmh = 1.0 / 3.6;  // m/s per km/h

}  // namespace

double CrossingTime(const std::vector<double>& t, const std::vector<double>& v, double speed_mps) {
  for (size_t i = 1; i < t.size() && i < v.size(); ++i) {
    if (v[i - 1] > speed_mps && v[i] <= speed_mps) {
      const double f = (v[i - 1] - speed_mps) / (v[i - 1] - v[i]);
      return t[i - 1] + f * (t[i] - t[i - 1]);
    }
  }
  return kNaN;
}

double BrakingRate(const std::vector<double>& t, const std::vector<double>& v, double from_kmh,
                   double to_kmh, double constant_s) {
  const double t0 = CrossingTime(t, v, from_kmh * kKmh);
  const double t1 = CrossingTime(t, v, to_kmh * kKmh);
  if (!std::isfinite(t0) || !std::isfinite(t1) || !(t1 > t0)) return kNaN;
  return constant_s / (t1 - t0);
}

double FrontAxleAdhesion(double z_m, const AxleLoads& l, double rear_resistance) {
  const double force = z_m * l.mass_kg * l.gravity_mps2;
  return (force - rear_resistance * l.rear_n) / (l.front_n + l.cg_height_m / l.wheelbase_m * force);
}

double RearAxleAdhesion(double z_m, const AxleLoads& l, double front_resistance) {
  const double force = z_m * l.mass_kg * l.gravity_mps2;
  return (force - front_resistance * l.front_n) /
         (l.rear_n - l.cg_height_m / l.wheelbase_m * force);
}

double WeightedAdhesion(double k_f, double k_r, double z_al, const AxleLoads& l) {
  const double transfer = l.cg_height_m / l.wheelbase_m * z_al * l.mass_kg * l.gravity_mps2;
  return (k_f * (l.front_n + transfer) + k_r * (l.rear_n - transfer)) /
         (l.mass_kg * l.gravity_mps2);
}

}  // namespace brakelab

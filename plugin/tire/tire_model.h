// TireModel: the tire-road friction curve μ(λ) of one surface (DESIGN §2, paper eqs. 4–5).
// Fx = Fz · μ(λ), with the friction scale θ folded into μ by the model. Models are immutable
// and odd in slip: μ(−λ) = −μ(λ), so a driven (negative-slip) wheel gets a traction force.
#ifndef BRAKELAB_PLUGIN_TIRE_TIRE_MODEL_H_
#define BRAKELAB_PLUGIN_TIRE_TIRE_MODEL_H_

#include <string>

namespace brakelab {

class TireModel {
 public:
  virtual ~TireModel() = default;

  // Friction coefficient at braking slip λ (θ included). Odd in λ; λ is clamped to [−1, 1].
  virtual double Mu(double slip) const = 0;

  // dμ/dλ at λ (θ included).
  virtual double MuSlope(double slip) const = 0;

  // Peak of μ over λ in [0, 1] and the slip λ* where it is reached (θ included).
  virtual double MuMax() const = 0;
  virtual double OptimalSlip() const = 0;

  // Friction scale θ this model applies.
  virtual double theta() const = 0;

  // Surface label, e.g. "dry_asphalt" or "custom".
  virtual std::string label() const = 0;
};

}  // namespace brakelab

#endif  // BRAKELAB_PLUGIN_TIRE_TIRE_MODEL_H_

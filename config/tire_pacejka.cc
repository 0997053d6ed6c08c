// Registry entry of the Pacejka Magic Formula 2002 tyre (tire/README.md): the published
// 205/60R15 passenger tyre, put on each road surface by scaling its friction (λμ) by that
// surface's μmax relative to dry asphalt.
#include "brakelab/common/config_error.h"
#include "brakelab/config/registry.h"
#include "brakelab/config/scene.h"
#include "brakelab/tire/burckhardt_tire.h"
#include "brakelab/tire/pacejka_tire.h"

namespace brakelab {

TireModelType PacejkaTireType() {
  TireModelType t;
  t.name = "pacejka";
  t.description = "Magic Formula 2002, 205/60R15 91V, friction scaled to each surface's μmax";
  t.build = [](const SurfaceSpec& s, double theta) -> std::shared_ptr<const TireModel> {
    // The surface's Burckhardt peak against dry asphalt's (SurfaceMuScale for a preset).
    const BurckhardtTire surface({SurfaceCoefficients(s), 1.0, SurfaceLabel(s)});
    const BurckhardtTire dry({*BurckhardtPreset("dry_asphalt"), 1.0, "dry_asphalt"});
    PacejkaDef def;
    def.theta = theta;
    def.mu_scale = surface.MuMax() / dry.MuMax();
    def.label = SurfaceLabel(s);
    return std::make_shared<PacejkaTire>(def);
  };
  return t;
}

}  // namespace brakelab

#include "annulus/scenario/fluid_parameters.hpp"

#include <algorithm>

namespace annulus {

fluid::Rheology rheologyFromSpec(const RheologySpec& spec, double density_kg_m3) {
  using fluid::Rheology;
  switch (spec.model) {
    case RheologyModel::Newtonian:
      return Rheology::newtonian(spec.kinematicViscosity_m2_s * density_kg_m3);
    case RheologyModel::PowerLaw:
      return Rheology::powerLaw(spec.consistencyIndex_Pa_sn, spec.flowBehaviourIndex,
                                1.0e3 * spec.consistencyIndex_Pa_sn);
    case RheologyModel::Bingham:
      return Rheology::bingham(spec.plasticViscosity_Pa_s, spec.yieldStress_Pa, 1000.0);
    case RheologyModel::HerschelBulkley:
      return Rheology::herschelBulkley(spec.consistencyIndex_Pa_sn, spec.flowBehaviourIndex,
                                       spec.yieldStress_Pa, 1000.0,
                                       1.0e3 * std::max(spec.consistencyIndex_Pa_sn, 1.0e-3));
  }
  return Rheology::newtonian(spec.kinematicViscosity_m2_s * density_kg_m3);
}

}  // namespace annulus

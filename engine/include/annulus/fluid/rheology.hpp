#pragma once
// Generalised-Newtonian rheology: every model is an apparent (dynamic) viscosity as a function
// of the shear rate, mu_app(gamma_dot), which the MPS viscous term reads particle by particle.
#include <string>

namespace annulus::fluid {

enum class RheologyKind { Newtonian, PowerLaw, Bingham, HerschelBulkley };

struct Rheology {
  RheologyKind kind = RheologyKind::Newtonian;
  double viscosity_Pa_s = 1.0e-3;  // Newtonian mu, or Bingham plastic viscosity
  double consistency_Pa_sn = 0.0;  // K (power law, Herschel-Bulkley)
  double flowIndex = 1.0;          // n (power law, Herschel-Bulkley)
  double yieldStress_Pa = 0.0;     // tau_y (Bingham, Herschel-Bulkley)
  // Papanastasiou regularisation exponent m: tau_y (1 - exp(-m gamma_dot)) / gamma_dot keeps the
  // viscosity finite in unyielded zones (Papanastasiou 1987); larger m is closer to the ideal
  // model.
  double regularisation_s = 1000.0;
  // Cap on the apparent viscosity: power-law viscosity diverges at zero shear (n < 1) and the
  // explicit viscous step is limited by the largest viscosity in the field.
  double maxViscosity_Pa_s = 1.0e3;

  double apparentViscosity_Pa_s(double shearRate_1_s) const;
  // Throws InputError naming `path` fields when a parameter is non-physical.
  void validate(const std::string& path) const;

  static Rheology newtonian(double viscosity_Pa_s);
  static Rheology powerLaw(double consistency_Pa_sn, double flowIndex, double maxViscosity_Pa_s);
  static Rheology bingham(double plasticViscosity_Pa_s, double yieldStress_Pa,
                          double regularisation_s);
  static Rheology herschelBulkley(double consistency_Pa_sn, double flowIndex, double yieldStress_Pa,
                                  double regularisation_s, double maxViscosity_Pa_s);
};

}  // namespace annulus::fluid

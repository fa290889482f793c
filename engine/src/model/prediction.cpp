#include "annulus/model/prediction.hpp"

namespace annulus {

const char* toString(RiskLevel level) {
  switch (level) {
    case RiskLevel::Low:
      return "LOW";
    case RiskLevel::Moderate:
      return "MODERATE";
    case RiskLevel::High:
      return "HIGH";
  }
  return "?";
}

}  // namespace annulus

#pragma once
// The quantities a simulate sweep tabulates, from summary.json (rom::summaryFigures); the column
// name carries the unit.
#include <vector>

#include "annulus/rom/backend.hpp"

namespace annulus::sweep {

struct Quantity {
  const char* column;
  const char* label;  // the plot's axis
  double (*value)(const rom::SummaryFigures&);
};

const std::vector<Quantity>& simulateQuantities();

}  // namespace annulus::sweep

#pragma once
// What one full run may cost when someone other than the operator asks for it (a recomputation
// submitted over RPC): limits on the resolution and on the number of steps and output rows, each
// named in the error so that the caller knows which key to change.
#include "annulus/core/error.hpp"
#include "annulus/scenario/scenario.hpp"

namespace annulus {

struct RunCostLimits {
  int maxElements = 400;
  double maxEndTime_s = 5.0;            // simulated time
  double maxFluidParticles = 200000.0;  // over all strips
  double maxSteps = 2e6;                // end_time_s / time_step_s, when a time step is given
  double maxOutputs = 10000.0;          // end_time_s / output_interval_s: rows of the time series
};

// Records every limit the scenario (after its fidelity preset) exceeds in `problems`, under
// "scenario.<key>".
void checkRunCost(const Scenario& s, ProblemList& problems, const RunCostLimits& limits = {});

}  // namespace annulus

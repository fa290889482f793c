#include "annulus/coupling/run_cost.hpp"

#include <cmath>
#include <string>

#include "annulus/geometry/derived.hpp"

namespace annulus {

void checkRunCost(const Scenario& s, ProblemList& pl, const RunCostLimits& lim) {
  if (s.string.elements > lim.maxElements)
    pl.add("scenario.string.elements", "value " + std::to_string(s.string.elements) +
                                           " exceeds the recomputation limit of " +
                                           std::to_string(lim.maxElements) + " elements");
  const double end_s = s.simulation.endTime_s;
  if (end_s > lim.maxEndTime_s)
    pl.add("scenario.simulation.end_time_s", "value " + formatNumber(end_s) +
                                                 " s exceeds the recomputation limit of " +
                                                 formatNumber(lim.maxEndTime_s) + " s simulated");
  // A tiny step or output interval costs as much as a long run: steps and rows are bounded too.
  const double dt_s = s.simulation.timeStep_s;
  if (dt_s > 0 && end_s / dt_s > lim.maxSteps)
    pl.add("scenario.simulation.time_step_s",
           "value " + formatNumber(dt_s) + " s gives " + formatNumber(std::round(end_s / dt_s)) +
               " steps over " + formatNumber(end_s) + " s; the recomputation limit is " +
               formatNumber(lim.maxSteps) +
               " steps (time_step_s >= " + formatNumber(end_s / lim.maxSteps) + " s)");
  const double out_s = s.simulation.outputInterval_s;
  if (out_s > 0 && end_s / out_s > lim.maxOutputs)
    pl.add("scenario.simulation.output_interval_s",
           "value " + formatNumber(out_s) + " s gives " + formatNumber(std::round(end_s / out_s)) +
               " output rows; the recomputation limit is " + formatNumber(lim.maxOutputs) +
               " (output_interval_s >= " + formatNumber(end_s / lim.maxOutputs) + " s)");
  if (s.fluid) {
    const double area = kPi * (std::pow(0.5 * s.well.holeDiameter_m, 2) -
                               std::pow(0.5 * s.string.outerDiameter_m, 2));
    const double spacing_m = s.fluid->particleSpacing_m;
    const double particles = s.fluid->strips * area / (spacing_m * spacing_m);
    if (particles > lim.maxFluidParticles)
      pl.add("scenario.fluid.particle_spacing_m",
             "about " + formatNumber(std::round(particles)) +
                 " fluid particles over all strips exceed the recomputation limit of " +
                 formatNumber(lim.maxFluidParticles));
  }
}

}  // namespace annulus

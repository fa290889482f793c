#pragma once
// summary.json (docs/interfaces.md): the window statistics, the energy balance, the regime, the
// coupling's and the solver's figures.
#include <nlohmann/json.hpp>

#include "annulus/coupling/coupled_solver.hpp"
#include "annulus/geometry/derived.hpp"
#include "annulus/scenario/scenario.hpp"
#include "run/run_state.hpp"

namespace annulus::run {

struct SummaryInputs {
  const Scenario& scenario;
  const DerivedQuantities& derived;
  const structure::StructureSolver& solver;
  const coupling::CoupledSolver* coupled = nullptr;  // two-way runs
  const RunState& state;
  double sampleStep_s = 0;  // the solver's advance per call (time_step_s of an implicit run)
  int ranks = 1;
  double wall_s = 0;
};
nlohmann::json buildSummary(const SummaryInputs& in);

}  // namespace annulus::run

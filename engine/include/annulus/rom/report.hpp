#pragma once
// The accuracy report of a model artifact (issue "Reduced-order model": markdown with the CV
// tables and predicted-vs-computed plots as SVG): report.md, one parity plot per output
// (leave-one-out prediction with its 95 % interval against the computed value) and the LOO table
// as CSV. Everything is recomputed from the artifact (training data and hyperparameters), so the
// report of a committed model can be regenerated and checked.
#include <string>
#include <vector>

#include "annulus/rom/model.hpp"

namespace annulus::rom {

struct LooPoint {
  double computed = 0.0;
  double predicted = 0.0;
  double std = 0.0;  // predictive standard deviation of the held-out point, output units
};

// Leave-one-out predictions of output k in its own unit (closed form, fixed hyperparameters).
std::vector<LooPoint> leaveOneOutPredictions(const Model& m, int output);

// A two-level model's fine runs, output k in its own unit: the fine run, the coarse run at the same
// point (nested design; NaN when the point is not a coarse run), the coarse level's prediction and
// the fine level's leave-one-out prediction, each with its predictive std.
struct FineLevelPoint {
  std::string scenarioHash;
  double computed = 0.0;
  double coarseComputed = 0.0;
  double coarsePredicted = 0.0, coarseStd = 0.0;
  double fineLoo = 0.0, fineLooStd = 0.0;
};
std::vector<FineLevelPoint> fineLevelPredictions(const Model& m, int output);

// The two-level section of the report (table of fine-level LOO against the coarse level on the
// fine runs, a coarse-vs-fine plot and CSV per output in dir); "" for a single-level model.
std::string fineLevelReport(const Model& m, const std::string& dir);

// Writes DIR/report.md, DIR/parity_<output>.svg, DIR/loo_<output>.csv; returns the report text.
std::string writeAccuracyReport(const Model& m, const std::string& dir);

}  // namespace annulus::rom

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

// Writes DIR/report.md, DIR/parity_<output>.svg, DIR/loo_<output>.csv; returns the report text.
std::string writeAccuracyReport(const Model& m, const std::string& dir);

}  // namespace annulus::rom

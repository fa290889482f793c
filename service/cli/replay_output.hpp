#pragma once
// What `annulus replay` writes (advisories.csv, replay.json, SVG plots), from one record per log
// row, whichever path answered it (in process or a server's StreamAdvisories).
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "annulus/advisory/types.hpp"

namespace annulus::cli {

struct ReplayRecord {
  std::size_t row = 0;  // 1-based data row of the log
  std::optional<std::int64_t> time_unix_ms;
  std::optional<double> depth_m;  // the depth index, or the bit depth
  std::string rigState;
  OperatingPoint point;
  std::optional<Estimate> predictedTorque_Nm;
  std::optional<double> measuredTorque_Nm;
  std::optional<double> frictionEstimate;  // the estimate made at this row
  std::string frictionNote;                // why none was made
  std::vector<std::string> alerts;
  std::vector<std::string> issues;        // "MNEMONIC reason (value unit): detail"
  std::vector<std::string> issueReasons;  // reason of each listed issue
  std::size_t issuesOmitted = 0;
  std::string rowError;  // non-empty: the row was malformed and skipped
  // With a well: the friction estimate's place (friction-versus-depth log) and the well's
  // expected surface figure at this row.
  std::optional<double> frictionBitDepth_m, frictionSigma;
  bool frictionAtBound = false;  // the figure lies outside what the friction range spans
  std::string frictionOperation, frictionHole;       // pick_up ...; open | cased
  std::string wellOperation;                         // the expected figure's operation
  std::optional<double> wellExpected, wellMeasured;  // N (hookload) or N m (torque)
};

struct ReplaySummary {
  std::string log, source, model;
  std::string well;  // empty: no well
  std::size_t rows = 0;
  double elapsed_s = 0.0;
  std::string truncated;
};

void writeAdvisoriesCsv(const std::string& path, const std::vector<ReplayRecord>& records);
// replay.json: counts per rig state and per issue kind, skipped rows, throughput. Returns its text.
std::string writeReplayJson(const std::string& path, const ReplaySummary& s,
                            const std::vector<ReplayRecord>& records);
// torque.svg (measured vs predicted with the 95 % band), friction.svg, rig_state.svg.
void writeReplayPlots(const std::string& dir, const std::vector<ReplayRecord>& records);
// With a well: friction_log.csv and friction_log.svg, the estimates against bit depth.
void writeFrictionLog(const std::string& dir, const std::vector<ReplayRecord>& records);

}  // namespace annulus::cli

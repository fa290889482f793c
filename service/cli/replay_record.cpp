#include "cli/replay_record.hpp"

#include "annulus/core/error.hpp"

namespace annulus::cli {

std::string describeIssue(const std::string& mnemonic, const std::string& reason,
                          const std::optional<double>& value, const std::string& unit,
                          const std::string& detail) {
  std::string s = mnemonic + " " + reason;
  s += " (" + (value ? formatNumber(*value) : std::string("no value"));
  if (!unit.empty()) s += " " + unit;
  s += "): " + detail;
  return s;
}

void fillRecord(const telemetry::Advisory& a, ReplayRecord& r) {
  r.time_unix_ms = a.time_unix_ms;
  if (!r.depth_m) r.depth_m = a.bitDepth_m;
  r.rigState = telemetry::toString(a.rigState);
  r.point = a.point;
  if (a.prediction) {
    r.predictedTorque_Nm = a.prediction->frictionTorque_Nm;
    if (a.prediction->risk.level == RiskLevel::High)
      r.alerts.push_back("lateral resonance risk HIGH (mode " +
                         std::to_string(a.prediction->risk.nearestMode) + ", " +
                         a.prediction->risk.nearestExcitation + ")");
    if (!a.prediction->inEnvelope) r.alerts.push_back("outside the calibrated envelope");
  } else {
    r.alerts.push_back("no prediction: " + a.predictionError);
  }
  r.measuredTorque_Nm = a.measuredTorque_Nm;
  if (a.friction.latest) r.frictionEstimate = a.friction.latest->frictionCoefficient;
  r.frictionNote = a.friction.latest ? a.friction.latest->note : a.friction.skippedReason;
  if (a.friction.trend && a.friction.trend->alert) r.alerts.push_back(a.friction.trend->message);
  for (const telemetry::ChannelIssue& i : a.issues) {
    r.issues.push_back(
        describeIssue(i.mnemonic, telemetry::toString(i.reason), i.value, i.unit, i.detail));
    r.issueReasons.push_back(telemetry::toString(i.reason));
  }
  r.issuesOmitted = a.issuesOmitted;
  if (const auto& p = a.friction.wellPoint) {
    r.frictionBitDepth_m = p->bitDepth_m;
    r.frictionSigma = p->sigma;
    r.frictionOperation = p->operation;
    r.frictionHole = p->openHole ? "open" : "cased";
    r.frictionAtBound = a.friction.latest && a.friction.latest->atBound;
  }
  if (a.well) {
    r.wellOperation = a.well->operation;
    r.wellExpected = a.well->expected;
    r.wellMeasured = a.well->measured;
  }
}

}  // namespace annulus::cli

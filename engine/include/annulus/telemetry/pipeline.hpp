#pragma once
// The one per-frame path every telemetry source uses (docs/design.md "The rig side"): raw frame ->
// conditioned channels + issues -> rig state -> operating point -> prediction -> friction
// estimate on steady windows -> Advisory. gRPC StreamAdvisories, `annulus replay` and the WITS0
// adapter all drive this class, so a replay reproduces what the live server would have said.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "annulus/advisory/advisor.hpp"
#include "annulus/advisory/friction.hpp"
#include "annulus/advisory/types.hpp"
#include "annulus/telemetry/conditioner.hpp"
#include "annulus/telemetry/config.hpp"
#include "annulus/telemetry/frame.hpp"
#include "annulus/telemetry/friction_window.hpp"
#include "annulus/telemetry/rig_state.hpp"
#include "annulus/well/well.hpp"

namespace annulus::telemetry {

// Per-stream settings (StreamConfig on gRPC, flags on replay).
struct StreamSettings {
  OperatingPoint base;         // inputs no channel carries, and the fallback past the hold
  double interval_s = 0.0;     // an advisory at most this often in frame time; 0 = every frame
  double sealTorque_Nm = 0.0;  // rig no-load torque subtracted from TQA
  double bitFrictionCoefficient = 0.0;
  double bitRadius_m = 0.0;
  advisory::FrictionTrend::Config trend;
  // The whole well (docs/torque-drag.md sec. 12). With one, the friction estimate is the well's
  // calibration from TQA (rotating) or HKLA (tripping) at the frame's bit depth, and each advisory
  // in those rig states carries the well's expected surface figure. Null: TQA is compared with
  // the section's torque after seal and bit torque (today's behaviour, a laboratory rig).
  std::shared_ptr<const well::Well> well;
  double blockWeight_N = 0.0;  // travelling block weight, subtracted from HKLA (well only)
};

// The well's expected surface figure at one frame (a well configured, an applicable rig state).
struct WellFigures {
  std::string operation;  // pick_up | slack_off | rotating_off_bottom | drilling
  double bitDepth_m = 0.0;
  bool torque = false;    // the figure is the surface torque (N m); else the hookload (N)
  double expected = 0.0;  // at the well file's friction: hookload (block weight excluded) or torque
  double expectedSigma = 0.0;      // the section's sigma (torque)
  std::optional<double> measured;  // HKLA - block weight, or TQA - seal torque, this frame
  std::string sectionNote;         // which model gave the section, or why none
};

// One friction estimate from the well: where and from what.
struct WellFrictionPoint {
  double bitDepth_m = 0.0;
  std::string operation;  // pick_up | slack_off | rotating_off_bottom | drilling
  bool openHole = false;  // the coefficient estimated: open hole (else cased)
  double friction = 0.0, sigma = 0.0;
  bool torque = false;
  double measured = 0.0, expected = 0.0;  // the figure, and at the well file's friction
};

// The no-well note every emitted advisory with a torque comparison carries.
inline constexpr const char* kNoWellNote =
    "no well configured: surface torque compared with the section torque after seal and bit "
    "torque";

struct FrictionReport {
  std::optional<advisory::FrictionEstimate> latest;     // this frame's estimate, if one was made
  std::optional<advisory::FrictionTrend::State> trend;  // after the newest estimate in the trend
  std::optional<advisory::FrictionEstimate> newest;     // the newest estimate on the stream
  std::uint64_t estimates = 0;                          // on this stream so far
  std::string skippedReason;                            // why this frame made no estimate
  std::optional<WellFrictionPoint> wellPoint;   // with a well: this frame's estimate, if made
  std::optional<WellFrictionPoint> wellNewest;  // with a well: the newest on the stream
};

struct Advisory {
  bool emitted = false;  // false: not due yet (interval); its issues go with the next advisory
  std::optional<std::int64_t> time_unix_ms;
  std::uint64_t framesReceived = 0;
  OperatingPoint point;                     // the operating point used, SI
  std::optional<Prediction> prediction;     // nothing when the model could not answer
  std::string predictionError;              // why, when it could not
  std::optional<double> measuredTorque_Nm;  // fresh TQA of this frame
  std::optional<double> bitDepth_m, holeDepth_m, hookload_N;
  RigState rigState = RigState::Unknown;
  std::vector<ChannelIssue> issues;  // capped (TelemetryConfig::maxIssuesPerAdvisory)
  std::size_t issuesOmitted = 0;
  FrictionReport friction;
  std::vector<std::string> notes;
  std::string wellName;             // empty: no well configured
  std::optional<WellFigures> well;  // emitted advisories in an applicable rig state
};

// Throws InputError naming the setting for anything out of range (the only way a stream ends).
void validate(const StreamSettings& s);

class Pipeline {
 public:
  Pipeline(TelemetryConfig config, StreamSettings settings);
  // Never throws for anything in the frame: every bad value becomes a channel issue.
  Advisory process(const Frame& frame, const Advisor& advisor);
  const TelemetryConfig& config() const { return config_; }

 private:
  OperatingPoint operatingPoint(const ConditionedFrame& f) const;
  void predict(Advisory& a, const Advisor& advisor) const;
  void updateFriction(Advisory& a, const ConditionedFrame& f, const Advisor& advisor);
  void wellFriction(const Advisory& a, const WindowVerdict& v, const Advisor& advisor);
  void wellFigures(Advisory& a, const Advisor& advisor) const;
  bool due(const std::optional<std::int64_t>& t) const;
  void carryIssues(const ConditionedFrame& f);

  TelemetryConfig config_;
  StreamSettings settings_;
  Conditioner conditioner_;
  RigStateDetector rigState_;
  FrictionWindow window_;
  advisory::FrictionTrend trend_;
  FrictionReport friction_;
  std::uint64_t frames_ = 0;
  std::optional<std::int64_t> lastEmitted_ms_;
  bool emittedOnce_ = false;
  std::vector<ChannelIssue> pendingIssues_;  // from frames not yet answered
  std::size_t pendingOmitted_ = 0;
};

}  // namespace annulus::telemetry

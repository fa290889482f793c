#pragma once
// The model artifact (docs/design.md "Model artifact"): one JSON file holding the schema version,
// the calibrated envelope, the normalisation, the training data, the GP hyperparameters, the
// cross-validated accuracy and the provenance, sealed by a SHA-256 checksum over its canonical
// content (the JSON without the "checksum" member, keys sorted, no whitespace).
// A loaded Model is immutable and safe to use from many threads.
#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "annulus/model/operating_point.hpp"
#include "annulus/model/prediction.hpp"
#include "annulus/rom/cokriging.hpp"
#include "annulus/rom/features.hpp"
#include "annulus/rom/gp.hpp"
#include "annulus/rom/modal_rom.hpp"
#include "annulus/rom/resonance.hpp"
#include "annulus/scenario/scenario.hpp"

namespace annulus::rom {

inline constexpr const char* kSchemaVersion = "annulus-rom/1";
// A two-level (multi-fidelity) artifact: today's keys hold the coarse level, `levels` adds the fine
// one (docs/interfaces.md "Model artifact, multi-fidelity"). A new schema, so that a loader that
// knows only one level refuses it instead of serving the coarse level.
inline constexpr const char* kSchemaVersionMultiFidelity = "annulus-rom/2";

struct EnvelopeRange {
  std::string input;  // operating-point key, e.g. "rotary_speed_rpm"
  double lo = 0.0;
  double hi = 0.0;
};

struct CvMetrics {
  double q2 = 0.0;          // 1 - sum (y - yhat)^2 / sum (y - ybar)^2
  double rmse = 0.0;        // in the output's unit
  double coverage95 = 0.0;  // fraction of held-out values inside mean +/- 1.96 std
};

struct OutputModel {
  std::string name;  // outputNames() entry
  // target "residual_to_soft_string": the GP learns t = (y - baseline - targetMean) / targetScale,
  // baseline = softStringBaseline; "residual_to_soft_string_per_work": t = ((y - baseline) / w -
  // targetMean) / targetScale, w = outputWorkScale (the energies as the torque that does them).
  std::string target = "residual_to_soft_string";
  // The w that this output's target is divided by, from outputWorkScale (rom/features.hpp).
  double workScale(const OutputVector& w, int k) const {
    return target == kTargetResidualPerWork ? w[static_cast<std::size_t>(k)] : 1.0;
  }
  double targetMean = 0.0;
  double targetScale = 1.0;
  GpHyperparameters hyper;
  CvMetrics leaveOneOut;
  CvMetrics kFold;
  int folds = 0;
  std::vector<double> observed;  // raw y of every training run, in training order
};

struct Provenance {
  std::string solver;  // e.g. "analytic-soft-string (test fixture, not physics)"
  std::string solverVersion;
  std::string engineVersion;
  std::string gitCommit;
  std::string resolutionPreset;
  std::string baseScenarioHash;
  std::vector<std::string> scenarioHashes;  // one per training run
  std::string design;                       // e.g. "maximin-lhs 40 + adaptive 8, seed 7"
  struct FailedRun {
    std::string scenarioHash;
    std::string reason;
  };
  std::vector<FailedRun> failedRuns;  // design points whose run failed: not in the fit
};

// The fine level of a two-level model, per output: y_f = rho m_c + beta + delta in the coarse
// level's normalised target (OutputModel: the same baseline, work scale, mean and scale).
struct FineOutputModel {
  CoKrigingParameters cokriging;
  std::vector<double> observed;  // raw y of every fine run, in fine-run order
  CvMetrics leaveOneOut;         // co-kriging, LOO over the fine runs
  CvMetrics coarseOnFine;        // the coarse level alone predicting the fine runs
};

struct FineLevel {
  std::string coarseName = "coarse";  // the level names of the config
  std::string name = "fine";
  std::string preset;  // the fine runs' fidelity preset (or resolution)
  std::string solver;
  std::string solverVersion;
  std::string design;  // e.g. "nested maximin 12 of 80 coarse runs, seed 20250612"
  std::vector<std::string> scenarioHashes;  // one per fine run
  std::vector<Provenance::FailedRun> failedRuns;
  std::vector<OperatingPoint> inputs;    // the fine runs' operating points
  std::vector<FineOutputModel> outputs;  // kOutputCount, in outputNames() order
};

struct ModelData {
  std::string schemaVersion = kSchemaVersion;
  std::string name;
  std::string version;
  std::string description;
  std::string createdAt;  // ISO 8601
  Provenance provenance;
  Scenario baseScenario;                // geometry and materials fixed per model
  std::vector<EnvelopeRange> envelope;  // the eight inputs, in operatingPointFields() order
  FeatureVector featureMean{};
  FeatureVector featureScale{};
  std::vector<OperatingPoint> trainingInputs;
  std::vector<OutputModel> outputs;  // kOutputCount, in outputNames() order
  ResonanceSettings resonance;
  int modeCount = 10;
  ModalRomOptions modal;  // natural frequencies: modal ROM on the structure module's FE matrices
  // Outside the envelope the std is multiplied by 1 + wideningPerRange * (distance outside the
  // box, in units of each input's calibrated range width; the largest over the inputs).
  double wideningPerRange = 4.0;
  // Present: a two-level model that serves the fine level (schema kSchemaVersionMultiFidelity).
  std::optional<FineLevel> fine;
};

class Model {
 public:
  // Builds the GP factorisations from the data; throws InputError when the data are inconsistent.
  explicit Model(ModelData data, std::string sourcePath = "");

  // Parse + validate (schema, types, finite values, sizes, checksum); InputError says what is
  // wrong.
  static std::shared_ptr<const Model> loadFile(const std::string& path);
  static std::shared_ptr<const Model> loadText(const std::string& jsonText,
                                               const std::string& sourceName = "<text>");
  std::string toJsonText(int indent = 2) const;  // includes the checksum
  void saveFile(const std::string& path) const;

  const ModelData& data() const { return data_; }
  const std::string& sourcePath() const { return sourcePath_; }
  // The coarse level's GP of an output (the only level of a single-level model).
  const GaussianProcess& gp(int output) const { return gps_[static_cast<std::size_t>(output)]; }
  bool multiFidelity() const { return !fine_.empty(); }
  // The fine level's co-kriging of an output (multiFidelity() only).
  const CoKriging& fineModel(int output) const {
    return fine_.at(static_cast<std::size_t>(output));
  }
  const ModalRom& modalRom() const { return modalRom_; }

  // Normalised GP input of an operating point (features standardised by the stored mean/scale).
  FeatureVector normalisedFeatures(const OperatingPoint& p) const;
  // Prediction without input validation (Advisor::predict validates first); the fine level of a
  // two-level model, else the only level.
  Prediction predict(const OperatingPoint& p) const;
  // The coarse level alone (equal to predict() for a single-level model).
  Prediction predictCoarse(const OperatingPoint& p) const;

 private:
  ModelData data_;
  std::string sourcePath_;
  Prediction predictWith(const OperatingPoint& p, bool fine) const;
  void buildFineLevel();  // fine_ from data_.fine (InputError when inconsistent)

  std::array<GaussianProcess, kOutputCount> gps_;
  std::vector<CoKriging> fine_;  // empty for a single-level model
  Scenario baseForPredict_;      // the base scenario without its bookkeeping strings
  ModalRom modalRom_;
};

// Checksum of the canonical content of a parsed artifact text (without "checksum").
std::string artifactChecksum(const std::string& jsonText);

}  // namespace annulus::rom

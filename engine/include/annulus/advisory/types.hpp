#pragma once
// Value types of the advisory facade (what rig software sends and gets back). SI units, the
// unit in every name. The operating point and the prediction are the model vocabulary
// (annulus/model/), shared with engine/rom; service/ maps them to proto.
#include <string>
#include <utility>
#include <vector>

#include "annulus/model/operating_point.hpp"
#include "annulus/model/prediction.hpp"

namespace annulus {

struct ModelInfo {
  std::string name;
  std::string version;
  std::string path;
  std::string schemaVersion;
  std::string createdAt;  // ISO 8601
  std::string solverVersion;
  int trainingRuns = 0;
  std::vector<std::pair<std::string, std::pair<double, double>>> envelope;  // input -> [lo, hi]
};

}  // namespace annulus

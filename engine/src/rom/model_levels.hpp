#pragma once
// The `levels` and top-level `accuracy` keys of a two-level model artifact (docs/interfaces.md
// "Model artifact, multi-fidelity"), written and read beside model.cpp's single-level keys.
#include <nlohmann/json.hpp>

#include "annulus/core/error.hpp"
#include "annulus/rom/model.hpp"

namespace annulus::rom::detail {

// Adds "levels" (coarse first) and "accuracy" (the served fine level's) to j; m.fine is set.
void writeLevels(const ModelData& m, nlohmann::json& j);

// Reads the fine level of j into m.fine (m's single-level keys read already); problems by path.
void readLevels(const nlohmann::json& j, ModelData& m, ProblemList& problems);

}  // namespace annulus::rom::detail

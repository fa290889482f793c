#pragma once
// A Prediction as JSON text (the `annulus predict --json` output), keys as in docs/interfaces.md.
#include <string>

#include "annulus/advisory/types.hpp"

namespace annulus {

std::string predictionToJsonText(const Prediction& p, int indent = 2);

}  // namespace annulus

#pragma once
// The run of a scenario lives in the run module (annulus/run/simulation.hpp).
#include "annulus/run/simulation.hpp"

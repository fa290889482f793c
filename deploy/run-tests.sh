#!/usr/bin/env bash
# Installs what is missing, builds with the given preset (default: ci) and runs the tests
# CI runs (every label but `slow`). Usage: deploy/run-tests.sh [ci|asan|release]
set -euo pipefail
cd "$(dirname "$0")/.."
preset="${1:-ci}"
bash deploy/install-deps.sh
cmake --preset "$preset"
cmake --build --preset "$preset" -j "$(nproc)"
ctest --preset "$preset"

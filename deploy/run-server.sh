#!/usr/bin/env bash
# Installs what is missing, builds (release) and runs the main job.
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/install-deps.sh
cmake --preset release
cmake --build --preset release -j "$(nproc)"
exec ./build/release/service/annulus validate models/scenarios/paper-benchmark.yaml "$@"

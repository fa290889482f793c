#!/usr/bin/env bash
# Reproduces the shipped model models/slimhole-76mm/model.json from its calibration config
# (80 real runs of the engine through the `structure` backend; resumable through the run cache)
# and its accuracy report models/slimhole-76mm/report/report.md.
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/install-deps.sh
cmake --preset release
cmake --build --preset release -j "$(nproc)" --target annulus
./build/release/service/annulus calibrate models/slimhole-76mm/calibration.yaml \
  --out models/slimhole-76mm/model.json --jobs "$(nproc)" --cache-dir var/calibration-cache "$@"
# The accuracy report (CV table, leave-one-out parity plots) beside the artifact.
exec ./build/release/service/annulus model-report models/slimhole-76mm/model.json --out models/slimhole-76mm/report

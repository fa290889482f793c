#!/usr/bin/env bash
# Reproduces the shipped model models/slimhole-76mm/model.json and its accuracy report
# models/slimhole-76mm/report/report.md.
#   deploy/calibrate-shipped-model.sh two-level  the shipped model (3.1.0, the default): the 80
#                                                two-way coupled runs below as the coarse level and
#                                                a nested subset of them rerun at 0.3 mm as the fine
#                                                level (calibration-two-level.yaml), from the
#                                                committed caches two-way-runs/ and
#                                                two-way-runs-fine/ (seconds; a missing fine run
#                                                takes 200-5500 s on one core and checkpoints, so a
#                                                killed calibration continues it)
#   deploy/calibrate-shipped-model.sh two-way    2.0.0: the 80 two-way coupled runs alone
#                                                (calibration-two-way.yaml: 64 maximin-LHS + 16
#                                                adaptive), from the committed run cache
#                                                models/slimhole-76mm/two-way-runs/ (seconds; a run
#                                                missing from it is run, 80-3200 s each on 2 cores,
#                                                and a killed calibration resumes where it stopped)
#   deploy/calibrate-shipped-model.sh two-way-initial
#                                                2.0.0-initial64: the 64 initial runs alone
#   deploy/calibrate-shipped-model.sh structure  version 1.0.0: 80 runs through the `structure`
#                                                backend (fluid as buoyancy + added mass; ~1 minute)
# Further arguments go to `annulus calibrate` (e.g. --jobs 4).
set -euo pipefail
cd "$(dirname "$0")/.."
mode=two-level
if [[ "${1:-}" == "two-level" || "${1:-}" == "two-way" || "${1:-}" == "two-way-initial" || "${1:-}" == "structure" ]]; then mode=$1; shift; fi
bash deploy/install-deps.sh
cmake --preset release
cmake --build --preset release -j "$(nproc)" --target annulus
# The runs share the cores as whole runs (--jobs); OpenMP threads inside each would only
# oversubscribe them.
export OMP_NUM_THREADS="${OMP_NUM_THREADS:-1}"
if [[ "$mode" == "two-level" ]]; then
  ./build/release/service/annulus calibrate models/slimhole-76mm/calibration-two-level.yaml \
    --out models/slimhole-76mm/model.json --jobs "$(nproc)" "$@"
elif [[ "$mode" == "two-way" ]]; then
  ./build/release/service/annulus calibrate models/slimhole-76mm/calibration-two-way.yaml \
    --out models/slimhole-76mm/model.json --jobs "$(nproc)" "$@"
elif [[ "$mode" == "two-way-initial" ]]; then
  ./build/release/service/annulus calibrate models/slimhole-76mm/calibration-two-way-initial.yaml \
    --out models/slimhole-76mm/model.json --jobs "$(nproc)" "$@"
else
  ./build/release/service/annulus calibrate models/slimhole-76mm/calibration.yaml \
    --out models/slimhole-76mm/model.json --jobs "$(nproc)" --cache-dir var/calibration-cache "$@"
fi
# The accuracy report (CV table, leave-one-out parity plots) beside the artifact.
exec ./build/release/service/annulus model-report models/slimhole-76mm/model.json --out models/slimhole-76mm/report

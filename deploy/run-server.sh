#!/usr/bin/env bash
# Installs what is missing, builds (release) and starts the gRPC advisory server on the shipped
# model: gRPC on 127.0.0.1:50051, metrics and dashboard on http://127.0.0.1:9464/, data in ./var.
# Extra arguments go to `annulus serve` (e.g. --listen 0.0.0.0:50051, --config deploy/annulus.yaml).
# Ctrl-C / SIGTERM drains in-flight calls and exits.
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/install-deps.sh
cmake --preset release
# Only the server binary: the tests and benchmarks are run-tests.sh's business.
cmake --build --preset release -j "$(nproc)" --target annulus

# The shipped model (models/slimhole-76mm/model.json) unless ANNULUS_MODEL names another.
model="${ANNULUS_MODEL:-models/slimhole-76mm/model.json}"
mkdir -p var
exec ./build/release/service/annulus serve --model "$model" --data-dir ./var "$@"

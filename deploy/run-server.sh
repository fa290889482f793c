#!/usr/bin/env bash
# Installs what is missing, builds (release) and starts the gRPC advisory server on the shipped
# model: gRPC on 127.0.0.1:50051, metrics and dashboard on http://127.0.0.1:9464/, data in ./var.
# Extra arguments go to `annulus serve` (e.g. --listen 0.0.0.0:50051, --config deploy/annulus.yaml).
# Ctrl-C / SIGTERM drains in-flight calls and exits.
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/install-deps.sh
cmake --preset release
cmake --build --preset release -j "$(nproc)"

# The shipped model is the calibrated artifact at the top of models/ (models/*.json).
model="${ANNULUS_MODEL:-}"
if [ -z "$model" ]; then
  for f in models/*.json; do
    [ -e "$f" ] && model="$f" && break
  done
fi
if [ -z "$model" ]; then
  model=tests/fixtures/analytic-model.json
  echo "run-server: no shipped model in models/*.json yet; serving the TEST FIXTURE $model" \
       "(calibrated on an analytic case, not for field use)" >&2
fi
mkdir -p var
exec ./build/release/service/annulus serve --model "$model" --data-dir ./var "$@"

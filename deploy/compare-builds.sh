#!/usr/bin/env bash
# Bit-for-bit comparison of two builds' figures, for refactors that must not move a number.
# Usage: deploy/compare-builds.sh REF_BUILD_DIR NEW_BUILD_DIR OUT_DIR [quick|short|full]
#   quick: the shipped model's predictions at five points (seconds)
#   short: + a 20 ms two-way calibration-preset run of the benchmark on one thread (a minute)
#   full:  + the verification tests' printed figures and the whole 0.4 s calibration-preset run
#          of models/scenarios/paper-benchmark.yaml on two threads (a few minutes a build)
# Compares with cmp; summary.json without its wall-time fields and git_commit. Exit 1 on a difference.
set -uo pipefail
cd "$(dirname "$0")/.."
ref=$1 new=$2 out=$3 mode=${4:-short}
mkdir -p "$out"
status=0
same() { if cmp -s "$1" "$2"; then echo "same      $3"; else echo "DIFFERENT $3"; status=1; fi; }
nowall() {
  /usr/bin/python3 - "$1" <<'PY'
import json, sys
def strip(o):
    if isinstance(o, dict):
        return {k: strip(v) for k, v in o.items() if 'wall' not in k and k != 'git_commit'}
    if isinstance(o, list):
        return [strip(x) for x in o]
    return o
print(json.dumps(strip(json.load(open(sys.argv[1]))), indent=1, sort_keys=True))
PY
}
points=("rotary_speed_rpm=600" "rotary_speed_rpm=300 flow_rate_L_min=40"
        "rotary_speed_rpm=750 feed_force_N=14000 density_kg_m3=1200"
        "rotary_speed_rpm=100 kinematic_viscosity_m2_s=5e-5 friction_coefficient=0.2"
        "rotary_speed_rpm=450 flow_rate_L_min=65 feed_force_N=3000")
for side in ref new; do
  dir=$([ "$side" = ref ] && echo "$ref" || echo "$new")
  i=0
  for p in "${points[@]}"; do
    i=$((i + 1)); args=()
    for kv in $p; do args+=(--set "$kv"); done
    "$dir/service/annulus" predict --model models/slimhole-76mm/model.json "${args[@]}" --json \
      > "$out/$side-predict-$i.json" 2>&1
  done
done
for i in 1 2 3 4 5; do same "$out/ref-predict-$i.json" "$out/new-predict-$i.json" "predict point $i"; done
[ "$mode" = quick ] && exit $status

run() {  # run SIDE BUILD SCENARIO THREADS NAME
  rm -rf "$out/$1-$5"
  OMP_NUM_THREADS=$4 "$2/service/annulus" simulate "$3" --fidelity calibration --out "$out/$1-$5" \
    > "$out/$1-$5.log" 2>&1
  nowall "$out/$1-$5/summary.json" > "$out/$1-$5.summary.json"
}
sed -e 's/^  end_time_s:.*/  end_time_s: 0.02/' -e 's/^  output_interval_s:.*/  output_interval_s: 0.001/' \
  models/scenarios/paper-benchmark.yaml > "$out/short.yaml"
printf '  averaging_start_s: 0.01\n' >> "$out/short.yaml"
for side in ref new; do run "$side" "$([ $side = ref ] && echo "$ref" || echo "$new")" "$out/short.yaml" 1 short; done
same "$out/ref-short/timeseries.csv" "$out/new-short/timeseries.csv" "20 ms run: timeseries.csv"
same "$out/ref-short.summary.json" "$out/new-short.summary.json" "20 ms run: summary.json"
[ "$mode" = short ] && exit $status

for side in ref new; do
  dir=$([ "$side" = ref ] && echo "$ref" || echo "$new")
  OMP_NUM_THREADS=2 "$dir/tests/annulus_verification_tests" 2>&1 | grep -v '^\[\|^$\|^Note\|^Running' \
    > "$out/$side-verification.txt"
  run "$side" "$dir" models/scenarios/paper-benchmark.yaml 2 benchmark
done
same "$out/ref-verification.txt" "$out/new-verification.txt" "verification tests' printed figures"
same "$out/ref-benchmark/timeseries.csv" "$out/new-benchmark/timeseries.csv" "benchmark run: timeseries.csv"
same "$out/ref-benchmark.summary.json" "$out/new-benchmark.summary.json" "benchmark run: summary.json"
exit $status

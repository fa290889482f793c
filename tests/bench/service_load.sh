#!/usr/bin/env bash
# Service figures (issues "Service" and "Recomputation jobs"), measured on loopback against the
# shipped model: Predict latency at fixed open-loop rates, with and without a recomputation
# running, and the time from kill -9 of the server to its interrupted job running again.
#   tests/bench/service_load.sh [BUILD_DIR] [DURATION_S]     (default build/release, 10 s)
# Prints one JSON object per measurement and a summary table. Not a CI test (label slow).
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build=${1:-$root/build/release}
duration=${2:-10}
bin=$build/service/annulus
[[ -x "$bin" ]] || { echo "service_load.sh: $bin not built" >&2; exit 2; }
work=$(mktemp -d /tmp/annulus-service-load.XXXXXX)
port=$(( 20000 + RANDOM % 20000 ))
target=127.0.0.1:$port
point=(--set rotary_speed_rpm=600 --set feed_force_N=10000 --set flow_rate_L_min=50
       --set kinematic_viscosity_m2_s=1e-5 --set density_kg_m3=1100 --set friction_coefficient=0.25
       --set formation_modulus_Pa=52e9 --set pump_pressure_Pa=2e6)
pid=
cleanup() { [[ -n "$pid" ]] && kill -9 "$pid" 2>/dev/null || true; rm -rf "$work"; }
trap cleanup EXIT

start_server() {
  rm -f "$work/ready.json"
  "$bin" serve --model "$root/models/slimhole-76mm/model.json" --listen "$target" --no-metrics \
    --data-dir "$work/var" --ready-file "$work/ready.json" >>"$work/server.log" 2>&1 &
  pid=$!
  for _ in $(seq 600); do [[ -s "$work/ready.json" ]] && return 0; sleep 0.01; done
  echo "server did not start:" >&2; cat "$work/server.log" >&2; exit 1
}
field() { /usr/bin/python3 -c "import json,sys; d=json.load(sys.stdin); print(d$1)"; }
state_of() { "$bin" client recomputation "$1" --target "$target" | field "['state']"; }
attempts_of() { "$bin" client recomputation "$1" --target "$target" | field ".get('attempts', 0)"; }
submit() {  # a two-way coupled recomputation at the calibration preset on the model's geometry
  "$bin" client recompute --target "$target" "${point[@]}" --fidelity calibration --fluid-model two-way | field "['name']"
}
wait_running() {
  for _ in $(seq 3000); do [[ "$(state_of "$1")" == RECOMPUTATION_STATE_RUNNING ]] && return 0; sleep 0.02; done
  echo "recomputation $1 never ran" >&2; exit 1
}

start_server
"$bin" client loadgen --target "$target" --rate 500 --duration 2 "${point[@]}" --json >/dev/null  # warm-up
declare -A result
for rate in 1000 2000 5000; do
  result[idle_$rate]=$("$bin" client loadgen --target "$target" --rate "$rate" --duration "$duration" "${point[@]}" --json)
  echo "{\"case\": \"idle\", \"rate_per_s\": $rate, \"result\": ${result[idle_$rate]}}"
done

job=$(submit)
wait_running "$job"
result[busy_2000]=$("$bin" client loadgen --target "$target" --rate 2000 --duration "$duration" "${point[@]}" --json)
busy_state=$(state_of "$job")
echo "{\"case\": \"recomputation running\", \"job\": \"$job\", \"job_state_after\": \"$busy_state\", \"rate_per_s\": 2000, \"result\": ${result[busy_2000]}}"

# kill -9 while the job runs; restart; time until the job runs again (attempt 2).
kill -9 "$pid"; wait "$pid" 2>/dev/null || true
t0=$(date +%s.%N)
start_server
t_ready=$(date +%s.%N)
for _ in $(seq 3000); do
  if [[ "$(state_of "$job")" == RECOMPUTATION_STATE_RUNNING && "$(attempts_of "$job")" -ge 2 ]]; then break; fi
  sleep 0.01
done
t1=$(date +%s.%N)
restart=$(/usr/bin/python3 -c "print(round($t1 - $t0, 3))")
ready=$(/usr/bin/python3 -c "print(round($t_ready - $t0, 3))")
echo "{\"case\": \"kill -9 restart\", \"job\": \"$job\", \"attempts\": $(attempts_of "$job"), \"server_ready_s\": $ready, \"job_running_again_s\": $restart}"

p99() { echo "$1" | field "['p99_ms']"; }
p50() { echo "$1" | field "['p50_ms']"; }
p999() { echo "$1" | field "['p999_ms']"; }
ach() { echo "$1" | field "['achieved_rate_per_s']"; }
fail() { echo "$1" | field "['failed']"; }
printf '\n| case | rate /s | achieved /s | p50 ms | p99 ms | p99.9 ms | failed |\n|---|---|---|---|---|---|---|\n'
for k in idle_1000 idle_2000 idle_5000 busy_2000; do
  r=${result[$k]}
  printf '| %s | %s | %.0f | %.3f | %.3f | %.3f | %s |\n' "${k%_*}" "${k#*_}" "$(ach "$r")" "$(p50 "$r")" "$(p99 "$r")" "$(p999 "$r")" "$(fail "$r")"
done
echo "kill -9 -> server ready ${ready} s, job running again (attempt 2) ${restart} s"

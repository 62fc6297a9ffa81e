#!/bin/bash
# `make test` on a loaded machine: RUNS runs, one after the other, each beside BURNERS CPU burners
# (busy loops, one per core by default; stress-ng --cpu N does the same). Prints one line per run
# (pass/fail, wall seconds, the test counts) and exits non-zero if any run failed. The burners are
# stopped on every exit path.
#   tools/loaded_test.sh [RUNS] [BURNERS]      (defaults: 3 runs, one burner per core)
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${1:-3}
burners=${2:-$(nproc)}
log_dir=${LOADED_LOG_DIR:-out/loaded}
mkdir -p "$log_dir"

pids=()
stop_burners() {
  for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null || true; done
  wait 2>/dev/null || true
}
trap stop_burners EXIT INT TERM

for _ in $(seq "$burners"); do
  /bin/sh -c 'while :; do :; done' &
  pids+=($!)
done
echo "loaded_test: $runs runs of make test beside $burners CPU burners on $(nproc) cores"

failed=0
for run in $(seq "$runs"); do
  start=$(date +%s)
  if make test >"$log_dir/run$run.log" 2>&1; then verdict=pass; else verdict=FAIL; failed=$((failed + 1)); fi
  summary=$(grep -E '^Summary:' "$log_dir/run$run.log" | tail -n 1 || true)
  echo "run $run: $verdict in $(( $(date +%s) - start )) s; ${summary:-no summary} (log $log_dir/run$run.log)"
done
echo "loaded_test: $failed of $runs runs failed"
[ "$failed" -eq 0 ]

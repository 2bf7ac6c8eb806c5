#!/usr/bin/env bash
# The full seeded stress test and its report, docs/stress.md.
#
# Runs the #[ignore]d test `stress_full` of tests/stress.rs: 500 random scenes with their full
# input schedules, then 600 s of the default scene, every run through the FMU's FMI 2.0 functions
# in a child process with a CPU-time budget. The seeds go in chunks (one cargo test process per
# chunk, each well under ten minutes); every result is appended to a JSON-lines file, and a last
# invocation checks all of them and writes the report. Exits non-zero when a run failed or
# overran its budget (the report lists them with their seeds).
#
# Environment (all optional):
#   STRESS_FULL_SEEDS  number of seeds (default 500)
#   STRESS_CHUNK       seeds per process (default 25)
#   STRESS_JOBS        child processes in parallel (default 1; CPU budgets keep results comparable)
#   STRESS_RESUME=1    keep the results file and skip the seeds already in it
#   STRESS_RESULTS     results file (default $CARGO_TARGET_DIR/stress/results.jsonl)
#   STRESS_REPORT      report (default docs/stress.md)
#   STRESS_CASES_DIR   where the scene files of the seeds that did not complete are copied (default $TARGET/stress/cases)
set -euo pipefail
cd "$(dirname "$0")/.."

target=${CARGO_TARGET_DIR:-target}
seeds=${STRESS_FULL_SEEDS:-500}
chunk=${STRESS_CHUNK:-25}
results=${STRESS_RESULTS:-$target/stress/results.jsonl}
report=${STRESS_REPORT:-docs/stress.md}
export STRESS_CASES_DIR=${STRESS_CASES_DIR:-$target/stress/cases}
mkdir -p "$(dirname "$results")" "$STRESS_CASES_DIR"
if [[ "${STRESS_RESUME:-0}" != 1 ]]; then
  : > "$results"
fi
touch "$results"

have() { grep -q "\"name\":\"$1\"" "$results"; }

# Build once and run that binary throughout, so that every chunk tests the same engine.
bin=$(cargo test --release --test stress --no-run 2>&1 | tee /dev/stderr |
  sed -n 's/.*Executable tests\/stress.rs (\(.*\))/\1/p' | tail -1)
[[ -x "$bin" ]] || { echo "stress_full.sh: no test binary found" >&2; exit 1; }
test_cmd=(nice -n 10 "$bin" stress_full --exact --ignored --nocapture)
rev=$(git rev-parse --short HEAD 2>/dev/null || echo unknown)
git diff --quiet HEAD -- src 2>/dev/null || rev="$rev with uncommitted changes in src/"
export STRESS_REVISION="$rev"

start=$(date +%s)
for ((a = 0; a < seeds; a += chunk)); do
  b=$((a + chunk < seeds ? a + chunk : seeds))
  todo=()
  for ((s = a; s < b; s++)); do
    have "seed $s" || todo+=("$s")
  done
  if ((${#todo[@]} == 0)); then
    continue
  fi
  list=$(IFS=,; echo "${todo[*]}")
  echo "== seeds ${todo[0]}..${todo[-1]} (${#todo[@]}), $(( $(date +%s) - start )) s so far" >&2
  # A chunk with a failed run exits non-zero; the report below decides.
  STRESS_SEEDS="$list" STRESS_RESULTS="$results" "${test_cmd[@]}" || true
done
if ! have "default scene, 600 s"; then
  echo "== 600 s of the default scene" >&2
  STRESS_SEEDS=none STRESS_LONG=1 STRESS_RESULTS="$results" "${test_cmd[@]}" || true
fi
echo "== report -> $report ($(( $(date +%s) - start )) s)" >&2
STRESS_REPORT_FROM="$results" STRESS_REPORT="$report" "${test_cmd[@]}"

#!/usr/bin/env bash
# The work-precision benchmark: sets up (scripts/setup.sh), builds the bench target, runs
# `cargo bench --bench work_precision` pinned to one core (taskset -c ${BENCH_CPU:-0}; release
# profile), and draws the log-log diagram of run time against error with scripts/plot_benchmarks.py.
#
#   bash scripts/benchmark.sh                  # full run (~15 min of CPU): docs/benchmarks.{md,csv,png}
#   bash scripts/benchmark.sh --quick          # short durations, few tolerances (development)
#   bash scripts/benchmark.sh rotation fmu     # only these sections (substring filter)
#   bash scripts/benchmark.sh --budget 30      # CPU-time budget per run [s] (default 30; quick 10)
#   bash scripts/benchmark.sh --out DIR        # write benchmarks.{md,csv,png} into DIR
#
# A quick or filtered run writes into $CARGO_TARGET_DIR/work_precision (default target/...) unless
# --out is given, so that it never replaces the published numbers in docs/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cargo bench --bench work_precision --no-run

out=""
partial=0
args=("$@")
for ((i = 0; i < ${#args[@]}; i++)); do
  case "${args[$i]}" in
    --out) out="${args[$((i + 1))]:-}"; i=$((i + 1)) ;;
    --budget) i=$((i + 1)) ;;
    --quick) partial=1 ;;
    -*) ;;
    *) partial=1 ;;
  esac
done
if [ -z "$out" ]; then
  if [ "$partial" = 1 ]; then
    out="${CARGO_TARGET_DIR:-target}/work_precision"
  else
    out="docs"
  fi
fi

pin=()
if command -v taskset >/dev/null 2>&1; then
  pin=(taskset -c "${BENCH_CPU:-0}")
else
  echo "benchmark: taskset not found, running unpinned" >&2
fi
"${pin[@]}" cargo bench --bench work_precision -- "$@"
.venv/bin/python scripts/plot_benchmarks.py "$out/benchmarks.csv" "$out/benchmarks.png"

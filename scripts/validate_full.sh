#!/usr/bin/env bash
# The full thesis validation: every case of fmpy_checks/test_thesis_*.py including the
# long variants (pytest --long), then docs/VALIDATION.md from the recorded rows. Sets itself up like
# the other commands (scripts/setup.sh: apt packages, .venv).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
fmu=$(cargo run --quiet --release --bin package-fmu | tail -n 1)
echo "FMU: $fmu"
INSTRUMENT_IN_TUBE_FMU="$fmu" .venv/bin/python -m pytest -q -p no:cacheprovider --long fmpy_checks/ -k thesis "$@"
.venv/bin/python scripts/validation_report.py

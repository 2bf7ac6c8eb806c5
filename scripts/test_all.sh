#!/usr/bin/env bash
# Sets up and runs every check: formatting, clippy and rustdoc (warnings are errors), the Rust unit and
# integration tests (release profile: the physics tests integrate seconds of simulated time), then
# packages the FMU and runs the fmpy checks against it (fmpy_checks/). pytest collecting no test
# (exit code 5) fails the run like any other failure.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cargo fmt --check
cargo clippy --all-targets -- -D warnings
RUSTDOCFLAGS="-D warnings" cargo doc --no-deps --quiet
cargo test --release
fmu=$(cargo run --quiet --release --bin package-fmu | tail -n 1)
echo "FMU: $fmu"
set +e
INSTRUMENT_IN_TUBE_FMU="$fmu" .venv/bin/python -m pytest -q -p no:cacheprovider fmpy_checks
rc=$?
set -e
if [ "$rc" -eq 5 ]; then
  echo "test_all: pytest collected no test in fmpy_checks/" >&2
  exit 1
fi
exit "$rc"

#!/usr/bin/env bash
# Installs FMI++ 2.1 (the `fmipp` package of PyPI, a source distribution) into .venv, for
# fmpy_checks/test_other_masters.py. Needs swig and the Boost filesystem/system libraries (Debian
# packages, installed by scripts/setup.sh). FMI++'s Model Exchange integrators are written against
# SUNDIALS up to 5, while Debian 12 ships SUNDIALS 6 with another API; the checks use FMI++'s
# Co-Simulation master only, so the build leaves SUNDIALS out: its setup.py gets the USE_SUNDIALS
# macro and the two SUNDIALS libraries removed (FMI++ builds without them, with fewer ME
# integrators). Does nothing when fmipp imports already.
set -euo pipefail
cd "$(dirname "$0")/.."
py=.venv/bin/python
if "$py" -c "import fmipp" >/dev/null 2>&1; then
  exit 0
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$py" -m pip download -q --disable-pip-version-check --no-deps --no-binary :all: fmipp==2.1.0 -d "$work"
tar -xzf "$work"/fmipp-2.1.0.tar.gz -C "$work"
setup="$work/fmipp-2.1.0/setup.py"
sed -i "s/    ( 'USE_SUNDIALS', None ),//; s/, '-DUSE_SUNDIALS' \]/ ]/; /'-lsundials_cvode',/d; /'-lsundials_nvecserial'/d" "$setup"
if grep -q -i "sundials_cvode\|'USE_SUNDIALS'" "$setup"; then
  echo "install_fmipp: could not take SUNDIALS out of $setup" >&2
  exit 1
fi
"$py" -m pip install -q --disable-pip-version-check "$work/fmipp-2.1.0"
"$py" -c "import fmipp"

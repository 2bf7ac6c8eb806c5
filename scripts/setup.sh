#!/usr/bin/env bash
# Installs what the project needs on a fresh Debian machine with the Rust toolchain and Python 3:
# Debian packages (as root, when missing: a C toolchain, python3-venv, and libclang-dev for the
# FMI headers' bindings), and a Python venv in .venv with the pinned packages of
# scripts/requirements.txt (fmpy, numpy, matplotlib, pytest; cargo-zigbuild and ziglang for the
# portable FMU binary; libcosimpy, a second FMI master; dask, distributed and pyarrow for the
# parameter studies), the studies package itself (instrument_in_tube_studies/, `pip install -e .`
# with the repository's pyproject.toml, which describes that Python package only), then FMI++ (a third master, built from its
# PyPI sdist by scripts/install_fmipp.sh; swig and Boost are the Debian packages it needs).
set -euo pipefail
cd "$(dirname "$0")/.."
have_deb() { dpkg-query -W -f='${Status}' "$1" 2>/dev/null | grep -q "install ok installed"; }
need_apt=()
command -v cc >/dev/null 2>&1 || need_apt+=(build-essential)
command -v python3 >/dev/null 2>&1 || need_apt+=(python3)
python3 -c "import venv, ensurepip" >/dev/null 2>&1 || need_apt+=(python3-venv)
if command -v dpkg-query >/dev/null 2>&1; then
  have_deb libclang-dev || need_apt+=(libclang-dev)
  # FMI++ (fmpy_checks/test_other_masters.py) is built from source: scripts/install_fmipp.sh.
  for p in swig libboost-filesystem-dev libboost-system-dev; do
    have_deb "$p" || need_apt+=("$p")
  done
fi
if [ ${#need_apt[@]} -gt 0 ]; then
  if [ "$(id -u)" = 0 ]; then
    echo "setup: installing ${need_apt[*]}"
    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${need_apt[@]}"
  else
    echo "missing Debian packages: ${need_apt[*]} (run as root or install them)" >&2
    exit 1
  fi
fi
if [ ! -x .venv/bin/python ]; then
  python3 -m venv .venv
fi
.venv/bin/python -m pip install -q --disable-pip-version-check -r scripts/requirements.txt
# The studies package, editable (once; -I keeps the working directory off sys.path for the check).
if ! .venv/bin/python -I -c "import instrument_in_tube_studies as m, sys; sys.exit(m.__file__ != '$PWD/instrument_in_tube_studies/__init__.py')" 2>/dev/null; then
  .venv/bin/python -m pip install -q --disable-pip-version-check --no-deps -e .
fi
bash scripts/install_fmipp.sh

#!/usr/bin/env bash
# The Python package (issue 14): python/dev.sh makes or refreshes the virtual environment
# python/.venv (pip installs maturin, pytest, numpy, scikit-learn, pandas from PyPI), builds the
# CLI the tests compare with and the package into the venv, and runs pytest; its exit status is
# pytest's. Needs ../shared beside the repository (the tests read shared/haf in place).
set -euo pipefail
bash python/dev.sh

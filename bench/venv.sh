#!/usr/bin/env bash
# Creates (once) the Python environment used only by the comparison scripts in bench/:
# scikit-learn and numpy in bench/.venv. Never a runtime dependency of topograsp.
# Prints the path of the venv's python.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
venv="$here/.venv"
if [ ! -x "$venv/bin/python" ] || ! "$venv/bin/python" -c "import sklearn, numpy" >/dev/null 2>&1; then
  python3 -m venv "$venv" >&2
  "$venv/bin/pip" install --quiet --disable-pip-version-check "scikit-learn>=1.5" numpy scipy >&2
fi
echo "$venv/bin/python"

#!/usr/bin/env bash
# Installs what the tests need and is missing; scripts/test-all.sh and .ci/run call it:
#   1. the Debian packages listed in scripts/apt-packages.txt (chromium and chromium-driver for
#      the browser tests, ROS 1 for the roscore test, python3-venv), with one `apt-get update`
#      and only when one is missing (needs root or sudo);
#   2. the virtual environment python/.venv with python/requirements-test.txt (maturin, pytest,
#      numpy, scikit-learn, pandas) for the Python package's tests.
set -euo pipefail
cd "$(dirname "$0")/.."

missing=()
while read -r line; do
  pkg="${line%%#*}"
  pkg="${pkg//[[:space:]]/}"
  [ -n "$pkg" ] || continue
  dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || missing+=("$pkg")
done < scripts/apt-packages.txt

if [ ${#missing[@]} -gt 0 ]; then
  echo "== installing Debian packages: ${missing[*]}"
  sudo=""
  if [ "$(id -u)" -ne 0 ]; then
    command -v sudo >/dev/null || {
      echo "error: these Debian packages are missing and I am not root (no sudo): ${missing[*]}" >&2
      exit 2
    }
    sudo="sudo"
  fi
  export DEBIAN_FRONTEND=noninteractive
  $sudo apt-get update -qq
  $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

bash python/dev.sh --venv-only

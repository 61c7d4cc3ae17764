#!/usr/bin/env bash
# Every test of the project in one command (the README's test command, and what CI runs):
#   1. installs the Debian packages listed in scripts/apt-packages.txt that are missing
#      (one `apt-get update`; needs root or sudo);
#   2. runs `cargo test --workspace` with the browser required (TOPOGRASP_REQUIRE_BROWSER=1:
#      a browser test that cannot start chromium fails instead of skipping);
#   3. runs every scripts/tests.d/*.sh in name order (the Python package's pytest suite, ...).
# Arguments are passed to `cargo test` (e.g. `scripts/test-all.sh -- --test-threads 1`).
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

export TOPOGRASP_REQUIRE_BROWSER=1
if [ -z "${TOPOGRASP_CHROMIUM:-}" ]; then
  TOPOGRASP_CHROMIUM="$(command -v chromium || command -v chromium-browser || true)"
fi
[ -n "$TOPOGRASP_CHROMIUM" ] || { echo "error: chromium not found after installing it" >&2; exit 2; }
export TOPOGRASP_CHROMIUM

echo "== cargo test --workspace"
cargo test --workspace "$@"

shopt -s nullglob
for suite in scripts/tests.d/*.sh; do
  echo "== $suite"
  bash "$suite"
done
echo "== all tests passed"

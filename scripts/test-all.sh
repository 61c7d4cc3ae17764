#!/usr/bin/env bash
# Every test of the project in one command (the README's test command, and what CI runs):
#   1. installs what the tests need and is missing (scripts/install-test-deps.sh: the Debian
#      packages of scripts/apt-packages.txt, chromium among them, and the Python venv);
#   2. runs `cargo test --workspace` with the browser required (TOPOGRASP_REQUIRE_BROWSER=1:
#      a browser test that cannot start chromium fails instead of skipping);
#   3. runs every scripts/tests.d/*.sh in name order (the Python package's pytest suite, ...).
# Arguments are passed to `cargo test` (e.g. `scripts/test-all.sh -- --test-threads 1`).
set -euo pipefail
cd "$(dirname "$0")/.."

scripts/install-test-deps.sh
export TOPOGRASP_VENV_READY=1  # python/dev.sh need not run pip again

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

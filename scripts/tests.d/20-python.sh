#!/usr/bin/env bash
# The Python package (issue 14). Its binding crate is outside the root workspace, so the root's
# fmt and clippy do not see it: they run here first. Then python/dev.sh makes or refreshes the
# virtual environment python/.venv (pip installs maturin, pytest, numpy, scikit-learn, pandas
# from PyPI), builds the CLI the tests compare with and the package into the venv, and runs
# pytest; its exit status is pytest's. Needs ../shared beside the repository (the tests read
# shared/haf in place).
set -euo pipefail
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$PWD/target}"
echo "== python/: cargo fmt --check, cargo clippy -D warnings"
cargo fmt --manifest-path python/Cargo.toml --check
cargo clippy --quiet --manifest-path python/Cargo.toml --all-targets -- -D warnings
bash python/dev.sh

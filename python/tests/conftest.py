"""Shared fixtures: the CLI binary the tests compare with, ../shared, and helpers."""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
SHARED = ROOT.parent / "shared"


def _cli_path() -> Path:
    env = os.environ.get("TOPOGRASP_CLI")
    return Path(env) if env else ROOT / "target" / "debug" / "topograsp"


@pytest.fixture(scope="session")
def cli():
    """Runs the topograsp CLI (built by dev.sh) and returns the completed process; the CLI
    must exist: these tests compare against it, they are never skipped for its absence."""
    path = _cli_path()
    assert path.is_file(), f"{path} not found: build it with `cargo build -p topograsp` (dev.sh does)"

    def run(*args, ok=True, cwd=None):
        r = subprocess.run(
            [str(path), *map(str, args)], capture_output=True, text=True, cwd=cwd
        )
        if ok:
            assert r.returncode == 0, f"topograsp {' '.join(map(str, args))}: {r.stderr}"
        return r

    return run


@pytest.fixture(scope="session")
def shared() -> Path:
    """../shared (haf_grasping's recorded data), read in place. Its absence fails the tests
    that need it (a skipped test would pass CI without testing anything)."""
    assert (SHARED / "haf" / "pcd1.pcd").is_file(), (
        f"{SHARED}/haf/pcd1.pcd not found: these tests read the shared haf_grasping data "
        "next to the repository (../shared)"
    )
    return SHARED


def write_csv_features(path: Path, X: np.ndarray, y: np.ndarray) -> None:
    """A labelled csv feature file (header label,f1..fd) holding X exactly (repr of floats)."""
    with open(path, "w") as f:
        f.write("label," + ",".join(f"f{k + 1}" for k in range(X.shape[1])) + "\n")
        for row, label in zip(X, y):
            f.write(f"{int(label):+d}," + ",".join(repr(float(v)) for v in row) + "\n")


def cli_scores(stdout: str) -> np.ndarray:
    """The scores of `topograsp predict` (one `label score` line per row)."""
    return np.array([float(line.split()[-1]) for line in stdout.splitlines() if line.strip()])


def toy_data(n: int = 120, d: int = 5, seed: int = 0):
    """A small learnable problem: labels from a noisy linear rule, +1 / -1."""
    rng = np.random.default_rng(seed)
    X = rng.normal(size=(n, d))
    w = np.arange(1, d + 1, dtype=float)
    y = np.where(X @ w + 0.3 * rng.normal(size=n) > 0, 1, -1).astype(np.int8)
    return X, y


@pytest.fixture(scope="session")
def synth_dir(tmp_path_factory, cli):
    """A small synth dataset made by the CLI (train 24 scenes, test 8, seed 3) and its grid
    datasets with flips."""
    d = tmp_path_factory.mktemp("synth")
    cli("synth", "--preset", "small", "--scenes", 24, "--test-scenes", 8, "--seed", 3, "-o", d / "s")
    for part in ("train", "test"):
        cli("grids", "--dataset", d / "s" / part, "-o", d / f"grids-{part}", "--augment", "flips")
    return d


def load_json(text: str):
    return json.loads(text)

#!/usr/bin/env python3
"""topograsp.ray against the single-process run, side by side in one process, and Ray's
per-task costs (issue 17 item 4; the figures are in docs/scale.md).

Measured, on a local Ray cluster of --num-cpus CPUs (the cluster start is timed apart):

* Ray's floor: the round trip of an empty task (submit, schedule, run, return), mean of 200;
* a shard task that has nothing to do (the grids stage sharded N ways of an experiment whose
  grids are cached): what one task costs on top of its work (worker start-up once, reading the
  experiment, checking the earlier stages' artifacts, its shard report);
* the experiment: `topograsp.run` (one process, every core through rayon) against
  `topograsp.ray.run` (one task per shard and stage, one CPU each), each from an empty output
  folder, alternating, best of --repeat; with the per-stage wall times of the Ray run.

The experiment: the `small` synth preset (--scenes training, --test-scenes test scenes), the
feature sets --sets, and per learner a 3 x 3 parameter grid (each set its own run), protocol
separate. Usage (the package built into the test venv by python/dev.sh):

    nice -n 19 python/.venv/bin/python bench/ray_scale.py --num-cpus 2

Writes bench/out/ray-scale.json and prints a table; the load average is printed beside it.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import tempfile
import time
from pathlib import Path

import ray

import topograsp
import topograsp.ray as tray

GRIDS = {
    "svm-rbf": 'C = [0.1, 1, 10], gamma = ["scale", 0.1, 1]',
    "tree": "max_depth = [3, 6, 12], min_samples_leaf = [1, 4, 16]",
    "knn": 'k = [1, 3, 9], algorithm = ["brute", "kd_tree", "auto"]',
    "forest": "n_estimators = [10, 30, 100], max_depth = [4, 8, 16]",
    "sgd": 'alpha = [0.00001, 0.0001, 0.001], loss = ["hinge", "log", "modified_huber"]',
    "svm-linear": 'C = [0.1, 1, 10], tol = [0.1, 0.01, 0.001]',
}


def experiment(out: Path, scenes: int, test_scenes: int, sets: str, learners: str) -> str:
    blocks = []
    for name in learners.split(","):
        blocks.append(f'[[learner]]\nname = "{name}"\nparams = {{ {GRIDS[name]} }}\n')
    sets_list = ", ".join(f'"{s}"' for s in sets.split(";"))
    return (
        f'output = "{out}"\nseed = 1\n[data]\n'
        f'synth = {{ preset = "small", seed = 7, scenes = {scenes}, test_scenes = {test_scenes} }}\n'
        f"[augment]\nflips = true\n[features]\nsets = [{sets_list}]\n" + "\n".join(blocks)
    )


@ray.remote(num_cpus=1)
def _empty() -> int:
    return 0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--num-cpus", type=int, default=2)
    ap.add_argument("--scenes", type=int, default=120)
    ap.add_argument("--test-scenes", type=int, default=40)
    ap.add_argument("--sets", default="cf;bcf", help="feature sets, `;`-separated")
    ap.add_argument("--learners", default="tree,knn", help="learners with a 3 x 3 grid each")
    ap.add_argument("--repeat", type=int, default=1)
    a = ap.parse_args()
    work = Path(tempfile.mkdtemp(prefix="ray-scale-"))
    load_before = open("/proc/loadavg").read().split()[:3]
    t = time.perf_counter()
    ray.init(num_cpus=a.num_cpus, include_dashboard=False, log_to_driver=False)
    ray_start = time.perf_counter() - t
    ray.get([_empty.remote() for _ in range(20)])  # warm the workers
    t = time.perf_counter()
    for _ in range(200):
        ray.get(_empty.remote())
    empty_task = (time.perf_counter() - t) / 200

    text = experiment(work / "x", a.scenes, a.test_scenes, a.sets, a.learners)
    single, on_ray, stages, single_stages = [], [], {}, {}
    runs = 0
    for i in range(a.repeat):
        for kind in ("single", "ray"):
            out = work / f"{kind}-{i}"
            t = time.perf_counter()
            if kind == "single":
                r = topograsp.run(text, output=out)
                single.append(time.perf_counter() - t)
                single_stages = dict(r["stage_seconds"])
            else:
                s: dict = {}
                r = tray.run(text, output=str(out), stage_seconds=s)
                on_ray.append(time.perf_counter() - t)
                stages = s
            runs = len(r["runs"])
    # a shard with nothing to do: the grids stage again, sharded 8 ways, on cached grids
    idle_out = work / "ray-0"
    exp_file = work / "exp.toml"
    exp_file.write_text(text)
    n_idle = 8
    t = time.perf_counter()
    ray.get(
        [
            ray.remote(tray._shard_task)
            .options(num_cpus=1)
            .remote(exp_file.read_text(), str(exp_file), str(idle_out), "grids", f"{k}/{n_idle}",
                    tray._Progress.remote(), 1, None)
            for k in range(1, n_idle + 1)
        ]
    )
    idle_task = (time.perf_counter() - t) / n_idle * a.num_cpus
    load_after = open("/proc/loadavg").read().split()[:3]
    row = {
        "num_cpus": a.num_cpus,
        "scenes": a.scenes,
        "test_scenes": a.test_scenes,
        "sets": a.sets,
        "learners": a.learners,
        "runs": runs,
        "ray_start_seconds": ray_start,
        "empty_task_seconds": empty_task,
        "idle_shard_task_seconds": idle_task,
        "single_seconds": min(single),
        "ray_seconds": min(on_ray),
        "ray_stage_seconds": stages,
        "single_stage_seconds": single_stages,
        "cache_bytes": {
            d.name: sum(f.stat().st_size for f in d.rglob("*") if f.is_file())
            for d in sorted((work / "ray-0" / "cache").iterdir())
        },
        "load_before": load_before,
        "load_after": load_after,
    }
    Path("bench/out").mkdir(parents=True, exist_ok=True)
    Path("bench/out/ray-scale.json").write_text(json.dumps(row, indent=2) + "\n")
    print(json.dumps(row, indent=2))
    ray.shutdown()
    shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    os.environ.setdefault("RAY_DEDUP_LOGS", "0")
    main()

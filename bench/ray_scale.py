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

The experiment: the synth preset --preset (`small`: --scenes training, --test-scenes test
scenes; `thesis`: the preset's own 2,869 + 1,000 scenes unless --scenes / --test-scenes are
given), the feature sets --sets, and per learner a parameter grid (each parameter set its own
run), protocol separate. `--matrix` is issue 17 item 4's run: the thesis's six feature sets x
six learners, each learner with its grid below (3 x 3, but k-NN's 3 x 2: its only other
parameter, the search method, returns identical neighbours by design). Usage (the package built
into the test venv with TOPOGRASP_BUILD=release python/dev.sh):

    nice -n 19 python/.venv/bin/python bench/ray_scale.py --num-cpus 2
    python/.venv/bin/python bench/ray_scale.py --num-cpus 2 --preset thesis --matrix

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
    # the matrix's k-NN grid: a k-d tree at 36 to 988 dimensions visits nearly every node
    "knn-matrix": 'k = [1, 3, 9], weights = ["uniform", "distance"]',
    "forest": "n_estimators = [10, 30, 100], max_depth = [4, 8, 16]",
    "sgd": 'alpha = [0.00001, 0.0001, 0.001], loss = ["hinge", "log", "modified_huber"]',
    "svm-linear": 'C = [0.1, 1, 10], tol = [0.1, 0.01, 0.001]',
    "logistic": "C = [0.1, 1, 10], tol = [0.01, 0.001, 0.0001]",
}
# the thesis's six feature sets and six learners (the `demo` experiment's matrix)
MATRIX_SETS = "haf;haf,shaf;cf;dicf;bcf;all"
MATRIX_LEARNERS = "svm-linear,svm-rbf,sgd,knn-matrix,tree,forest"


def experiment(
    out: Path, preset: str, scenes: int | None, test_scenes: int | None, sets: str, learners: str
) -> str:
    blocks = []
    for key in learners.split(","):
        name = key.removesuffix("-matrix")
        blocks.append(f'[[learner]]\nname = "{name}"\nparams = {{ {GRIDS[key]} }}\n')
    sets_list = ", ".join(f'"{s}"' for s in sets.split(";"))
    counts = "".join(
        f", {k} = {v}" for k, v in (("scenes", scenes), ("test_scenes", test_scenes)) if v is not None
    )
    return (
        f'output = "{out}"\nseed = 1\n[data]\n'
        f'synth = {{ preset = "{preset}", seed = 7{counts} }}\n'
        f"[augment]\nflips = true\n[features]\nsets = [{sets_list}]\n" + "\n".join(blocks)
    )


@ray.remote(num_cpus=1)
def _empty() -> int:
    return 0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--num-cpus", type=int, default=2)
    ap.add_argument("--preset", default="small", choices=["small", "thesis"])
    ap.add_argument("--scenes", type=int, help="training scenes (small: 120, thesis: the preset's)")
    ap.add_argument("--test-scenes", type=int, help="test scenes (small: 40, thesis: the preset's)")
    ap.add_argument("--sets", default="cf;bcf", help="feature sets, `;`-separated")
    ap.add_argument("--learners", default="tree,knn", help="learners with a grid each")
    ap.add_argument("--matrix", action="store_true", help="the thesis's 6 sets x 6 learners")
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--out", default="bench/out/ray-scale.json")
    a = ap.parse_args()
    if a.preset == "small":
        a.scenes = 120 if a.scenes is None else a.scenes
        a.test_scenes = 40 if a.test_scenes is None else a.test_scenes
    if a.matrix:
        a.sets, a.learners = MATRIX_SETS, MATRIX_LEARNERS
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

    text = experiment(work / "x", a.preset, a.scenes, a.test_scenes, a.sets, a.learners)
    single, on_ray, stages, single_stages, fits = [], [], {}, {}, {}
    runs = 0
    for i in range(a.repeat):
        for kind in ("single", "ray"):
            out = work / f"{kind}-{i}"
            print(f"== {kind} run {i + 1}/{a.repeat}, load {os.getloadavg()[0]:.2f}", flush=True)
            t = time.perf_counter()
            if kind == "single":
                r = topograsp.run(text, output=out)
                single.append(time.perf_counter() - t)
                single_stages = dict(r["stage_seconds"])
                # each learner's fit seconds, summed over its runs (the paper model's per-fit cost)
                fits: dict = {}
                for run in r["runs"]:
                    f = fits.setdefault(run["learner"], {"runs": 0, "build_seconds": 0.0})
                    f["runs"] += 1
                    f["build_seconds"] += run["build_seconds"]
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
        "preset": a.preset,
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
        "single_fit_seconds_by_learner": fits,
        "cache_bytes": {
            d.name: sum(f.stat().st_size for f in d.rglob("*") if f.is_file())
            for d in sorted((work / "ray-0" / "cache").iterdir())
        },
        "load_before": load_before,
        "load_after": load_after,
    }
    Path(a.out).parent.mkdir(parents=True, exist_ok=True)
    Path(a.out).write_text(json.dumps(row, indent=2) + "\n")
    print(json.dumps(row, indent=2))
    ray.shutdown()
    shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    os.environ.setdefault("RAY_DEDUP_LOGS", "0")
    main()

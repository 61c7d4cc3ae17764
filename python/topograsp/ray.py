"""The experiment on a Ray cluster: every stage split into Ray tasks over shards.

::

    python -m topograsp.ray run experiment.toml --address auto      # an existing cluster
    python -m topograsp.ray run experiment.toml --address local --num-cpus 2

or from Python::

    import topograsp.ray
    results = topograsp.ray.run("experiment.toml", address="local", num_cpus=2)

Stage by stage (data, grids, features, models, and grasps with ``[grasp_benchmark]``), the
driver submits one Ray task per shard ``K/N``; each task calls the library's
``run_stage_shard`` (the GIL released) and writes its units into the experiment's output
folder's content-addressed cache, exactly as ``topograsp run --stage S --shard K/N`` would. The
output folder must be a path every worker sees (a shared file system; on one machine, any
folder): the workers read the stages before theirs from it themselves, and only shard reports
(a few hundred bytes) travel through Ray. A stage starts when every shard of the stage before it
has finished. A task whose worker dies (killed, out of memory, a lost node) or that fails with
an ``OSError`` is retried up to ``max_retries`` times; a retried shard reuses every artifact it
had finished. Progress lines come from the tasks through a small Ray actor. At the end the
driver merges (``topograsp run --merge``): ``results.json``, ``results.csv`` and
``report.html`` are byte-identical, timings aside, to those of one ``topograsp run``.

Test hook: ``TOPOGRASP_RAY_KILL_ONCE=MARKER`` (read by the driver, passed to the tasks) makes
the first task of the models stage to finish a model end its worker process with ``os._exit`` unless
the file ``MARKER`` exists (which it creates first): a task killed mid-way, which Ray retries.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from typing import Any, Callable, Dict, List, Optional, Sequence

try:
    import ray
except ImportError as e:  # pragma: no cover - the message is the point
    raise ImportError(
        "topograsp.ray needs Ray: pip install 'ray>=2.10' (the test requirements hold it)"
    ) from e

from . import _native
from .experiments import Experiment, ProgressEvent, Results, _text_and_path

#: The stages in run order (``grasps`` only with ``[grasp_benchmark]``).
STAGES = ("data", "grids", "features", "models", "grasps")

KILL_ENV = "TOPOGRASP_RAY_KILL_ONCE"


@ray.remote(num_cpus=0)
class _Progress:
    """Collects the tasks' events; the driver drains them while it waits."""

    def __init__(self) -> None:
        self.events: List[Dict[str, Any]] = []

    def put(self, event: Dict[str, Any]) -> None:
        self.events.append(event)

    def drain(self) -> List[Dict[str, Any]]:
        out, self.events = self.events, []
        return out


def _shard_task(
    text: str,
    path: str,
    output: str,
    stage: str,
    shard: str,
    sink: Any,
    threads: int,
    kill_marker: Optional[str],
) -> Dict[str, Any]:
    """One shard of one stage, in a Ray worker: the library does the work (GIL released)."""
    # rayon's pool is built on first use in this worker process: as many threads as the
    # task's CPUs, so N tasks on N cores do not oversubscribe them
    os.environ.setdefault("RAYON_NUM_THREADS", str(threads))
    attempt = {"ticks": 0}

    def progress(d: Dict[str, Any]) -> None:
        if d["kind"] == "tick" and d["stage"] == "models":
            attempt["ticks"] += 1
            if (
                kill_marker
                and stage == "models"
                and attempt["ticks"] == 1
                and not os.path.exists(kill_marker)
            ):
                with open(kill_marker, "w") as f:
                    f.write(f"killed {stage} {shard} after its first unit\n")
                os._exit(17)
        if d["kind"] in ("item", "warn"):
            sink.put.remote({"stage": stage, "shard": shard, **d})

    report = _native.run_stage_shard(text, path, stage, shard, output, progress)
    return json.loads(report)


def _print_event(e: Dict[str, Any]) -> None:
    prefix = "warning: " if e["kind"] == "warn" else ""
    print(f"[{e['stage']} {e['shard']}] {prefix}{e['text']}", file=sys.stderr, flush=True)


def run(
    experiment: Experiment,
    *,
    address: Optional[str] = None,
    num_cpus: Optional[int] = None,
    shards: Optional[int] = None,
    max_retries: int = 3,
    output: Optional[str] = None,
    progress: Optional[Callable[[ProgressEvent, str], Any]] = None,
    stage_seconds: Optional[Dict[str, float]] = None,
) -> Results:
    """Runs ``experiment`` (a path, TOML text or a dict) on Ray and returns the merged results.

    ``address``: ``None`` uses Ray as already initialised (or starts a local cluster), ``"local"``
    starts a local cluster of ``num_cpus`` CPUs, anything else (``"auto"``, ``"ray://host:10001"``)
    connects to that cluster. ``shards``: tasks per stage (default: the cluster's CPUs).
    ``output`` overrides the experiment's output folder; it must be visible to every worker.
    ``progress(event, where)`` gets each task's item and warning lines (``where`` is
    ``"models 2/4"``); without it they go to stderr. ``stage_seconds``, when given, receives
    each stage's wall time (submission to the last shard's end) and the merge's.
    """
    text, path = _text_and_path(experiment)
    # the workers anchor relative paths like the driver does: absolute file and output paths
    path = os.path.abspath(path)
    checked = json.loads(_native.check_experiment(text, path))
    out = os.path.abspath(output if output is not None else checked["output"])
    if address == "local":
        if not ray.is_initialized():
            ray.init(num_cpus=num_cpus, include_dashboard=False)
    elif address is not None:
        if not ray.is_initialized():
            ray.init(address=address)
    elif not ray.is_initialized():
        ray.init(num_cpus=num_cpus, include_dashboard=False)
    n = shards or max(1, int(ray.cluster_resources().get("CPU", 1)))
    stages = [s for s in STAGES if s != "grasps" or checked.get("grasp_benchmark")]
    kill_marker = os.environ.get(KILL_ENV) or None
    sink = _Progress.remote()
    task = ray.remote(_shard_task).options(
        num_cpus=1, max_retries=max_retries, retry_exceptions=[OSError]
    )

    def relay() -> None:
        for e in ray.get(sink.drain.remote()):
            if progress is not None:
                progress(
                    ProgressEvent(e["kind"], e["stage"], e["done"], e["total"], e["text"]),
                    f"{e['stage']} {e['shard']}",
                )
            else:
                _print_event(e)

    try:
        for stage in stages:
            t = time.perf_counter()
            pending = [
                task.remote(text, path, out, stage, f"{k}/{n}", sink, 1, kill_marker)
                for k in range(1, n + 1)
            ]
            while pending:
                done, pending = ray.wait(pending, num_returns=len(pending), timeout=0.5)
                ray.get(done)  # raises the first failure (after its retries)
                relay()
            relay()
            if stage_seconds is not None:
                stage_seconds[stage] = time.perf_counter() - t
        t = time.perf_counter()
        js, table = _native.merge_experiment(text, path, out, None)
        if stage_seconds is not None:
            stage_seconds["merge"] = time.perf_counter() - t
    finally:
        ray.kill(sink)
    r = Results(json.loads(js))
    r.summary_table = table
    return r


def main(argv: Optional[Sequence[str]] = None) -> int:
    """``python -m topograsp.ray run EXPERIMENT [options]``; exit 0 ok, 2 on an error."""
    ap = argparse.ArgumentParser(
        prog="python -m topograsp.ray",
        description="Run a topograsp experiment on a Ray cluster: every stage split into "
        "one Ray task per shard, the output folder shared by the workers, the merge on the "
        "driver (the same results as `topograsp run`).",
    )
    sub = ap.add_subparsers(dest="command", required=True)
    rp = sub.add_parser("run", help="run an experiment file on Ray")
    rp.add_argument("experiment", help="the experiment file (TOML), as for `topograsp run`")
    rp.add_argument(
        "--address",
        default="local",
        help="`local` (default): start a local cluster; `auto`: the running cluster this "
        "machine belongs to; or a cluster address such as ray://head:10001",
    )
    rp.add_argument("--num-cpus", type=int, default=None, help="CPUs of a local cluster")
    rp.add_argument(
        "--shards", type=int, default=None, help="tasks per stage (default: the cluster's CPUs)"
    )
    rp.add_argument(
        "--max-retries",
        type=int,
        default=3,
        help="retries of a task whose worker died or that hit an I/O error (default 3)",
    )
    rp.add_argument(
        "-o", "--output", default=None, help="output folder (default: the experiment's); "
        "every worker must see it"
    )
    a = ap.parse_args(argv)
    if a.shards is not None and a.shards < 1:
        print("error: --shards must be at least 1", file=sys.stderr)
        return 2
    try:
        seconds: Dict[str, float] = {}
        r = run(
            a.experiment,
            address=a.address,
            num_cpus=a.num_cpus,
            shards=a.shards,
            max_retries=a.max_retries,
            output=a.output,
            stage_seconds=seconds,
        )
    except (ValueError, OSError, ray.exceptions.RayError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    print(r.summary_table)
    print(
        "stages: " + ", ".join(f"{k} {v:.1f} s" for k, v in seconds.items()),
        file=sys.stderr,
    )
    return 0


if __name__ == "__main__":
    from topograsp.ray import main as _main  # the importable module, so workers can load it

    sys.exit(_main())

"""Experiments: ``topograsp run`` from Python, with progress and cancellation."""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from typing import Any, Callable, Dict, Mapping, Optional, Union

from . import _native

Experiment = Union[str, "os.PathLike[str]", Mapping[str, Any]]


@dataclass(frozen=True)
class ProgressEvent:
    """What a run reports: ``kind`` is ``stage`` (a stage starts; ``text`` = its name),
    ``tick`` (``done`` of ``total`` units of the stage), ``item`` (``text`` = what it is on,
    e.g. ``grids train: 1,204 / 2,869 clouds``), ``warn`` (``text`` = the warning) or
    ``stage_done``."""

    kind: str
    stage: str
    done: int
    total: int
    text: str


class Results(dict):
    """``results.json`` as a dict (every run's metrics, parameters, timings, the planner
    pick), with ``summary_table`` (the thesis-style table ``topograsp run`` prints)."""

    summary_table: str = ""


def example_experiment() -> str:
    """The commented example experiment (``topograsp init``)."""
    return _native.example_experiment()


def _text_and_path(experiment: Experiment) -> "tuple[str, str]":
    if isinstance(experiment, Mapping):
        return _native.json_to_toml(json.dumps(dict(experiment))), "<experiment>"
    if isinstance(experiment, os.PathLike) or (
        isinstance(experiment, str) and "\n" not in experiment and os.path.isfile(experiment)
    ):
        path = os.fspath(experiment)
        with open(path, encoding="utf-8") as f:
            return f.read(), path
    if isinstance(experiment, str):
        return experiment, "<experiment>"
    raise TypeError(
        "experiment: expected TOML text, a path to an experiment file or a dict, got "
        f"{type(experiment)!r}"
    )


def check_experiment(experiment: Experiment) -> Dict[str, Any]:
    """The checked experiment (paths resolved), or ValueError with the CLI's message (the
    key, its line, what is accepted, a did-you-mean)."""
    text, path = _text_and_path(experiment)
    return json.loads(_native.check_experiment(text, path))


def run(
    experiment: Experiment,
    progress: Optional[Callable[[ProgressEvent], Any]] = None,
    *,
    entry: str = "pcd",
    output: Optional[Union[str, "os.PathLike[str]"]] = None,
) -> Results:
    """Runs an experiment (TOML text, a path to a file, or a dict of the same tables) as
    ``topograsp run``: every (feature set x learner), cached in ``<output>/cache`` so a rerun
    reuses what is valid. ``entry``: ``pcd`` | ``grids`` | ``features`` | ``model`` (the
    thesis's four modes); ``output`` overrides the experiment's. ``progress`` is called with
    a :class:`ProgressEvent` per event; if it raises (or Ctrl-C arrives) the run stops
    cleanly before its next unit of work, the exception propagates, and the finished
    artifacts stay valid in the cache for the rerun. The GIL is released while it runs."""
    text, path = _text_and_path(experiment)
    cb = None
    if progress is not None:
        def cb(d: Dict[str, Any]) -> None:
            progress(ProgressEvent(**d))
    js, table = _native.run_experiment(
        text, path, entry, None if output is None else os.fspath(output), cb
    )
    r = Results(json.loads(js))
    r.summary_table = table
    return r

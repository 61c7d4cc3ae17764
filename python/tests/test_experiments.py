"""Experiments: `run` gives the CLI's results, reports progress, stops cleanly on an exception
or Ctrl-C and resumes from the cache."""

import json
import os
import signal
import threading

import pytest

import topograsp

EXPERIMENT = """
output = "{out}"
seed = 1
[data]
synth = {{ preset = "small", seed = 7, scenes = 30, test_scenes = 12 }}
[test]
protocol = "separate"
[features]
sets = ["cf", "bcf"]
[[learner]]
name = "knn"
[[learner]]
name = "tree"
params = {{ max_depth = 3 }}
"""


def untimed(v):
    """`v` without its timings (keys ending in `seconds`), which differ between two runs."""
    if isinstance(v, dict):
        return {k: untimed(x) for k, x in v.items() if not k.endswith("seconds")}
    if isinstance(v, list):
        return [untimed(x) for x in v]
    return v


def test_run_equals_the_cli_and_reports_progress(tmp_path, cli):
    text = EXPERIMENT.format(out=tmp_path / "py")
    events = []
    r = topograsp.run(text, progress=events.append)
    (tmp_path / "exp.toml").write_text(EXPERIMENT.format(out=tmp_path / "cli"))
    cli("run", tmp_path / "exp.toml")
    want = json.loads((tmp_path / "cli" / "results.json").read_text())
    assert len(r["runs"]) == 4 == len(want["runs"])
    for a, b in zip(r["runs"], want["runs"]):
        assert untimed(a) == untimed(b), a["id"]
    assert untimed(r["mcnemar"]) == untimed(want["mcnemar"])
    assert r == json.loads((tmp_path / "py" / "results.json").read_text())
    assert "FD" in r.summary_table and "knn" in r.summary_table
    kinds = {e.kind for e in events}
    assert {"stage", "tick", "item", "stage_done"} <= kinds
    assert any(e.kind == "item" and e.text.startswith("grids train:") for e in events)
    stages = [e.text for e in events if e.kind == "stage"]
    assert stages[0] == "synth" and "grids train" in stages and "models" in stages
    ticks = [e for e in events if e.kind == "tick" and e.stage == "models"]
    assert ticks[-1].done == ticks[-1].total


def test_an_exception_in_the_callback_cancels_and_the_rerun_resumes(tmp_path):
    text = EXPERIMENT.format(out=tmp_path / "out")
    seen = []

    def stop_at_models(e):
        seen.append(e)
        if e.kind == "stage" and e.text == "models":
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        topograsp.run(text, progress=stop_at_models)
    assert not (tmp_path / "out" / "results.json").exists()
    r = topograsp.run(text)
    statuses = {(c["stage"], c["status"]) for c in r["cache"]}
    assert ("features", "reused") in statuses and ("models", "computed") in statuses

    class Boom(Exception):
        pass

    def boom(e):
        raise Boom("from the callback")

    with pytest.raises(Boom, match="from the callback"):
        topograsp.run(text, progress=boom)


def test_ctrl_c_stops_the_run_and_the_rerun_resumes(tmp_path):
    # SIGINT arrives while the grids are being built (sent from the first grids tick, which
    # may run on a worker thread: then the run's own signal check between clouds raises it).
    text = EXPERIMENT.format(out=tmp_path / "out")
    sent = []

    def interrupt_in_grids(e):
        if e.kind == "tick" and e.stage.startswith("grids") and not sent:
            sent.append(threading.current_thread() is threading.main_thread())
            os.kill(os.getpid(), signal.SIGINT)

    with pytest.raises(KeyboardInterrupt):
        topograsp.run(text, progress=interrupt_in_grids)
    assert sent and not (tmp_path / "out" / "results.json").exists()
    r = topograsp.run(text)
    statuses = {(c["stage"], c["status"]) for c in r["cache"]}
    assert ("clouds", "reused") in statuses and ("models", "computed") in statuses


def test_dicts_files_and_errors(tmp_path):
    exp = {
        "output": str(tmp_path / "d"),
        "data": {"synth": {"preset": "small", "seed": 7, "scenes": 20, "test_scenes": 10}},
        "test": {"protocol": "kfold", "test_portion": 0.5},
        "features": {"sets": ["cf"]},
        "learner": [{"name": "knn", "params": {"k": 1}}],
    }
    r = topograsp.run(exp)
    assert r["runs"][0]["folds"]["folds"] == 2
    f = tmp_path / "e.toml"
    f.write_text(EXPERIMENT.format(out=tmp_path / "f"))
    assert topograsp.check_experiment(f)["protocol"] == {"kind": "separate"}
    assert topograsp.check_experiment(str(f))["seed"] == 1
    bad = EXPERIMENT.format(out=tmp_path / "x").replace('"separate"', '"seperate"')
    with pytest.raises(ValueError, match=r"<experiment>: line 7: bad value \"seperate\" for key `test.protocol`; did you mean `separate`\?"):
        topograsp.run(bad)
    assert "[[learner]]" in topograsp.example_experiment()

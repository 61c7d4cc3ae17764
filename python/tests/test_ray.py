"""topograsp.ray: an experiment on a local Ray cluster (2 CPUs) equals `topograsp run`, also
when a task is killed mid-way and retried; errors come back as the CLI's."""

import csv
import io
import json
import subprocess
import sys

import pytest

import ray  # the test requirements install it: a missing Ray fails here, never skips

import topograsp.ray as tray

EXPERIMENT = """
output = "{out}"
seed = 4
[data]
synth = {{ preset = "small", seed = 7, scenes = 24, test_scenes = 10 }}
[test]
protocol = "separate"
[features]
sets = ["cf", "bcf"]
[[learner]]
name = "knn"
[[learner]]
name = "tree"
params = {{ max_depth = [2, 3] }}
"""


@pytest.fixture(scope="module")
def cluster():
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    yield
    ray.shutdown()


def untimed(v):
    """`v` without timings (keys ending in `seconds`) and the cache log (computed vs reused)."""
    if isinstance(v, dict):
        return {
            k: untimed(x)
            for k, x in v.items()
            if not k.endswith("seconds") and k not in ("cache", "planner_pick")
        }
    if isinstance(v, list):
        return [untimed(x) for x in v]
    return v


def csv_untimed(path):
    rows = list(csv.reader(io.StringIO(path.read_text())))
    keep = [i for i, h in enumerate(rows[0]) if not h.endswith("_seconds")]
    assert len(keep) < len(rows[0]), "results.csv has timing columns"
    return [[r[i] for i in keep] for r in rows]


def same_as_cli(tmp_path, cli, out):
    """The Ray run's outputs in `out` equal the CLI's single-process run's."""
    (tmp_path / "cli.toml").write_text(EXPERIMENT.format(out=tmp_path / "cli"))
    cli("run", tmp_path / "cli.toml")
    want = json.loads((tmp_path / "cli" / "results.json").read_text())
    got = json.loads((out / "results.json").read_text())
    assert [r["id"] for r in got["runs"]] == [
        "CF/knn",
        "CF/tree[max_depth=2]",
        "CF/tree[max_depth=3]",
        "BCF/knn",
        "BCF/tree[max_depth=2]",
        "BCF/tree[max_depth=3]",
    ]
    for key in ("runs", "mcnemar", "train", "test", "tool", "version"):
        assert untimed(got[key]) == untimed(want[key]), key
    assert csv_untimed(out / "results.csv") == csv_untimed(tmp_path / "cli" / "results.csv")
    assert (out / "report.html").is_file()
    return got


def test_a_ray_run_equals_topograsp_run(tmp_path, cli, cluster):
    exp = tmp_path / "exp.toml"
    exp.write_text(EXPERIMENT.format(out=tmp_path / "ray"))
    seen = []
    seconds = {}
    r = tray.run(
        exp, shards=3, progress=lambda e, where: seen.append((where, e.text)), stage_seconds=seconds
    )
    got = same_as_cli(tmp_path, cli, tmp_path / "ray")
    assert untimed(dict(r)) == untimed(got)
    # every stage ran as 3 shards, each leaving its report; progress came from the tasks
    for stage in ("data", "grids", "features", "models"):
        for k in (1, 2, 3):
            assert (tmp_path / "ray" / "shards" / f"{stage}-{k}of3.json").is_file()
    assert list(seconds) == ["data", "grids", "features", "models", "merge"]
    assert any(w.startswith("models ") and t.startswith("models: ") for w, t in seen), seen
    # the 12 models (2 sets x 3 learner runs x 1 fold) were dealt round robin to the shards
    units = [
        json.loads((tmp_path / "ray" / "shards" / f"models-{k}of3.json").read_text())["units"]
        for k in (1, 2, 3)
    ]
    assert [len(u) for u in units] == [2, 2, 2]


def test_a_task_killed_mid_way_is_retried_and_the_results_stay_the_same(
    tmp_path, cli, cluster, monkeypatch
):
    marker = tmp_path / "killed"
    monkeypatch.setenv(tray.KILL_ENV, str(marker))
    exp = tmp_path / "exp.toml"
    exp.write_text(EXPERIMENT.format(out=tmp_path / "ray"))
    tray.run(exp, shards=2, max_retries=2)
    # one worker died after its first model; its retry reused that model and did the rest
    assert marker.read_text().startswith("killed models ")
    same_as_cli(tmp_path, cli, tmp_path / "ray")
    killed = marker.read_text().split()[2]  # "K/N"
    k = killed.split("/")[0]
    report = json.loads((tmp_path / "ray" / "shards" / f"models-{k}of2.json").read_text())
    statuses = [u["status"] for u in report["units"]]
    assert statuses[0] == "reused" and set(statuses[1:]) == {"computed"}, statuses


def test_without_retries_a_killed_task_fails_the_run(tmp_path, cluster, monkeypatch):
    monkeypatch.setenv(tray.KILL_ENV, str(tmp_path / "killed"))
    exp = tmp_path / "exp.toml"
    exp.write_text(EXPERIMENT.format(out=tmp_path / "ray"))
    with pytest.raises(ray.exceptions.RayError):
        tray.run(exp, shards=2, max_retries=0)
    assert not (tmp_path / "ray" / "results.json").exists()


def test_bad_experiments_raise_the_clis_message(tmp_path, cluster):
    exp = tmp_path / "exp.toml"
    exp.write_text(EXPERIMENT.format(out=tmp_path / "ray").replace("seed = 4", "sed = 4"))
    with pytest.raises(ValueError, match=r"line 3: unknown key `sed`; did you mean `seed`\?"):
        tray.run(exp)


def test_the_command_line_reports_errors_with_exit_status_2(tmp_path):
    exp = tmp_path / "exp.toml"
    exp.write_text("[data]\n")
    r = subprocess.run(
        [sys.executable, "-m", "topograsp.ray", "run", str(exp), "--num-cpus", "1"],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 2, r.stderr
    assert "error: " in r.stderr and str(exp) in r.stderr
    r = subprocess.run(
        [sys.executable, "-m", "topograsp.ray", "run", str(exp), "--shards", "0"],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 2
    assert r.stderr.strip() == "error: --shards must be at least 1"

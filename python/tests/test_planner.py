"""The planner: the CLI's grasps on shared/haf scenes, models both ways, haf_grasping
compatibility, the GIL released, errors."""

import json
import threading
import time

import numpy as np
import pytest

import topograsp


def cli_grasps(cli, *args):
    return json.loads(cli("grasp", *args, "--format", "json").stdout)["grasps"]


def same(grasps, want):
    assert len(grasps) == len(want) > 0
    for g, w in zip(grasps, want):
        assert [list(p) for p in g.finger_points] == w["finger_points"]
        assert list(g.center) == w["center"] and list(g.approach) == w["approach"]
        assert (g.roll_deg, g.opening_m, g.score) == (w["roll_deg"], w["opening_m"], w["score"])


def test_builtin_model_equals_the_cli(cli, shared):
    haf = shared / "haf"
    for name, kwargs, args in [
        ("pcd1.pcd", {}, []),
        ("pcd3.pcd", {"top_n": 3, "roll_step_deg": 30, "max_opening_m": 0.08}, ["--top", 3, "--roll-step", 30, "--max-opening", 8]),
        ("table2_mult_obj_rcs_1428580941635676.pcd", {"top_n": 2, "area_m": (0.2, 0.3)},
         ["--top", 2, "--area", "20x30"]),
    ]:
        pts = topograsp.read_cloud(haf / name)
        same(topograsp.Planner(**kwargs).plan(pts), cli_grasps(cli, haf / name, *args))


def test_a_python_model_plans_as_the_cli(tmp_path, cli, shared, synth_dir):
    ds = topograsp.GridDataset.read(synth_dir / "grids-train")
    X = topograsp.FeatureSet("bcf").extract(ds.grids)
    m = topograsp.Model.train(X, ds.labels, "forest", feature_spec="bcf", n_estimators=4, seed=1)
    m.save(tmp_path / "bcf.model")
    scene = shared / "haf" / "pcd2.pcd"
    pts = topograsp.read_cloud(scene)
    want = cli_grasps(cli, scene, "--model", tmp_path / "bcf.model", "--threshold", -1)
    same(topograsp.Planner(m, min_score=-1).plan(pts), want)
    same(topograsp.Planner(tmp_path / "bcf.model", min_score=-1).plan(pts), want)


def test_haf_grasping_compat_equals_the_cli(cli, shared):
    haf = shared / "haf"
    args = ["--haf-grasping-compat", "--model", haf / "compat" / "model_lin.model",
            "--range", haf / "range21062012_allfeatures", "--features", haf / "Features.txt"]
    p = topograsp.Planner(haf / "compat" / "model_lin.model", features=str(haf / "Features.txt"),
                          range_file=haf / "range21062012_allfeatures", haf_grasping_compat=True)
    assert p.config["evaluation"] == "Votes" and p.config["z_offset_m"] == 0.15
    same(p.plan(topograsp.read_cloud(haf / "pcd1.pcd")), cli_grasps(cli, haf / "pcd1.pcd", *args))


def test_search_details_and_no_grasp():
    flat = np.array([[x * 0.01, y * 0.01, 0.0] for x in range(-20, 21) for y in range(-20, 21)], np.float32)
    s = topograsp.Planner().search(flat)
    assert s.grasps == [] and s.rolls == 12 and s.grid_side == 56 and s.center == (0.0, 0.0, 0.0)
    with pytest.raises(ValueError, match="the point cloud is empty: there is nothing to grasp"):
        topograsp.Planner().plan(np.zeros((0, 3)))
    with pytest.raises(ValueError, match="none of the cloud's 1 points has three finite coordinates"):
        topograsp.Planner().plan([[np.nan, 0, 0]])
    with pytest.raises(TypeError, match="unknown option 'top_k'; did you mean 'top_n'"):
        topograsp.Planner(top_k=3)
    with pytest.raises(ValueError, match=r"bad planner configuration: top_n = 0: expected at least 1"):
        topograsp.Planner(top_n=0)
    with pytest.raises(ValueError, match="kernel tap 1 \"x\": expected d_row:d_col:weight"):
        topograsp.Planner(kernel="x")
    with pytest.raises(ValueError, match="is not a topograsp model file; as a libsvm model it needs features"):
        topograsp.Planner(__file__)


def test_the_gil_is_released_while_planning(shared):
    # While one thread plans, another Python thread keeps running: with the GIL held for the
    # whole call it could not run at all. (A deterministic check; speed is in the benchmarks.)
    pts = topograsp.read_cloud(shared / "haf" / "table2_mult_obj_rcs_1428580941635676.pcd")
    planner = topograsp.Planner()
    n_calls = 20
    ticks = []
    done = threading.Event()

    def count():
        while not done.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0)

    t = threading.Thread(target=count)
    t.start()
    try:
        calls = []
        for _ in range(n_calls):
            start = time.perf_counter()
            planner.plan(pts)
            calls.append((start, time.perf_counter()))
    finally:
        done.set()
        t.join()
    # With the GIL held through the native search the other thread could tick only at the
    # call's few bytecodes around it (about one tick per call at most).
    inside = [x for x in ticks if any(a < x < b for a, b in calls)]
    assert len(inside) > 3 * n_calls, len(inside)


def test_threads_share_one_planner(shared):
    pts = topograsp.read_cloud(shared / "haf" / "pcd1.pcd")
    planner = topograsp.Planner()
    want = planner.plan(pts)
    out = [None] * 4
    def work(k):
        out[k] = planner.plan(pts)
    threads = [threading.Thread(target=work, args=(k,)) for k in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert all(o == want for o in out)

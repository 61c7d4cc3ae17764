#!/usr/bin/env python3
"""topograsp's learners against scikit-learn's through the Python package, in one process.

Fit against fit and predict against predict on the same in-memory float64 numpy arrays, no
file parsing on either side (unlike compare_sklearn.py, which times the CLI):

* data: the `thesis` (default) or `small` preset's scenes made by the CLI (`synth`, then
  `grids --augment flips`, kept in bench/out/compare-py/ and reused), read with
  `topograsp.GridDataset.read` and turned into the 343 `all` features by
  `topograsp.FeatureSet("all").extract`; min-max [0, 1] scaling fitted on the training rows
  here, so both tools get identical arrays (topograsp trains with `scale="none"`);
* the planner-sized batch: every 14 x 14 window of a 56 x 56 grid of ../shared/haf/pcd1.pcd at
  the planner's centre, for each of the planner's 12 rolls (0 to 165 degrees in 15 degree
  steps): 12 x 43 x 43 = 22,188 rows, scaled with the same scaler;
* times: the wall time of `topograsp.Model.train` against `fit` (best of --repeat), and of
  the one scoring call (`decision_function`, or `predict_proba` for knn / tree / forest, as
  compare_sklearn.py) on the test rows and on the planner batch, both called from Python on
  the same arrays, each timed call after a 0.2 s pause and one untimed call (see `best`);
  accuracy and AUROC of both on the test rows;
* the planner from a thread pool: N scenes planned by 1 thread and by 2 threads, each with
  RAYON_NUM_THREADS=1 (in a child process), so the figure shows what releasing the GIL gives.

Usage (the package built in release mode into the bench venv, then the script):
    bash bench/venv.sh && bench/.venv/bin/pip install ./python
    bench/.venv/bin/python bench/compare_sklearn_py.py [--preset small] [--learners knn,tree]

Prints a table with the ratios (scikit-learn seconds / topograsp seconds, > 1: topograsp
faster) against the targets of issue 14 (fit >= 2x except k-NN, predict >= 2x on the planner
batch); writes bench/out/compare-py.json.
"""

import argparse
import json
import os
import shutil
import subprocess
import sys
import threading
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
OUT = os.path.join(HERE, "out")
PCD1 = os.path.join(os.path.dirname(ROOT), "shared", "haf", "pcd1.pcd")


def need(module, hint):
    try:
        return __import__(module)
    except ImportError:
        sys.exit(f"{module} is not importable: {hint}")


def cli(args, *cmd):
    full = [args.topograsp, *map(str, cmd)]
    print("+", " ".join(full), file=sys.stderr, flush=True)
    r = subprocess.run(full, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"{' '.join(full)} failed: {r.stderr.strip()}")


def make_grids(args, work):
    """The preset's train and test grid datasets (flips), made once by the CLI."""
    done = [os.path.join(work, f"grids-{p}", "meta.json") for p in ("train", "test")]
    if all(os.path.exists(p) for p in done) and not args.regenerate:
        print(f"reusing the grids in {work} (--regenerate to make them again)", file=sys.stderr)
    else:
        synth = os.path.join(work, "synth")
        cli(args, "synth", "--preset", args.preset, "--seed", args.seed, "-o", synth)
        for part in ("train", "test"):
            cli(args, "grids", "--dataset", os.path.join(synth, part), "-o",
                os.path.join(work, f"grids-{part}"), "--augment", "flips")
        shutil.rmtree(synth)  # the clouds (~340 MB for thesis) are not needed again
    return [os.path.join(work, f"grids-{p}") for p in ("train", "test")]


def learner_table(n_features, seed):
    from sklearn.ensemble import RandomForestClassifier
    from sklearn.linear_model import LogisticRegression, SGDClassifier
    from sklearn.neighbors import KNeighborsClassifier
    from sklearn.svm import SVC, LinearSVC
    from sklearn.tree import DecisionTreeClassifier
    # (topograsp learner, its params, scikit-learn name, factory, scoring call); cheapest
    # first. Parameters as compare_sklearn.py (topograsp's defaults, the thesis's Table 4.3).
    return [
        ("knn", {}, "KNeighborsClassifier(3)", lambda: KNeighborsClassifier(3), "proba"),
        ("tree", {"seed": seed}, "DecisionTreeClassifier()",
         lambda: DecisionTreeClassifier(random_state=seed), "proba"),
        ("forest", {"seed": seed}, "RandomForestClassifier(10)",
         lambda: RandomForestClassifier(10, random_state=seed), "proba"),
        ("sgd", {"seed": seed}, "SGDClassifier(modified_huber)",
         lambda: SGDClassifier(loss="modified_huber", alpha=0.0001, random_state=seed),
         "decision"),
        ("logistic", {}, "LogisticRegression(C=1)",
         lambda: LogisticRegression(C=1.0, max_iter=1000), "decision"),
        ("svm-linear", {}, "LinearSVC()", lambda: LinearSVC(C=1.0), "decision"),
        ("svm-linear", {"solver": "smo"}, "SVC(kernel='linear')",
         lambda: SVC(kernel="linear", C=1.0), "decision"),
        ("svm-rbf", {}, "SVC(rbf, gamma=1/d)",
         lambda: SVC(kernel="rbf", C=1.0, gamma=1.0 / n_features), "decision"),
    ]


CPU = {}
IDLE_S = 0.2


def best(repeat, f, cpu_key=None, warm=False):
    """(the smallest wall time of `repeat` calls of f, f's last result). With cpu_key, the
    smallest CPU time of the process over one call (every thread: rayon's and the BLAS's) is
    kept in CPU[cpu_key]: on a machine shared with other work it moves far less than wall
    time (a thread that waits for a core costs wall time, not CPU time).

    Each call follows an idle pause: OpenBLAS's worker threads spin for 50-200 ms after a
    call, and a timed call of the other tool would share the second core with them (measured:
    topograsp's batch call took 4.2 ms right after numpy's `X @ w`, 2.5 ms after 0.2 s idle).
    With warm, an untimed call of f comes between the pause and the timed call, so that each
    tool is timed with its own threads awake, as in a planner's loop of calls (after the
    pause alone, a VM's idle cores add 0.2-0.3 ms of wake-up to a short call)."""
    times, cpus, out = [], [], None
    for _ in range(repeat):
        time.sleep(IDLE_S)
        if warm:
            f()
        c0, t0 = time.process_time(), time.perf_counter()
        out = f()
        times.append(time.perf_counter() - t0)
        cpus.append(time.process_time() - c0)
    if cpu_key is not None:
        CPU[cpu_key] = min(cpus)
    return min(times), out


def sk_scores(est, kind, x):
    if kind == "decision":
        return est.decision_function(x)
    return est.predict_proba(x)[:, list(est.classes_).index(1)]


def tg_scores(model, kind, x):
    return model.decision_function(x) if kind == "decision" else model.predict_proba(x)


def quality(y, scores, kind):
    from sklearn.metrics import accuracy_score, roc_auc_score
    cut = 0.0 if kind == "decision" else 0.5
    pred = [1 if s > cut else -1 for s in scores]
    return float(accuracy_score(y, pred)), float(roc_auc_score(y, scores))


def planner_batch(tg, fs):
    """Every 14 x 14 window of 56 x 56 grids of pcd1 at the planner's centre, 12 rolls."""
    pts = tg.read_cloud(PCD1)
    centre = tg.Planner().search(pts).center
    rows = []
    for k in range(12):
        grid = tg.height_grid(pts, size=56, center=centre, roll_deg=15.0 * k)
        w = fs.extract_windows(grid)
        rows.append(w.reshape(-1, w.shape[-1]))
    import numpy as np
    return np.concatenate(rows)


def thread_scaling(n_scenes):
    """Child process (RAYON_NUM_THREADS=1): seconds to plan n scenes with 1 and 2 threads."""
    import topograsp as tg
    pts = tg.read_cloud(PCD1)
    planner = tg.Planner()
    planner.plan(pts)  # warm up

    def serial():
        for _ in range(n_scenes):
            planner.plan(pts)

    def two_threads():
        half = [n_scenes // 2, n_scenes - n_scenes // 2]
        ts = [threading.Thread(target=lambda m=m: [planner.plan(pts) for _ in range(m)])
              for m in half]
        for t in ts:
            t.start()
        for t in ts:
            t.join()

    one, _ = best(2, serial)
    two, _ = best(2, two_threads)
    print(json.dumps({"scenes": n_scenes, "one_thread_s": one, "two_threads_s": two}))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--preset", default="thesis", choices=["thesis", "small"])
    ap.add_argument("--seed", type=int, default=0, help="seed of the data and seeded learners")
    ap.add_argument("--learners", help="comma-separated topograsp learner names (default: all)")
    ap.add_argument("--repeat", type=int, default=3, help="best of this many calls (default 3)")
    release, debug = (os.path.join(ROOT, "target", p, "topograsp") for p in ("release", "debug"))
    ap.add_argument("--topograsp", default=release if os.path.exists(release) else debug,
                    help="the CLI that makes the data (default: target/release/topograsp, else "
                    "target/debug/topograsp; it is not timed)")
    ap.add_argument("--regenerate", action="store_true", help="make the data again")
    ap.add_argument("--threads-scenes", type=int, default=8,
                    help="scenes for the planner thread-pool figure (0: skip it)")
    ap.add_argument("--thread-scaling-child", type=int, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.thread_scaling_child:
        thread_scaling(args.thread_scaling_child)
        return
    np = need("numpy", "run with bench/.venv/bin/python (bash bench/venv.sh)")
    sklearn = need("sklearn", "run with bench/.venv/bin/python (bash bench/venv.sh)")
    tg = need("topograsp", "install the package: bench/.venv/bin/pip install ./python")
    if not os.access(args.topograsp, os.X_OK):
        sys.exit(f"{args.topograsp} not found: cargo build -p topograsp")
    work = os.path.join(OUT, f"compare-py-{args.preset}")
    os.makedirs(work, exist_ok=True)
    train_dir, test_dir = make_grids(args, work)
    fs = tg.FeatureSet("all")
    train, test = tg.GridDataset.read(train_dir), tg.GridDataset.read(test_dir)
    xtr, xte = fs.extract(train.grids), fs.extract(test.grids)
    ytr, yte = train.labels.astype(int), test.labels.astype(int)
    batch = planner_batch(tg, fs)
    lo, hi = xtr.min(axis=0), xtr.max(axis=0)
    span = np.where(hi > lo, hi - lo, 1.0)

    def scale(x):
        return np.ascontiguousarray((x - lo) / span)

    xtr, xte, batch = scale(xtr), scale(xte), scale(batch)
    load = open("/proc/loadavg").read().split()[:3]
    print(f"data: the {args.preset} preset (seed {args.seed}), grids with flips, features `all`; "
          f"train {xtr.shape[0]} x {xtr.shape[1]}, test {xte.shape[0]}, planner batch "
          f"{batch.shape[0]} rows (12 rolls x 43 x 43 windows of pcd1); min-max [0, 1]")
    print(f"topograsp {tg.__version__}, scikit-learn {sklearn.__version__}, numpy "
          f"{np.__version__}; {os.cpu_count()} cores; load average {' '.join(load)} at the start; "
          f"best of {args.repeat}")
    wanted = set(args.learners.split(",")) if args.learners else None
    table = [t for t in learner_table(xtr.shape[1], args.seed) if not wanted or t[0] in wanted]
    hdr = (f"{'topograsp':<21} {'scikit-learn':<29} {'fit s tg':>9} {'sk':>8} {'x':>6} "
           f"{'pred s tg':>9} {'sk':>8} {'x':>6} {'batch tg':>9} {'sk':>8} {'x':>6} "
           f"{'acc tg':>7} {'sk':>7} {'AUC tg':>7} {'sk':>7} {'batch CPU tg':>12} {'sk':>8} {'x':>6}")
    print(hdr)
    print("-" * len(hdr), flush=True)
    rows = []
    for name, params, skname, factory, kind in table:
        label = " ".join([name] + [f"{k}={v}" for k, v in params.items() if k != "seed"])
        print(f"  {label} vs {skname} ...", file=sys.stderr, flush=True)
        tg_fit, model = best(args.repeat, lambda: tg.Model.train(
            xtr, ytr, name, scale="none", **params))
        sk_fit, est = best(args.repeat, lambda: factory().fit(xtr, ytr))
        tg_pred, s_tg = best(args.repeat, lambda: tg_scores(model, kind, xte), warm=True)
        sk_pred, s_sk = best(args.repeat, lambda: sk_scores(est, kind, xte), warm=True)
        tg_batch, _ = best(args.repeat, lambda: tg_scores(model, kind, batch), "tg", warm=True)
        sk_batch, _ = best(args.repeat, lambda: sk_scores(est, kind, batch), "sk", warm=True)
        acc_tg, auc_tg = quality(yte, s_tg, kind)
        acc_sk, auc_sk = quality(yte, s_sk, kind)
        row = {"learner": name, "params": params, "sklearn": skname,
               "fit_s": [tg_fit, sk_fit], "predict_s": [tg_pred, sk_pred],
               "batch_s": [tg_batch, sk_batch], "batch_cpu_s": [CPU["tg"], CPU["sk"]],
               "accuracy": [acc_tg, acc_sk],
               "auroc": [auc_tg, auc_sk]}
        rows.append(row)
        print(f"{label:<21} {skname:<29} {tg_fit:>9.3f} {sk_fit:>8.3f} {sk_fit / tg_fit:>6.1f} "
              f"{tg_pred:>9.4f} {sk_pred:>8.4f} {sk_pred / tg_pred:>6.1f} "
              f"{tg_batch:>9.4f} {sk_batch:>8.4f} {sk_batch / tg_batch:>6.1f} "
              f"{acc_tg:>7.4f} {acc_sk:>7.4f} {auc_tg:>7.4f} {auc_sk:>7.4f} "
              f"{CPU['tg']:>12.4f} {CPU['sk']:>8.4f} {CPU['sk'] / max(CPU['tg'], 1e-9):>6.1f}",
              flush=True)
    print("x = scikit-learn seconds / topograsp seconds (> 1: topograsp faster); targets: "
          "fit x >= 2 (k-NN excepted), batch x >= 2; batch CPU = CPU seconds of the process "
          "(all threads) for the fastest batch call")
    for r in rows:
        fit_x = r["fit_s"][1] / r["fit_s"][0]
        batch_x = r["batch_s"][1] / r["batch_s"][0]
        miss = []
        if r["learner"] != "knn" and fit_x < 2:
            miss.append(f"fit {fit_x:.1f}x")
        if batch_x < 2:
            miss.append(f"planner batch {batch_x:.1f}x")
        label = " ".join([r["learner"]] + [f"{k}={v}" for k, v in r["params"].items() if k != "seed"])
        print(f"  {label} vs {r['sklearn']}: " + ("targets met" if not miss else
              "below target: " + ", ".join(miss)))
    scaling = None
    if args.threads_scenes:
        env = dict(os.environ, RAYON_NUM_THREADS="1")
        out = subprocess.run([sys.executable, __file__, "--thread-scaling-child",
                              str(args.threads_scenes)], env=env, capture_output=True,
                             text=True, check=True).stdout
        scaling = json.loads(out.strip().splitlines()[-1])
        print(f"planner, RAYON_NUM_THREADS=1: {scaling['scenes']} plans of pcd1 in "
              f"{scaling['one_thread_s']:.3f} s on 1 Python thread, "
              f"{scaling['two_threads_s']:.3f} s on 2 threads "
              f"({scaling['one_thread_s'] / scaling['two_threads_s']:.2f}x)")
    load_end = open("/proc/loadavg").read().split()[:3]
    print(f"load average at the end: {' '.join(load_end)}")
    with open(os.path.join(OUT, "compare-py.json"), "w") as f:
        json.dump({"preset": args.preset, "train": list(xtr.shape), "test": list(xte.shape),
                   "batch_rows": int(batch.shape[0]), "load": [load, load_end], "rows": rows,
                   "planner_threads": scaling}, f, indent=1)


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""topograsp's learners against scikit-learn's, side by side, in one run.

Trains and tests each of the thesis's learners with the same parameters on the same svmlight
train/test files, topograsp through its CLI (`topograsp train` / `topograsp evaluate --format
json`) and scikit-learn in this process, and prints one table: learner, train seconds,
predict seconds, accuracy and AUROC for both, and the speed ratios (scikit-learn / topograsp,
so > 1 means topograsp is faster).

Usage:
    python3 bench/compare_sklearn.py                      # default data (see below)
    python3 bench/compare_sklearn.py --data TRAIN TEST    # your svmlight files (labels +1/-1)
    python3 bench/compare_sklearn.py --learners knn,tree  # a subset
    python3 bench/compare_sklearn.py --metrics-reference  # reference values for the Rust tests

The script runs itself inside bench/.venv (created by `bash bench/venv.sh`). Default data: the
`thesis` preset features made with topograsp (synth -> grids -> features extract all) when
those subcommands work, else a fixed `make_classification` set of 11,476 x 343 training and
2,240 x 343 test instances; the output says which. Both tools get the same min-max [0, 1]
scaled files (scaled once here, fitted on the training file) and topograsp trains with
`--scale none`, so the inputs are identical. Times: topograsp's `build_seconds` and
`predict_seconds` (fit and scoring, without file I/O); scikit-learn's `fit` and the one call
that gives scores (`decision_function`, or `predict_proba` for knn / tree / forest), labels
being derived from those scores in both. Results also go to bench/out/compare.json.
"""

import argparse
import json
import os
import shutil
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
OUT = os.path.join(HERE, "out")


def ensure_venv():
    """Re-executes this script with bench/.venv's python unless scikit-learn is importable."""
    try:
        import sklearn  # noqa: F401
        import numpy  # noqa: F401
        return
    except ImportError:
        pass
    if os.environ.get("TOPOGRASP_BENCH_REEXEC"):
        sys.exit("bench/.venv has no scikit-learn; run `bash bench/venv.sh` and check its output")
    py = subprocess.run(["bash", os.path.join(HERE, "venv.sh")], check=True,
                        capture_output=True, text=True).stdout.strip().splitlines()[-1]
    os.environ["TOPOGRASP_BENCH_REEXEC"] = "1"
    os.execv(py, [py] + sys.argv)


# ---------------------------------------------------------------------------------------------
# Reference values for crates/topograsp-learn/src/metrics.rs and crates/topograsp/tests/eval.rs


def reference_vectors():
    """The fixed vectors of metrics.rs's `reference_vectors()` (same LCG, same rounding)."""
    state = 12345
    truth, pred, scores = [], [], []

    def nxt():
        nonlocal state
        state = (state * 1103515245 + 12345) % 2147483648
        return state

    for _ in range(40):
        t = 1 if (nxt() >> 16) % 2 == 0 else -1
        noise = ((nxt() >> 16) % 21) / 10.0 - 1.0
        s = round((0.5 * t + noise) * 10.0) / 10.0
        truth.append(t)
        pred.append(1 if s > 0.0 else -1)
        scores.append(s)
    return truth, pred, scores


def sklearn_metrics(truth, pred, scores):
    from sklearn import metrics as m
    return {
        "confusion_matrix": m.confusion_matrix(truth, pred, labels=[-1, 1]).tolist(),
        "precision": float(m.precision_score(truth, pred, pos_label=1, zero_division=0)),
        "recall": float(m.recall_score(truth, pred, pos_label=1, zero_division=0)),
        "f1": float(m.f1_score(truth, pred, pos_label=1, zero_division=0)),
        "accuracy": float(m.accuracy_score(truth, pred)),
        "auroc": float(m.roc_auc_score(truth, scores)),
    }


def metrics_reference(predictions):
    """Prints scikit-learn's metrics as Rust constants, for the fixed vectors or for a file of
    `truth label score` lines (e.g. from `topograsp predict` plus the true labels)."""
    import sklearn
    if predictions:
        truth, pred, scores = [], [], []
        with open(predictions) as f:
            for line in f:
                if line.strip():
                    t, p, s = line.split()
                    truth.append(int(t))
                    pred.append(int(p))
                    scores.append(float(s))
    else:
        truth, pred, scores = reference_vectors()
    r = sklearn_metrics(truth, pred, scores)
    (tn, fp), (fn, tp) = r["confusion_matrix"]
    print(f"// scikit-learn {sklearn.__version__}, {len(truth)} instances")
    print(f"const SK_CONFUSION: [[u64; 2]; 2] = [[{tn}, {fp}], [{fn}, {tp}]];")
    for k in ["precision", "recall", "f1", "accuracy", "auroc"]:
        print(f"const SK_{k.upper()}: f64 = {r[k]!r};")


# ---------------------------------------------------------------------------------------------
# Data


def topograsp_bin(args):
    return os.path.abspath(args.topograsp)


def try_thesis_features(args, work):
    """Makes the `thesis` preset with topograsp; returns (train, test) svmlight paths or None."""
    tg = topograsp_bin(args)
    synth = os.path.join(work, "synth")
    done = (os.path.join(work, "train.svm"), os.path.join(work, "test.svm"))
    if all(os.path.exists(p) for p in done) and not args.regenerate:
        print(f"reusing {done[0]} and {done[1]} (--regenerate to make them again)", file=sys.stderr)
        return done
    if os.path.exists(synth):
        shutil.rmtree(synth)
    steps = [[tg, "synth", "--preset", "thesis", "--seed", str(args.seed), "-o", synth]]
    for part in ["train", "test"]:
        grids = os.path.join(work, f"grids-{part}")
        steps.append([tg, "grids", "--dataset", os.path.join(synth, part), "-o", grids,
                      "--augment", "flips"])
        steps.append([tg, "features", "extract", "--defs", "all", "--grids", grids,
                      "-o", os.path.join(work, f"{part}.svm")])
    for cmd in steps:
        print("+", " ".join(cmd), file=sys.stderr)
        r = subprocess.run(cmd, capture_output=True, text=True)
        if r.returncode != 0:
            print(f"  (failed: {r.stderr.strip().splitlines()[-1:] or r.returncode})", file=sys.stderr)
            return None
    return os.path.join(work, "train.svm"), os.path.join(work, "test.svm")


def make_classification_files(work, seed):
    from sklearn.datasets import make_classification, dump_svmlight_file
    x, y = make_classification(n_samples=11476 + 2240, n_features=343, n_informative=40,
                               n_redundant=60, n_clusters_per_class=4, flip_y=0.05,
                               class_sep=1.0, random_state=seed)
    y = 2 * y - 1
    paths = (os.path.join(work, "mc-train.svm"), os.path.join(work, "mc-test.svm"))
    dump_svmlight_file(x[:11476], y[:11476], paths[0], zero_based=False)
    dump_svmlight_file(x[11476:], y[11476:], paths[1], zero_based=False)
    return paths


def scaled_copies(train, test, work):
    """Min-max [0, 1] scaling fitted on `train`, written as dense svmlight for both tools."""
    import numpy as np
    from sklearn.datasets import load_svmlight_file, dump_svmlight_file
    from sklearn.preprocessing import MinMaxScaler
    xtr, ytr = load_svmlight_file(train)
    xte, yte = load_svmlight_file(test, n_features=xtr.shape[1])
    xtr, xte = xtr.toarray(), xte.toarray()
    sc = MinMaxScaler().fit(xtr)
    xtr, xte = sc.transform(xtr), sc.transform(xte)
    out = (os.path.join(work, "train.scaled.svm"), os.path.join(work, "test.scaled.svm"))
    dump_svmlight_file(xtr, ytr.astype(int), out[0], zero_based=False)
    dump_svmlight_file(xte, yte.astype(int), out[1], zero_based=False)
    # Read back what the files hold (%.17g in dump_svmlight_file, so exact).
    xtr2, ytr2 = load_svmlight_file(out[0], n_features=xtr.shape[1])
    xte2, yte2 = load_svmlight_file(out[1], n_features=xtr.shape[1])
    return out, (xtr2.toarray(), ytr2.astype(int), xte2.toarray(), yte2.astype(int)), np


# ---------------------------------------------------------------------------------------------
# Learners: (topograsp learner, its --param pairs, scikit-learn name, estimator factory, score)


def learner_table(n_features, seed):
    from sklearn.svm import SVC, LinearSVC
    from sklearn.linear_model import SGDClassifier
    from sklearn.neighbors import KNeighborsClassifier
    from sklearn.tree import DecisionTreeClassifier
    from sklearn.ensemble import RandomForestClassifier
    # Cheapest first, so that a run cut short still reports most learners.
    return [
        ("knn", [], "KNeighborsClassifier(3)", lambda: KNeighborsClassifier(3), "proba"),
        ("tree", [], "DecisionTreeClassifier()",
         lambda: DecisionTreeClassifier(random_state=seed), "proba"),
        ("forest", [], "RandomForestClassifier(10)",
         lambda: RandomForestClassifier(10, random_state=seed), "proba"),
        ("sgd", [], "SGDClassifier(modified_huber)",
         lambda: SGDClassifier(loss="modified_huber", alpha=0.0001, random_state=seed), "decision"),
        ("svm-linear", [], "LinearSVC()", lambda: LinearSVC(C=1.0), "decision"),
        ("svm-rbf", [], "SVC(rbf, gamma=1/d)",
         lambda: SVC(kernel="rbf", C=1.0, gamma=1.0 / n_features), "decision"),
        ("svm-linear", [], "SVC(kernel='linear')", lambda: SVC(kernel="linear", C=1.0), "decision"),
        # libsvm's own problem and solver (SMO, unregularised intercept): SVC's exact answers.
        ("svm-linear", ["solver=smo"], "SVC(kernel='linear')",
         lambda: SVC(kernel="linear", C=1.0), "decision"),
    ]


def run_sklearn(factory, kind, xtr, ytr, xte, yte):
    from sklearn.metrics import accuracy_score, roc_auc_score
    est = factory()
    t0 = time.perf_counter()
    est.fit(xtr, ytr)
    t1 = time.perf_counter()
    if kind == "decision":
        scores = est.decision_function(xte)
        pred = [1 if s > 0 else -1 for s in scores]
    else:
        proba = est.predict_proba(xte)[:, list(est.classes_).index(1)]
        scores = proba
        pred = [1 if p > 0.5 else -1 for p in proba]
    t2 = time.perf_counter()
    return {"train_s": t1 - t0, "predict_s": t2 - t1,
            "accuracy": float(accuracy_score(yte, pred)), "auroc": float(roc_auc_score(yte, scores))}


def run_topograsp(args, name, params, train, test, work):
    tg = topograsp_bin(args)
    stem = "-".join([name] + [p.replace("=", "-") for p in params])
    model = os.path.join(work, f"{stem}.model")
    cmd = [tg, "train", "--features", train, "--learner", name, "--scale", "none", "-o", model]
    for p in params:
        cmd += ["--param", p]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        return {"error": r.stderr.strip()[-300:]}
    r = subprocess.run([tg, "evaluate", "--model", model, "--features", test, "--format", "json"],
                       capture_output=True, text=True)
    if r.returncode != 0:
        return {"error": r.stderr.strip()[-300:]}
    e = json.loads(r.stdout)
    return {"train_s": e["build_seconds"], "predict_s": e["predict_seconds"],
            "accuracy": e["accuracy"], "auroc": e["auroc"]}


def fmt(v, spec):
    return "-" if v is None else format(v, spec)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--data", nargs=2, metavar=("TRAIN", "TEST"),
                    help="svmlight train and test files (labels +1/-1)")
    ap.add_argument("--topograsp", default=os.path.join(ROOT, "target/release/topograsp"),
                    help="the topograsp binary (default: target/release/topograsp)")
    ap.add_argument("--learners", help="comma-separated topograsp learner names (default: all)")
    ap.add_argument("--seed", type=int, default=0, help="seed for data and seeded learners")
    ap.add_argument("--regenerate", action="store_true",
                    help="make the thesis-preset features again even if bench/out/compare has them")
    ap.add_argument("--no-thesis", action="store_true",
                    help="skip trying the thesis preset; use make_classification")
    ap.add_argument("--metrics-reference", action="store_true",
                    help="print scikit-learn's metrics for the Rust tests' fixed vectors and exit")
    ap.add_argument("--predictions", help="with --metrics-reference: a file of `truth label score`")
    args = ap.parse_args()
    ensure_venv()
    if args.metrics_reference:
        metrics_reference(args.predictions)
        return
    import sklearn
    work = os.path.join(OUT, "compare")
    os.makedirs(work, exist_ok=True)
    if not os.access(topograsp_bin(args), os.X_OK):
        sys.exit(f"{args.topograsp} not found: build it with `cargo build --release -p topograsp`")
    if args.data:
        train, test = args.data
        source = f"given files {train} / {test}"
    else:
        got = None if args.no_thesis else try_thesis_features(args, work)
        if got:
            train, test = got
            source = "topograsp `thesis` preset (synth -> grids -> features extract all)"
        else:
            train, test = make_classification_files(work, args.seed)
            source = ("sklearn make_classification(11476 + 2240 x 343, n_informative=40, "
                      f"n_redundant=60, n_clusters_per_class=4, flip_y=0.05, random_state={args.seed}); "
                      "the thesis preset could not be made with this build")
    (strain, stest), (xtr, ytr, xte, yte), _ = scaled_copies(train, test, work)
    print(f"data: {source}")
    print(f"train {xtr.shape[0]} x {xtr.shape[1]}, test {xte.shape[0]}; min-max [0, 1] scaled; "
          f"scikit-learn {sklearn.__version__}; {os.cpu_count()} cores")
    wanted = set(args.learners.split(",")) if args.learners else None
    table = [t for t in learner_table(xtr.shape[1], args.seed) if not wanted or t[0] in wanted]

    def label(name, params):
        return " ".join([name] + params)

    width = max([11] + [len(label(t[0], t[1])) for t in table])
    hdr = (f"{'learner':<{width}} {'scikit-learn':<29} {'train s tg':>10} {'sk':>9} {'x':>6} "
           f"{'pred s tg':>10} {'sk':>9} {'x':>6} {'acc tg':>7} {'sk':>7} {'AUROC tg':>8} {'sk':>7}")
    print(hdr)
    print("-" * len(hdr), flush=True)
    rows = []
    cache, sk_cache = {}, {}
    for name, params, skname, factory, kind in table:
        lab = label(name, params)
        print(f"  {lab} vs {skname} ...", file=sys.stderr, flush=True)
        if lab not in cache:
            cache[lab] = run_topograsp(args, name, params, strain, stest, work)
        tg = cache[lab]
        # An estimator faced by two topograsp settings is fitted once.
        if skname not in sk_cache:
            sk_cache[skname] = run_sklearn(factory, kind, xtr, ytr, xte, yte)
        sk = sk_cache[skname]
        rows.append({"learner": name, "params": params, "sklearn": skname, "topograsp": tg,
                     "scikit_learn": sk})
        if "error" in tg:
            print(f"{lab:<{width}} {skname:<29} topograsp failed: {tg['error'][:80]}", flush=True)
            continue
        tr = sk["train_s"] / tg["train_s"] if tg["train_s"] > 0 else None
        pr = sk["predict_s"] / tg["predict_s"] if tg["predict_s"] > 0 else None
        print(f"{lab:<{width}} {skname:<29} {tg['train_s']:>10.3f} {sk['train_s']:>9.3f} "
              f"{fmt(tr, '>6.1f')} {tg['predict_s']:>10.3f} {sk['predict_s']:>9.3f} {fmt(pr, '>6.1f')} "
              f"{tg['accuracy']:>7.4f} {sk['accuracy']:>7.4f} {fmt(tg['auroc'], '>8.4f')} {sk['auroc']:>7.4f}",
              flush=True)
    print("x = scikit-learn seconds / topograsp seconds (> 1: topograsp faster)")
    with open(os.path.join(OUT, "compare.json"), "w") as f:
        json.dump({"data": source, "rows": rows}, f, indent=1)


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Does `topograsp train` spend less time reading its feature file than fitting? (issue 21)

Makes the thesis-sized training file once (synth `thesis` preset, grids with flips, features
`all` as svmlight: 11,476 rows x 343 features, 90 MB at full precision), then trains each learner on it
with the release CLI and reads the two figures `train` prints on stderr: the read time (file
size and MB/s) and the fit time. Prints one table with the load average; writes
bench/out/train-read-fit.json. Only the Python standard library is needed.

Usage (after `cargo build --release -p topograsp`):

    python3 bench/train_read_fit.py                     # every learner
    python3 bench/train_read_fit.py --learners sgd,tree # a subset
    python3 bench/train_read_fit.py --regenerate        # make the file again
"""

import argparse
import json
import os
import re
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
LEARNERS = "knn,tree,forest,sgd,logistic,svm-linear,svm-rbf"
READ = re.compile(r"^read .* \(([\d.]+) MB\) in ([\d.]+) s \((\d+) MB/s\)$", re.M)
FIT = re.compile(r"^trained \S+ on (\d+) rows x (\d+) features in ([\d.]+) s", re.M)


def run(cmd):
    print("+", " ".join(cmd), file=sys.stderr, flush=True)
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"failed ({r.returncode}): {' '.join(cmd)}\n{r.stderr.strip()}")
    return r.stderr


def training_file(tg, work, regenerate):
    path = os.path.join(work, "train.svm")
    if os.path.exists(path) and not regenerate:
        return path
    synth, grids = os.path.join(work, "synth"), os.path.join(work, "grids")
    run([tg, "synth", "--preset", "thesis", "--seed", "0", "-o", synth])
    run([tg, "grids", "--dataset", os.path.join(synth, "train"), "-o", grids, "--augment", "flips"])
    run([tg, "features", "extract", "--defs", "all", "--grids", grids, "-o", path])
    return path


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--topograsp", default=os.path.join(ROOT, "target/release/topograsp"))
    ap.add_argument("--learners", default=LEARNERS)
    ap.add_argument("--work", default=os.path.join(HERE, "out", "train-read-fit"))
    ap.add_argument("--regenerate", action="store_true")
    a = ap.parse_args()
    if not os.path.exists(a.topograsp):
        sys.exit(f"{a.topograsp} not found: build it with `cargo build --release -p topograsp`")
    os.makedirs(a.work, exist_ok=True)
    train = training_file(a.topograsp, a.work, a.regenerate)
    load = open("/proc/loadavg").read().split()[:3]
    rows = []
    for learner in a.learners.split(","):
        model = os.path.join(a.work, f"{learner}.tgm")
        err = run([a.topograsp, "train", "--features", train, "--learner", learner, "-o", model])
        r, f = READ.search(err), FIT.search(err)
        if not (r and f):
            sys.exit(f"could not find the read and fit lines in train's output:\n{err}")
        rows.append({"learner": learner, "file_mb": float(r[1]), "read_s": float(r[2]),
                     "read_mb_s": int(r[3]), "rows": int(f[1]), "features": int(f[2]),
                     "fit_s": float(f[3])})
    load_after = open("/proc/loadavg").read().split()[:3]
    print(f"file {train}: {rows[0]['file_mb']} MB, {rows[0]['rows']} rows x "
          f"{rows[0]['features']} features; load average {' '.join(load)} at the start, "
          f"{' '.join(load_after)} at the end; {os.cpu_count()} CPUs")
    print(f"{'learner':<12}{'read s':>9}{'MB/s':>7}{'fit s':>9}  reading < fitting?")
    for x in rows:
        verdict = "yes" if x["read_s"] < x["fit_s"] else "no"
        print(f"{x['learner']:<12}{x['read_s']:>9.3f}{x['read_mb_s']:>7}{x['fit_s']:>9.3f}  {verdict}")
    with open(os.path.join(HERE, "out", "train-read-fit.json"), "w") as out:
        json.dump({"load_before": load, "load_after": load_after, "rows": rows}, out, indent=2)


if __name__ == "__main__":
    main()

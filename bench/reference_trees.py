#!/usr/bin/env python3
"""Writes scikit-learn reference outputs for topograsp-learn's knn and tree learners.

Run once (the output is committed):  PY=$(bash bench/venv.sh); $PY bench/reference_trees.py

Reads  crates/topograsp-learn/tests/data/small.svmlight (200 x 10, written by reference_svm.py).
Trains on the first 150 rows, tests on the last 50, and writes
crates/topograsp-learn/tests/data/reference_trees.json with, per model: the parameters, the
predictions and probabilities of +1 on the 50 test rows and (knn) the neighbour indices and
distances, (tree) the fitted tree's nodes (feature, threshold, children, class counts).

Trees: scikit-learn visits the features of every node in a random order, so among exactly equally
good splits its choice depends on random_state (deep nodes of few rows often have several
features that split them perfectly). The script fits seeds 0..19 and records every distinct tree
they give and the lowest agreement of two seeds' test predictions, so the Rust test can check
"identical to one of scikit-learn's trees" (shallow trees) or "as close to scikit-learn as two
scikit-learn seeds are to each other" (fully grown trees).
"""
import json
import os

import numpy as np
import sklearn
from sklearn.neighbors import KNeighborsClassifier
from sklearn.tree import DecisionTreeClassifier

HERE = os.path.dirname(os.path.abspath(__file__))
DATA = os.path.join(HERE, "..", "crates", "topograsp-learn", "tests", "data")
N_TRAIN = 150


def read_svmlight(path):
    rows, labels = [], []
    with open(path) as f:
        for line in f:
            parts = line.split()
            labels.append(int(parts[0]))
            rows.append([float(t.split(":")[1]) for t in parts[1:]])
    return np.array(rows), np.array(labels)


def tree_nodes(m):
    t = m.tree_
    out = []
    for i in range(t.node_count):
        leaf = t.children_left[i] == -1
        out.append(
            {
                "feature": -1 if leaf else int(t.feature[i]),
                # As text (Python's repr is exact): JSON number parsers may round differently.
                "threshold": None if leaf else repr(float(t.threshold[i])),
                "left": int(t.children_left[i]),
                "right": int(t.children_right[i]),
                # scikit-learn >= 1.4 stores fractions in value; n_node_samples gives counts.
                "proba_pos": float(t.value[i][0][1] / t.value[i][0].sum()),
                "n": int(t.n_node_samples[i]),
            }
        )
    return out


def structure(m):
    t = m.tree_
    return tuple(
        (int(t.feature[i]), round(float(t.threshold[i]), 12)) for i in range(t.node_count)
    )


def main():
    x, y = read_svmlight(os.path.join(DATA, "small.svmlight"))
    xtr, ytr, xte = x[:N_TRAIN], y[:N_TRAIN], x[N_TRAIN:]
    ref = {"sklearn": sklearn.__version__, "n_train": N_TRAIN, "models": {}}
    for k, weights in [(3, "uniform"), (5, "distance"), (4, "uniform")]:
        for algorithm in ["brute", "kd_tree"]:
            m = KNeighborsClassifier(n_neighbors=k, weights=weights, algorithm=algorithm).fit(xtr, ytr)
            dist, ind = m.kneighbors(xte)
            ref["models"][f"knn_k{k}_{weights}_{algorithm}"] = {
                "params": {"k": k, "weights": weights, "algorithm": algorithm},
                "predict": [int(v) for v in m.predict(xte)],
                "proba_pos": [float(v) for v in m.predict_proba(xte)[:, 1]],
                "neighbors": ind.tolist(),
                "distances": dist.tolist(),
            }
    for criterion in ["gini", "entropy"]:
        for max_depth in [None, 3]:
            fits = [
                DecisionTreeClassifier(criterion=criterion, max_depth=max_depth, random_state=s).fit(xtr, ytr)
                for s in range(20)
            ]
            name = f"tree_{criterion}_depth{max_depth if max_depth else 'none'}"
            distinct = {}
            for f in fits:
                distinct.setdefault(structure(f), f)
            preds = [f.predict(xte) for f in fits]
            agree = [
                float((preds[i] == preds[j]).mean())
                for i in range(len(fits))
                for j in range(i + 1, len(fits))
            ]
            ref["models"][name] = {
                "params": {"criterion": criterion, "max_depth": max_depth},
                "min_pairwise_test_agreement_over_20_seeds": min(agree),
                "trees": [
                    {
                        "predict": [int(v) for v in m.predict(xte)],
                        "proba_pos": [float(v) for v in m.predict_proba(xte)[:, 1]],
                        # Node lists only for the depth-limited trees (compared node by node).
                        "nodes": tree_nodes(m) if max_depth else None,
                    }
                    for m in distinct.values()
                ],
            }
    path = os.path.join(DATA, "reference_trees.json")
    with open(path + ".tmp", "w") as f:
        json.dump(ref, f, separators=(",", ":"))
        f.write("\n")
    os.replace(path + ".tmp", path)
    for name, r in ref["models"].items():
        extra = (len(r["trees"]), r["min_pairwise_test_agreement_over_20_seeds"]) if "trees" in r else ""
        print(name, extra)


if __name__ == "__main__":
    main()

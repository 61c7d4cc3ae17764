#!/usr/bin/env python3
"""Writes the small fixed test dataset and scikit-learn / libsvm reference outputs for the SVM,
SGD and logistic learners of topograsp-learn.

Run once (the outputs are committed):  PY=$(bash bench/venv.sh); $PY bench/reference_svm.py

Writes into crates/topograsp-learn/tests/data/:
  small.svmlight       200 rows x 10 features from make_classification(random_state=5),
                       values rounded to 6 decimals (so text and float agree exactly),
                       labels +1/-1, every feature written (1-based indices).
  reference_svm.json   per reference model: parameters, coefficients, intercepts, support
                       indices and dual coefficients, decision values and predictions on the
                       200 rows (fitted on all 200).
  libsvm_rbf.model     (when libsvm's own Python package is installed in the venv:
                       `pip install libsvm-official`) a model written by libsvm's
                       svm_save_model, plus its decision values in the JSON; with the
                       same package, libsvm's linear-kernel C-SVC (`-t 0`, C = 1 and
                       C = 10 without shrinking) in the JSON as libsvm_linear*.
"""
import json
import os
import sys
import warnings

import numpy as np
from sklearn.datasets import make_classification
from sklearn.linear_model import LogisticRegression, SGDClassifier
from sklearn.svm import SVC, LinearSVC

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "..", "crates", "topograsp-learn", "tests", "data")


def main():
    os.makedirs(OUT, exist_ok=True)
    x, y01 = make_classification(
        n_samples=200,
        n_features=10,
        n_informative=5,
        n_redundant=2,
        flip_y=0.05,
        class_sep=1.0,
        random_state=5,
    )
    x = np.round(x, 6)
    y = np.where(y01 == 1, 1, -1)
    path = os.path.join(OUT, "small.svmlight")
    with open(path + ".tmp", "w") as f:
        for row, label in zip(x, y):
            feats = " ".join(f"{j + 1}:{v:.6f}" for j, v in enumerate(row))
            f.write(f"{label:+d} {feats}\n")
    os.replace(path + ".tmp", path)
    # Re-read what was written, so the references use exactly the committed numbers.
    x = np.array(
        [[float(t.split(":")[1]) for t in line.split()[1:]] for line in open(path)]
    )
    y = np.array([int(line.split()[0]) for line in open(path)])

    ref = {"n_rows": int(x.shape[0]), "n_features": int(x.shape[1]), "models": {}}

    def svc_entry(m, params):
        return {
            "params": params,
            "intercept": float(m.intercept_[0]),
            "support": [int(i) for i in m.support_],
            "n_support": [int(v) for v in m.n_support_],
            "dual_coef": [float(v) for v in m.dual_coef_[0]],
            "decision": [float(v) for v in m.decision_function(x)],
            "predict": [int(v) for v in m.predict(x)],
        }

    m = SVC(kernel="linear", C=1.0, tol=1e-3).fit(x, y)
    e = svc_entry(m, {"kernel": "linear", "C": 1.0, "tol": 1e-3})
    e["coef"] = [float(v) for v in m.coef_[0]]
    ref["models"]["svc_linear"] = e

    for name, gamma in [("svc_rbf_auto", "auto"), ("svc_rbf_scale", "scale")]:
        m = SVC(kernel="rbf", C=1.0, gamma=gamma, tol=1e-3).fit(x, y)
        e = svc_entry(m, {"kernel": "rbf", "C": 1.0, "gamma": float(m._gamma), "tol": 1e-3})
        ref["models"][name] = e

    m = SVC(kernel="rbf", C=10.0, gamma=0.05, tol=1e-3).fit(x, y)
    ref["models"]["svc_rbf_c10"] = svc_entry(
        m, {"kernel": "rbf", "C": 10.0, "gamma": 0.05, "tol": 1e-3}
    )

    for loss in ["hinge", "squared_hinge"]:
        m = LinearSVC(C=1.0, loss=loss, dual=True, tol=1e-6, max_iter=200000).fit(x, y)
        ref["models"][f"linearsvc_{loss}"] = {
            "params": {"C": 1.0, "loss": loss, "intercept_scaling": 1.0},
            "coef": [float(v) for v in m.coef_[0]],
            "intercept": float(m.intercept_[0]),
            "decision": [float(v) for v in m.decision_function(x)],
            "predict": [int(v) for v in m.predict(x)],
        }

    # SGD with the optimal rate is chaotic: after a few epochs rounding differences (the order of
    # additions in a dot product) grow into different models. The exact references therefore
    # stop after 4 epochs (tol=None); the converged run is compared by accuracy only.
    for loss in ["modified_huber", "hinge", "log_loss"]:
        for penalty in ["l2", "l1", "elasticnet"]:
            m = SGDClassifier(
                loss=loss, penalty=penalty, alpha=1e-4, l1_ratio=0.15, epsilon=0.1,
                shuffle=False, max_iter=4, tol=None, learning_rate="optimal",
                random_state=0,
            )
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                m.fit(x, y)
            e = {
                "params": {"loss": loss, "penalty": penalty, "alpha": 1e-4, "l1_ratio": 0.15,
                           "shuffle": False, "max_iter": 4, "tol": None},
                "coef": [float(v) for v in m.coef_[0]],
                "intercept": float(m.intercept_[0]),
                "n_iter": int(m.n_iter_),
                "decision": [float(v) for v in m.decision_function(x)],
                "predict": [int(v) for v in m.predict(x)],
            }
            if loss != "hinge":
                e["proba"] = [float(v) for v in m.predict_proba(x)[:, 1]]
            ref["models"][f"sgd_{loss}_{penalty}"] = e
    m = SGDClassifier(loss="modified_huber", shuffle=False, random_state=0).fit(x, y)
    ref["models"]["sgd_default_noshuffle"] = {
        "params": {"loss": "modified_huber", "shuffle": False},
        "n_iter": int(m.n_iter_),
        "accuracy": float(m.score(x, y)),
        "predict": [int(v) for v in m.predict(x)],
    }

    m = LogisticRegression(C=1.0, tol=1e-12, max_iter=100000).fit(x, y)
    ref["models"]["logistic"] = {
        "params": {"C": 1.0},
        "coef": [float(v) for v in m.coef_[0]],
        "intercept": float(m.intercept_[0]),
        "decision": [float(v) for v in m.decision_function(x)],
        "proba": [float(v) for v in m.predict_proba(x)[:, 1]],
        "predict": [int(v) for v in m.predict(x)],
    }

    try:
        from libsvm import svmutil
    except ImportError:
        print("libsvm Python package not installed: no libsvm_rbf.model", file=sys.stderr)
    else:
        prob = svmutil.svm_problem(y.tolist(), x.tolist())
        param = svmutil.svm_parameter("-s 0 -t 2 -c 1 -g 0.1 -e 0.001 -q")
        model = svmutil.svm_train(prob, param)
        mpath = os.path.join(OUT, "libsvm_rbf.model")
        svmutil.svm_save_model(mpath, model)
        _, _, dec = svmutil.svm_predict(y.tolist(), x.tolist(), model, "-q")
        ref["models"]["libsvm_rbf"] = {
            "params": {"C": 1.0, "gamma": 0.1, "tol": 1e-3},
            "labels": [int(v) for v in model.get_labels()],
            "decision": [float(v[0]) for v in dec],
        }
        # libsvm's C-SVC with the linear kernel (svm-train -t 0): the exact answers that
        # svm-linear solver=smo reproduces. Decision values are for label +1 (libsvm orders
        # them by first appearance; the sign is flipped when -1 comes first).
        for name, c, shrink in [("libsvm_linear", 1.0, 1), ("libsvm_linear_c10_noshrink", 10.0, 0)]:
            param = svmutil.svm_parameter(f"-s 0 -t 0 -c {c:g} -e 0.001 -h {shrink} -q")
            model = svmutil.svm_train(prob, param)
            _, _, dec = svmutil.svm_predict(y.tolist(), x.tolist(), model, "-q")
            labels = [int(v) for v in model.get_labels()]
            sign = 1.0 if labels[0] == 1 else -1.0
            coef = np.array([v[0] for v in model.get_sv_coef()]) * sign
            sv = np.array([[d.get(j + 1, 0.0) for j in range(x.shape[1])]
                           for d in model.get_SV()])
            ref["models"][name] = {
                "params": {"C": c, "tol": 1e-3, "shrinking": bool(shrink)},
                "labels": labels,
                "coef": [float(v) for v in coef @ sv],
                "intercept": float(-model.rho[0] * sign),
                "support": sorted(int(i) - 1 for i in model.get_sv_indices()),
                "decision": [float(v[0]) * sign for v in dec],
            }

    path = os.path.join(OUT, "reference_svm.json")
    with open(path + ".tmp", "w") as f:
        json.dump(ref, f, indent=1)
        f.write("\n")
    os.replace(path + ".tmp", path)
    print("wrote", OUT, file=sys.stderr)


if __name__ == "__main__":
    main()

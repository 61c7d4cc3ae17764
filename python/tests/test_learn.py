"""Models and evaluation: equal to the CLI's train / predict / evaluate / cv / compare, model
files both ways, every learner, errors."""

import json
import pickle

import numpy as np
import pytest

import topograsp
from conftest import cli_scores, toy_data, write_csv_features


@pytest.fixture(scope="module")
def data(tmp_path_factory):
    X, y = toy_data(160, 5, seed=1)
    d = tmp_path_factory.mktemp("learn")
    write_csv_features(d / "train.csv", X[:120], y[:120])
    write_csv_features(d / "test.csv", X[120:], y[120:])
    return d, X, y


def test_python_model_files_score_as_the_cli(data, cli):
    d, X, y = data
    for learner, params in [("forest", {"n_estimators": 5, "seed": 2}), ("svm-rbf", {"C": 10}), ("knn", {"k": 5})]:
        m = topograsp.Model.train(X[:120], y[:120], learner, **params)
        path = d / f"{learner}.model"
        m.save(path)
        r = cli("predict", "--model", path, "--features", d / "test.csv")
        np.testing.assert_array_equal(m.decision_function(X[120:]), cli_scores(r.stdout))
        np.testing.assert_array_equal(m.predict(X[120:]), np.where(cli_scores(r.stdout) > 0, 1, -1))


def test_cli_model_files_load_in_python(data, cli):
    d, X, y = data
    path = d / "cli-tree.model"
    cli("train", "--features", d / "train.csv", "--learner", "tree", "--param", "max_depth=3", "-o", path)
    m = topograsp.Model.load(path)
    assert m.learner == "tree" and m.params["max_depth"] == "3" and m.n_features == 5
    assert m.feature_names == ["f1", "f2", "f3", "f4", "f5"] and m.scaling.startswith("minmax")
    r = cli("predict", "--model", path, "--features", d / "test.csv")
    np.testing.assert_array_equal(m.decision_function(X[120:]), cli_scores(r.stdout))
    np.testing.assert_array_equal(m.predict_proba(X[120:]) - 0.5, cli_scores(r.stdout))
    # the same fit in Python gives the same model file content
    again = topograsp.Model.train(X[:120], y[:120], "tree", max_depth=3)
    np.testing.assert_array_equal(again.decision_function(X), m.decision_function(X))
    back = pickle.loads(pickle.dumps(m))
    np.testing.assert_array_equal(back.decision_function(X), m.decision_function(X))
    assert topograsp.Model.from_bytes(m.to_bytes()).params == m.params


def test_every_learner_trains_and_predicts():
    X, y = toy_data(80, 4, seed=2)
    for info in topograsp.learners():
        name = info["name"]
        params = {"learners": "knn;tree"} if name in ("vote", "stack") else {}
        m = topograsp.Model.train(X, y, name, **params)
        s = m.decision_function(X)
        assert s.shape == (80,) and np.isfinite(s).all(), name
        acc = (m.predict(X) == y).mean()
        assert acc > 0.7, (name, acc)
        if m.has_proba:
            p = m.predict_proba(X)
            assert ((p >= 0) & (p <= 1)).all(), name
        else:
            with pytest.raises(AttributeError, match="has no probabilities"):
                m.predict_proba(X)


def test_learners_and_metrics_equal_the_cli(data, cli):
    d, X, y = data
    assert topograsp.learners() == json.loads(cli("learners", "--format", "json").stdout)
    assert topograsp.learners("knn")[0]["params"][0] == {
        "name": "k", "default": "3", "range": "1..=training rows", "meaning": "number of nearest neighbours that vote"}
    path = d / "lr.model"
    cli("train", "--features", d / "train.csv", "--learner", "logistic", "-o", path)
    ev = json.loads(cli("evaluate", "--model", path, "--features", d / "test.csv", "--format", "json").stdout)
    m = topograsp.metrics(y[120:], topograsp.Model.load(path).decision_function(X[120:]))
    for k in ["precision", "recall", "f1", "accuracy", "auroc", "confusion_matrix", "roc", "n_instances", "zero_division"]:
        assert m[k] == ev[k], k


def test_metrics_by_hand():
    m = topograsp.metrics([1, 1, -1, -1], [0.9, -0.2, 0.3, -0.8])
    assert m["confusion_matrix"] == [[1, 1], [1, 1]]
    assert m["precision"] == 0.5 and m["recall"] == 0.5 and m["accuracy"] == 0.5
    assert m["auroc"] == 0.75
    one = topograsp.metrics([1, 1], [0.5, -0.5])
    assert one["auroc"] is None and "auroc" in one["zero_division"]


def test_cross_validate_equals_cli_cv(data, cli):
    d, X, y = data
    Xt, yt = X[:120], y[:120]
    for protocol, args in [("kfold", ["--folds", 4]), ("holdout", ["--test-portion", 0.3, "--holdout"])]:
        cv = json.loads(cli("cv", "--features", d / "train.csv", "--learner", "forest", *args,
                            "--seed", 5, "--format", "json").stdout)
        tp = 0.25 if protocol == "kfold" else 0.3
        got = topograsp.cross_validate(Xt, yt, "forest", protocol, test_portion=tp, seed=5)
        assert got["protocol"] == cv["protocol"] and got["params"] == cv["params"]
        strip = lambda folds: [{k: v for k, v in f.items() if not k.endswith("seconds")} for f in folds]
        assert strip(got["folds"]) == strip(cv["folds"])
        assert got["summary"] == cv["summary"]
    chunks = np.arange(120) % 3 + 1
    loco = topograsp.cross_validate(Xt, yt, "knn", "leave-one-chunk-out", chunks=chunks)
    assert loco["summary"]["folds"] == 3 and [f["n_test"] for f in loco["folds"]] == [40, 40, 40]


def test_mcnemar_and_5x2cv_equal_cli_compare(data, cli):
    d, X, y = data
    for name in ("knn", "tree"):
        cli("train", "--features", d / "train.csv", "--learner", name, "-o", d / f"c-{name}.model")
    r = json.loads(cli("compare", "--model", d / "c-knn.model", "--model", d / "c-tree.model",
                       "--features", d / "test.csv", "--format", "json").stdout)
    pa = topograsp.Model.load(d / "c-knn.model").predict(X[120:])
    pb = topograsp.Model.load(d / "c-tree.model").predict(X[120:])
    got = topograsp.mcnemar(y[120:], pa, pb)
    assert (got.a_right_b_wrong, got.a_wrong_b_right, got.p_value) == (
        r["a_right_b_wrong"], r["a_wrong_b_right"], r["p_value"])
    r = json.loads(cli("compare", "--learner", "knn", "--learner", "tree:max_depth=2",
                       "--features", d / "train.csv", "--seed", 4, "--format", "json").stdout)
    got = topograsp.five_by_two_cv(X[:120], y[:120], "knn", "tree:max_depth=2", seed=4)
    assert got.t == r["t"] and got.p_value == r["p_value"] and got.df == r["df"]
    assert got.error_rate_differences.tolist() == r["error_rate_differences"]
    assert topograsp.mcnemar([1, -1], [1, -1], [1, -1]) == (0, 0, 1.0)


def test_errors_name_what_is_wrong(data, tmp_path, cli):
    d, X, y = data
    with pytest.raises(ValueError, match=r"unknown learner \"forrest\"; did you mean forest\?"):
        topograsp.Model.train(X, y, "forrest")
    with pytest.raises(ValueError, match=r"learner knn has no parameter \"n_neighbors\"; its parameters are: k"):
        topograsp.Model.train(X, y, "knn", n_neighbors=3)
    with pytest.raises(ValueError, match=r"label of row 0 is 0 \(expected \+1 or -1"):
        topograsp.Model.train(X[:3], [0, 1, -1], "knn")
    with pytest.raises(ValueError, match=r"the training data holds only one class \(\+1\)"):
        topograsp.Model.train(X[:3], [1, 1, 1], "knn")
    bad = X.copy()
    bad[3, 2] = np.nan
    with pytest.raises(ValueError, match=r"feature 2 of row 3 is NaN \(features must be finite\)"):
        topograsp.Model.train(bad, y, "knn")
    m = topograsp.Model.train(X, y, "knn")
    with pytest.raises(ValueError, match=r"the rows have 4 features but the model was trained on 5"):
        m.decision_function(X[:, :4])
    with pytest.raises(ValueError, match=r"feature 2 of row 3 is NaN"):
        m.predict(bad)
    with pytest.raises(ValueError, match=r"expected a 2-D array \(n_samples, n_features\)"):
        m.predict(X[0])
    with pytest.raises(ValueError, match=r'unknown scaling "minmx"; did you mean minmax\?'):
        topograsp.Model.train(X, y, "knn", scale="minmx")
    with pytest.raises(FileNotFoundError, match="no.model"):
        topograsp.Model.load(tmp_path / "no.model")
    damaged = tmp_path / "damaged.model"
    damaged.write_bytes(m.to_bytes()[:-3])
    with pytest.raises(ValueError) as e:
        topograsp.Model.load(damaged)
    assert "truncated" in str(e.value)
    r = cli("predict", "--model", damaged, "--features", d / "test.csv", ok=False)
    assert str(e.value) in r.stderr
    with pytest.raises(ValueError, match=r"unknown protocol \"kfodl\"; did you mean kfold\?"):
        topograsp.cross_validate(X, y, "knn", "kfodl")

"""The scikit-learn estimators: check_estimator, Pipeline, GridSearchCV, cross_val_score, and
the same numbers as the Model API."""

import pickle

import numpy as np
import pytest
from sklearn.model_selection import GridSearchCV, cross_val_score
from sklearn.pipeline import make_pipeline
from sklearn.utils.estimator_checks import check_estimator

import topograsp
from conftest import toy_data
from topograsp.sklearn import TopograspClassifier, TopograspFeatures

# Checks that feed TopograspFeatures generic matrices of 1 to 20 columns: such rows are no
# height grids (the features need grids of at least 14 x 14 cells), so fit refuses them with a
# ValueError saying so. Documented in docs/python.md.
NOT_GRIDS = "feeds rows of fewer than 14 x 14 values, which are not height grids"
FEATURES_XFAIL = {name: NOT_GRIDS for name in [
    "check_fit_score_takes_y", "check_estimators_overwrite_params", "check_dont_overwrite_parameters",
    "check_estimators_fit_returns_self", "check_readonly_memmap_input", "check_n_features_in_after_fitting",
    "check_positive_only_tag_during_fit", "check_estimators_dtypes", "check_dtype_object",
    "check_pipeline_consistency", "check_estimators_nan_inf", "check_estimators_pickle",
    "check_f_contiguous_array_estimator", "check_transformer_data_not_an_array", "check_transformer_general",
    "check_transformer_preserve_dtypes", "check_methods_sample_order_invariance", "check_methods_subset_invariance",
    "check_fit2d_1sample", "check_fit2d_1feature", "check_dict_unchanged", "check_fit_idempotent",
    "check_fit_check_is_fitted", "check_n_features_in", "check_fit2d_predict1d",
]}


def run_checks(estimator, expected=None):
    results = check_estimator(estimator, on_fail=None, expected_failed_checks=expected or {})
    bad = [(r["check_name"], str(r["exception"])[:200]) for r in results if r["status"] == "failed"]
    skipped = {r["check_name"] for r in results if r["status"] == "skipped"}
    return results, bad, skipped


def test_classifier_passes_check_estimator():
    results, bad, skipped = run_checks(TopograspClassifier("forest", n_estimators=5))
    assert bad == []
    # Only the array API check is skipped (it needs SCIPY_ARRAY_API and array-api-strict).
    assert skipped == {"check_array_api_input"}
    assert len(results) > 50
    results, bad, _ = run_checks(TopograspClassifier("svm-rbf"))
    assert bad == []


def test_features_pass_check_estimator_where_inputs_are_grids():
    results, bad, _ = run_checks(TopograspFeatures("cf,bcf"), FEATURES_XFAIL)
    assert bad == []
    passed = [r["check_name"] for r in results if r["status"] == "passed"]
    assert "check_estimators_unfitted" in passed and "check_get_params_invariance" in passed


def test_same_numbers_as_the_model_api_and_any_two_classes():
    X, y = toy_data(100, 4, seed=3)
    labels = np.where(y > 0, "grasp", "miss")
    clf = TopograspClassifier("knn", k=5).fit(X, labels)
    assert list(clf.classes_) == ["grasp", "miss"]
    # classes_[1] ("miss") is topograsp's +1
    m = topograsp.Model.train(X, np.where(labels == "miss", 1, -1), "knn", k=5)
    np.testing.assert_array_equal(clf.decision_function(X), m.decision_function(X))
    np.testing.assert_array_equal(clf.predict_proba(X)[:, 1], m.predict_proba(X))
    assert clf.get_params() == {"learner": "knn", "scale": "minmax", "k": 5}
    assert clf.k == 5 and "k=5" in repr(clf)
    assert not hasattr(TopograspClassifier("svm-linear").fit(X, y), "predict_proba")
    # known before fitting, as scikit-learn's checks ask
    assert not hasattr(TopograspClassifier("svm-rbf"), "predict_proba")
    assert hasattr(TopograspClassifier("svm-rbf", probability=True), "predict_proba")
    assert not hasattr(TopograspClassifier("sgd", loss="hinge"), "predict_proba")
    assert topograsp.learner_has_proba("sgd", loss="log")
    assert topograsp.learner_has_proba("stack", final="logistic")
    assert not topograsp.learner_has_proba("stack", final="svm-linear")
    back = pickle.loads(pickle.dumps(clf))
    np.testing.assert_array_equal(back.predict(X), clf.predict(X))
    with pytest.raises(ValueError, match="learner knn has no parameter \"n_neighbors\""):
        TopograspClassifier("knn", n_neighbors=3).fit(X, y)
    with pytest.raises(ValueError, match="Only binary classification is supported"):
        TopograspClassifier().fit(X, np.arange(100) % 3)


def test_grid_search_and_cross_val_score():
    X, y = toy_data(120, 4, seed=4)
    search = GridSearchCV(TopograspClassifier("forest", seed=1), {"n_estimators": [2, 8], "max_depth": [2, 6]}, cv=3)
    search.fit(X, y)
    assert set(search.best_params_) == {"n_estimators", "max_depth"}
    assert search.best_score_ > 0.7
    assert search.best_estimator_.model_.params["n_estimators"] == str(search.best_params_["n_estimators"])
    scores = cross_val_score(TopograspClassifier("logistic"), X, y, cv=4)
    assert scores.shape == (4,) and scores.mean() > 0.8
    search = GridSearchCV(TopograspClassifier(), {"learner": ["knn", "tree"]}, cv=2).fit(X, y)
    assert search.best_params_["learner"] in ("knn", "tree")


def test_pipeline_from_grids(synth_dir):
    ds = topograsp.GridDataset.read(synth_dir / "grids-train")
    flat = ds.grids.reshape(len(ds), -1)
    pipe = make_pipeline(TopograspFeatures("bcf"), TopograspClassifier("forest", n_estimators=5, seed=2))
    pipe.fit(flat, ds.labels)
    X = topograsp.FeatureSet("bcf").extract(ds.grids)
    m = topograsp.Model.train(X, ds.labels, "forest", n_estimators=5, seed=2)
    np.testing.assert_array_equal(pipe.decision_function(flat), m.decision_function(X))
    f = TopograspFeatures("cf").fit(ds.grids)
    assert list(f.get_feature_names_out()) == topograsp.FeatureSet("cf").names
    np.testing.assert_array_equal(f.transform(ds.grids), topograsp.FeatureSet("cf").extract(ds.grids))
    with pytest.raises(ValueError, match="X has 10 columns, which is not a 3 x 3 grid"):
        TopograspFeatures().fit(np.zeros((2, 10)))
    scores = cross_val_score(pipe, flat, ds.labels, cv=3)
    assert scores.shape == (3,)

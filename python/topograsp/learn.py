"""Learning: models (the same ``.model`` files as the CLI), the learners' parameter tables,
metrics, cross-validation and significance tests, on numpy arrays. Labels are +1 (the grasp
succeeds) and -1 (it fails); :mod:`topograsp.sklearn` takes any two classes."""

from __future__ import annotations

import json
import os
from typing import Any, Dict, List, NamedTuple, Optional, Sequence, Tuple, Union

import numpy as np

from . import _arrays, _native

PathLike = Union[str, "os.PathLike[str]"]


def param_text(value: Any) -> str:
    """A learner parameter as the CLI's ``name=value`` text (``True`` -> ``true``)."""
    if isinstance(value, (bool, np.bool_)):
        return "true" if value else "false"
    if isinstance(value, (float, np.floating)):
        return repr(float(value))
    return str(value)


def _pairs(params: Dict[str, Any]) -> List[Tuple[str, str]]:
    return [(str(k), param_text(v)) for k, v in params.items()]


def _path(p: Optional[PathLike]) -> Optional[str]:
    return None if p is None else os.fspath(p)


class Model:
    """A fitted model with its scaling, feature spec and feature names: what a ``.model``
    file holds. Make one with :meth:`Model.train` or :meth:`Model.load`. Thread-safe; every
    call releases the GIL."""

    def __init__(self, native: Any) -> None:
        if not isinstance(native, _native.Model):
            raise TypeError("use Model.train(...) or Model.load(path)")
        self._m = native

    @classmethod
    def train(
        cls,
        X: Any,
        y: Any,
        learner: str = "forest",
        scale: str = "minmax",
        *,
        groups: Any = None,
        feature_spec: str = "custom",
        feature_names: Optional[Sequence[str]] = None,
        range_file: Optional[PathLike] = None,
        **params: Any,
    ) -> "Model":
        """Fits ``learner`` (see :func:`learners`) with ``params`` (its parameters by name,
        e.g. ``n_estimators=10``, ``C=10``) on X (n, d) and y (+1 / -1), as ``topograsp
        train``: the scaling (``minmax`` [0, 1], ``minmax-sym`` [-1, 1], ``standard``,
        ``none``, or a libsvm ``range_file``) is fitted on these rows and stored in the
        model. ``feature_spec`` (e.g. ``"bcf"``) lets the planner compute the features."""
        x = _arrays.matrix(X)
        yy = _arrays.labels(y, x.shape[0])
        g = None if groups is None else _arrays.vector(groups, np.uint64, "groups", x.shape[0])
        names = None if feature_names is None else [str(n) for n in feature_names]
        if names is None and feature_spec != "custom":
            # The planner recomputes the spec's features: the names must be the spec's.
            from .features import FeatureSet

            names = FeatureSet(feature_spec).names
            if len(names) != x.shape[1]:
                raise ValueError(
                    f"feature_spec {feature_spec!r} has {len(names)} features but X has "
                    f"{x.shape[1]} columns"
                )
        return cls(
            _native.Model.train(
                x, yy, learner, _pairs(params), scale, _path(range_file), feature_spec, names, g
            )
        )

    @classmethod
    def load(cls, path: PathLike) -> "Model":
        """Reads a model file (from ``topograsp train``, ``run``, ``demo`` or :meth:`save`);
        a damaged or foreign file is refused with the CLI's message."""
        return cls(_native.Model.load(os.fspath(path)))

    @classmethod
    def from_bytes(cls, data: bytes) -> "Model":
        return cls(_native.Model.from_bytes(bytes(data)))

    def to_bytes(self) -> bytes:
        """The model file's bytes."""
        return self._m.to_bytes()

    def save(self, path: PathLike) -> None:
        """Writes the model file atomically (``topograsp predict --model`` reads it)."""
        self._m.save(os.fspath(path))

    def __reduce__(self):
        return (Model.from_bytes, (self.to_bytes(),))

    def decision_function(self, X: Any) -> np.ndarray:
        """Decision value per row of unscaled X (n, d): larger = more likely a grasp,
        ``> 0`` predicts +1."""
        return self._m.decision_function(_arrays.matrix(X))

    def predict(self, X: Any) -> np.ndarray:
        """+1 / -1 per row (int8)."""
        return self._m.predict(_arrays.matrix(X))

    def predict_proba(self, X: Any) -> np.ndarray:
        """The probability of +1 per row (n,), for learners that have one (``has_proba``;
        knn, tree, forest, vote, logistic, sgd, svm-rbf with ``probability=true``, ...)."""
        return self._m.predict_proba(_arrays.matrix(X))

    @property
    def has_proba(self) -> bool:
        return self._m.has_proba

    @property
    def learner(self) -> str:
        return self._m.learner

    @property
    def params(self) -> Dict[str, str]:
        """Every parameter's effective value as text (as ``topograsp learners`` names them)."""
        return dict(self._m.params)

    @property
    def feature_spec(self) -> str:
        return self._m.feature_spec

    @property
    def feature_names(self) -> List[str]:
        return self._m.feature_names

    @property
    def n_features(self) -> int:
        return self._m.n_features

    @property
    def scaling(self) -> str:
        return self._m.scaling

    @property
    def build_seconds(self) -> float:
        return self._m.build_seconds

    def __repr__(self) -> str:
        return repr(self._m)


def learners(*names: str) -> List[Dict[str, Any]]:
    """The learners with their parameters: ``[{name, summary, params: [{name, default,
    range, meaning}]}]`` (all when no name is given), as ``topograsp learners --format
    json``. A misspelt name is a ValueError with a did-you-mean."""
    return json.loads(_native.learners_json(list(names)))


def learner_has_proba(learner: str, **params: Any) -> bool:
    """Whether ``learner`` with ``params`` fits models that have ``predict_proba`` (tree,
    forest, knn, vote, logistic; the svms with ``probability=True``; sgd with ``loss="log"``
    or ``"modified_huber"``; stack when its final learner has them), known before fitting."""
    return _native.learner_has_proba(learner, _pairs(params))


def metrics(y: Any, scores: Any) -> Dict[str, Any]:
    """Every metric of decision values ``scores`` against labels ``y`` (+1 / -1), labels
    predicted by ``scores > 0``: precision, recall, f1, accuracy, auroc (None with one class),
    confusion_matrix ``[[TN, FP], [FN, TP]]``, roc, n_instances, zero_division; the numbers of
    ``topograsp evaluate`` (and of scikit-learn for the same predictions)."""
    s = _arrays.vector(scores, np.float64, "scores")
    yy = _arrays.labels(y, s.shape[0])
    return json.loads(_native.metrics_json(yy, s))


PROTOCOLS = ("holdout", "grouped-holdout", "kfold", "grouped-kfold", "leave-one-chunk-out")


def cross_validate(
    X: Any,
    y: Any,
    learner: str = "forest",
    protocol: str = "kfold",
    *,
    test_portion: Optional[float] = None,
    groups: Any = None,
    chunks: Any = None,
    seed: int = 0,
    scale: str = "minmax",
    range_file: Optional[PathLike] = None,
    **params: Any,
) -> Dict[str, Any]:
    """``topograsp cv``: ``learner`` under ``protocol`` (``holdout`` / ``grouped-holdout``
    with test share ``test_portion``, ``kfold`` / ``grouped-kfold`` with k = floor(1 /
    test_portion) folds (0.5 when None), ``leave-one-chunk-out`` on ``chunks``), scaling
    fitted on each training side, splits and seeded learners seeded by ``seed``. Returns the
    same object as ``cv --format json``: protocol, folds (each with every metric), summary
    (mean and population std), timings."""
    x = _arrays.matrix(X)
    n = x.shape[0]
    yy = _arrays.labels(y, n)
    g = None if groups is None else _arrays.vector(groups, np.uint64, "groups", n)
    c = None if chunks is None else _arrays.vector(chunks, np.uint8, "chunks", n)
    out = _native.cross_validate_json(
        x,
        yy,
        learner,
        _pairs(params),
        protocol,
        None if test_portion is None else float(test_portion),
        int(seed),
        scale,
        g,
        c,
        _path(range_file),
    )
    return json.loads(out)


class McNemar(NamedTuple):
    """McNemar's exact test between two models' predictions."""

    a_right_b_wrong: int
    a_wrong_b_right: int
    p_value: float


def mcnemar(y: Any, pred_a: Any, pred_b: Any) -> McNemar:
    """McNemar's exact test (two-sided) of two models' +1 / -1 predictions on one test set,
    as ``topograsp compare --model A --model B``."""
    yy = _arrays.vector(y, np.int8, "y")
    n = yy.shape[0]
    return McNemar(
        *_native.mcnemar(
            yy,
            _arrays.vector(pred_a, np.int8, "pred_a", n),
            _arrays.vector(pred_b, np.int8, "pred_b", n),
        )
    )


class PairedT(NamedTuple):
    """Dietterich's 5x2cv paired t-test."""

    t: float
    df: float
    p_value: float
    error_rate_differences: np.ndarray


def five_by_two_cv(
    X: Any,
    y: Any,
    learner_a: str,
    learner_b: str,
    *,
    groups: Any = None,
    grouped: bool = False,
    seed: int = 0,
    scale: str = "minmax",
) -> PairedT:
    """Dietterich's 5x2cv paired t-test on the error rate of two learners, each ``NAME`` or
    ``NAME:k=v,k=v`` (e.g. ``"svm-rbf:C=10"``), as ``topograsp compare --learner A --learner
    B``: five replications (seeds seed..seed+4) of 2-fold cross-validation (keeping
    ``groups`` together when ``grouped``)."""
    x = _arrays.matrix(X)
    n = x.shape[0]
    yy = _arrays.labels(y, n)
    g = None if groups is None else _arrays.vector(groups, np.uint64, "groups", n)
    if grouped and g is None:
        raise ValueError("grouped=True needs groups (one id per row)")
    t, df, p, diffs = _native.five_by_two_cv(
        x, yy, learner_a, learner_b, bool(grouped), int(seed), scale, g
    )
    return PairedT(t, df, p, np.asarray(diffs, dtype=np.float64))

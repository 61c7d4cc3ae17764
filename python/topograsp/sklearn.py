"""scikit-learn estimators: :class:`TopograspClassifier` (any topograsp learner, with its
parameters as keyword arguments) and :class:`TopograspFeatures` (height grids -> features).
Both follow scikit-learn's rules (``check_estimator``), so they work in ``Pipeline``,
``GridSearchCV`` and ``cross_val_score``.

    from sklearn.model_selection import GridSearchCV
    from topograsp.sklearn import TopograspClassifier
    search = GridSearchCV(TopograspClassifier("forest"), {"n_estimators": [5, 20]}, cv=3)
    search.fit(X, y)
"""

from __future__ import annotations

from typing import Any, Dict, Optional

import numpy as np

try:
    from sklearn.base import BaseEstimator, ClassifierMixin, TransformerMixin
    from sklearn.utils.metaestimators import available_if
    from sklearn.utils.multiclass import check_classification_targets, type_of_target
    from sklearn.utils.validation import check_is_fitted, validate_data
except ImportError as e:  # pragma: no cover - the message is the point
    raise ImportError(
        "topograsp.sklearn needs scikit-learn (pip install scikit-learn); the rest of topograsp "
        "does not"
    ) from e

from .features import FeatureSet
from .learn import Model, learner_has_proba

_BASE = ("learner", "scale")


class TopograspClassifier(ClassifierMixin, BaseEstimator):
    """A topograsp learner as a scikit-learn binary classifier.

    ``learner``: ``svm-linear``, ``svm-rbf``, ``sgd``, ``knn``, ``tree``, ``forest``,
    ``logistic``, ``vote``, ``stack`` (see :func:`topograsp.learners`); ``scale``: the scaling
    fitted on the training rows (``minmax`` [0, 1], ``minmax-sym``, ``standard``, ``none``);
    every other keyword is a parameter of the learner by its topograsp name (``C=10``,
    ``gamma=0.01``, ``k=5``, ``n_estimators=20``, ``seed=1``, ``probability=True``), with
    topograsp's defaults for those not given. ``get_params`` / ``set_params`` see them, so
    ``GridSearchCV`` can search them.

    Any two classes are accepted: ``classes_[1]`` is topograsp's +1 (the grasp succeeds),
    ``decision_function > 0`` predicts it. Fitted attributes: ``classes_``, ``model_`` (a
    :class:`topograsp.Model`), ``n_features_in_``.
    """

    def __init__(self, learner: str = "forest", scale: str = "minmax", **params: Any) -> None:
        self.learner = learner
        self.scale = scale
        # The learner's parameters live in one private dict (scikit-learn's rule: init sets
        # only its own arguments), seen through get_params / set_params and as attributes.
        self._params = dict(params)

    def __getattr__(self, name: str) -> Any:
        params = self.__dict__.get("_params", {})
        if name in params:
            return params[name]
        raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")

    def get_params(self, deep: bool = True) -> Dict[str, Any]:
        out = {"learner": self.learner, "scale": self.scale}
        out.update(self._params)
        return out

    def set_params(self, **params: Any) -> "TopograspClassifier":
        """Sets ``learner``, ``scale`` or any learner parameter (checked by ``fit``, whose
        error lists the learner's parameters)."""
        for k, v in params.items():
            if k in _BASE:
                setattr(self, k, v)
            else:
                self._params[k] = v
        return self

    def __sklearn_tags__(self):
        tags = super().__sklearn_tags__()
        tags.classifier_tags.multi_class = False
        return tags

    def fit(self, X: Any, y: Any) -> "TopograspClassifier":
        X, y = validate_data(self, X, y, dtype=np.float64, order="C")
        check_classification_targets(y)
        classes = np.unique(y)
        if classes.shape[0] == 1:
            raise ValueError(
                "TopograspClassifier needs samples of 2 classes; y holds 1 class only "
                f"({classes[0]!r})"
            )
        if classes.shape[0] != 2:
            kind = type_of_target(y, input_name="y")
            raise ValueError(
                "Only binary classification is supported. TopograspClassifier needs exactly 2 "
                f"classes; y has {classes.shape[0]} ({kind})"
            )
        self.classes_ = classes
        signs = np.where(y == classes[1], 1, -1).astype(np.int8)
        self.model_ = Model.train(X, signs, self.learner, self.scale, **self._params)
        return self

    def decision_function(self, X: Any) -> np.ndarray:
        """topograsp's decision value per row: > 0 predicts ``classes_[1]``."""
        check_is_fitted(self)
        X = validate_data(self, X, dtype=np.float64, order="C", reset=False)
        return self.model_.decision_function(X)

    def predict(self, X: Any) -> np.ndarray:
        check_is_fitted(self)
        return self.classes_[(self.decision_function(X) > 0).astype(int)]

    def _has_proba(self) -> bool:
        # Known before fitting (scikit-learn asks hasattr(est, "predict_proba") on unfitted
        # estimators): the svms with probability=True, sgd with loss log / modified_huber, ...
        model = getattr(self, "model_", None)
        if model is not None:
            return model.has_proba
        try:
            return learner_has_proba(self.learner, **self._params)
        except ValueError:
            return False  # fit raises the error that names the bad learner or parameter

    @available_if(_has_proba)
    def predict_proba(self, X: Any) -> np.ndarray:
        """``[P(classes_[0]), P(classes_[1])]`` per row, for learners with probabilities."""
        check_is_fitted(self)
        X = validate_data(self, X, dtype=np.float64, order="C", reset=False)
        p = self.model_.predict_proba(X)
        return np.column_stack([1.0 - p, p])

    @available_if(_has_proba)
    def predict_log_proba(self, X: Any) -> np.ndarray:
        with np.errstate(divide="ignore"):
            return np.log(self.predict_proba(X))


class TopograspFeatures(TransformerMixin, BaseEstimator):
    """Height grids -> topograsp features, as a scikit-learn transformer.

    Input: an array of shape (n, rows * cols) (each row a flattened grid, as scikit-learn
    passes 2-D data) with ``grid_shape=(rows, cols)``, or (n, rows, cols) grids; output: the
    features of each grid's centred 14 x 14 window, (n, d) float64. ``spec``: a feature spec
    (``all``, ``bcf,cf``, a definition file, ...). ``grid_shape=None`` takes square grids
    (rows = cols = sqrt of the row length). Stateless: ``fit`` only checks the input.
    """

    def __init__(
        self,
        spec: str = "all",
        grid_shape: Optional[tuple] = None,
        haf_count: int = 302,
        haf_grasping_compat: bool = False,
    ) -> None:
        self.spec = spec
        self.grid_shape = grid_shape
        self.haf_count = haf_count
        self.haf_grasping_compat = haf_grasping_compat

    def _set(self) -> FeatureSet:
        return FeatureSet(
            self.spec, haf_count=self.haf_count, haf_grasping_compat=self.haf_grasping_compat
        )

    def _grids(self, X: Any, reset: bool) -> np.ndarray:
        a = np.asarray(X) if not hasattr(X, "tocsr") else X
        if getattr(a, "ndim", 0) == 3:
            a = np.asarray(a, dtype=np.float32)
            flat = a.reshape(a.shape[0], -1)
            validate_data(self, flat, dtype=np.float32, reset=reset)
            return np.ascontiguousarray(a)
        flat = validate_data(self, X, dtype=np.float32, order="C", reset=reset)
        n, m = flat.shape
        if self.grid_shape is not None:
            rows, cols = (int(v) for v in self.grid_shape)
        else:
            side = int(round(np.sqrt(m)))
            rows = cols = side
        if rows * cols != m:
            raise ValueError(
                f"X has {m} columns, which is not a {rows} x {cols} grid per row (set grid_shape "
                "or pass (n, rows, cols) grids)"
            )
        if rows < 14 or cols < 14:
            raise ValueError(
                f"X's rows are {rows} x {cols} grids, smaller than the 14 x 14 window of the "
                "features (set grid_shape, or pass (n, rows, cols) grids)"
            )
        return flat.reshape(n, rows, cols)

    def fit(self, X: Any, y: Any = None) -> "TopograspFeatures":
        self._grids(X, reset=True)
        self.n_features_out_ = len(self._set())
        return self

    def transform(self, X: Any) -> np.ndarray:
        check_is_fitted(self)
        return self._set().extract(self._grids(X, reset=False))

    def get_feature_names_out(self, input_features: Any = None) -> np.ndarray:
        check_is_fitted(self)
        return np.asarray(self._set().names, dtype=object)

    def __sklearn_tags__(self):
        tags = super().__sklearn_tags__()
        tags.requires_fit = True
        return tags

"""Property tests (hypothesis) of every array-taking API on hostile arrays (issue 16).

Each API gets arrays of any dtype, 0 to 3 dimensions, C or Fortran order, strided views,
NaN, infinities, -0.0, denormals and 1e38. The answer is either the documented exception
(ValueError for a wrong array or wrong values, TypeError for a wrong type, MemoryError for a
claimed size that does not fit in memory), or the same result as for the canonical array
(C-contiguous, the dtype the API takes): a layout or dtype the Python layer converts never
changes a result. A crash, a panic (RuntimeError) or any other exception fails the test.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import topograsp

DOCUMENTED = (ValueError, TypeError, MemoryError)

SPECIAL = [np.nan, np.inf, -np.inf, -0.0, 5e-324, 1e-310, 1e38, -1e38, 3.4e38]

DTYPES = st.sampled_from(
    [
        np.float32,
        np.float64,
        np.float16,
        np.int8,
        np.int64,
        np.uint8,
        np.uint64,
        np.bool_,
        np.complex128,
        ">f8",
        ">f4",
        "<M8[s]",
        "U3",
        object,
    ]
)


@st.composite
def hostile_arrays(draw, min_dims=0, max_dims=3, max_side=5, last=None):
    """An array of any dtype and shape in C or Fortran order, sometimes a strided or reversed
    view of a larger one, with special values mixed in; `last` fixes the last dimension."""
    dtype = np.dtype(draw(DTYPES))
    shape = draw(hnp.array_shapes(min_dims=min_dims, max_dims=max_dims, min_side=0, max_side=max_side))
    if last is not None and shape:
        shape = shape[:-1] + (last,)
    if dtype.kind == "O":
        a = np.array(draw(st.lists(st.one_of(st.floats(), st.text(max_size=2), st.none()), min_size=int(np.prod(shape)), max_size=int(np.prod(shape)))), dtype=object).reshape(shape)
    elif dtype.kind in "MU":
        a = np.zeros(shape, dtype=dtype)
    else:
        if dtype.kind in "fc":
            elements = st.one_of(
                st.sampled_from(SPECIAL), st.floats(-10, 10, width=16 if dtype.itemsize == 2 else 32)
            )
            values = draw(
                st.lists(elements, min_size=int(np.prod(shape)), max_size=int(np.prod(shape)))
            )
            with np.errstate(over="ignore", invalid="ignore"):
                a = np.array(values, dtype=np.float64).astype(dtype).reshape(shape)
        else:
            a = draw(hnp.arrays(dtype, shape))
    layout = draw(st.sampled_from(["C", "F", "strided", "reversed"]))
    if layout == "F":
        a = np.asfortranarray(a)
    elif layout == "strided" and a.ndim > 0:
        big = np.repeat(a, 2, axis=-1)
        a = big[..., ::2]
    elif layout == "reversed" and a.ndim > 0:
        a = a[::-1]
    return a


def canonical(a, dtype):
    """The array the API takes, or None when the Python layer must refuse `a`: not numbers,
    or (for an integer dtype) values that the dtype does not hold exactly."""
    if a.dtype.kind == "O":
        # Object arrays of numbers are converted (to float64 first), any other is refused.
        try:
            a = a.astype(np.float64)
        except (TypeError, ValueError):
            return None
    if a.dtype.kind not in "biuf":
        return None
    with np.errstate(all="ignore"):
        # np.array, not np.ascontiguousarray: the latter makes a 0-D array 1-D.
        c = np.array(a, dtype=dtype, order="C")
        if np.issubdtype(dtype, np.integer):
            wide = a.astype(np.float64)
            if not np.array_equal(c.astype(np.float64), wide):
                return None
    return c


def same(x, y):
    if isinstance(x, np.ndarray):
        np.testing.assert_array_equal(x, y)
    elif isinstance(x, (list, tuple)):
        assert len(x) == len(y)
        for p, q in zip(x, y):
            same(p, q)
    elif isinstance(x, dict):
        assert x.keys() == y.keys()
        for k in x:
            same(x[k], y[k])
    elif isinstance(x, float) and np.isnan(x):
        assert np.isnan(y)
    else:
        assert x == y


def outcome(f, a):
    """('ok', result) or ('error', the exception type); anything undocumented fails."""
    try:
        return "ok", f(a)
    except DOCUMENTED as e:
        assert str(e), f"{type(e).__name__} without a message"
        return "error", type(e)


def check_api(f, a, dtype):
    kind, got = outcome(f, a)
    ref = canonical(a, dtype)
    if ref is None:
        assert kind == "error", f"an array of dtype {a.dtype} was accepted"
        return
    ref_kind, want = outcome(f, ref)
    assert kind == ref_kind, f"{a.dtype} {a.shape}: {kind} but the canonical array gives {ref_kind}"
    if kind == "ok":
        same(got, want)
    else:
        assert got == want


_MODEL = None


def model():
    global _MODEL
    if _MODEL is None:
        X = np.array([[0.0, 0.0, 0.0], [1.0, 1.0, 1.0], [0.2, 0.1, 0.0], [0.9, 1.0, 0.8]])
        _MODEL = topograsp.Model.train(X, [-1, 1, -1, 1], "knn", k=1)
    return _MODEL


def rows(a):
    """A row count for the labels that go with `a` (0-D arrays have none: a TypeError both
    ways)."""
    return a.shape[0] if a.ndim else len(a)


def alternating(n):
    return np.array([1, -1] * (n // 2) + [1] * (n % 2), np.int8)


FEATURES = topograsp.FeatureSet("cf")
PLANNER = topograsp.Planner(area_m=(0.04, 0.04), roll_step_deg=90, top=2)

# Every array-taking API, with the dtype its array is converted to.
POINT_APIS = {
    "height_grid": lambda p: topograsp.height_grid(p, 4, 0.05),
    "flip_points": lambda p: topograsp.flip_points(p, "mirror_i"),
    "to_grasp_frame": lambda p: topograsp.to_grasp_frame(p, (0, 0, 0), (0, 0, 1)),
    "write_cloud": None,  # below: needs a folder
    "planner.plan": lambda p: [(g.center, g.roll_deg, g.score) for g in PLANNER.plan(p)],
}
MATRIX_APIS = {
    "predict": lambda X: model().predict(X),
    "decision_function": lambda X: model().decision_function(X),
    "train": lambda X: topograsp.Model.train(X, alternating(rows(X)), "knn", k=1).predict(X),
}
GRID_APIS = {
    "flip": lambda g: topograsp.flip(g, "mirror_j"),
    "features.extract": lambda g: FEATURES.extract(g),
}
VECTOR_APIS = {
    "metrics.scores": lambda s: topograsp.metrics(alternating(rows(s)), s),
    "metrics.y": lambda y: topograsp.metrics(y, np.linspace(-1, 1, rows(y))),
    "mcnemar": lambda y: topograsp.mcnemar(y, y, alternating(rows(y))),
}

# derandomize: the same examples on every run (a failure in CI reproduces on a laptop).
COMMON = settings(
    max_examples=60,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
    database=None,
    derandomize=True,
)
POINTS = st.one_of(hostile_arrays(), hostile_arrays(min_dims=2, max_dims=2, last=3))


@pytest.mark.parametrize("name", sorted(POINT_APIS))
@COMMON
@given(a=POINTS)
def test_point_apis_on_hostile_arrays(name, a, tmp_path_factory):
    f = POINT_APIS[name]
    if f is None:
        folder = tmp_path_factory.mktemp("clouds")

        def f(p):
            path = folder / "c.pcd"
            topograsp.write_cloud(path, p)
            with warnings.catch_warnings():
                # Non-finite points are dropped with a CloudWarning: expected here.
                warnings.simplefilter("ignore", topograsp.CloudWarning)
                return topograsp.read_cloud(path)

    check_api(f, a, np.float32)


@pytest.mark.parametrize("name", sorted(MATRIX_APIS))
@COMMON
@given(a=st.one_of(hostile_arrays(), hostile_arrays(min_dims=2, max_dims=2, last=3)))
def test_matrix_apis_on_hostile_arrays(name, a):
    check_api(MATRIX_APIS[name], a, np.float64)


@pytest.mark.parametrize("name", sorted(GRID_APIS))
@COMMON
@given(a=st.one_of(hostile_arrays(max_side=16), hostile_arrays(min_dims=3, max_dims=3, max_side=16, last=14)))
def test_grid_apis_on_hostile_arrays(name, a):
    check_api(GRID_APIS[name], a, np.float32)


@st.composite
def label_like(draw):
    """Mostly +1 / -1 in any dtype and layout (so the accepted path runs too), else anything."""
    a = draw(hostile_arrays(max_dims=2))
    if draw(st.booleans()) and a.dtype.kind in "iuf" and a.ndim == 1:
        with np.errstate(all="ignore"):
            a = np.where(np.nan_to_num(a.astype(np.float64)) > 0, 1, -1).astype(a.dtype)
    return a


@pytest.mark.parametrize("name", sorted(VECTOR_APIS))
@COMMON
@given(a=label_like())
def test_vector_apis_on_hostile_arrays(name, a):
    dtype = np.float64 if name == "metrics.scores" else np.int8
    check_api(VECTOR_APIS[name], a, dtype)


@pytest.mark.parametrize(
    "call",
    [
        lambda a: topograsp.height_grid(a),
        lambda a: model().predict(a),
        lambda a: topograsp.flip(a, "mirror_i"),
        lambda a: topograsp.metrics(a[:, 0], a[:, 1]),
    ],
    ids=["height_grid", "predict", "flip", "metrics"],
)
def test_huge_claimed_shapes_raise_memory_or_value_errors(call):
    # A broadcast view claims 2^40 rows of three values backed by 24 bytes: converting it
    # would need terabytes, so numpy refuses at once; nothing is attempted row by row.
    a = np.broadcast_to(np.zeros(3), (1 << 40, 3))
    with pytest.raises((MemoryError, ValueError)):
        call(a)
    # The native layer never copies more than the buffer it is given holds.
    from topograsp import _native

    with pytest.raises(ValueError, match="not C-contiguous|claims more elements"):
        _native.flip_points(np.broadcast_to(np.zeros(3, np.float32), (1 << 40, 3)), "none")

"""Array arguments: converted to the dtype and memory order the native layer takes, or refused
with a message naming the argument, what it got and what it expects."""

from __future__ import annotations

from typing import Any, Optional

import numpy as np

_NUMERIC = "biuf"


def _as_array(value: Any, name: str) -> np.ndarray:
    try:
        a = np.asarray(value)
    except Exception as e:  # ragged lists and the like
        raise ValueError(f"{name}: cannot be read as an array ({e})") from None
    if a.dtype.kind == "O":
        try:
            a = a.astype(np.float64)
        except (TypeError, ValueError) as e:
            raise ValueError(f"{name}: expected numbers, got an object array ({e})") from None
    if a.dtype.kind not in _NUMERIC:
        raise ValueError(f"{name}: expected numbers, got an array of dtype {a.dtype}")
    return a


def points(value: Any, name: str = "points") -> np.ndarray:
    """An (N, 3) float32 C-contiguous array of x, y, z in metres."""
    a = _as_array(value, name)
    if a.ndim != 2 or a.shape[1] != 3:
        raise ValueError(f"{name}: shape {a.shape}, expected (N, 3) points x, y, z")
    return np.ascontiguousarray(a, dtype=np.float32)


def matrix(value: Any, name: str = "X") -> np.ndarray:
    """A 2-D float64 C-contiguous feature matrix (n_samples, n_features)."""
    a = _as_array(value, name)
    if a.ndim != 2:
        raise ValueError(
            f"{name}: a {a.ndim}-D array of shape {a.shape}, expected a 2-D array "
            "(n_samples, n_features)"
        )
    return np.ascontiguousarray(a, dtype=np.float64)


def grid(value: Any, name: str = "grid") -> np.ndarray:
    """One (rows, cols) float32 C-contiguous height grid."""
    a = _as_array(value, name)
    if a.ndim != 2:
        raise ValueError(f"{name}: shape {a.shape}, expected one (rows, cols) height grid")
    return np.ascontiguousarray(a, dtype=np.float32)


def grids(value: Any, name: str = "grids") -> tuple[np.ndarray, bool]:
    """(n, rows, cols) float32 grids, and whether a single (rows, cols) grid was given."""
    a = _as_array(value, name)
    if a.ndim == 2:
        return np.ascontiguousarray(a[None, :, :], dtype=np.float32), True
    if a.ndim != 3:
        raise ValueError(
            f"{name}: shape {a.shape}, expected (n, rows, cols) grids or one (rows, cols) grid"
        )
    return np.ascontiguousarray(a, dtype=np.float32), False


def vector(value: Any, dtype: Any, name: str, n: Optional[int] = None) -> np.ndarray:
    """A 1-D array of `dtype` (integers checked to fit), of length `n` when given."""
    a = _as_array(value, name)
    if a.ndim != 1:
        raise ValueError(f"{name}: shape {a.shape}, expected a 1-D array")
    if n is not None and a.shape[0] != n:
        raise ValueError(f"{name}: {a.shape[0]} entries for {n} rows (expected one per row)")
    if np.issubdtype(dtype, np.integer):
        if a.dtype.kind == "f" and not np.all(np.isfinite(a) & (a == np.round(a))):
            raise ValueError(f"{name}: expected whole numbers")
        info = np.iinfo(dtype)
        if a.size and (a.min() < info.min or a.max() > info.max):
            raise ValueError(
                f"{name}: values from {a.min()} to {a.max()} do not fit {np.dtype(dtype).name} "
                f"({info.min}..{info.max})"
            )
    return np.ascontiguousarray(a, dtype=dtype)


def labels(value: Any, n: int, name: str = "y") -> np.ndarray:
    """+1 / -1 labels as int8 (+1 = the grasp succeeds)."""
    a = _as_array(value, name)
    if a.ndim != 1:
        raise ValueError(f"{name}: shape {a.shape}, expected a 1-D array of +1 / -1 labels")
    if a.shape[0] != n:
        raise ValueError(f"{name}: {a.shape[0]} labels for {n} rows")
    bad = np.flatnonzero((a != 1) & (a != -1))
    if bad.size:
        k = int(bad[0])
        raise ValueError(
            f"{name}: label of row {k} is {a[k].item()!r} (expected +1 or -1; "
            "topograsp.sklearn.TopograspClassifier takes any two classes)"
        )
    return np.ascontiguousarray(a, dtype=np.int8)


def vec3(value: Any, name: str) -> tuple[float, float, float]:
    """Three finite floats."""
    a = _as_array(value, name).astype(np.float64).ravel()
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        raise ValueError(f"{name}: {value!r}, expected three finite numbers (x, y, z)")
    return (float(a[0]), float(a[1]), float(a[2]))

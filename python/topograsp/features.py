"""Feature sets: named attributes of a 14 x 14 window of a height grid (HAF, SHAF, CF, DICF,
BCF), extracted from numpy grids; HAF generation by F-score."""

from __future__ import annotations

import os
from typing import Any, List, NamedTuple, Tuple, Union

import numpy as np

from . import _arrays, _native

BUILTIN_SETS = ("haf", "shaf", "cf", "dicf", "bcf", "all")


class FeatureSet:
    """A feature set from a spec: a comma list of built-in sets (``haf`` 302, ``shaf`` 21,
    ``cf`` 7, ``dicf`` 6, ``bcf`` 7, ``all`` = the five, 343) and definition files (``*.toml``,
    or Fischinger's ``Features.txt`` format, of which the first ``haf_count`` lines are HAF)
    or folders of them. ``haf_grasping_compat`` evaluates as haf_grasping's production code."""

    def __init__(
        self,
        spec: Union[str, "os.PathLike[str]"] = "all",
        *,
        haf_count: int = 302,
        haf_grasping_compat: bool = False,
    ) -> None:
        if not isinstance(spec, str):
            spec = os.fspath(spec)
        self._set = _native.FeatureSet(spec, haf_count, haf_grasping_compat)

    @classmethod
    def _wrap(cls, native: Any) -> "FeatureSet":
        fs = cls.__new__(cls)
        fs._set = native
        return fs

    @property
    def names(self) -> List[str]:
        """The attribute names, in column order."""
        return self._set.names

    @property
    def spec(self) -> str:
        return self._set.spec

    @property
    def families(self) -> List[Tuple[str, int]]:
        """Attributes per family: ``[("haf", 302), ("shaf", 21), ...]``."""
        return self._set.families

    @property
    def haf_grasping_compat(self) -> bool:
        return self._set.haf_grasping_compat

    def __len__(self) -> int:
        return len(self._set)

    def __repr__(self) -> str:
        return repr(self._set)

    def __reduce__(self):
        if self.spec == "generated":
            raise TypeError(
                "a generated FeatureSet pickles through its definitions: save .to_toml() to a "
                "file and use FeatureSet(path)"
            )
        return (
            _rebuild,
            (self.spec, self._set.haf_count, self._set.haf_grasping_compat),
        )

    def extract(self, grids: Any) -> np.ndarray:
        """Features of the centred 14 x 14 window of each grid: (n, rows, cols) grids give an
        (n, d) float64 matrix, one (rows, cols) grid a (d,) vector. The centred window starts
        at row (rows - 14) // 2, column (cols - 14) // 2. Every cell must be finite."""
        g, single = _arrays.grids(grids)
        x = self._set.extract(g)
        return x[0] if single else x

    def extract_windows(self, grid: Any) -> np.ndarray:
        """Features of every 14 x 14 window of one grid: (rows - 13, cols - 13, d); entry
        ``[t, l]`` is the window whose top-left cell is (t, l) (``reshape(-1, d)`` gives the
        rows of ``topograsp features extract --all-windows``)."""
        return self._set.extract_windows(_arrays.grid(grid))

    def extract_at(self, grid: Any, top: int, left: int) -> np.ndarray:
        """Features of the window whose top-left cell is (top, left): (d,)."""
        return self._set.extract_at(_arrays.grid(grid), int(top), int(left))

    def to_toml(self, description: str = "feature definitions written by topograsp") -> str:
        """The definitions in topograsp's TOML format (a file that ``FeatureSet(path)``
        reads)."""
        return self._set.to_toml(description)


def _rebuild(spec: str, haf_count: int, compat: bool) -> FeatureSet:
    return FeatureSet(spec, haf_count=haf_count, haf_grasping_compat=compat)


class GeneratedHaf(NamedTuple):
    """What :func:`generate_haf` returns."""

    features: FeatureSet
    fscores: np.ndarray
    n_candidates: int
    n_skipped_correlated: int


def generate_haf(
    grids: Any, labels: Any, count: int = 302, max_corr: float = 0.98
) -> GeneratedHaf:
    """``topograsp features generate``: ~70,000 symmetric HAF candidates ranked by F-score on
    the centred windows of labelled grids (+1 / -1), the best ``count`` kept without
    near-duplicates (|Pearson r| > ``max_corr``); deterministic."""
    g, _ = _arrays.grids(grids)
    y = _arrays.labels(labels, g.shape[0], "labels")
    native, fscores, n_cand, n_skip = _native.generate_haf(g, y, int(count), float(max_corr))
    return GeneratedHaf(FeatureSet._wrap(native), fscores, n_cand, n_skip)

"""Height grids: (rows, cols) float32 arrays of the highest point per cell, their mirrors, and
labelled grid datasets on disk (the folders ``topograsp grids`` writes)."""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from typing import Any, List, Optional, Union

import numpy as np

from . import _arrays, _native

FLIPS = ("none", "mirror_j", "mirror_i", "both")


def _fill_text(fill: Union[str, float]) -> str:
    if isinstance(fill, str):
        return fill
    return repr(float(fill))


def height_grid(
    points: Any,
    size: int = 14,
    resolution_m: float = 0.01,
    *,
    center: Any = (0.0, 0.0, 0.0),
    roll_deg: float = 0.0,
    approach: Any = (0.0, 0.0, 1.0),
    z_offset_m: float = 0.0,
    fill: Union[str, float] = "zero",
    rows: Optional[int] = None,
    cols: Optional[int] = None,
) -> np.ndarray:
    """The height grid of ``points`` as ``topograsp grid`` builds it: the points move into
    haf_grasping's grasp frame (minus ``center``, rotated for ``approach``, lifted by
    ``z_offset_m``, rolled by ``roll_deg``), then row ``i = floor((x + N*res/2) / res)``,
    column ``j`` likewise from y, for ``-N*res/2 < x, y < N*res/2``; a cell keeps the highest
    z, an empty cell holds ``fill`` (``"zero"``, ``"nan"``, ``"min"`` or a height in metres).
    Returns a (rows, cols) float32 array (``size`` x ``size`` unless ``rows``/``cols``).
    Points with a NaN or infinite coordinate are left out."""
    return _native.height_grid(
        _arrays.points(points),
        int(rows if rows is not None else size),
        int(cols if cols is not None else size),
        float(resolution_m),
        _fill_text(fill),
        _arrays.vec3(center, "center"),
        _arrays.vec3(approach, "approach"),
        float(z_offset_m),
        math.radians(roll_deg),
    )


def flip(grids: Any, how: str) -> np.ndarray:
    """Mirrored grids, (rows, cols) or (n, rows, cols): ``mirror_j`` maps column j to
    cols - 1 - j, ``mirror_i`` row i to rows - 1 - i, ``both`` does both, ``none`` nothing."""
    g, single = _arrays.grids(grids)
    out = _native.flip_grids(g, how)
    return out[0] if single else out


def flip_points(points: Any, how: str) -> np.ndarray:
    """Points mirrored about the frame origin: ``mirror_i`` x -> -x, ``mirror_j`` y -> -y."""
    return _native.flip_points(_arrays.points(points), how)


@dataclass
class GridDataset:
    """Labelled height grids of one size, as ``topograsp grids`` writes them (``grids.npy`` +
    ``index.csv`` + ``meta.json``): ``grids`` (n, rows, cols) float32 metres, ``labels`` +1 /
    -1, ``groups`` (the scene: an original and its flips share one), ``chunks`` (a synth
    scene's chunk 1-5, or None), ``sources`` and ``flips`` per grid."""

    grids: np.ndarray
    labels: np.ndarray
    groups: Optional[np.ndarray] = None
    chunks: Optional[np.ndarray] = None
    sources: Optional[List[str]] = None
    flips: Optional[List[str]] = None
    resolution_m: float = 0.01
    fill: Optional[str] = None
    _checked: bool = field(default=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        self.grids, _ = _arrays.grids(self.grids)
        n = self.grids.shape[0]
        self.labels = _arrays.labels(self.labels, n, "labels")
        self.groups = (
            np.arange(n, dtype=np.uint64)
            if self.groups is None
            else _arrays.vector(self.groups, np.uint64, "groups", n)
        )
        if self.chunks is not None:
            self.chunks = _arrays.vector(self.chunks, np.uint8, "chunks", n)
        self.sources = [""] * n if self.sources is None else [str(s) for s in self.sources]
        self.flips = ["none"] * n if self.flips is None else [str(f) for f in self.flips]
        for what, v in (("sources", self.sources), ("flips", self.flips)):
            if len(v) != n:
                raise ValueError(f"{what}: {len(v)} entries for {n} grids")

    def __len__(self) -> int:
        return int(self.grids.shape[0])

    @property
    def rows(self) -> int:
        return int(self.grids.shape[1])

    @property
    def cols(self) -> int:
        return int(self.grids.shape[2])

    @classmethod
    def read(cls, folder: Union[str, "os.PathLike[str]"]) -> "GridDataset":
        """Reads a dataset folder (format 1 or 2), checking that its three files agree."""
        g, res, labels, groups, chunks, sources, flips, fill = _native.read_grid_dataset(
            os.fspath(folder)
        )
        return cls(g, labels, groups, chunks, sources, flips, res, fill)

    def write(self, folder: Union[str, "os.PathLike[str]"]) -> None:
        """Writes the dataset folder (format 2), each file atomically, ``meta.json`` last."""
        _native.write_grid_dataset(
            os.fspath(folder),
            self.grids,
            float(self.resolution_m),
            self.labels,
            self.groups,
            self.chunks,
            list(self.sources or []),
            list(self.flips or []),
            self.fill,
        )

"""Simulated labelled scenes in memory: the scenes ``topograsp synth`` writes (a simulated
Kinect over objects on a table, labelled by the thesis's grasp rule), same seed, same points."""

from __future__ import annotations

import json
from dataclasses import dataclass
from typing import Any, Dict, Iterator, List, Optional

import numpy as np

from . import _native
from .clouds import CameraPose, table_from_camera

PRESETS = ("thesis", "small")


@dataclass(frozen=True)
class Scene:
    """One scene: ``points`` in the camera frame ((N, 3) float32), the ``camera`` pose (its
    ``table_from_camera`` maps them to the table frame), the label (+1 graspable / -1), the
    chunk (1-5), and the manifest's fields: index, file, cause, centre_object, width_m,
    depth_m, objects (each object's exact geometry)."""

    index: int
    file: str
    label: int
    chunk: int
    cause: str
    camera: CameraPose
    points: np.ndarray
    centre_object: Optional[int]
    width_m: Optional[float]
    depth_m: Optional[float]
    objects: List[Dict[str, Any]]

    def points_in_table(self) -> np.ndarray:
        """The points in the table frame (z up, table at z = 0, scene centre at the origin)."""
        return table_from_camera(self.points, self.camera)


class Scenes:
    """An iterator over the scenes of one split (see :func:`scenes`); ``len()`` is the count,
    ``config`` the generator's parameters."""

    def __init__(self, stream: Any) -> None:
        self._s = stream

    def __len__(self) -> int:
        return len(self._s)

    @property
    def config(self) -> Dict[str, Any]:
        return json.loads(self._s.config_json)

    def __iter__(self) -> Iterator[Scene]:
        return self

    def __next__(self) -> Scene:
        nxt = self._s.__next__()
        if nxt is None:
            raise StopIteration
        text, points = nxt
        r = json.loads(text)
        return Scene(
            index=r["index"],
            file=r["file"],
            label=r["label"],
            chunk=r["chunk"],
            cause=r["cause"],
            camera=CameraPose.of(r["camera"]),
            points=points,
            centre_object=r.get("centre_object"),
            width_m=r.get("width_m"),
            depth_m=r.get("depth_m"),
            objects=r["objects"],
        )


def scenes(
    preset: str = "small",
    n: Optional[int] = None,
    seed: int = 0,
    *,
    split: str = "train",
    **params: Any,
) -> Scenes:
    """The scenes of ``split`` (``train`` or ``test``) of ``preset`` (``thesis``: 2,869 +
    560 scenes, ``small``: 300 + 100), ``n`` of them, from ``seed``: scene i is the one
    ``topograsp synth --preset PRESET --seed SEED --scenes N`` writes to
    ``train/{positive,negative}/scene_i.pcd``, point for point. ``params`` override the
    generator's parameters by their ``SynthConfig`` names (``positive_fraction``, ``clutter``,
    ``heap_fraction``, ``hard_fraction``, ``camera_distance_m``, ...). Scenes are drawn in
    parallel batches with the GIL released."""
    overrides = json.dumps(params) if params else None
    return Scenes(_native.SceneStream(preset, n, int(seed), split, overrides))

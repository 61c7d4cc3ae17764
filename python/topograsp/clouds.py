"""Point clouds and frames: PCD/PLY files as (N, 3) float32 arrays, the camera-to-table
transform of the thesis (eq. 4.1) and haf_grasping's grasp frame."""

from __future__ import annotations

import math
import os
import warnings
from dataclasses import dataclass
from typing import Any, Mapping, Optional, Union

import numpy as np

from . import _arrays, _native

PathLike = Union[str, "os.PathLike[str]"]


class CloudWarning(UserWarning):
    """Something odd a cloud reader accepted (it names the file and the place), or points
    dropped for NaN or infinite coordinates."""


def read_cloud(path: PathLike, *, fields: bool = False):
    """The finite points of a PCD (ascii, binary, binary_compressed) or PLY file as an (N, 3)
    float32 array, metres, in file order. Points with a NaN or infinite coordinate are dropped
    and reader oddities accepted; both are reported as :class:`CloudWarning`.

    With ``fields=True`` returns ``(points, fields)``: every other field of a PCD file (``rgb``,
    ``intensity``, ...) of the kept points as an (N, count) float64 array by name (a PLY gives
    ``{}``). Raises FileNotFoundError / OSError / ValueError with the CLI's messages.
    """
    pts, dropped, notes, extra = _native.read_cloud(os.fspath(path), fields)
    for w in notes:
        warnings.warn(w, CloudWarning, stacklevel=2)
    if dropped:
        warnings.warn(
            f"{os.fspath(path)}: {dropped} points with NaN or infinite coordinates were dropped",
            CloudWarning,
            stacklevel=2,
        )
    if fields:
        return pts, {name: values for name, values in extra}
    return pts


_DEFAULT_ENCODING = {".pcd": "binary", ".ply": "binary_little_endian"}


def write_cloud(path: PathLike, points: Any, encoding: Optional[str] = None) -> None:
    """Writes (N, 3) points as a PCD or PLY file (by the extension), atomically. ``encoding``:
    PCD ``ascii`` | ``binary`` (default) | ``binary_compressed``; PLY ``ascii`` |
    ``binary_little_endian`` (default) | ``binary_big_endian``."""
    p = os.fspath(path)
    ext = os.path.splitext(p)[1].lower()
    enc = encoding if encoding is not None else _DEFAULT_ENCODING.get(ext, "")
    _native.write_cloud(p, _arrays.points(points), enc)


@dataclass(frozen=True)
class CameraPose:
    """A camera pose as the thesis gives it (eq. 4.1): ``p_table = Rz(yaw) Ry(pitch) Rx(roll)
    (p_camera - d)``, ``d = translation_m`` in metres, angles in radians (what a synth
    scene's manifest records)."""

    translation_m: tuple[float, float, float]
    roll_rad: float
    pitch_rad: float
    yaw_rad: float

    @classmethod
    def from_degrees(
        cls, dx: float, dy: float, dz: float, roll_deg: float, pitch_deg: float, yaw_deg: float
    ) -> "CameraPose":
        """The pose of the CLI's ``--camera DX,DY,DZ,ROLL,PITCH,YAW`` (metres, degrees)."""
        return cls(
            (float(dx), float(dy), float(dz)),
            math.radians(roll_deg),
            math.radians(pitch_deg),
            math.radians(yaw_deg),
        )

    @classmethod
    def of(cls, pose: Union["CameraPose", Mapping[str, Any]]) -> "CameraPose":
        """A pose from a CameraPose or a mapping with the same keys."""
        if isinstance(pose, CameraPose):
            return pose
        if isinstance(pose, Mapping):
            try:
                t = pose["translation_m"]
                return cls(
                    _arrays.vec3(t, "translation_m"),
                    float(pose["roll_rad"]),
                    float(pose["pitch_rad"]),
                    float(pose["yaw_rad"]),
                )
            except KeyError as e:
                raise ValueError(
                    f"camera pose: no key {e} (expected translation_m, roll_rad, pitch_rad, "
                    "yaw_rad)"
                ) from None
        raise TypeError(f"camera pose: expected a CameraPose or a mapping, got {type(pose)!r}")

    def matrix(self) -> np.ndarray:
        """The 4 x 4 matrix of ``table_from_camera``."""
        return _native.table_from_camera_matrix(
            self.translation_m, self.roll_rad, self.pitch_rad, self.yaw_rad
        )


def table_from_camera(points: Any, pose: Union[CameraPose, Mapping[str, Any]]) -> np.ndarray:
    """The points moved from the camera frame to the table frame (z up, table at z = 0),
    computed in float64 and rounded to float32 exactly as ``topograsp grids`` does."""
    p = CameraPose.of(pose)
    return _native.points_table_from_camera(
        _arrays.points(points), p.translation_m, p.roll_rad, p.pitch_rad, p.yaw_rad
    )


def grasp_frame_matrix(
    center: Any = (0.0, 0.0, 0.0),
    approach: Any = (0.0, 0.0, 1.0),
    z_offset_m: float = 0.0,
    roll_deg: float = 0.0,
) -> np.ndarray:
    """The 4 x 4 matrix from the input frame to haf_grasping's grasp frame: minus the centre,
    rotated for the approach vector, lifted by ``z_offset_m``, rolled by ``roll_deg``."""
    return _native.grasp_frame_matrix(
        _arrays.vec3(center, "center"),
        _arrays.vec3(approach, "approach"),
        float(z_offset_m),
        math.radians(roll_deg),
    )


def to_grasp_frame(
    points: Any,
    center: Any = (0.0, 0.0, 0.0),
    approach: Any = (0.0, 0.0, 1.0),
    z_offset_m: float = 0.0,
    roll_deg: float = 0.0,
) -> np.ndarray:
    """The points in haf_grasping's grasp frame (see :func:`grasp_frame_matrix`), float32, as
    ``topograsp grid`` moves them before binning."""
    return _native.points_in_grasp_frame(
        _arrays.points(points),
        _arrays.vec3(center, "center"),
        _arrays.vec3(approach, "approach"),
        float(z_offset_m),
        math.radians(roll_deg),
    )

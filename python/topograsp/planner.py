"""The grasp planner: every gripper roll's height grid around the search centre, every 14 x 14
window near points scored by a model, neighbours combined by haf_grasping's kernel, the best
distinct positions returned as grasps."""

from __future__ import annotations

import difflib
import json
import math
import os
from dataclasses import dataclass
from typing import Any, Dict, List, Optional, Tuple, Union

import numpy as np

from . import _arrays, _native
from .learn import Model

Vec3 = Tuple[float, float, float]


@dataclass(frozen=True)
class Grasp:
    """One grasp in the cloud's frame: the two finger contact points (metres), their midpoint
    ``center``, the unit ``approach`` vector, the gripper roll (degrees, 0..180), the opening
    (distance between the fingers, metres) and the evaluation ``score`` (decision units; the
    vote sum with ``evaluation="votes"``)."""

    finger_points: Tuple[Vec3, Vec3]
    center: Vec3
    approach: Vec3
    roll_deg: float
    opening_m: float
    score: float

    def __str__(self) -> str:
        """One line: ``score +0.412 at (+0.052, -0.013, +0.061) m, roll 30 deg, opening
        0.046 m``."""
        c = ", ".join(f"{v:+.3f}" for v in self.center)
        return (
            f"score {self.score:+.3f} at ({c}) m, roll {self.roll_deg:.0f} deg, "
            f"opening {self.opening_m:.3f} m"
        )

    @classmethod
    def _of(cls, d: Dict[str, Any]) -> "Grasp":
        fp = d["finger_points"]
        return cls(
            (tuple(fp[0]), tuple(fp[1])),
            tuple(d["center"]),
            tuple(d["approach"]),
            float(d["roll_deg"]),
            float(d["opening_m"]),
            float(d["score"]),
        )


@dataclass(frozen=True)
class Search:
    """A search's grasps (best first) and what it covered."""

    grasps: List[Grasp]
    windows_scored: int
    rolls: int
    grid_side: int
    center: Vec3


_ALIASES = {"center": "centre_m", "center_m": "centre_m", "top": "top_n"}


class Planner:
    """A planner for ``model`` (None = the built-in model, a 10-tree forest on BCF; a
    :class:`~topograsp.Model`; or a path to a model file, or with ``features`` and
    ``range_file`` to a libsvm model for ``haf_grasping_compat``) with the search options of
    ``topograsp grasp`` in SI units, by their ``PlannerConfig`` names:

    ``center`` (metres; default: the middle of each cloud's x-y extent at z = 0), ``area_m``
    (0.18, 0.30), ``approach`` (0, 0, 1), ``roll_step_deg`` 15, ``z_offset_m`` 0,
    ``resolution_m`` 0.01, ``grid_side`` None, ``kernel`` "haf" (or "single" or
    "d_row:d_col:weight,..."), ``evaluation`` "scores" | "votes", ``empty_radius_cells`` 4,
    ``empty_min_sum_m`` 0.03, ``min_score`` 0, ``top_n`` 5, ``nms_distance_m`` 0.02,
    ``opening_m`` None (fitted), ``object_min_height_m`` 0.01, ``max_opening_m`` None,
    ``finger_depth_m`` 0.01, ``haf_show_only_best_grasp`` False.

    ``haf_grasping_compat=True`` starts from haf_grasping's own settings (votes, 0.15 m lift,
    6 cm opening, its arithmetic). The planner is checked once, thread-safe and reusable;
    :meth:`plan` releases the GIL, so a thread pool plans scenes in parallel."""

    def __init__(
        self,
        model: Union[None, str, "os.PathLike[str]", Model] = None,
        *,
        features: Optional[str] = None,
        range_file: Optional[Union[str, "os.PathLike[str]"]] = None,
        haf_grasping_compat: bool = False,
        **config: Any,
    ) -> None:
        cfg = json.loads(_native.planner_defaults(bool(haf_grasping_compat)))
        center = None
        for key, value in config.items():
            name = _ALIASES.get(key, key)
            if name == "roll_step_deg":
                cfg["roll_step_rad"] = math.radians(float(value))
                continue
            if name == "centre_m":
                center = None if value is None else _arrays.vec3(value, "center")
                continue
            if name not in cfg or name == "haf_grasping_quirks":
                known = sorted([k for k in cfg if k != "haf_grasping_quirks"] + ["center", "roll_step_deg"])
                hint = difflib.get_close_matches(key, known, n=1)
                raise TypeError(
                    f"Planner() got an unknown option {key!r}"
                    + (f"; did you mean {hint[0]!r}?" if hint else "")
                    + f" (options: {', '.join(known)})"
                )
            if isinstance(value, np.ndarray):
                value = value.tolist()
            elif isinstance(value, tuple):
                value = list(value)
            cfg[name] = value
        native_model = model._m if isinstance(model, Model) else (
            None if model is None else os.fspath(model)
        )
        self._p = _native.Planner(
            native_model,
            json.dumps(cfg),
            center,
            features,
            None if range_file is None else os.fspath(range_file),
        )

    @property
    def config(self) -> Dict[str, Any]:
        """The checked configuration (``centre_m`` is the origin when each cloud gets its own
        default centre)."""
        return json.loads(self._p.config_json)

    @property
    def description(self) -> str:
        """What the model is, e.g. ``built-in default: forest on bcf (7 features, ...)``."""
        return self._p.description

    def search(self, points: Any) -> Search:
        """Searches (N, 3) points (z up, table at z = 0) for grasps; see :meth:`plan`."""
        d = json.loads(self._p.plan(_arrays.points(points)))
        return Search(
            [Grasp._of(g) for g in d["grasps"]],
            int(d["windows_scored"]),
            int(d["rolls"]),
            int(d["grid_side"]),
            tuple(d["centre"]),
        )

    def plan(self, points: Any) -> List[Grasp]:
        """The best grasps in (N, 3) points (z up, table at z = 0), best first: at most
        ``top_n``, all above ``min_score``; ``[]`` when nothing is graspable. Raises
        ValueError for an empty cloud or one without a finite point."""
        return self.search(points).grasps

    def __repr__(self) -> str:
        return f"Planner({self.description})"

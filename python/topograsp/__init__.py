"""topograsp: learn where a robot should grasp from the topography of a point cloud.

numpy arrays in and out, the library's own code underneath (the same numbers as the
``topograsp`` CLI), the GIL released around every long call::

    import topograsp
    points = topograsp.read_cloud("scene.pcd")           # (N, 3) float32, metres
    for g in topograsp.Planner().plan(points):           # the built-in model
        print(g.center, g.roll_deg, g.score)

Clouds and frames: :func:`read_cloud`, :func:`write_cloud`, :func:`table_from_camera`,
:class:`CameraPose`, :func:`to_grasp_frame`. Grids: :func:`height_grid`, :func:`flip`,
:class:`GridDataset`. Features: :class:`FeatureSet`, :func:`generate_haf`. Learning:
:class:`Model`, :func:`learners`, :func:`learner_has_proba`, :func:`metrics`,
:func:`cross_validate`, :func:`mcnemar`,
:func:`five_by_two_cv`. Simulated data: :func:`topograsp.synth.scenes`. Experiments:
:func:`run`. Planning: :class:`Planner`, :class:`Grasp`. scikit-learn:
:mod:`topograsp.sklearn` (``TopograspClassifier``, ``TopograspFeatures``).
"""

from . import synth
from ._native import __version__
from .clouds import (
    CameraPose,
    CloudWarning,
    grasp_frame_matrix,
    read_cloud,
    table_from_camera,
    to_grasp_frame,
    write_cloud,
)
from .experiments import (
    ProgressEvent,
    Results,
    check_experiment,
    example_experiment,
    run,
)
from .features import BUILTIN_SETS, FeatureSet, GeneratedHaf, generate_haf
from .grids import FLIPS, GridDataset, flip, flip_points, height_grid
from .learn import (
    PROTOCOLS,
    McNemar,
    Model,
    PairedT,
    cross_validate,
    five_by_two_cv,
    learner_has_proba,
    learners,
    mcnemar,
    metrics,
)
from .planner import Grasp, Planner, Search

__all__ = [
    "__version__",
    "BUILTIN_SETS",
    "CameraPose",
    "CloudWarning",
    "FLIPS",
    "FeatureSet",
    "GeneratedHaf",
    "Grasp",
    "GridDataset",
    "McNemar",
    "Model",
    "PROTOCOLS",
    "PairedT",
    "Planner",
    "ProgressEvent",
    "Results",
    "Search",
    "check_experiment",
    "cross_validate",
    "example_experiment",
    "five_by_two_cv",
    "flip",
    "flip_points",
    "generate_haf",
    "grasp_frame_matrix",
    "height_grid",
    "learner_has_proba",
    "learners",
    "mcnemar",
    "metrics",
    "read_cloud",
    "run",
    "synth",
    "table_from_camera",
    "to_grasp_frame",
    "write_cloud",
]

"""Type stubs of the extension module ``topograsp._native`` (python/src/*.rs): the engine room
of the ``topograsp`` package, whose pure-Python modules convert arguments and results. Arrays
passed here must already have the dtype and shape named (C-contiguous); the public API
converts them."""

from typing import Iterator, List, Optional, Sequence, Tuple

import numpy as np
import numpy.typing as npt

__version__: str

F32 = npt.NDArray[np.float32]
F64 = npt.NDArray[np.float64]
I8 = npt.NDArray[np.int8]
U8 = npt.NDArray[np.uint8]
U64 = npt.NDArray[np.uint64]
Vec3 = Tuple[float, float, float]
Pairs = Sequence[Tuple[str, str]]

# clouds and frames
def read_cloud(path: str, fields: bool = False) -> Tuple[F32, int, List[str], List[Tuple[str, F64]]]: ...
def write_cloud(path: str, points_xyz: F32, encoding: str) -> None: ...
def points_table_from_camera(
    points_xyz: F32, translation_m: Vec3, roll_rad: float, pitch_rad: float, yaw_rad: float
) -> F32: ...
def table_from_camera_matrix(
    translation_m: Vec3, roll_rad: float, pitch_rad: float, yaw_rad: float
) -> F64: ...
def points_in_grasp_frame(
    points_xyz: F32, centre_m: Vec3, approach: Vec3, z_offset_m: float, roll_rad: float
) -> F32: ...
def grasp_frame_matrix(centre_m: Vec3, approach: Vec3, z_offset_m: float, roll_rad: float) -> F64: ...
def approach_angles(approach: Vec3) -> F64: ...

# grids
def height_grid(
    points_xyz: F32,
    rows: int,
    cols: int,
    resolution_m: float,
    fill: str,
    centre_m: Vec3,
    approach: Vec3,
    z_offset_m: float,
    roll_rad: float,
) -> F32: ...
def flip_grids(grids: F32, flip: str) -> F32: ...
def flip_points(points_xyz: F32, flip: str) -> F32: ...
def read_grid_dataset(
    dir: str,
) -> Tuple[F32, float, I8, U64, Optional[U8], List[str], List[str], Optional[str]]: ...
def write_grid_dataset(
    dir: str,
    grids: F32,
    resolution_m: float,
    labels: I8,
    groups: U64,
    chunks: Optional[U8],
    sources: Sequence[str],
    flips: Sequence[str],
    fill: Optional[str] = None,
) -> None: ...

# features
class FeatureSet:
    def __init__(self, spec: str, haf_count: int = 302, haf_grasping_compat: bool = False) -> None: ...
    @property
    def names(self) -> List[str]: ...
    @property
    def spec(self) -> str: ...
    @property
    def haf_count(self) -> int: ...
    @property
    def haf_grasping_compat(self) -> bool: ...
    @property
    def families(self) -> List[Tuple[str, int]]: ...
    def __len__(self) -> int: ...
    def extract(self, grids: F32) -> F64: ...
    def extract_windows(self, grid: F32) -> F64: ...
    def extract_at(self, grid: F32, top: int, left: int) -> F64: ...
    def to_toml(self, description: str = ...) -> str: ...

def generate_haf(grids: F32, labels: I8, count: int, max_corr: float) -> Tuple[FeatureSet, F64, int, int]: ...

# learning
class Model:
    @staticmethod
    def train(
        x: F64,
        y: I8,
        learner: str,
        params: Pairs,
        scale: str = "minmax",
        range_file: Optional[str] = None,
        feature_spec: str = "custom",
        feature_names: Optional[Sequence[str]] = None,
        groups: Optional[U64] = None,
    ) -> "Model": ...
    @staticmethod
    def load(path: str) -> "Model": ...
    @staticmethod
    def from_bytes(data: bytes) -> "Model": ...
    def save(self, path: str) -> None: ...
    def to_bytes(self) -> bytes: ...
    def decision_function(self, x: F64) -> F64: ...
    def predict(self, x: F64) -> I8: ...
    def predict_proba(self, x: F64) -> F64: ...
    @property
    def has_proba(self) -> bool: ...
    @property
    def learner(self) -> str: ...
    @property
    def params(self) -> List[Tuple[str, str]]: ...
    @property
    def feature_spec(self) -> str: ...
    @property
    def feature_names(self) -> List[str]: ...
    @property
    def n_features(self) -> int: ...
    @property
    def scaling(self) -> str: ...
    @property
    def build_seconds(self) -> float: ...
    @property
    def tool_version(self) -> str: ...

def learners_json(names: Sequence[str]) -> str: ...
def learner_has_proba(learner: str, params: Pairs) -> bool: ...
def metrics_json(y: I8, scores: F64) -> str: ...
def cross_validate_json(
    x: F64,
    y: I8,
    learner: str,
    params: Pairs,
    protocol: str,
    test_portion: Optional[float],
    seed: int,
    scale: str,
    groups: Optional[U64] = None,
    chunks: Optional[U8] = None,
    range_file: Optional[str] = None,
) -> str: ...
def mcnemar(y: I8, pred_a: I8, pred_b: I8) -> Tuple[int, int, float]: ...
def five_by_two_cv(
    x: F64,
    y: I8,
    learner_a: str,
    learner_b: str,
    grouped: bool,
    seed: int,
    scale: str,
    groups: Optional[U64] = None,
) -> Tuple[float, float, float, List[Tuple[float, float]]]: ...

# simulated scenes
class SceneStream(Iterator[Optional[Tuple[str, F32]]]):
    def __init__(
        self,
        preset: str,
        n: Optional[int],
        seed: int,
        split: str = "train",
        overrides: Optional[str] = None,
        batch: int = 32,
    ) -> None: ...
    @property
    def config_json(self) -> str: ...
    def __len__(self) -> int: ...
    def __iter__(self) -> "SceneStream": ...
    def __next__(self) -> Optional[Tuple[str, F32]]: ...

# experiments
def example_experiment() -> str: ...
def check_experiment(text: str, path: str) -> str: ...
def json_to_toml(text: str) -> str: ...
def run_experiment(
    text: str,
    path: str,
    entry: str = "pcd",
    output: Optional[str] = None,
    progress: Optional[object] = None,
) -> Tuple[str, str]: ...
def run_stage_shard(
    text: str,
    path: str,
    stage: str,
    shard: str,
    output: Optional[str] = None,
    progress: Optional[object] = None,
) -> str: ...
def merge_experiment(
    text: str,
    path: str,
    output: Optional[str] = None,
    progress: Optional[object] = None,
) -> Tuple[str, str]: ...

# planner
def planner_defaults(haf_grasping_compat: bool) -> str: ...

class Planner:
    def __init__(
        self,
        model: Optional[object],
        config_json: str,
        centre: Optional[Vec3] = None,
        features: Optional[str] = None,
        range_file: Optional[str] = None,
    ) -> None: ...
    @property
    def config_json(self) -> str: ...
    @property
    def description(self) -> str: ...
    def plan(self, points_xyz: F32) -> str: ...

def debug_panic() -> None: ...

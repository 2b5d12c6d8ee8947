# Type stubs of the trussseg package (the extension module trussseg._trussseg and its wrappers).
from os import PathLike
from typing import Any, Mapping, Optional, Sequence, TypedDict, Union, overload

import numpy as np
import numpy.typing as npt

__version__: str

class Cloud(TypedDict):
    fields: dict[str, np.ndarray]  # (N,) or (H, W) per field, (..., COUNT) for COUNT > 1
    width: int
    height: int
    viewpoint: npt.NDArray[np.float64]  # tx ty tz qw qx qy qz

class SimulatedScan(Cloud):
    pose: npt.NDArray[np.float64]  # sensor-to-scene tx ty tz qw qx qy qz
    scene_seed: int

class Mesh(TypedDict):
    vertices: npt.NDArray[np.float32]  # (V, 3)
    faces: npt.NDArray[np.int32]  # (F, 3), counter-clockwise = outward
    labels: npt.NDArray[np.uint32]  # (F,), 1 .. label_count
    label_count: int
    bars: int

class CloudMetrics(TypedDict):
    precision: float
    recall: float
    f1: float
    iou: float
    tp: int
    fp: int
    tn: int
    fn: int

class DatasetMetrics(TypedDict):
    clouds: list[CloudMetrics]
    mean: dict[str, float]  # precision, recall, f1, iou averaged over clouds
    pooled: CloudMetrics  # of the summed counts

Points = npt.NDArray[Union[np.float32, np.float64]]  # (N, 3) or (H, W, 3); NaN = no return

def read_pcd(path: Union[str, PathLike[str]]) -> Cloud:
    """Reads a PCD file; organized clouds give (H, W) field arrays. ValueError for a bad file."""

def write_pcd(path: Union[str, PathLike[str]], fields: Union[Mapping[str, npt.ArrayLike], Cloud],
              width: Optional[int] = None, height: Optional[int] = None,
              viewpoint: Optional[Sequence[float]] = None, encoding: str = "binary") -> None:
    """Writes a PCD file atomically from a dict of field arrays (or a read_pcd dict)."""

def xyz(cloud: Union[Cloud, Mapping[str, np.ndarray]]) -> npt.NDArray[np.float32]:
    """(N, 3) or (H, W, 3) float32 points of a cloud dict (a copy)."""

def analytical_modes() -> list[str]:
    """Names of the analytical presets, paper order first."""

def faces(points: npt.ArrayLike, mask: npt.ArrayLike) -> dict[str, Any]:
    """Face and bar instances of the structure points (mask != 0, any method's): {"face", "bar":
    int32 arrays of the points' leading shape, -1 = none; "faces": [{"centre", "normal", "axis",
    "width", "length", "residual", "points", "bar", "shape"}]; "bars": count}. Lengths in metres,
    the points' frame; normals face the origin (the sensor)."""

class AnalyticalSegmenter:
    """The analytical method; mode None = the config's mode, else "improved"."""
    def __init__(self, mode: Optional[str] = None,
                 config: Union[None, str, PathLike[str], Mapping[str, Any]] = None,
                 no_return: str = "auto") -> None: ...
    def segment(self, points: Points) -> npt.NDArray[np.uint8]:
        """uint8 mask of shape (N,) or (H, W); the GIL is released meanwhile."""
    @property
    def last_result(self) -> Optional[dict[str, Any]]:
        """plane_found, plane, clusters, coarse_ground, region, timings_ms, call_ms, input_copied."""
    @property
    def config_yaml(self) -> str:
        """The effective configuration as YAML."""

class LearnedSegmenter:
    """A trained model directory, run through the CLI's learned-methods plugin."""
    def __init__(self, model_dir: str, threshold: str = "pr", device: str = "cpu", points: int = 0,
                 votes: int = 0, no_return: str = "auto") -> None: ...
    def segment(self, points: Points) -> npt.NDArray[np.uint8]:
        """uint8 mask of shape (N,) or (H, W); the GIL is released meanwhile."""
    @property
    def last_score(self) -> Optional[npt.NDArray[np.float32]]:
        """Per-point scores of the last segment() call."""

@overload
def metrics(pred: npt.ArrayLike, label: npt.ArrayLike, points: Optional[Points] = None) -> CloudMetrics: ...
@overload
def metrics(pred: Sequence[npt.ArrayLike], label: Sequence[npt.ArrayLike],
            points: Optional[Sequence[Points]] = None) -> DatasetMetrics: ...

def simulate_scan(scene: str = "ortho-test", sensor: str = "os1-128",
                  pose: Optional[npt.ArrayLike] = None, seed: int = 0, index: int = 0,
                  organized: bool = True) -> SimulatedScan:
    """One labelled scan; pose None = file `index` of `trussseg simulate --seed SEED`."""

def truss(layout: str = "orthogonal", cells: Optional[Sequence[int]] = None,
          size: Optional[Sequence[float]] = None, bar_length: float = 2.0, bar_width: float = 0.15,
          profile: str = "box", thickness: float = 0.012, tube_sides: int = 12, labels: str = "face",
          taper: float = 0.4) -> Mesh:
    """The truss generator's labelled mesh."""

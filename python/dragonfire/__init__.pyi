# Type stubs for the dragonfire package (the C++ module plus _errors.py).
# python/tests/test_stubs.py checks that every public name has a stub.
import os
from typing import Any, TypedDict

import numpy as np
import numpy.typing as npt

__version__: str
__all__: list[str]

class Error(RuntimeError):
    kind: str
    def __init__(self, message: str, kind: str) -> None: ...

class SceneError(Error):
    problems: list[str]
    def __init__(self, message: str, problems: list[str]) -> None: ...

class Scene:
    def __init__(self) -> None: ...
    @staticmethod
    def from_file(path: str | os.PathLike[str]) -> Scene: ...
    @staticmethod
    def from_json(text: str) -> Scene: ...
    @staticmethod
    def from_dict(scene: dict[str, Any]) -> Scene: ...
    def problems(self) -> list[str]: ...
    def validate(self) -> None: ...
    def copy(self) -> Scene: ...
    def __copy__(self) -> Scene: ...
    def __deepcopy__(self, memo: Any) -> Scene: ...
    frames: int
    seed: int
    @property
    def fps(self) -> float: ...
    @property
    def particles_per_segment(self) -> int: ...
    @property
    def width(self) -> int: ...
    @property
    def height(self) -> int: ...

class FireParticles(TypedDict):
    x: npt.NDArray[np.float32]
    y: npt.NDArray[np.float32]
    z: npt.NDArray[np.float32]
    temperature: npt.NDArray[np.float32]
    age: npt.NDArray[np.float32]
    vx: npt.NDArray[np.float32]
    vy: npt.NDArray[np.float32]
    vz: npt.NDArray[np.float32]
    id: npt.NDArray[np.uint64]

class SmokeParticles(TypedDict):
    x: npt.NDArray[np.float32]
    y: npt.NDArray[np.float32]
    z: npt.NDArray[np.float32]
    vx: npt.NDArray[np.float32]
    vy: npt.NDArray[np.float32]
    vz: npt.NDArray[np.float32]
    temperature: npt.NDArray[np.float32]
    age: npt.NDArray[np.float32]
    size: npt.NDArray[np.float32]
    density: npt.NDArray[np.float32]
    id: npt.NDArray[np.uint64]

class Spline(TypedDict):
    id: int
    emitter: int
    separated: bool
    position: npt.NDArray[np.float32]
    velocity: npt.NDArray[np.float32]
    temperature: npt.NDArray[np.float32]
    age: npt.NDArray[np.float32]
    end_point: npt.NDArray[np.bool_]
    point_id: npt.NDArray[np.uint32]

class Stats(TypedDict):
    frame: int
    time: float
    attached_splines: int
    separated_splines: int
    segments: int
    control_points: int
    fire_particles: int
    smoke_particles: int
    separations: int
    flame_length: float
    fire_centroid: tuple[float, float, float]
    fire_bbox: tuple[tuple[float, float, float], tuple[float, float, float]]

class Simulation:
    def __init__(
        self,
        scene: Scene,
        backend: str = "auto",
        threads: int = 0,
        device: int | str | None = None,
        relaxed_math: bool = False,
    ) -> None: ...
    def step(self) -> None: ...
    @property
    def frame(self) -> int: ...
    @property
    def time(self) -> float: ...
    @property
    def backend(self) -> str: ...
    @property
    def width(self) -> int: ...
    @property
    def height(self) -> int: ...
    def fire_particles(self) -> FireParticles: ...
    def smoke_particles(self) -> SmokeParticles: ...
    def splines(self) -> list[Spline]: ...
    def stats(self) -> Stats: ...
    def render(self) -> npt.NDArray[np.float32]: ...
    def write_frame(
        self, out_dir: str | os.PathLike[str], images: bool = True, particles: bool = False, volumes: bool = False
    ) -> None: ...
    def save_state(self) -> bytes: ...
    def restore_state(self, state: bytes) -> None: ...
    def set_fire_particles(self, on: bool) -> None: ...

def backends() -> list[str]: ...
def devices() -> list[str]: ...
def version() -> str: ...

"""dragonfire: flames animated by structural modeling (docs/python.md).

A binding of the library's public C++ API: read a scene, run a Simulation on a
backend, read its particles and skeleton as numpy arrays, render, and write
the CLI's outputs.
"""

from __future__ import annotations

from ._dragonfire import Scene, Simulation, backends, devices, version
from ._errors import Error, SceneError

__version__: str = version()

__all__ = [
    "Error",
    "Scene",
    "SceneError",
    "Simulation",
    "__version__",
    "backends",
    "devices",
    "version",
]

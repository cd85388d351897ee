"""dragonfire's exceptions. The C++ module raises these (python/module.cpp)."""

from __future__ import annotations


class Error(RuntimeError):
    """Every failure of the library. ``kind`` is 'scene', 'backend' or 'io'."""

    def __init__(self, message: str, kind: str) -> None:
        super().__init__(message)
        self.kind = kind


class SceneError(Error):
    """An invalid scene. ``problems`` lists every problem as a
    ``"json.path: message (expected ...)"`` string, exactly the lines
    ``dragonfire validate`` prints (a problem of the whole file, such as
    malformed JSON, has no path)."""

    def __init__(self, message: str, problems: list[str]) -> None:
        super().__init__(message, "scene")
        self.problems = list(problems)

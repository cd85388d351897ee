"""docs/python.md's worked example runs as written (headless) and plots."""

from __future__ import annotations

import os
import re
import runpy
import sys

import pytest

MARKER = "<!-- tested: python/tests/test_docs.py -->"


def example_code(root) -> str:
    text = (root / "docs" / "python.md").read_text()
    assert text.count(MARKER) == 1
    after = text.split(MARKER, 1)[1]
    match = re.match(r"\s*```python\n(.*?)\n```", after, re.DOTALL)
    assert match, "the marker must stand right before the example's ```python block"
    return match.group(1)


def test_the_worked_example_writes_a_flame_length_plot(root, tmp_path, monkeypatch, capsys):
    pytest.importorskip("matplotlib")
    code = example_code(root)
    assert 'matplotlib.use("Agg")' in code
    script = tmp_path / "example.py"
    script.write_text(code + "\n")
    (tmp_path / "scenes").symlink_to(root / "scenes")  # the example runs from the project folder
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(sys, "argv", [str(script)])
    runpy.run_path(str(script), run_name="__main__")
    plot = tmp_path / "flame_length.png"
    assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert os.path.getsize(plot) > 5000  # axes, labels and a curve, not an empty canvas
    printed = capsys.readouterr().out
    assert re.fullmatch(r"48 frames, longest flame 0\.\d\d m\n", printed), printed

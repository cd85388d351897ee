"""integrations/blender/dragonfire_blender.py: its PLY reader (plain Python,
tested everywhere) and, where Blender is installed, a headless import of a
PLY and VDB sequence and a Cycles render."""

from __future__ import annotations

import importlib.util
import json
import re
import shutil
import subprocess

import numpy as np
import pytest

import dragonfire

from conftest import ROOT

SCRIPT = ROOT / "integrations" / "blender" / "dragonfire_blender.py"
PROPERTIES = ["x", "y", "z", "temperature", "age", "vx", "vy", "vz", "density", "pscale", "red", "green", "blue",
              "spline", "id", "kind"]


def load_integration():
    spec = importlib.util.spec_from_file_location("dragonfire_blender", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture()
def shot(cli, tmp_path, small_scene):
    """A 3-frame OUT with particles (fire and smoke) and volumes, and its scene."""
    small_scene["frames"] = 3
    scene = tmp_path / "scene.json"
    scene.write_text(json.dumps(small_scene))
    out = tmp_path / "out"
    subprocess.run([str(cli), "simulate", str(scene), "-o", str(out), "--particles", "--volumes", "--backend", "serial",
                    "--quiet"], check=True)
    return scene, out


def test_the_ply_reader_keeps_every_attribute(shot):
    scene, out = shot
    blender = load_integration()
    sim = dragonfire.Simulation(dragonfire.Scene.from_file(str(scene)), backend="serial")
    compared = 0
    for frame in (1, 2, 3):
        sim.step()
        comments, columns = blender.read_ply(out / "particles" / f"particles.{frame:04d}.ply")
        assert comments == [f"dragonfire {dragonfire.__version__} frame {frame}"]
        assert list(columns) == PROPERTIES
        fire = sim.fire_particles()
        count = len(fire["x"])
        compared += count
        for name in ("x", "y", "z", "temperature", "age", "vx", "vy", "vz"):
            assert np.array_equal(np.asarray(columns[name][:count], dtype=fire[name].dtype), fire[name]), name
        pair = (np.asarray(columns["spline"][:count], np.uint64) << np.uint64(32)) | np.asarray(columns["id"][:count],
                                                                                               np.uint64)
        assert np.array_equal(pair, fire["id"])
        assert set(columns["kind"][:count]) <= {0}
        assert set(columns["kind"][count:]) <= {1}
        assert all(p > 0 for p in columns["pscale"])
    assert compared > 0


def test_a_file_that_is_not_a_binary_ply_is_refused_naming_it(tmp_path):
    blender = load_integration()
    bad = tmp_path / "bad.ply"
    bad.write_text("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n1\n")
    with pytest.raises(blender.PlyError, match="bad.ply: format ascii 1.0"):
        blender.read_ply(bad)
    bad.write_bytes(b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nend_header\n\0\0")
    with pytest.raises(blender.PlyError, match="expected 3 x 4"):
        blender.read_ply(bad)


@pytest.mark.skipif(shutil.which("blender") is None,
                    reason="Blender is not installed (Debian: apt-get install blender); the PLY reader is tested above")
def test_blender_imports_both_sequences_and_renders_the_fire(shot, tmp_path):
    scene, out = shot
    frames = tmp_path / "render"
    result = subprocess.run(
        ["blender", "-b", "--factory-startup", "-P", str(SCRIPT), "--", str(out), "--scene", str(scene),
         "--frames", "2-3", "--render", str(frames / "frame.####"), "--resolution", "64", "48", "--samples", "2",
         "--save", str(tmp_path / "fire.blend")],
        capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    imported = re.search(r"dragonfire: imported 2 PLY frames, attributes (.*)", result.stdout)
    assert imported, result.stdout[-3000:]
    kept = imported.group(1).split()
    assert set(PROPERTIES) - {"x", "y", "z"} <= set(kept)
    assert {"velocity", "Col"} <= set(kept)
    grids = re.search(r"dragonfire: imported 2 VDB frames, grids (.*)", result.stdout)
    assert grids and set(grids.group(1).split()) == {"density", "temperature", "flame", "soot", "vel"}
    means = [float(m) for m in re.findall(r"dragonfire: rendered frame \d+ to .*, mean ([0-9.]+)", result.stdout)]
    assert len(means) == 2 and all(m > 0.0 for m in means), result.stdout[-3000:]
    assert (frames / "frame.0002.png").is_file() and (frames / "frame.0003.png").is_file()
    assert (tmp_path / "fire.blend").is_file()

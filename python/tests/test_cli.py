"""Python gives what the CLI gives for the same scene and seed."""

from __future__ import annotations

import json
import pathlib
import subprocess

import numpy as np
import pytest

import dragonfire

PLY_FIELDS = ("x", "y", "z", "temperature", "age", "vx", "vy", "vz")
PLY_TYPES = {"float": "<f4", "uint": "<u4", "uchar": "u1"}


def read_ply(path: pathlib.Path) -> dict[str, np.ndarray]:
    """The CLI's binary PLY (core/io/ply_writer.cpp): 13 float32 properties (the 8 above, then density,
    pscale, red, green, blue), uint32 spline and id, uchar kind (0 fire, 1 smoke)."""
    data = path.read_bytes()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    header = data[:end].decode("ascii").splitlines()
    assert "format binary_little_endian 1.0" in header
    count = int(next(line for line in header if line.startswith("element vertex")).split()[2])
    properties = [tuple(line.split()[1:3]) for line in header if line.startswith("property ")]
    floats = PLY_FIELDS + ("density", "pscale", "red", "green", "blue")
    assert properties == ([("float", name) for name in floats] +
                          [("uint", "spline"), ("uint", "id"), ("uchar", "kind")])
    dtype = np.dtype([(name, PLY_TYPES[kind]) for kind, name in properties])
    table = np.frombuffer(data, dtype=dtype, offset=end, count=count)
    out = {name: table[name] for _, name in properties}
    out["id"] = (table["spline"].astype(np.uint64) << np.uint64(32)) | table["id"].astype(np.uint64)
    return out


def write_scene(tmp_path: pathlib.Path, scene: dict) -> pathlib.Path:
    path = tmp_path / "scene.json"
    path.write_text(json.dumps(scene))
    return path


def test_particles_equal_the_cli_ply(cli, tmp_path, small_scene):
    small_scene["seed"] = 3
    small_scene["smoke"]["enabled"] = True  # the campfire ships with it on; the test needs it
    scene_file = write_scene(tmp_path, small_scene)
    out = tmp_path / "cli"
    subprocess.run([str(cli), "simulate", str(scene_file), "-o", str(out), "--particles", "--backend", "serial",
                    "--quiet"], check=True)
    sim = dragonfire.Simulation(dragonfire.Scene.from_file(str(scene_file)), backend="serial")
    compared = compared_smoke = 0
    for frame in range(1, small_scene["frames"] + 1):
        sim.step()
        ply = read_ply(out / "particles" / f"particles.{frame:04d}.ply")
        fire, smoke = ply["kind"] == 0, ply["kind"] == 1
        assert np.all(fire | smoke)
        mine = sim.fire_particles()
        for name in PLY_FIELDS + ("id",):
            assert np.array_equal(mine[name], ply[name][fire]), f"frame {frame}: {name} differs from the CLI's PLY"
        assert np.all(ply["density"][fire] == 0), "fire carries no soot"
        puffs = sim.smoke_particles()
        for name in PLY_FIELDS + ("density", "id"):
            assert np.array_equal(puffs[name], ply[name][smoke]), f"frame {frame}: smoke {name} differs from the PLY"
        compared += len(mine["x"])
        compared_smoke += len(puffs["x"])
    assert compared > 0
    assert compared_smoke > 0


def test_a_bad_scene_raises_the_lines_dragonfire_validate_prints(cli, tmp_path, small_scene):
    small_scene["framez"] = 3
    small_scene["emitters"][0]["radius"] = -1
    small_scene["render"]["width"] = "wide"
    scene_file = write_scene(tmp_path, small_scene)
    result = subprocess.run([str(cli), "validate", str(scene_file)], capture_output=True, text=True)
    assert result.returncode == 2
    lines = result.stderr.splitlines()
    assert lines[-1].startswith("dragonfire: error: ")  # the summary line; the problems come before it
    expected = lines[:-1]
    assert len(expected) == 3
    for load in (lambda: dragonfire.Scene.from_file(scene_file),
                 lambda: dragonfire.Scene.from_json(scene_file.read_text()),
                 lambda: dragonfire.Scene.from_dict(small_scene)):
        with pytest.raises(dragonfire.SceneError) as raised:
            load()
        assert raised.value.problems == expected


def test_malformed_json_reports_as_the_cli_does(cli, tmp_path):
    scene_file = tmp_path / "broken.json"
    scene_file.write_text('{"frames": 3,,}')
    result = subprocess.run([str(cli), "validate", str(scene_file)], capture_output=True, text=True)
    assert result.returncode == 2
    with pytest.raises(dragonfire.SceneError) as raised:
        dragonfire.Scene.from_json(scene_file.read_text())
    assert raised.value.problems == result.stderr.splitlines()[:-1]


def test_write_frame_writes_the_cli_file_names(cli, tmp_path, small_scene):
    small_scene["frames"] = 2
    scene_file = write_scene(tmp_path, small_scene)
    subprocess.run([str(cli), "simulate", str(scene_file), "-o", str(tmp_path / "cli"), "--particles", "--quiet"],
                   check=True)
    sim = dragonfire.Simulation(dragonfire.Scene.from_file(scene_file))
    for _ in range(2):
        sim.step()
        sim.write_frame(tmp_path / "py", images=True, particles=True)

    def files(folder: pathlib.Path) -> list[str]:
        return sorted(str(p.relative_to(folder)) for p in folder.rglob("*") if p.is_file())

    assert files(tmp_path / "py") == files(tmp_path / "cli")
    assert "frames/frame.0002.png" in files(tmp_path / "py")
    stats = [json.loads(line) for line in (tmp_path / "py" / "stats.jsonl").read_text().splitlines()]
    assert [line["frame"] for line in stats] == [1, 2]


def test_write_frame_into_a_file_raises_an_io_error(tmp_path, small_scene):
    blocker = tmp_path / "not_a_folder"
    blocker.write_text("")
    sim = dragonfire.Simulation(dragonfire.Scene.from_dict(small_scene), backend="serial")
    sim.step()
    with pytest.raises(dragonfire.Error) as raised:
        sim.write_frame(blocker)
    assert raised.value.kind == "io"

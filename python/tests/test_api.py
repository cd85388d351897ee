"""The Python API: scenes, simulation state, arrays, errors."""

from __future__ import annotations

import importlib.metadata
import json

import numpy as np
import pytest

import dragonfire


def test_version_matches_the_package():
    assert dragonfire.__version__ == dragonfire.version() == importlib.metadata.version("dragonfire")


def test_backends_list_serial_and_devices_name_them():
    names = dragonfire.backends()
    assert "serial" in names
    lines = "\n".join(dragonfire.devices())
    for name in names:
        assert name in lines


def test_scene_from_file_dict_and_json_agree(root, small_scene):
    from_file = dragonfire.Scene.from_file(root / "scenes" / "campfire.json")
    assert (from_file.frames, from_file.seed, from_file.width, from_file.height) == (48, 7, 640, 480)
    from_dict = dragonfire.Scene.from_dict(small_scene)
    from_json = dragonfire.Scene.from_json(json.dumps(small_scene))
    for scene in (from_dict, from_json):
        assert (scene.frames, scene.width, scene.height, scene.particles_per_segment) == (6, 80, 60, 400)
        assert scene.fps == 24


def test_frames_and_seed_are_settable_and_checked(small_scene):
    scene = dragonfire.Scene.from_dict(small_scene)
    scene.frames = 3
    scene.seed = 11
    assert (scene.frames, scene.seed) == (3, 11)
    assert scene.problems() == []
    scene.validate()
    scene.frames = 0
    with pytest.raises(dragonfire.SceneError) as raised:
        scene.validate()
    assert len(raised.value.problems) == 1
    assert raised.value.problems[0].startswith("frames: 0 is out of range")
    assert scene.problems() == raised.value.problems
    with pytest.raises(dragonfire.SceneError):
        dragonfire.Simulation(scene, backend="serial")


def test_scene_error_is_an_error_of_kind_scene():
    with pytest.raises(dragonfire.Error) as raised:
        dragonfire.Scene.from_json("{\"emitters\": [{\"radius\": -1}]}")
    assert isinstance(raised.value, dragonfire.SceneError)
    assert raised.value.kind == "scene"
    assert raised.value.problems == [
        "emitters[0].radius: -1 is out of range (expected a number > 0 and <= 100, metres)"
    ]


def test_from_dict_rejects_what_json_cannot_hold():
    with pytest.raises(TypeError):
        dragonfire.Scene.from_dict({"frames": object()})


def test_unknown_backend_and_bad_threads_raise_backend_errors(small_scene):
    scene = dragonfire.Scene.from_dict(small_scene)
    with pytest.raises(dragonfire.Error) as raised:
        dragonfire.Simulation(scene, backend="bogus")
    assert raised.value.kind == "backend"
    assert "bogus" in str(raised.value)
    with pytest.raises(dragonfire.Error) as raised:
        dragonfire.Simulation(scene, backend="serial", threads=-1)
    assert raised.value.kind == "backend"
    with pytest.raises(TypeError):
        dragonfire.Simulation(scene, device=1.5)


def test_step_frame_time_and_stats(small_scene):
    sim = dragonfire.Simulation(dragonfire.Scene.from_dict(small_scene), backend="serial")
    assert (sim.frame, sim.backend) == (0, "serial")
    for _ in range(4):
        sim.step()
    assert sim.frame == 4
    assert sim.time == pytest.approx(4 / 24)
    stats = sim.stats()
    assert stats["frame"] == 4 and stats["time"] == sim.time
    assert stats["fire_particles"] == len(sim.fire_particles()["x"]) > 0
    assert stats["flame_length"] > 0
    low, high = (np.array(corner) for corner in stats["fire_bbox"])
    assert np.all(low <= np.array(stats["fire_centroid"])) and np.all(np.array(stats["fire_centroid"]) <= high)


def test_smoke_particles_are_float32_copies_and_counted(small_scene):
    sim = dragonfire.Simulation(dragonfire.Scene.from_dict(small_scene), backend="serial")
    for _ in range(6):
        sim.step()
    puffs = sim.smoke_particles()
    assert sorted(puffs) == ["age", "density", "id", "size", "temperature", "vx", "vy", "vz", "x", "y", "z"]
    assert sim.stats()["smoke_particles"] == len(puffs["x"]) > 0, "the shipped campfire has smoke on"
    for name, array in puffs.items():
        assert array.dtype == (np.uint64 if name == "id" else np.float32), name
        assert array.ndim == 1 and len(array) == len(puffs["x"])
    assert np.all(puffs["id"] >> np.uint64(63) == 1), "the top bit tells puffs from fire particles"
    assert np.all(puffs["size"] > 0) and np.all(puffs["density"] >= 0)
    small_scene["smoke"]["enabled"] = False
    off = dragonfire.Simulation(dragonfire.Scene.from_dict(small_scene), backend="serial")
    off.step()
    assert len(off.smoke_particles()["x"]) == 0 and off.stats()["smoke_particles"] == 0


def test_fire_particles_are_float32_copies(small_scene):
    sim = dragonfire.Simulation(dragonfire.Scene.from_dict(small_scene), backend="serial")
    for _ in range(3):
        sim.step()
    first = sim.fire_particles()
    assert sorted(first) == ["age", "id", "temperature", "vx", "vy", "vz", "x", "y", "z"]
    for name, array in first.items():
        assert array.dtype == (np.uint64 if name == "id" else np.float32), name
        assert array.ndim == 1 and len(array) == len(first["x"])
        assert array.flags.owndata or array.base is not None
    kept = {name: array.copy() for name, array in first.items()}
    first["x"][:] = 99.0  # writing to the copy changes nothing inside
    assert np.array_equal(sim.fire_particles()["x"], kept["x"])
    sim.step()
    # Still valid (and unchanged) after the next step: they are copies.
    for name in ("y", "z", "temperature", "age", "vx", "vy", "vz", "id"):
        assert np.array_equal(first[name], kept[name])


def test_coherent_particles_keep_their_ids_and_move_by_their_velocity(small_scene):
    small_scene.setdefault("separation", {})["enabled"] = False
    small_scene["dynamics"] = {**small_scene.get("dynamics", {}), "diffusion": 0.0}
    sim = dragonfire.Simulation(dragonfire.Scene.from_dict(small_scene), backend="serial")
    for _ in range(30):  # past max_age: a steady flame
        sim.step()
    before = sim.fire_particles()
    sim.step()
    after = sim.fire_particles()
    assert len(np.unique(after["id"])) == len(after["id"])
    common, i, j = np.intersect1d(before["id"], after["id"], return_indices=True)
    assert len(common) > 0.5 * len(after["id"])
    # The figure: median |p(t + D) - p(t) - v D| <= 10 % of median |v D|.
    dt = 1.0 / small_scene.get("fps", 24)
    moved = np.stack([after[a][j] - before[a][i] for a in "xyz"])
    step = np.stack([before["v" + a][i] * dt for a in "xyz"])
    error = np.median(np.linalg.norm(moved - step, axis=0))
    assert error <= 0.1 * np.median(np.linalg.norm(step, axis=0))


def test_splines_hold_the_skeleton(small_scene):
    sim = dragonfire.Simulation(dragonfire.Scene.from_dict(small_scene), backend="serial")
    for _ in range(4):
        sim.step()
    splines = sim.splines()
    assert len(splines) == sim.stats()["attached_splines"] + sim.stats()["separated_splines"]
    points = 0
    for spline in splines:
        n = len(spline["temperature"])
        points += n
        assert spline["position"].shape == spline["velocity"].shape == (n, 3)
        assert spline["position"].dtype == np.float32
        assert spline["end_point"].dtype == np.bool_ and spline["end_point"].shape == (n,)
        assert spline["point_id"].dtype == np.uint32 and len(set(spline["point_id"])) == n
        assert isinstance(spline["id"], int) and isinstance(spline["separated"], bool)
        assert spline["emitter"] == 0
    assert points > len(splines)


def test_render_is_height_by_width_by_4_float32(small_scene):
    sim = dragonfire.Simulation(dragonfire.Scene.from_dict(small_scene), backend="serial")
    for _ in range(4):
        sim.step()
    image = sim.render()
    assert image.shape == (60, 80, 4) and image.dtype == np.float32
    assert (sim.height, sim.width) == (60, 80)
    assert image[..., 3].max() > 0  # the flame covers some pixels
    assert np.array_equal(image, sim.render())


def test_an_unreadable_scene_file_is_one_problem_without_a_path(tmp_path):
    with pytest.raises(dragonfire.SceneError) as raised:
        dragonfire.Scene.from_file(tmp_path / "missing.json")
    assert len(raised.value.problems) == 1
    assert raised.value.problems[0].startswith("cannot read scene file ")


def test_scene_copies_are_independent(small_scene):
    import copy

    scene = dragonfire.Scene.from_dict(small_scene)
    for other in (scene.copy(), copy.copy(scene), copy.deepcopy(scene)):
        other.frames = 2
        assert scene.frames == 6

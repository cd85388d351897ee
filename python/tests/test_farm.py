"""The Dask farm (dragonfire.farm) writes what one machine writes: chunks on a
LocalCluster, a worker killed mid-chunk, wedges and its argument errors."""

from __future__ import annotations

import csv
import json
import os
import pathlib
import subprocess
import sys

import pytest

pytest.importorskip("distributed", reason="the farm extra is not installed (pip install .[farm])")

from dragonfire import farm  # noqa: E402  (after the skip)

TIMING_FIELDS = ("timings_ms",)


def run_farm(*args: str, env: dict | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "dragonfire.farm", *args], capture_output=True, text=True,
                          env={**os.environ, **(env or {})}, timeout=600)


def run_cli(cli: pathlib.Path, scene: pathlib.Path, out: pathlib.Path, *args: str) -> None:
    subprocess.run([str(cli), "simulate", str(scene), "-o", str(out), "--quiet", *args], check=True)


def stats_without_timings(out: pathlib.Path) -> list[dict]:
    lines = [json.loads(line) for line in (out / "stats.jsonl").read_text().splitlines()]
    for line in lines:
        for name in TIMING_FIELDS:
            line.pop(name, None)
    return lines


def assert_same_outputs(expected: pathlib.Path, actual: pathlib.Path) -> None:
    """Every file byte for byte, stats.jsonl less its timings; nothing more, nothing less."""
    def files(root: pathlib.Path) -> list[str]:
        return sorted(str(p.relative_to(root)) for p in root.rglob("*") if p.is_file())

    assert files(actual) == files(expected)
    for name in files(expected):
        if name != "stats.jsonl":
            assert (actual / name).read_bytes() == (expected / name).read_bytes(), name
    assert stats_without_timings(actual) == stats_without_timings(expected)


@pytest.fixture()
def shot(tmp_path, small_scene) -> pathlib.Path:
    small_scene["frames"] = 48
    path = tmp_path / "shot.json"
    path.write_text(json.dumps(small_scene))
    return path


def test_four_chunks_on_two_workers_equal_one_machine(cli, tmp_path, shot):
    run_cli(cli, shot, tmp_path / "one", "--particles", "--volumes", "--backend", "serial")
    result = run_farm(str(shot), "-o", str(tmp_path / "farm"), "--workers", "2", "--chunk", "12", "--particles",
                      "--volumes", "--backend", "serial")
    assert result.returncode == 0, result.stderr
    assert result.stderr.count(" done on ") == 4  # one log line per chunk
    assert_same_outputs(tmp_path / "one", tmp_path / "farm")


def test_a_worker_killed_mid_chunk_is_retried(cli, tmp_path, shot):
    run_cli(cli, shot, tmp_path / "one", "--backend", "serial")
    marker = tmp_path / "killed"
    result = run_farm(str(shot), "-o", str(tmp_path / "farm"), "--workers", "2", "--chunk", "12",
                      "--backend", "serial", env={"DRAGONFIRE_FARM_KILL_AT": f"30:{marker}"})
    assert result.returncode == 0, result.stderr
    assert marker.exists(), "the worker was not killed: the test proves nothing"
    assert_same_outputs(tmp_path / "one", tmp_path / "farm")
    frames = [line["frame"] for line in stats_without_timings(tmp_path / "farm")]
    assert frames == list(range(1, 49))  # nothing lost, nothing twice


def test_two_by_two_wedge(cli, tmp_path, shot):
    result = run_farm(str(shot), "-o", str(tmp_path / "farm"), "--frames", "6", "--chunk", "3", "--workers", "2",
                      "--backend", "serial", "--wedge", "fire.particles_per_segment=200,300", "--wedge", "seed=1..2")
    assert result.returncode == 0, result.stderr
    with open(tmp_path / "farm" / "wedges.csv", newline="") as file:
        table = list(csv.reader(file))
    assert table == [["shot", "fire.particles_per_segment", "seed"], ["wedge_001", "200", "1"],
                     ["wedge_002", "200", "2"], ["wedge_003", "300", "1"], ["wedge_004", "300", "2"]]
    # Shot 3 is the scene with 300 particles per segment and seed 1, as the CLI makes it.
    scene = json.loads(shot.read_text())
    scene["fire"]["particles_per_segment"] = 300
    wedge_scene = tmp_path / "wedge3.json"
    wedge_scene.write_text(json.dumps(scene))
    run_cli(cli, wedge_scene, tmp_path / "one", "--frames", "6", "--seed", "1", "--backend", "serial")
    assert_same_outputs(tmp_path / "one", tmp_path / "farm" / "wedge_003")
    counts = {stats_without_timings(tmp_path / "farm" / f"wedge_00{n}")[-1]["fire_particles"] for n in (1, 3)}
    assert len(counts) == 2  # the swept key reached the simulation


def test_frame_range_with_a_step(cli, tmp_path, shot):
    run_cli(cli, shot, tmp_path / "one", "--frame-range", "5-20x5", "--backend", "serial")
    result = run_farm(str(shot), "-o", str(tmp_path / "farm"), "--frame-range", "5-20x5", "--chunk", "2",
                      "--workers", "2", "--backend", "serial")
    assert result.returncode == 0, result.stderr
    assert_same_outputs(tmp_path / "one", tmp_path / "farm")
    assert [line["frame"] for line in stats_without_timings(tmp_path / "farm")] == [5, 10, 15, 20]


@pytest.mark.parametrize("args, message", [
    (["--frame-range", "9-3"], "--frame-range: '9-3' ends before it starts"),
    (["--frame-range", "0-3"], "--frame-range: '0-3' has a number out of range"),
    (["--frame-range", "1-x"], "--frame-range: '1-x' is not a frame range"),
    (["--chunk", "0"], "--chunk: 0 is not a positive number"),
    (["--wedge", "seed"], "--wedge: 'seed' is not a wedge"),
    (["--wedge", "seed=4..1"], "--wedge seed: '4..1' must run upwards"),
    (["--wedge", "fire.particles_per_segment=-5"], "fire.particles_per_segment"),
    (["--wedge", "emitters.7.radius=0.1"], "--wedge emitters.7.radius: emitters.7 is not an item"),
])
def test_bad_arguments_exit_2_naming_them(tmp_path, shot, args, message):
    result = run_farm(str(shot), "-o", str(tmp_path / "farm"), *args)
    assert result.returncode == 2, result.stderr
    assert message in result.stderr
    assert not (tmp_path / "farm").exists()  # refused before OUT is touched


def test_frame_range_parser_matches_the_cli_rules():
    assert farm.parse_frame_range("7") == farm.FrameRange(7, 7, 1)
    assert farm.parse_frame_range("10-40x2").frames() == list(range(10, 41, 2))
    for bad in ("", "-3", "3-", "1-2x0", "1-2x", "+1-3", "1-100001", "٣-4"):
        with pytest.raises(farm.FarmInputError, match="--frame-range"):
            farm.parse_frame_range(bad)
    assert farm.chunk_frames([1, 2, 3, 4, 5], 2) == [[1, 2], [3, 4], [5]]


def test_the_cli_hands_farm_over_to_python(cli, tmp_path, shot):
    env = {**os.environ, "DRAGONFIRE_PYTHON": sys.executable}
    result = subprocess.run([str(cli), "farm", str(shot), "-o", str(tmp_path / "farm"), "--frame-range", "9-3"],
                            capture_output=True, text=True, env=env)
    assert result.returncode == 2, result.stderr
    assert "--frame-range: '9-3' ends before it starts" in result.stderr
    help_text = subprocess.run([str(cli), "farm", "--help"], capture_output=True, text=True, env=env)
    assert help_text.returncode == 0 and help_text.stdout.startswith("usage: dragonfire farm")

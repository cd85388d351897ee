"""examples/farm/slurm_array.sh, run against a stand-in sbatch that runs each job
at once (array tasks one after another), makes what one `dragonfire simulate`
run makes."""

from __future__ import annotations

import json
import os
import pathlib
import subprocess

import pytest

FAKE_SBATCH = r"""#!/usr/bin/env python3
# Stand-in for Slurm's sbatch: runs the --wrap command now, once per --array index.
import os, pathlib, subprocess, sys
args, wrap, tasks = sys.argv[1:], None, [None]
for i, arg in enumerate(args):
    if arg == "--wrap":
        wrap = args[i + 1]
    elif arg.startswith("--array="):
        low, high = map(int, arg.split("=", 1)[1].split("-"))
        tasks = list(range(low, high + 1))
counter = pathlib.Path(os.environ["FAKE_SBATCH_JOBS"])
job = int(counter.read_text()) + 1 if counter.exists() else 1
counter.write_text(str(job))
for task in tasks:
    env = dict(os.environ)
    if task is not None:
        env["SLURM_ARRAY_TASK_ID"] = str(task)
    subprocess.run(["bash", "-c", wrap], env=env, check=True)
print(job)
"""


def stats_without_timings(path: pathlib.Path) -> list[dict]:
    lines = [json.loads(line) for line in path.read_text().splitlines()]
    for line in lines:
        line.pop("timings_ms")
    return lines


def test_slurm_array_example_equals_one_run(cli, root, tmp_path, small_scene):
    small_scene["frames"] = 11
    scene = tmp_path / "shot.json"
    scene.write_text(json.dumps(small_scene))
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    (bin_dir / "sbatch").write_text(FAKE_SBATCH)
    (bin_dir / "sbatch").chmod(0o755)
    (bin_dir / "dragonfire").symlink_to(cli)
    env = {**os.environ, "PATH": f"{bin_dir}:{os.environ['PATH']}", "FAKE_SBATCH_JOBS": str(tmp_path / "jobs")}
    result = subprocess.run(["bash", str(root / "examples" / "farm" / "slurm_array.sh"), str(scene),
                             str(tmp_path / "farm"), "11", "4"], env=env, capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert "3 chunks of 4 frames" in result.stdout
    subprocess.run([str(cli), "simulate", str(scene), "-o", str(tmp_path / "one"), "--quiet"], check=True)
    one, farm = sorted((tmp_path / "one" / "frames").iterdir()), sorted((tmp_path / "farm" / "frames").iterdir())
    assert [p.name for p in farm] == [p.name for p in one]
    for expected, actual in zip(one, farm):
        assert actual.read_bytes() == expected.read_bytes(), actual.name
    assert stats_without_timings(tmp_path / "farm" / "stats.jsonl") == stats_without_timings(
        tmp_path / "one" / "stats.jsonl")
    assert not list((tmp_path / "farm").glob("chunk.*"))  # merged and cleaned up


@pytest.mark.parametrize("args", [["scene.json"], ["missing.json", "out", "10"], ["scene.json", "out", "ten"], ["scene.json", "out", "10", "0"]])
def test_slurm_array_example_refuses_bad_arguments(root, tmp_path, args):
    (tmp_path / "scene.json").write_text("{}")
    result = subprocess.run(["bash", str(root / "examples" / "farm" / "slurm_array.sh"), *args],
                            capture_output=True, text=True, cwd=tmp_path)
    assert result.returncode == 2
    assert not (tmp_path / "out").exists()

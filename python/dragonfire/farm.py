"""A render farm on Dask distributed: ``python -m dragonfire.farm SCENE -o OUT``.

The shot is cut into chunks of frames. A skeleton pass on the client
simulates the shot once, without images, and hands each chunk to Dask as
soon as the simulation state before its first frame is known: a worker
restores that state and writes the chunk's frames into its own staging
folder inside OUT. The client moves a finished chunk's
files into place, so OUT only ever holds complete frames, and a chunk whose
worker died is simply run again (Dask retries it) into a fresh staging
folder. docs/farm.md has the design, the per-chunk command lines for other
farm managers and the measured figures.
"""

from __future__ import annotations

import argparse
import contextlib
import csv
import fcntl
import itertools
import json
import os
import queue
import shutil
import signal
import sys
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterator, Optional, Sequence

# The scene reader's limit on `frames` (docs/scene-format.md), as in the CLI.
MAX_FRAME = 100000
# Exit statuses, as the CLI's (docs/cli.md).
EXIT_SUCCESS, EXIT_RUNTIME_FAILURE, EXIT_INVALID_INPUT = 0, 1, 2
STAGING = ".farm"  # OUT's folder for chunks in flight and checkpoints; removed at the end


class FarmInputError(ValueError):
    """A bad argument or wedge: the message names it and the expected form."""


# --- frame addressing (the CLI's --frame-range rules, cli/frame_range.cpp) ---


@dataclass(frozen=True)
class FrameRange:
    first: int
    last: int
    step: int = 1

    def frames(self) -> list[int]:
        return list(range(self.first, self.last + 1, self.step))


def _range_error(text: str, why: str) -> FarmInputError:
    shown = repr(text) if text else "an empty value"
    return FarmInputError(
        f"--frame-range: {shown} {why} (expected A-B[xSTEP] with 1 <= A <= B, e.g. 1-48, 10-40x2 or 7)"
    )


def parse_frame_range(text: str, max_frame: int = MAX_FRAME) -> FrameRange:
    span, _, step_text = text.partition("x")
    first_text, dash, last_text = span.partition("-")

    def number(part: str) -> int:
        if not part or not part.isascii() or not part.isdigit():
            raise _range_error(text, "is not a frame range")
        value = int(part)
        if not 1 <= value <= max_frame:
            raise _range_error(text, f"has a number out of range (frames are 1 to {max_frame})")
        return value

    first = number(first_text)
    last = number(last_text) if dash else first
    step = number(step_text) if "x" in text else 1
    if last < first:
        raise _range_error(text, "ends before it starts")
    return FrameRange(first, last, step)


def chunk_frames(frames: Sequence[int], chunk: int) -> list[list[int]]:
    """Consecutive runs of at most `chunk` frames to write."""
    return [list(frames[i : i + chunk]) for i in range(0, len(frames), chunk)]


# --- wedges: parameter sweeps, every combination its own shot ---


def _parse_value(text: str) -> Any:
    try:
        return json.loads(text)
    except ValueError:
        return text  # a bare word is a string, e.g. fire.sampling=redraw


def parse_wedge(text: str) -> tuple[str, list[Any]]:
    """KEY=V1,V2,... or KEY=A..B (integers, inclusive)."""
    key, equals, values = text.partition("=")
    expected = "expected KEY=V1,V2,... or KEY=A..B, e.g. fire.particles_per_segment=1000,3000 or seed=1..4"
    if not equals or not key or not values:
        raise FarmInputError(f"--wedge: {text!r} is not a wedge ({expected})")
    if ".." in values:
        low, _, high = values.partition("..")
        try:
            low_value, high_value = int(low), int(high)
        except ValueError:
            raise FarmInputError(f"--wedge {key}: {values!r} is not an integer range A..B ({expected})") from None
        if high_value < low_value or high_value - low_value >= 10000:
            raise FarmInputError(f"--wedge {key}: {values!r} must run upwards over at most 10000 values")
        return key, list(range(low_value, high_value + 1))
    parts = values.split(",")
    if any(not part for part in parts):
        raise FarmInputError(f"--wedge {key}: {values!r} has an empty value ({expected})")
    return key, [_parse_value(part) for part in parts]


def apply_setting(scene: dict, key: str, value: Any) -> None:
    """Sets a dotted scene key (list items by index: emitters.0.radius) in place."""
    parts = key.split(".")
    node: Any = scene
    for depth, part in enumerate(parts):
        last = depth == len(parts) - 1
        where = ".".join(parts[: depth + 1])
        if isinstance(node, list):
            if not part.isdigit() or int(part) >= len(node):
                raise FarmInputError(f"--wedge {key}: {where} is not an item of a {len(node)}-item list")
            index = int(part)
            if last:
                node[index] = value
            node = node[index]
        elif isinstance(node, dict):
            if last:
                node[part] = value
            elif part not in node:
                node[part] = {}  # an object the scene leaves at its defaults
            node = node[part]
        else:
            raise FarmInputError(f"--wedge {key}: {'.'.join(parts[:depth])} is a value, not an object or list")


# --- one chunk: runs on a worker ---


@dataclass
class RenderSettings:
    """What every chunk of a shot makes; plain data, sent to the workers."""

    backend: str = "auto"
    threads: int = 1
    images: bool = True
    particles: bool = False
    volumes: bool = False


@dataclass
class ChunkResult:
    frames: list[int]
    stats_lines: list[str]
    seconds: float
    worker: str = ""


def _fault_injection(stage: Path, frame: int) -> None:
    # Tests only (python/tests/test_farm.py): DRAGONFIRE_FARM_KILL_AT=FRAME:MARKER
    # kills this worker process after FRAME is written, once (MARKER remembers).
    spec = os.environ.get("DRAGONFIRE_FARM_KILL_AT", "")
    if not spec:
        return
    kill_frame, _, marker = spec.partition(":")
    if int(kill_frame) == frame and not os.path.exists(marker):
        Path(marker).write_text(str(stage))
        os.kill(os.getpid(), signal.SIGKILL)


def render_chunk(scene_json: str, settings: RenderSettings, frames: list[int], stage: str,
                 state: Optional[bytes] = None) -> ChunkResult:
    """Makes `frames` (ascending) of the scene into the folder `stage`, afresh.

    `state` is the simulation's state after frame frames[0] - 1 (the skeleton
    pass's save_state()); without it the chunk simulates from frame 1 without
    writing. Idempotent: a retried chunk removes what a dead attempt left and
    starts over.
    """
    import dragonfire

    started = time.monotonic()
    stage_dir = Path(stage)
    shutil.rmtree(stage_dir, ignore_errors=True)
    stage_dir.mkdir(parents=True)
    scene = dragonfire.Scene.from_json(scene_json)
    simulation = dragonfire.Simulation(scene, backend=settings.backend, threads=settings.threads)
    if state is not None:
        simulation.restore_state(state)
    wanted = set(frames)
    while simulation.frame < frames[-1]:
        simulation.step()
        if simulation.frame in wanted:
            simulation.write_frame(stage_dir, images=settings.images, particles=settings.particles,
                                   volumes=settings.volumes)
            _fault_injection(stage_dir, simulation.frame)
    lines = (stage_dir / "stats.jsonl").read_text().splitlines()
    worker = ""
    with contextlib.suppress(Exception):
        from distributed import get_worker

        worker = get_worker().address
    return ChunkResult(frames, lines, time.monotonic() - started, worker)


def skeleton_pass(shot: Shot, settings: RenderSettings, chunks: list[list[int]]) -> Iterator[Optional[bytes]]:
    """The simulation state before each chunk's first frame, in chunk order.

    One cheap pass over the shot on the client (no images, no files): chunk k
    is handed out as soon as its state is known, while the pass goes on.
    """
    import dragonfire

    simulation = dragonfire.Simulation(dragonfire.Scene.from_json(shot.scene_json), backend=settings.backend,
                                       threads=settings.threads)
    simulation.set_fire_particles(False)  # the states are the same without them, at a fraction of the cost
    for frames in chunks:
        while simulation.frame < frames[0] - 1:
            simulation.step()
        yield simulation.save_state() if simulation.frame > 0 else None


# --- the client: plan, submit, collect ---


@dataclass
class Shot:
    out: Path
    scene_json: str
    frames: list[int]
    parameters: dict[str, Any] = field(default_factory=dict)
    stats: dict[int, str] = field(default_factory=dict)  # frame -> its stats.jsonl line


def _move_chunk(shot: Shot, stage: Path) -> None:
    """Renames a finished chunk's files into OUT (same file system: atomic)."""
    for folder in sorted(p for p in stage.iterdir() if p.is_dir()):
        target = shot.out / folder.name
        target.mkdir(exist_ok=True)
        for file in sorted(folder.iterdir()):
            os.replace(file, target / file.name)


def _write_stats(shot: Shot) -> None:
    """stats.jsonl lists exactly the frames in OUT, in frame order (whole or not at all)."""
    temporary = shot.out / ".stats.jsonl.farm-tmp"
    with open(temporary, "w") as file:
        for frame in sorted(shot.stats):
            file.write(shot.stats[frame] + "\n")
        file.flush()
        os.fsync(file.fileno())
    os.replace(temporary, shot.out / "stats.jsonl")


class Progress:
    """One line on stderr: chunks and frames done, elapsed and remaining time."""

    def __init__(self, total_frames: int, total_chunks: int, enabled: bool):
        self.total_frames, self.total_chunks = total_frames, total_chunks
        self.frames = self.chunks = 0
        self.enabled = enabled
        self.tty = enabled and sys.stderr.isatty()
        self.started = time.monotonic()

    def advance(self, frames: int, note: str) -> None:
        self.frames += frames
        self.chunks += 1
        if not self.enabled:
            return
        elapsed = time.monotonic() - self.started
        remaining = elapsed / self.frames * (self.total_frames - self.frames) if self.frames else 0.0
        filled = int(30 * self.frames / max(self.total_frames, 1))
        bar = "#" * filled + "." * (30 - filled)
        line = (
            f"farm [{bar}] {self.frames}/{self.total_frames} frames, {self.chunks}/{self.total_chunks} chunks, "
            f"{elapsed:.1f} s elapsed, ~{remaining:.0f} s left"
        )
        if self.tty:
            print(f"\r\033[K{note}\n{line}", end="", file=sys.stderr, flush=True)
        else:
            print(f"{note}\n{line}", file=sys.stderr, flush=True)

    def finish(self) -> None:
        if self.tty:
            print(file=sys.stderr, flush=True)


@contextlib.contextmanager
def _locked(out: Path) -> Iterator[None]:
    """One farm per OUT at a time (the CLI's writers lock their own folders)."""
    out.mkdir(parents=True, exist_ok=True)
    with open(out / ".farm.lock", "w") as lock:
        try:
            fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            raise FarmInputError(f"-o {out}: another farm run is writing into it") from None
        try:
            yield
        finally:
            fcntl.flock(lock, fcntl.LOCK_UN)
    with contextlib.suppress(OSError):
        (out / ".farm.lock").unlink()


def _start_client(scheduler: str, workers: int, quiet: bool):
    from distributed import Client, LocalCluster

    if scheduler == "local":
        import dask

        # Worker processes forked from a server that has imported Dask once,
        # instead of each spawned afresh and importing it again: the cluster is
        # up about 0.6 s sooner on two cores. A method set in the environment wins.
        if "DASK_DISTRIBUTED__WORKER__MULTIPROCESSING_METHOD" not in os.environ:
            dask.config.set({"distributed.worker.multiprocessing-method": "forkserver"})
        # A chunk runs for seconds, so the workers' housekeeping can be calmer
        # than Dask's defaults, which suit millisecond tasks: no statistical
        # profiler sampling the rendering thread 100 times a second, and
        # event-loop, system and memory checks 5-10 times less often. On the
        # workers' own cores this is CPU the frames get back (about 3 % of a
        # two-worker run here). The local cluster has no dashboard to show
        # the profiles anyway.
        dask.config.set({
            "distributed.worker.profile.enabled": False,
            "distributed.admin.tick.interval": "200ms",
            "distributed.admin.system-monitor.interval": "2s",
            "distributed.worker.memory.monitor-interval": "1s",
        })
        # One single-threaded worker process per core: a frame's PNG/EXR
        # encoding is serial, so processes scale where threads would not.
        cluster = LocalCluster(
            n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None,
            silence_logs=50 if quiet else 30,
        )
        return Client(cluster), cluster
    return Client(scheduler), None


class SkeletonPasses:
    """Every shot's skeleton pass on a thread of its own, started at once, so
    it runs while the cluster starts (the simulation releases the GIL):
    chunks() yields (shot, frames, state) in order as the states are known,
    and raises what the pass raised."""

    _END = object()

    def __init__(self, shots: list[Shot], settings: RenderSettings, chunk: int):
        self._queue: queue.Queue = queue.Queue()
        self._thread = threading.Thread(target=self._run, args=(shots, settings, chunk), daemon=True)
        self._thread.start()

    def _run(self, shots: list[Shot], settings: RenderSettings, chunk: int) -> None:
        try:
            for shot in shots:
                chunks = chunk_frames(shot.frames, chunk)
                for frames, state in zip(chunks, skeleton_pass(shot, settings, chunks)):
                    self._queue.put((shot, frames, state))
            self._queue.put(self._END)
        except BaseException as error:  # handed to the client's thread
            self._queue.put(error)

    def chunks(self) -> Iterator[tuple[Shot, list[int], Optional[bytes]]]:
        while (item := self._queue.get()) is not self._END:
            if isinstance(item, BaseException):
                raise item
            yield item


def run_shots(shots: list[Shot], passes: SkeletonPasses, settings: RenderSettings, chunk: int, client,
              retries: int, quiet: bool) -> None:
    from distributed import as_completed

    total_chunks = sum(len(chunk_frames(shot.frames, chunk)) for shot in shots)
    progress = Progress(sum(len(s.frames) for s in shots), total_chunks, not quiet)
    by_future = {}
    pending = as_completed()
    for shot, frames, state in passes.chunks():
        stage = shot.out / STAGING / f"chunk.{frames[0]:04d}-{frames[-1]:04d}"
        future = client.submit(
            render_chunk, shot.scene_json, settings, frames, str(stage), state,
            key=f"dragonfire-{shot.out.name}-{frames[0]}-{frames[-1]}-{time.monotonic_ns()}",
            retries=retries, pure=False,
        )
        by_future[future] = (shot, stage)
        pending.add(future)
    for future in pending:
        shot, stage = by_future[future]
        result: ChunkResult = future.result()
        _move_chunk(shot, stage)
        for line in result.stats_lines:
            shot.stats[json.loads(line)["frame"]] = line
        _write_stats(shot)
        shutil.rmtree(stage, ignore_errors=True)
        where = f" on {result.worker}" if result.worker else ""
        progress.advance(
            len(result.frames),
            f"farm: {shot.out.name}: frames {result.frames[0]}-{result.frames[-1]} done{where} in {result.seconds:.1f} s",
        )
    progress.finish()


# --- the command line ---


def _parser(prog: str) -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog=prog,
        description="Render a scene's frames on a Dask cluster (docs/farm.md). OUT gets the same files as "
        "`dragonfire simulate SCENE -o OUT` with the same options.",
    )
    parser.add_argument("scene", help="scene file (JSON, docs/scene-format.md)")
    parser.add_argument("-o", "--output", required=True, help="output folder (created)")
    parser.add_argument("--scheduler", default="local",
                        help="a Dask scheduler address (tcp://host:8786) or 'local' (default): a LocalCluster here")
    parser.add_argument("--workers", type=int, default=None,
                        help="worker processes of the local cluster (default: one per core)")
    parser.add_argument("--chunk", type=int, default=24, help="frames per task (default 24)")
    frames = parser.add_mutually_exclusive_group()
    frames.add_argument("--frames", type=int, help="frames to make from 1 (overrides the scene's frames)")
    frames.add_argument("--frame-range", help="frames to make: A-B[xSTEP] from 1, e.g. 10-40x2")
    parser.add_argument("--seed", type=int, help="random seed 0..4294967295 (overrides the scene's seed)")
    parser.add_argument("--backend", default="auto", help="serial, openmp, opencl or auto (default)")
    parser.add_argument("--threads", type=int, default=1, help="threads per task for openmp (default 1)")
    parser.add_argument("--particles", action="store_true", help="also write particles/particles.NNNN.ply")
    parser.add_argument("--volumes", action="store_true", help="also write volumes/fire.NNNN.vdb (OpenVDB)")
    parser.add_argument("--no-render", action="store_true", help="write no images")
    parser.add_argument("--wedge", action="append", default=[], metavar="KEY=VALUES",
                        help="sweep a scene key: KEY=V1,V2 or KEY=A..B; several --wedge run every combination, "
                        "each into OUT/wedge_NNN/ (table in OUT/wedges.csv)")
    parser.add_argument("--retries", type=int, default=3, help="times a failed chunk is run again (default 3)")
    parser.add_argument("-q", "--quiet", action="store_true", help="no progress line")
    return parser


def _check_arguments(args: argparse.Namespace) -> FrameRange | None:
    if args.chunk < 1:
        raise FarmInputError(f"--chunk: {args.chunk} is not a positive number of frames (expected an integer >= 1)")
    if args.workers is not None and args.workers < 1:
        raise FarmInputError(f"--workers: {args.workers} is not a positive number (expected an integer >= 1)")
    if args.retries < 0:
        raise FarmInputError(f"--retries: {args.retries} is negative (expected an integer >= 0)")
    if args.frames is not None and not 1 <= args.frames <= MAX_FRAME:
        raise FarmInputError(f"--frames: {args.frames} is out of range (expected 1 to {MAX_FRAME})")
    if args.seed is not None and not 0 <= args.seed <= 0xFFFFFFFF:
        raise FarmInputError(f"--seed: {args.seed} is out of range (expected 0 to 4294967295)")
    return parse_frame_range(args.frame_range) if args.frame_range else None


def plan_shots(args: argparse.Namespace, frame_range: FrameRange | None) -> list[Shot]:
    """One shot, or one per wedge combination; every scene validated up front."""
    import dragonfire

    try:
        document = json.loads(Path(args.scene).read_text())
    except OSError as error:
        raise FarmInputError(f"{args.scene}: cannot read the scene ({error.strerror})") from None
    except ValueError as error:
        raise FarmInputError(f"{args.scene}: not JSON ({error})") from None
    if not isinstance(document, dict):
        raise FarmInputError(f"{args.scene}: a scene is a JSON object")
    wedges = [parse_wedge(text) for text in args.wedge]
    keys = [key for key, _ in wedges]
    if len(set(keys)) != len(keys):
        raise FarmInputError("--wedge: a key is swept twice (give each key one --wedge)")
    combinations = list(itertools.product(*[values for _, values in wedges])) if wedges else [()]
    out = Path(args.output)
    shots = []
    for number, values in enumerate(combinations, start=1):
        scene_document = json.loads(json.dumps(document))
        if args.seed is not None:
            scene_document["seed"] = args.seed
        if frame_range is not None:
            scene_document["frames"] = frame_range.last
        elif args.frames is not None:
            scene_document["frames"] = args.frames
        parameters = dict(zip(keys, values))
        for key, value in parameters.items():
            apply_setting(scene_document, key, value)
        scene_json = json.dumps(scene_document)
        where = f"{args.scene}" + (f" with {', '.join(f'{k}={v}' for k, v in parameters.items())}" if parameters else "")
        try:
            scene = dragonfire.Scene.from_json(scene_json)
            scene.validate()
        except dragonfire.SceneError as error:
            raise FarmInputError(f"{where}: {error}") from None
        frames = frame_range.frames() if frame_range else list(range(1, scene.frames + 1))
        shot_out = out / f"wedge_{number:03d}" if wedges else out
        shots.append(Shot(shot_out, scene_json, frames, parameters))
    return shots


def _write_wedge_table(out: Path, shots: list[Shot]) -> None:
    keys = list(shots[0].parameters)
    temporary = out / ".wedges.csv.farm-tmp"
    with open(temporary, "w", newline="") as file:
        writer = csv.writer(file)
        writer.writerow(["shot", *keys])
        for shot in shots:
            writer.writerow([shot.out.name, *[json.dumps(shot.parameters[k]) for k in keys]])
    os.replace(temporary, out / "wedges.csv")


class _Stopped(Exception):
    def __init__(self, signal_number: int):
        super().__init__(signal.Signals(signal_number).name)
        self.signal_number = signal_number


def _stop(signal_number: int, _frame) -> None:
    raise _Stopped(signal_number)


def main(argv: Optional[Sequence[str]] = None, prog: str = "python -m dragonfire.farm") -> int:
    """The command line; `dragonfire farm` calls it with its own name as prog."""
    args = _parser(prog).parse_args(argv)
    signal.signal(signal.SIGTERM, _stop)
    signal.signal(signal.SIGINT, _stop)
    try:
        frame_range = _check_arguments(args)
        shots = plan_shots(args, frame_range)
    except FarmInputError as error:
        print(f"dragonfire.farm: error: {error}", file=sys.stderr)
        return EXIT_INVALID_INPUT
    settings = RenderSettings(args.backend, args.threads, not args.no_render, args.particles, args.volumes)
    workers = args.workers or os.cpu_count() or 1
    out = Path(args.output)
    try:
        with _locked(out):
            for shot in shots:
                # As simulate: stats.jsonl starts afresh; frames already there are replaced.
                shot.out.mkdir(parents=True, exist_ok=True)
                shutil.rmtree(shot.out / STAGING, ignore_errors=True)
                _write_stats(shot)
            if len(shots) > 1:
                _write_wedge_table(out, shots)
            passes = SkeletonPasses(shots, settings, args.chunk)
            client, cluster = _start_client(args.scheduler, workers, args.quiet)
            try:
                run_shots(shots, passes, settings, args.chunk, client, args.retries, args.quiet)
            finally:
                client.close()
                if cluster is not None:
                    cluster.close()
            for shot in shots:
                shutil.rmtree(shot.out / STAGING, ignore_errors=True)
    except FarmInputError as error:
        print(f"dragonfire.farm: error: {error}", file=sys.stderr)
        return EXIT_INVALID_INPUT
    except _Stopped as stopped:
        print(f"dragonfire.farm: stopped by {stopped}; {out} holds the complete chunks so far", file=sys.stderr)
        return 128 + stopped.signal_number
    except Exception as error:  # a chunk that failed every retry, an unreachable scheduler, ...
        print(f"dragonfire.farm: error: {type(error).__name__}: {error}", file=sys.stderr)
        return EXIT_RUNTIME_FAILURE
    if not args.quiet:
        frames = sum(len(shot.frames) for shot in shots)
        print(f"{frames} frames of {len(shots)} shot{'s' if len(shots) > 1 else ''} written to {out}")
    return EXIT_SUCCESS


if __name__ == "__main__":
    sys.exit(main())

"""Backends agree, and step()/render() let other Python threads run."""

from __future__ import annotations

import sys
import threading

import numpy as np
import pytest

import dragonfire


def particles_after(scene: dragonfire.Scene, frames: int, **options) -> dict[str, np.ndarray]:
    sim = dragonfire.Simulation(scene, **options)
    for _ in range(frames):
        sim.step()
    return sim.fire_particles()


@pytest.mark.skipif("openmp" not in dragonfire.backends(), reason="the OpenMP backend is not compiled in")
def test_serial_and_openmp_particles_are_equal(small_scene):
    scene = dragonfire.Scene.from_dict(small_scene)
    serial = particles_after(scene, 5, backend="serial")
    openmp = particles_after(scene, 5, backend="openmp", threads=2)
    assert len(serial["x"]) > 0
    for name, array in serial.items():
        assert np.array_equal(array, openmp[name]), name


def test_step_and_render_release_the_gil(small_scene):
    # Heavy enough that one step takes far longer than a thread switch.
    small_scene["fire"]["particles_per_segment"] = 20000
    small_scene["render"]["width"], small_scene["render"]["height"] = 320, 240
    sim = dragonfire.Simulation(dragonfire.Scene.from_dict(small_scene), backend="serial")
    for _ in range(3):
        sim.step()
    # A long switch interval: a thread holding the GIL is not preempted while
    # in C++, so the counter can advance during a call only if the call
    # releases the GIL.
    old = sys.getswitchinterval()
    sys.setswitchinterval(0.2)
    stop = threading.Event()
    ticks = 0

    def count():
        nonlocal ticks
        while not stop.is_set():
            ticks += 1

    counter = threading.Thread(target=count)
    counter.start()
    try:
        advanced = {}
        for name in ("step", "render"):
            call = getattr(sim, name)
            before = ticks
            call()
            advanced[name] = ticks - before
    finally:
        stop.set()
        counter.join()
        sys.setswitchinterval(old)
    assert all(n > 1000 for n in advanced.values()), advanced


def test_overlapping_calls_on_one_simulation_are_refused(small_scene):
    small_scene["fire"]["particles_per_segment"] = 20000
    sim = dragonfire.Simulation(dragonfire.Scene.from_dict(small_scene), backend="serial")
    for _ in range(3):
        sim.step()
    started = threading.Event()
    errors = []

    def step_many():
        started.set()
        for _ in range(3):
            sim.step()

    worker = threading.Thread(target=step_many)
    worker.start()
    started.wait()
    while worker.is_alive():
        try:
            sim.fire_particles()
        except RuntimeError as error:
            errors.append(str(error))
            break
    worker.join()
    assert errors and "another thread" in errors[0]
    assert sim.frame == 6


def test_two_simulations_on_two_threads_give_the_bits_of_one_alone(small_scene):
    scene = dragonfire.Scene.from_dict(small_scene)
    alone = particles_after(scene, 5, backend="serial")
    results: list[dict[str, np.ndarray]] = [{}, {}]

    def run(i: int) -> None:
        results[i] = particles_after(scene, 5, backend="serial")

    threads = [threading.Thread(target=run, args=(i,)) for i in range(2)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    for result in results:
        for name, array in alone.items():
            assert np.array_equal(result[name], array), name

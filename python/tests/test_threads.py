"""The GIL is released while rendering: two Python threads render in parallel and
get the images a single thread gets."""

from __future__ import annotations

import threading

import numpy as np

import polyshade
from polyshade import _native


def test_two_threads_render_the_same_images():
    mesh = polyshade.Mesh.generate("uv_sphere", slices=48, stacks=24)
    serial = [polyshade.render(mesh, size=(200, 150), shading=s) for s in ("phong", "gouraud")]
    results = [None, None]

    def work(i: int, shading: str) -> None:
        results[i] = polyshade.render(mesh, size=(200, 150), shading=shading)

    threads = [threading.Thread(target=work, args=(i, s)) for i, s in enumerate(("phong", "gouraud"))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert all(np.array_equal(a, b) for a, b in zip(results, serial))


def test_python_runs_while_rust_renders(monkeypatch):
    # a counter thread counts while the native render runs: with the GIL held
    # throughout the call no Python bytecode could run, so the count could not move
    counter = [0]
    stop = threading.Event()

    def count() -> None:
        while not stop.is_set():
            counter[0] += 1

    during = []
    real = _native.render_state

    def wrapped(*args, **kwargs):
        before = counter[0]
        out = real(*args, **kwargs)
        during.append(counter[0] - before)
        return out

    monkeypatch.setattr(_native, "render_state", wrapped)
    t = threading.Thread(target=count)
    t.start()
    try:
        mesh = polyshade.Mesh.generate("uv_sphere", slices=64, stacks=32)
        polyshade.render(mesh, size=(1024, 1024), aa=3)
    finally:
        stop.set()
        t.join()
    assert during and during[0] > 0

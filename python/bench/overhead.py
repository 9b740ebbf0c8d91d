"""The cost of going through Python: a mesh given as numpy arrays rendered with
polyshade.render against the same render in Rust alone (the state resolved once,
then only `render_supersampled`), at 640x480 with the default aa 2.

    python python/bench/overhead.py [MESH] [--frames N] [--threads N]

MESH defaults to the Stanford bunny of /work/shared/meshes (69,451 triangles). Not a
test: it prints timings (medians), which depend on the machine.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

import polyshade
from polyshade import _native, _scene


def median_ms(samples):
    return statistics.median(samples) * 1e3


def min_ms(samples):
    return min(samples) * 1e3


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("mesh", nargs="?", default="/work/shared/meshes/stanford-bunny.obj")
    ap.add_argument("--frames", type=int, default=30)
    ap.add_argument("--size", default="640x480")
    ap.add_argument("--threads", type=int, default=None, help="render threads (default: one per core)")
    args = ap.parse_args()
    w, h = (int(x) for x in args.size.split("x"))

    loaded = polyshade.Mesh.load(args.mesh)
    v = np.ascontiguousarray(loaded.vertices, dtype=np.float32)
    f = np.ascontiguousarray(loaded.faces, dtype=np.int64)
    n = np.ascontiguousarray(loaded.normals, dtype=np.float32)
    print(f"mesh: {args.mesh}: {len(v)} vertices, {len(f)} triangles; {w}x{h}, aa 2")

    # the Rust side: the same state, resolved once, rendered `frames` times
    mesh = polyshade.Mesh(v, f, n)
    scene, bare = _scene._bare_state(mesh, (w, h), None, None, None, None, None, None, None)
    text, meshes = _scene._write(scene, {})
    _native.time_render(text, meshes, bare=bare, frames=3, threads=args.threads)  # warm up
    pairs = _native.time_render(text, meshes, bare=bare, frames=args.frames, threads=args.threads)
    render_only = [render for _, render in pairs]
    framing = [resolve for resolve, _ in pairs]
    # the same render in Rust: framing the bare mesh (camera, lights) and rendering,
    # what a Rust program rendering this mesh does
    rust = [a + b for a, b in pairs]

    def python(arrays):
        polyshade.render(arrays, size=(w, h), threads=args.threads)  # warm up
        times = []
        for _ in range(args.frames):
            t = time.perf_counter()
            polyshade.render(arrays, size=(w, h), threads=args.threads)
            times.append(time.perf_counter() - t)
        return times

    with_normals = python((v, f, n))
    without_normals = python((v, f))
    prepared = python(mesh)
    r, rmin = median_ms(rust), min_ms(rust)
    print(f"{'':40s} median    min   (of {args.frames}; overhead against Rust's)")
    print(f"{'rust: framing':40s}{median_ms(framing):7.2f} {min_ms(framing):7.2f} ms")
    print(f"{'rust: render_supersampled':40s}{median_ms(render_only):7.2f} {min_ms(render_only):7.2f} ms")
    print(f"{'rust: both (the baseline)':40s}{r:7.2f} {rmin:7.2f} ms")
    for label, t in [
        ("python render(Mesh)", prepared),
        ("python render((v, f, normals))", with_normals),
        ("python render((v, f)), normals computed", without_normals),
    ]:
        m, mn = median_ms(t), min_ms(t)
        print(f"{label:40s}{m:7.2f} {mn:7.2f} ms  overhead {m - r:+.2f} / {mn - rmin:+.2f} ms")
    fixed_cost(v, f, n, max(args.frames, 50), args.threads)


def fixed_cost(v, f, n, frames: int, threads) -> None:
    """The per-call cost of Python without the frame: the same mesh at 1 x 1, aa 1,
    where the render is the vertex stage alone, through Python and in Rust (minima:
    on a loaded machine the medians drown a millisecond)."""
    mesh = polyshade.Mesh(v, f, n)
    scene, bare = _scene._bare_state(mesh, (1, 1), None, None, None, None, None, None, None)
    text, meshes = _scene._write(scene, {})
    pairs = _native.time_render(text, meshes, bare=bare, aa=1, frames=frames, threads=threads)
    rust = [a + b for a, b in pairs]
    out = {}
    for label, arrays in [("render(Mesh)", mesh), ("render((v, f, normals))", (v, f, n))]:
        times = []
        for _ in range(frames):
            t = time.perf_counter()
            polyshade.render(arrays, size=(1, 1), aa=1, threads=threads)
            times.append(time.perf_counter() - t)
        out[label] = times
    r = min_ms(rust)
    print(f"at 1x1, aa 1 (min of {frames}): rust (framing + render) {r:.3f} ms", end="")
    for label, times in out.items():
        print(f"; python {label} {min_ms(times):.3f} ms (+{min_ms(times) - r:.3f})", end="")
    print()


if __name__ == "__main__":
    main()

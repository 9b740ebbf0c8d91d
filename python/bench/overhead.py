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
    rust = _native.time_render(text, meshes, bare=bare, frames=args.frames, threads=args.threads)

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
    print(f"{'rust render_supersampled':40s}{r:7.2f} {rmin:7.2f} ms")
    for label, t in [
        ("python render(Mesh)", prepared),
        ("python render((v, f, normals))", with_normals),
        ("python render((v, f)), normals computed", without_normals),
    ]:
        m, mn = median_ms(t), min_ms(t)
        print(f"{label:40s}{m:7.2f} {mn:7.2f} ms  overhead {m - r:+.2f} / {mn - rmin:+.2f} ms")


if __name__ == "__main__":
    main()

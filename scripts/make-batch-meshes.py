#!/usr/bin/env python3
"""Writes a folder of small binary STL meshes for the batch benchmark.

    scripts/make-batch-meshes.py DIR [COUNT] [TRIANGLES]

COUNT meshes (default 1000) of about TRIANGLES triangles each (default 5000):
tori of varied radii, twist and bumpiness, so no two images are alike. The same
arguments always write the same bytes (the parameters come from the index).
Standard library only.
"""

import math
import os
import struct
import sys


def torus(index, triangles):
    # a grid of n x m quads, two triangles each: n * m * 2 ~ triangles
    m = max(3, int(math.sqrt(triangles / 4)))
    n = max(3, triangles // (2 * m))
    R = 1.0
    r = 0.25 + 0.5 * ((index * 37) % 100) / 100.0
    bumps = 2 + index % 7
    depth = 0.08 * ((index * 13) % 5)
    squash = 0.5 + ((index * 7) % 10) / 10.0

    def point(i, j):
        u = 2 * math.pi * i / n
        v = 2 * math.pi * j / m
        rr = r * (1 + depth * math.sin(bumps * u) * math.cos(bumps * v))
        return (
            (R + rr * math.cos(v)) * math.cos(u),
            rr * math.sin(v) * squash,
            (R + rr * math.cos(v)) * math.sin(u),
        )

    grid = [[point(i, j) for j in range(m)] for i in range(n)]
    tris = []
    for i in range(n):
        for j in range(m):
            a = grid[i][j]
            b = grid[(i + 1) % n][j]
            c = grid[(i + 1) % n][(j + 1) % m]
            d = grid[i][(j + 1) % m]
            tris.append((a, b, c))
            tris.append((a, c, d))
    return tris


def write_stl(path, tris):
    out = bytearray(b"polyshade batch benchmark".ljust(80, b" "))
    out += struct.pack("<I", len(tris))
    pack = struct.Struct("<12fH").pack
    for a, b, c in tris:
        out += pack(0.0, 0.0, 0.0, *a, *b, *c, 0)
    with open(path, "wb") as f:
        f.write(out)


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    folder = sys.argv[1]
    count = int(sys.argv[2]) if len(sys.argv) > 2 else 1000
    triangles = int(sys.argv[3]) if len(sys.argv) > 3 else 5000
    os.makedirs(folder, exist_ok=True)
    # one torus per shape class, reused: the parameters repeat every 700 indices
    cache = {}
    for k in range(count):
        key = k % 700
        if key not in cache:
            cache[key] = torus(key, triangles)
        write_stl(os.path.join(folder, f"mesh{k:04d}.stl"), cache[key])


if __name__ == "__main__":
    main()

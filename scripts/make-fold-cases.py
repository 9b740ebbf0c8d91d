#!/usr/bin/env python3
"""Writes the conformance cases of silhouette folds and intersecting faces.

Where a front and a back face share an edge and overlap on screen (a fold), or two
faces cross, the face kept at the pixel centres next to the edge or the crossing
depends on the depth arithmetic to the last bit: llvmpipe takes depth from the
plane through the exact float window positions, not the snapped ones. These cases
put many such pixels inside the image, with faces of very different colours on
either side (two-sided lighting with a distinct back material, or facets lit from
different directions), so a renderer that keeps the other face there fails them.

Such pixels are rare (a pixel centre within 1/512 pixel of a fold edge, or next to
a crossing): these scenes were chosen from candidates as ones where depth from the
snapped positions loses several pixels by 27 to 173 levels and llvmpipe's own plane
arithmetic matches Mesa exactly. Shallower crossings (two quads at 0.5 to 6 degrees)
were left out: there a few pixels are within a float rounding of the vertex
transform, which this renderer does not reproduce bit for bit.

Run from the repository root; it writes tests/data/conformance/meshes/fold_*.obj,
cross_*.obj and the cases. Then render the expected images with Mesa:

    for c in fold_screen_flat fold_screen_phong cross_icospheres_flat \\
             cross_icospheres_gouraud; do
        python3 CONFORMANCE/tools/glref.py tests/data/conformance/cases/$c.json \\
            -o tests/data/conformance/expected/$c.png
    done

(CONFORMANCE is the shared suite with glref.py; the meshes use only `v`, `vn` and
`f a//n`, and the cases only the documented format.)
"""
import json
import math
import os

import numpy as np

SUITE = os.environ.get("SUITE", "tests/data/conformance")


def fmt(a):
    return " ".join("%.9g" % float(x) for x in np.asarray(a, dtype=np.float32))


def write_obj(name, positions, normals, faces, comment):
    """faces: (position index, normal index) triples, 0-based."""
    lines = ["# " + comment]
    lines += ["v " + fmt(p) for p in positions]
    lines += ["vn " + fmt(n) for n in normals]
    for f in faces:
        lines.append("f " + " ".join("%d//%d" % (p + 1, n + 1) for p, n in f))
    with open(os.path.join(SUITE, "meshes", name), "w") as fh:
        fh.write("\n".join(lines) + "\n")


def faceted(positions, tris):
    """One normal per triangle, normalize(cross(p1 - p0, p2 - p0)) in float64."""
    normals, faces = [], []
    for k, (a, b, c) in enumerate(tris):
        n = np.cross(positions[b] - positions[a], positions[c] - positions[a])
        normals.append(n / np.linalg.norm(n))
        faces.append([(a, k), (b, k), (c, k)])
    return normals, faces


def accordion(panels, rows, width=2.8, depth=0.45):
    """A strip folded back and forth like a folding screen: its profile zigzags
    between z = 0 and z = `depth` while x steps across `width`, `rows` quads a
    panel, y in [-1, 1]. Seen from far to the side, every other panel faces away,
    and each fold is a silhouette edge shared by a front and a back face."""
    step = width / panels
    cols = [(-width / 2 + step * k, depth * (k % 2)) for k in range(panels + 1)]
    positions = []
    for (x, z) in cols:
        for r in range(rows + 1):
            positions.append(np.array([x, -1.0 + 2.0 * r / rows, z], dtype=np.float64))
    positions = np.array(positions)
    tris = []
    at = lambda c, r: c * (rows + 1) + r
    for c in range(panels):
        for r in range(rows):
            a, b, cc, d = at(c, r), at(c + 1, r), at(c + 1, r + 1), at(c, r + 1)
            tris += [(a, b, cc), (a, cc, d)]
    return positions, tris


def icosphere(k):
    """The suite's icosphere (README, "Procedural meshes"): positions, triangles."""
    t = (1 + math.sqrt(5)) / 2
    v = [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t), (0, -1, -t),
         (0, 1, -t), (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]
    pos = [np.array(p, dtype=np.float64) / np.linalg.norm(p) for p in v]
    faces = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4),
             (11, 10, 2), (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8),
             (3, 8, 9), (4, 9, 5), (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)]
    for _ in range(k):
        mid = {}

        def m(a, b):
            key = (min(a, b), max(a, b))
            if key not in mid:
                s = pos[a] + pos[b]
                pos.append(s / np.linalg.norm(s))
                mid[key] = len(pos) - 1
            return mid[key]
        new = []
        for (a, b, c) in faces:
            ab, bc, ca = m(a, b), m(b, c), m(c, a)
            new += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
        faces = new
    return np.array(pos), faces


def two_icospheres():
    """Two faceted icospheres (2 subdivisions), radius 1, centres 1.1 apart in x and
    0.25 in y: their surfaces cross along a closed curve in front."""
    p, f = icosphere(2)
    a = p + np.array([-0.55, -0.12, 0.0])
    b = p + np.array([0.55, 0.13, 0.05])
    positions = np.concatenate([a, b])
    tris = list(f) + [(i + len(p), j + len(p), k + len(p)) for (i, j, k) in f]
    return positions, tris


def light(position, diffuse, specular, ambient=(0, 0, 0, 1)):
    return {"position": list(position), "ambient": list(ambient), "diffuse": list(diffuse),
            "specular": list(specular), "spot_direction": [0, 0, -1], "spot_exponent": 0,
            "spot_cutoff": 180, "attenuation": [1, 0, 0]}


FRONT = {"ambient": [0.25, 0.08, 0.05, 1], "diffuse": [0.9, 0.25, 0.15, 1],
         "specular": [0.5, 0.5, 0.5, 1], "emission": [0, 0, 0, 1], "shininess": 24}
BACK = {"ambient": [0.05, 0.12, 0.25, 1], "diffuse": [0.15, 0.55, 0.95, 1],
        "specular": [0.8, 0.8, 0.8, 1], "emission": [0, 0, 0, 1], "shininess": 50}


def case(name, mesh, shading, view, model, two_side, lights, size=(384, 384), back=True,
         projection=None, local_viewer=False):
    c = {
        "name": name,
        "size": list(size),
        "clear_color": [0, 0, 0, 0],
        "mesh": mesh,
        "projection": projection or {"perspective": {"fovy_deg": 38, "near": 0.5, "far": 20}},
        "view": view,
        "model": model,
        "shading": shading,
        "normalize": True,
        "cull": "none",
        "light_model": {"ambient": [0.15, 0.15, 0.15, 1], "local_viewer": local_viewer,
                        "two_side": two_side, "separate_specular": False},
        "material": FRONT,
    }
    if back:
        c["back_material"] = BACK
    c["lights"] = lights
    with open(os.path.join(SUITE, "cases", name + ".json"), "w") as fh:
        json.dump(c, fh, indent=2)
        fh.write("\n")


def main():
    os.makedirs(os.path.join(SUITE, "meshes"), exist_ok=True)
    os.makedirs(os.path.join(SUITE, "cases"), exist_ok=True)
    dir_lights = [light((0.4, 0.7, 1.0, 0), (0.9, 0.9, 0.9, 1), (0.6, 0.6, 0.6, 1)),
                  light((-0.8, -0.2, 0.5, 0), (0.35, 0.35, 0.35, 1), (0.2, 0.2, 0.2, 1))]

    # a folding screen of 24 panels seen from far to the side: 23 folds, each a
    # front and a back face sharing an edge, the back one lit blue under two-sided
    # lighting, the front one red
    p, t = accordion(24, 4, 2.8, 0.12)
    n, f = faceted(p, t)
    write_obj("fold_screen_24x4.obj", p, n, f,
              "a folding screen of 24 panels of 4 quads: scripts/make-fold-cases.py")
    for shading in ("flat", "phong"):
        case("fold_screen_" + shading, "meshes/fold_screen_24x4.obj", shading,
             {"eye": [3.8, 0.2, 2.0], "center": [0, 0, 0.05], "up": [0, 1, 0]},
             [{"rotate": [4, 1, 0, 0]}, {"scale": [0.9, 0.9, 0.9]}], True, dir_lights,
             size=(768, 768))

    # two faceted icospheres crossing: a closed curve of intersecting faces
    p, t = two_icospheres()
    n, f = faceted(p, t)
    write_obj("cross_icospheres_2.obj", p, n, f,
              "two interpenetrating faceted icospheres: scripts/make-fold-cases.py")
    for shading in ("flat", "gouraud"):
        case("cross_icospheres_" + shading, "meshes/cross_icospheres_2.obj", shading,
             {"eye": [0.3, 0.5, 4.6], "center": [0, 0, 0], "up": [0, 1, 0]},
             [{"rotate": [21, 0, 1, 0]}], False, dir_lights, size=(1024, 1024), back=False)


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Render a vertex-colored conformance case with Mesa (llvmpipe through OSMesa).

  scripts/glref-color.py CASE.json -o OUT.png [--tools DIR]
  scripts/glref-color.py --color-obj IN.obj OUT.obj     add colors to a suite OBJ

The suite's glref.py (tools/glref.py of the conformance suite, found with --tools,
$POLYSHADE_GLREF_TOOLS or ../shared/conformance/tools beside the repository) renders
every case but keeps GL_COLOR_MATERIAL off. This wrapper renders the cases that set
`"color_material": true` (otherwise the same format): their OBJ gives each position a
color, `v x y z r g b`, which is sent with glColorPointer, and

    glColorMaterial(GL_FRONT_AND_BACK, GL_AMBIENT_AND_DIFFUSE)
    glEnable(GL_COLOR_MATERIAL)

makes it the ambient and diffuse color of both materials at that vertex (`gouraud`,
`flat`). For `phong`, the suite's GLSL program, whose material comes from uniforms,
is changed in two lines: the vertex shader passes gl_Color on as a varying
(interpolated perspective-correctly), and the fragment shader takes it as the
ambient and diffuse color of whichever material it lights with. Everything else
(state, matrices, lights, validation, the rest of the shaders) is glref.py's.

--color-obj rewrites a suite OBJ with `v x y z r g b` where the color is the position
mapped from [-1, 1] to [0, 1] per axis (0.5 + 0.5 p, 9 significant digits), for
making a colored mesh from a suite mesh.
"""
import argparse
import ctypes
import json
import os
import sys

import numpy as np


def tools_dir(arg):
    if arg:
        return arg
    env = os.environ.get("POLYSHADE_GLREF_TOOLS")
    if env:
        return env
    here = os.path.dirname(os.path.abspath(__file__))
    for up in ("..", "../..", "../../.."):
        d = os.path.normpath(os.path.join(here, up, "shared", "conformance", "tools"))
        if os.path.isfile(os.path.join(d, "glref.py")):
            return d
    sys.exit("glref-color: cannot find glref.py: give --tools DIR or set POLYSHADE_GLREF_TOOLS")


def parse_colored_obj(path, glref):
    """The suite's OBJ subset with `v x y z r g b` on every position: (P, N, F, C)."""
    vs, cs, vns, fs = [], [], [], []
    with open(path) as fh:
        for lineno, line in enumerate(fh, 1):
            s = line.strip()
            if not s or s.startswith("#"):
                continue
            parts = s.split()
            tag = parts[0]
            if tag == "v" and len(parts) == 7:
                vs.append([float(x) for x in parts[1:4]])
                cs.append([float(x) for x in parts[4:7]])
            elif tag == "vn" and len(parts) == 4:
                vns.append([float(x) for x in parts[1:]])
            elif tag == "f" and len(parts) == 4:
                corner = []
                for p in parts[1:]:
                    a, sep, b = p.partition("//")
                    if not sep:
                        raise glref.CaseError(f"mesh {path}:{lineno}: face corner {p!r} is not v//vn")
                    corner.append((int(a) - 1, int(b) - 1))
                fs.append(corner)
            else:
                raise glref.CaseError(f"mesh {path}:{lineno}: expected 'v x y z r g b', 'vn', 'f'")
    if len(cs) != len(vs) or not fs:
        raise glref.CaseError(f"mesh {path}: every position needs a color, and faces")
    return (np.array(vs, np.float64), np.array(vns, np.float64), np.array(fs, np.int64),
            np.array(cs, np.float64))


def expand_colored(mesh, glref):
    """glref.expand_mesh, each vertex with its position's color (float32 RGBA)."""
    P, N, F, C = mesh
    pos, nrm, idx = glref.expand_mesh((P, N, F))
    # the vertex of each corner, and the position it came from
    corners = F.reshape(-1, 2)[:, 0]
    col = np.zeros((len(pos), 4), np.float32)
    col[idx, :3] = np.asarray(C, np.float32)[corners]
    col[:, 3] = 1.0
    return pos, nrm, idx, np.ascontiguousarray(col)


def render(case_path, out, glref):
    with open(case_path) as fh:
        raw = json.load(fh)
    if raw.pop("color_material", False) is not True:
        raise glref.CaseError(f"{case_path}: not a color_material case (use glref.py)")
    case = glref.validate_case(raw)
    if case["shading"] == "phong":
        patch_shaders(glref)
    if isinstance(case["mesh"], dict):
        raise glref.CaseError(f"{case_path}: the mesh must be an OBJ with colors")
    mesh = parse_colored_obj(os.path.join(glref.suite_root(case_path), case["mesh"]), glref)
    pos, nrm, idx, col = expand_colored(mesh, glref)

    class ColorRenderer(glref.Renderer):
        def _setup_state(self):
            super()._setup_state()
            GL = self.GL
            GL.glColorMaterial(GL.GL_FRONT_AND_BACK, GL.GL_AMBIENT_AND_DIFFUSE)
            GL.glEnable(GL.GL_COLOR_MATERIAL)

        def _upload(self, pos, nrm, idx):
            GL = self.GL
            inter = np.ascontiguousarray(np.concatenate([pos, nrm, col], axis=1).astype(np.float32))
            self.vbo, self.ibo = GL.glGenBuffers(2)
            GL.glBindBuffer(GL.GL_ARRAY_BUFFER, self.vbo)
            GL.glBufferData(GL.GL_ARRAY_BUFFER, inter.nbytes, inter, GL.GL_STATIC_DRAW)
            GL.glBindBuffer(GL.GL_ELEMENT_ARRAY_BUFFER, self.ibo)
            GL.glBufferData(GL.GL_ELEMENT_ARRAY_BUFFER, idx.nbytes, idx, GL.GL_STATIC_DRAW)
            GL.glEnableClientState(GL.GL_VERTEX_ARRAY)
            GL.glEnableClientState(GL.GL_NORMAL_ARRAY)
            GL.glEnableClientState(GL.GL_COLOR_ARRAY)
            GL.glVertexPointer(3, GL.GL_FLOAT, 40, ctypes.c_void_p(0))
            GL.glNormalPointer(GL.GL_FLOAT, 40, ctypes.c_void_p(12))
            GL.glColorPointer(4, GL.GL_FLOAT, 40, ctypes.c_void_p(24))
            self.nindices = len(idx)

    r = ColorRenderer(case, (pos, nrm, idx))
    try:
        r.draw()
        glref.write_png(out, r.image())
    finally:
        r.close()


def patch_shaders(glref):
    """glref's Phong program with the interpolated vertex color as ambient and diffuse."""
    def sub(src, old, new):
        if src.count(old) != 1:
            sys.exit(f"glref-color: glref.py's shader changed: {old!r} not found once")
        return src.replace(old, new)
    vs = sub(glref.VERTEX_SHADER, "varying vec3 v_nrm;", "varying vec3 v_nrm;\nvarying vec4 v_col;")
    glref.VERTEX_SHADER = sub(vs, "    gl_Position = ftransform();",
                              "    v_col = gl_Color;\n    gl_Position = ftransform();")
    fs = sub(glref.FRAGMENT_SHADER, "varying vec3 v_nrm;", "varying vec3 v_nrm;\nvarying vec4 v_col;")
    glref.FRAGMENT_SHADER = sub(fs, "#if LOCAL_VIEWER\n    vec3 Ve",
                                "    a = v_col; d = v_col;   // GL_AMBIENT_AND_DIFFUSE\n#if LOCAL_VIEWER\n    vec3 Ve")


def color_obj(src, dst):
    lines = []
    with open(src) as fh:
        for line in fh:
            parts = line.split()
            if parts and parts[0] == "v":
                p = [float(x) for x in parts[1:4]]
                c = [min(1.0, max(0.0, 0.5 + 0.5 * x)) for x in p]
                line = "v " + " ".join(parts[1:4]) + " " + " ".join(f"{x:.9g}" for x in c) + "\n"
            lines.append(line)
    with open(dst, "w") as fh:
        fh.writelines(lines)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("case", nargs="?")
    ap.add_argument("-o", "--output")
    ap.add_argument("--tools", help="the directory of the suite's glref.py")
    ap.add_argument("--color-obj", nargs=2, metavar=("IN", "OUT"))
    a = ap.parse_args()
    if a.color_obj:
        color_obj(*a.color_obj)
        return 0
    if not (a.case and a.output):
        ap.error("give CASE.json -o OUT.png, or --color-obj IN OUT")
    sys.path.insert(0, tools_dir(a.tools))
    import glref  # noqa: E402 (sets PYOPENGL_PLATFORM=osmesa before OpenGL is imported)
    try:
        render(a.case, a.output, glref)
    except glref.CaseError as e:
        print(f"glref-color: error: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())

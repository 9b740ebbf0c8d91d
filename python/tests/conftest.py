"""Shared fixtures: the `polyshade` command (built from this repository when it is not
there yet), the repository root, and small meshes written here (tests never use the
real meshes of /work/shared/meshes)."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def root() -> Path:
    return ROOT


@pytest.fixture(scope="session")
def cli() -> Path:
    """target/release/polyshade (or $POLYSHADE_BIN), built with cargo if missing."""
    env = os.environ.get("POLYSHADE_BIN")
    path = Path(env) if env else ROOT / "target" / "release" / "polyshade"
    if not path.exists():
        subprocess.run(
            ["cargo", "build", "--release", "-p", "polyshade-cli"], cwd=ROOT, check=True
        )
    assert path.exists(), f"no polyshade binary at {path}"
    return path


def run_cli(cli: Path, *args: str, cwd: Path | None = None) -> subprocess.CompletedProcess:
    return subprocess.run(
        [str(cli), *args], cwd=cwd, capture_output=True, text=True, check=False
    )


def torus_arrays(major: int = 24, minor: int = 12):
    """A torus as (vertices, faces) arrays, without normals (the renderer computes
    them as for a file without normals)."""
    u = np.linspace(0, 2 * np.pi, major, endpoint=False)
    v = np.linspace(0, 2 * np.pi, minor, endpoint=False)
    uu, vv = np.meshgrid(u, v, indexing="ij")
    r, a = 1.0, 0.35
    x = (r + a * np.cos(vv)) * np.cos(uu)
    z = (r + a * np.cos(vv)) * np.sin(uu)
    y = a * np.sin(vv)
    vertices = np.stack([x, y, z], -1).reshape(-1, 3).astype(np.float32)
    faces = []
    for i in range(major):
        for j in range(minor):
            p = i * minor + j
            q = ((i + 1) % major) * minor + j
            pn = i * minor + (j + 1) % minor
            qn = ((i + 1) % major) * minor + (j + 1) % minor
            faces.append([p, pn, q])
            faces.append([q, pn, qn])
    return vertices, np.array(faces, dtype=np.int64)


def write_obj(path: Path, vertices, faces, colors=None) -> None:
    """An OBJ whose numbers read back as the same float32 values."""
    lines = []
    for i, v in enumerate(np.asarray(vertices, dtype=np.float32)):
        xyz = " ".join(repr(float(c)) for c in v)
        if colors is not None:
            xyz += " " + " ".join(repr(float(c)) for c in np.asarray(colors, dtype=np.float32)[i][:3])
        lines.append(f"v {xyz}")
    for f in np.asarray(faces):
        lines.append("f " + " ".join(str(int(i) + 1) for i in f))
    path.write_text("\n".join(lines) + "\n")


@pytest.fixture()
def torus_obj(tmp_path: Path) -> Path:
    v, f = torus_arrays()
    p = tmp_path / "torus.obj"
    write_obj(p, v, f)
    return p

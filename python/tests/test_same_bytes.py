"""A render through Python is `polyshade render` of the same state, byte for byte:
bare meshes with the command line's defaults and options, scene files (the examples,
and states written by Scene.save), conformance cases and figures."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import polyshade
from conftest import run_cli, torus_arrays, write_obj


def cli_png(cli: Path, tmp_path: Path, *args: str) -> bytes:
    out = tmp_path / "cli.png"
    r = run_cli(cli, *args, "-o", str(out))
    assert r.returncode == 0, r.stderr
    return out.read_bytes()


def test_bare_mesh_defaults(cli, tmp_path, torus_obj):
    # the command line's defaults for a bare mesh: framed from the orbit, creased
    # normals, two-sided lighting, the clay material, two lights, Phong, aa 2
    expected = cli_png(cli, tmp_path, "render", str(torus_obj), "--size", "160x120")
    img = polyshade.render(str(torus_obj), size=(160, 120))
    assert img.to_png() == expected
    # the same mesh as arrays (the OBJ's numbers read back as the same float32)
    v, f = torus_arrays()
    assert polyshade.render((v, f), size=(160, 120)).to_png() == expected


def test_bare_mesh_default_size(cli, tmp_path, torus_obj):
    expected = cli_png(cli, tmp_path, "render", str(torus_obj))
    assert polyshade.render(torus_obj).to_png() == expected


@pytest.mark.parametrize(
    "args,kwargs",
    [
        (["--shading", "gouraud"], {"shading": "gouraud"}),
        (["--shading", "flat-gl"], {"shading": "flat_gl"}),
        (["--specular", "phong"], {"specular": "phong"}),
        (["--material", "gold"], {"material": "gold"}),
        (["--background", "1,1,1"], {"background": (1, 1, 1)}),
        (["--aa", "3"], {"aa": 3}),
        (["--aa", "1", "--azimuth", "100", "--elevation", "-10"],
         {"aa": 1, "camera": polyshade.Orbit(azimuth=100, elevation=-10)}),
    ],
)
def test_bare_mesh_options(cli, tmp_path, torus_obj, args, kwargs):
    expected = cli_png(cli, tmp_path, "render", str(torus_obj), "--size", "120x90", *args)
    assert polyshade.render(torus_obj, size=(120, 90), **kwargs).to_png() == expected


def test_vertex_colors(cli, tmp_path):
    v, f = torus_arrays()
    colors = np.abs(v) / np.abs(v).max()
    path = tmp_path / "colored.obj"
    write_obj(path, v, f, colors)
    expected = cli_png(cli, tmp_path, "render", str(path), "--size", "100x80")
    assert polyshade.render(path, size=(100, 80)).to_png() == expected


@pytest.mark.parametrize(
    "name", ["preset_spheres", "spotlight", "ortho_gouraud", "optics", "brushed"]
)
def test_example_scenes(cli, tmp_path, root, name):
    path = root / "examples" / "scenes" / f"{name}.toml"
    expected = cli_png(cli, tmp_path, "render", str(path), "--size", "180x120")
    # the file itself, and the file read into a Scene and written back
    assert polyshade.render(path, size=(180, 120)).to_png() == expected
    scene = polyshade.load_scene(path)
    assert polyshade.render(scene, size=(180, 120)).to_png() == expected


def test_saved_state(cli, tmp_path, torus_obj):
    # a state built in Python, written as a scene file and rendered by the command
    scene = polyshade.Scene(
        size=(128, 96),
        background=(0.05, 0.05, 0.1, 1),
        camera=polyshade.Camera(eye=(0, 1.5, 3.5), center=(0, 0, 0), fovy=40, near=0.5, far=10),
        light_model=polyshade.LightModel(ambient=(0.1, 0.1, 0.1, 1), local_viewer=True, two_side=True),
        specular="phong",
        materials={"mine": polyshade.Material(diffuse=(0.2, 0.5, 0.8, 1), specular=(0.5, 0.5, 0.5, 1), shininess=30)},
        lights=[
            polyshade.Light.directional((1, 2, 1)),
            polyshade.Light.point((0, 2, 2), (0.3, 0.3, 0.2), attenuation=(1, 0.1, 0)),
        ],
        objects=[
            polyshade.Object(mesh=torus_obj, material="mine", shading="phong", cull="back"),
            polyshade.Object(generate={"icosphere": {"subdivisions": 2}}, material="ruby",
                             back_material=polyshade.Material.preset("chrome"),
                             transform=[polyshade.scale(0.4)], normalize=True),
        ],
    )
    path = tmp_path / "state.toml"
    scene.save(path)
    expected = cli_png(cli, tmp_path, "render", str(path))
    assert scene.render().to_png() == expected
    assert polyshade.render(path).to_png() == expected


def test_conformance_case(cli, tmp_path, root):
    cases = sorted((root / "tests" / "data" / "conformance").rglob("*.json"))
    cases = [c for c in cases if c.name != "manifest.json"][:3]
    assert cases
    for case in cases:
        expected = cli_png(cli, tmp_path, "render", str(case))
        assert polyshade.render(case).to_png() == expected, case


@pytest.mark.parametrize("kind", ["terms", "shading", "specular", "wireframe"])
def test_figures(cli, tmp_path, kind):
    expected = cli_png(cli, tmp_path, "figure", kind, "--size", "64x64", "--aa", "1")
    assert polyshade.figure(kind, size=(64, 64), aa=1).to_png() == expected


def test_figure_on_a_mesh(cli, tmp_path, torus_obj):
    expected = cli_png(cli, tmp_path, "figure", "terms", str(torus_obj), "--size", "64x48", "--aa", "1")
    assert polyshade.figure("terms", torus_obj, size=(64, 48), aa=1).to_png() == expected

"""render() on every mesh input form, the Image it returns, shading modes, scenes."""

from __future__ import annotations

import io
import struct
import zlib

import numpy as np
import pytest

import polyshade
from conftest import torus_arrays, write_obj


def decode_png(data: bytes) -> np.ndarray:
    """A minimal decoder for the 8-bit RGBA PNGs polyshade writes (no filter tricks
    needed beyond the five standard ones)."""
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    pos, idat, width = 8, b"", 0
    while pos < len(data):
        (n,) = struct.unpack(">I", data[pos : pos + 4])
        kind = data[pos + 4 : pos + 8]
        body = data[pos + 8 : pos + 8 + n]
        if kind == b"IHDR":
            width, height, depth, color = struct.unpack(">IIBB", body[:10])
            assert (depth, color) == (8, 6)
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    raw = zlib.decompress(idat)
    stride = width * 4
    rows, prev = [], bytearray(stride)
    for y in range(height):
        f = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1 : (y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - 4] if i >= 4 else 0
            b = prev[i]
            c = prev[i - 4] if i >= 4 else 0
            if f == 1:
                line[i] = (line[i] + a) & 255
            elif f == 2:
                line[i] = (line[i] + b) & 255
            elif f == 3:
                line[i] = (line[i] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                pr = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                line[i] = (line[i] + pr) & 255
        rows.append(bytes(line))
        prev = line
    return np.frombuffer(b"".join(rows), dtype=np.uint8).reshape(height, width, 4)


SIZE = (96, 64)


def test_every_mesh_form_gives_the_same_image(torus_obj):
    v, f = torus_arrays()
    from_path = polyshade.render(str(torus_obj), size=SIZE)
    from_pathlike = polyshade.render(torus_obj, size=SIZE)
    from_mesh = polyshade.render(polyshade.Mesh(v, f), size=SIZE)
    from_tuple = polyshade.render((v, f), size=SIZE)
    from_float64 = polyshade.render((v.astype(np.float64), f.astype(np.int32)), size=SIZE)

    class TrimeshLike:
        vertices = v.astype(np.float64)
        faces = f

    from_duck = polyshade.render(TrimeshLike(), size=SIZE)
    assert from_path.shape == (64, 96, 4) and from_path.dtype == np.uint8
    # something is drawn, and the background is transparent
    assert from_path[..., 3].max() == 255 and from_path[0, 0, 3] == 0
    for other in (from_pathlike, from_mesh, from_tuple, from_float64, from_duck):
        assert np.array_equal(other, from_path)


def test_normals_and_colors_are_used():
    v, f = torus_arrays()
    plain = polyshade.render((v, f), size=SIZE)
    flipped = polyshade.render((v, f, -polyshade.Mesh(v, f).normals), size=SIZE)
    assert not np.array_equal(plain, flipped)
    red = np.tile([1.0, 0.0, 0.0], (len(v), 1))
    colored = polyshade.render((v, f, None, red), size=SIZE)
    drawn = colored[..., 3] > 0
    # color_material: the vertex colors drive ambient and diffuse, so no green from them
    assert colored[drawn][:, 0].mean() > 3 * colored[drawn][:, 1].mean()
    u8 = polyshade.render((v, f, None, (red * 255).astype(np.uint8)), size=SIZE)
    assert np.array_equal(u8, colored)


def test_image_is_a_view_of_the_renderers_buffer():
    img = polyshade.render(polyshade.Mesh.generate("cube"), size=SIZE)
    assert isinstance(img, polyshade.Image) and isinstance(img, np.ndarray)
    assert img.flags.c_contiguous and not img.flags.owndata
    # the chain of views ends at the Rust buffer, not at an array numpy allocated
    base = img
    while isinstance(base, np.ndarray):
        base = base.base
    assert base is not None and not isinstance(base, (bytes, bytearray, np.ndarray))
    assert img.stats["triangles"] == 12 and img.stats["aa"] == 2
    assert (img.width, img.height) == SIZE


def test_repr_png_is_the_image():
    img = polyshade.render(polyshade.Mesh.generate("uv_sphere", slices=16, stacks=8), size=SIZE)
    png = img._repr_png_()
    assert np.array_equal(decode_png(png), img)
    assert img[..., 0]._repr_png_() is None  # not an RGBA image any more


def test_save_writes_the_png(tmp_path):
    img = polyshade.render(polyshade.Mesh.generate("cube"), size=SIZE)
    img.save(tmp_path / "cube.png")
    assert (tmp_path / "cube.png").read_bytes() == img.to_png()
    assert [p.name for p in tmp_path.iterdir()] == ["cube.png"]


@pytest.mark.parametrize("shading", ["flat", "flat_gl", "gouraud", "phong"])
def test_shading_modes_differ(shading):
    mesh = polyshade.Mesh.generate("uv_sphere", slices=8, stacks=4)
    img = polyshade.render(mesh, size=SIZE, shading=shading)
    others = [
        polyshade.render(mesh, size=SIZE, shading=s)
        for s in ("flat", "flat_gl", "gouraud", "phong")
        if s != shading
    ]
    assert all(not np.array_equal(img, o) for o in others)


def test_background_opaque_gives_an_opaque_image():
    img = polyshade.render(polyshade.Mesh.generate("cube"), size=SIZE, background=(1, 1, 1))
    assert (img[..., 3] == 255).all() and tuple(img[0, 0]) == (255, 255, 255, 255)


def test_material_lights_camera_light_model():
    mesh = polyshade.Mesh.generate("uv_sphere", slices=24, stacks=12)
    base = polyshade.render(mesh, size=SIZE)
    gold = polyshade.render(mesh, size=SIZE, material="gold")
    gold2 = polyshade.render(mesh, size=SIZE, material=polyshade.Material.preset("gold"))
    assert np.array_equal(gold, gold2) and not np.array_equal(gold, base)
    red = polyshade.render(mesh, size=SIZE, lights=[polyshade.Light.directional((0, 0, 1), (1, 0, 0))])
    drawn = red[..., 3] > 0
    assert red[drawn][:, 1].max() < red[drawn][:, 0].max()
    cam = polyshade.Camera(eye=(0, 0, 5), center=(0, 0, 0), fovy=30, near=1, far=10)
    framed = polyshade.render(mesh, size=SIZE, camera=cam)
    assert not np.array_equal(framed, base)
    orbit = polyshade.render(mesh, size=SIZE, camera=polyshade.Orbit(azimuth=35, elevation=25))
    assert np.array_equal(orbit, base)
    dark = polyshade.render(mesh, size=SIZE, light_model=polyshade.LightModel(ambient=(0, 0, 0, 1)))
    assert not np.array_equal(dark, base)


def test_scene_render_and_round_trip(tmp_path):
    scene = polyshade.Scene(
        size=(80, 60),
        background=(0.1, 0.1, 0.1, 1),
        camera=polyshade.Camera(eye=(3, 2, 4), center=(0, 0, 0), fovy=40, near=0.5, far=20),
        materials={"shiny": polyshade.Material.preset("jade", shininess=60)},
        lights=[
            polyshade.Light.directional((1, 1, 1)),
            polyshade.Light.spot((0, 4, 0), (0, -1, 0), cutoff=30, exponent=5, color=(0.5, 0.5, 0.6)),
        ],
        objects=[
            polyshade.Object(generate={"cube": {"divisions": 2}}, material="shiny", shading="flat",
                             transform=[polyshade.rotate(30, 0, 1, 0), polyshade.scale(0.8)]),
            polyshade.Object(generate={"plane_grid": {"n": 8}}, material="white_plastic",
                             transform=[polyshade.translate(0, -1, 0), polyshade.scale(3, 1, 3)]),
        ],
    )
    img = scene.render()
    assert img.shape == (60, 80, 4)
    path = tmp_path / "s.toml"
    scene.save(path)
    back = polyshade.load_scene(path)
    assert np.array_equal(back.render(), img)
    assert np.array_equal(polyshade.render(path), img)
    assert np.array_equal(polyshade.render(scene, size=(40, 30)).shape, (30, 40, 4))


def test_scene_file_examples_load(root):
    for p in sorted((root / "examples" / "scenes").glob("*.toml")):
        scene = polyshade.load_scene(p)
        assert scene.objects, p


def test_presets_and_defaults():
    names = polyshade.material_presets()
    assert "gold" in names and "default" in names
    gl, preset = polyshade.Material(), polyshade.Material.preset("default")
    for key in ("ambient", "diffuse", "specular", "emission"):
        # the library's values are float32
        assert np.array_equal(np.float32(getattr(gl, key)), np.float32(getattr(preset, key))), key
    assert polyshade.Material.preset("gold").shininess == pytest.approx(51.2)
    with pytest.raises(polyshade.SceneError, match="unknown material preset 'gould'"):
        polyshade.Material.preset("gould")


def test_mesh_properties(tmp_path):
    v, f = torus_arrays(8, 4)
    m = polyshade.Mesh(v, f)
    assert m.triangle_count == len(f) and m.faces.shape == f.shape
    assert m.normals.shape == m.vertices.shape
    assert np.allclose(np.linalg.norm(m.normals, axis=1), 1, atol=1e-5)
    assert m.colors is None and m.part_count == 1 and m.path is None
    p = tmp_path / "t.obj"
    write_obj(p, v, f)
    loaded = polyshade.Mesh.load(p)
    assert loaded.path == str(p) and loaded.triangle_count == len(f)
    assert "polyshade.Mesh(" in repr(loaded)


def test_figure_kinds():
    for kind in ("terms", "shading", "specular", "tessellation", "wireframe", "normals"):
        sheet = polyshade.figure(kind, size=(64, 64), aa=1)
        assert sheet.ndim == 3 and sheet.shape[2] == 4 and sheet.panels, kind
        for name, panel in sheet.panels.items():
            assert panel.label and panel.shape[2] == 4
    with pytest.raises(polyshade.SceneError, match="unknown figure kind"):
        polyshade.figure("lobes")
    on_mesh = polyshade.figure("terms", polyshade.Mesh.generate("cube"), size=(48, 48), aa=1)
    assert len(on_mesh.panels) == 4

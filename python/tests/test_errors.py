"""Bad input raises Python exceptions with the command line's messages (the
bad-input corpus through render), subclasses of ValueError or OSError; odd input
warns as the command line does."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import polyshade

tomllib = pytest.importorskip("tomllib")


def test_the_bad_input_corpus(root, monkeypatch):
    # run from the corpus with relative names, as the command line's test does, so
    # the messages name the files as they do there
    corpus = root / "tests" / "bad-input"
    monkeypatch.chdir(corpus)
    expected = tomllib.loads((corpus / "expected.toml").read_text())
    assert len(expected["files"]) > 40
    problems = []
    for name, want in expected["files"].items():
        assert want["exit"] == 1, name
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                if name.endswith(".json"):
                    polyshade.render(name)  # a case fixes its size
                else:
                    polyshade.render(name, size=(16, 16))
        except polyshade.PolyshadeError as e:
            if not isinstance(e, (ValueError, OSError)):
                problems.append(f"{name}: {type(e).__name__} is neither a ValueError nor an OSError")
            if want["stderr"] not in str(e):
                problems.append(f"{name}: message {str(e)!r} lacks {want['stderr']!r}")
        except Exception as e:  # noqa: BLE001 - any other exception is the failure
            problems.append(f"{name}: {type(e).__name__}: {e}")
        else:
            problems.append(f"{name}: rendered without an error")
    assert not problems, "\n".join(problems)


def test_odd_input_warns(root):
    corpus = root / "tests" / "odd-input"
    expected = tomllib.loads((corpus / "expected.toml").read_text())
    for name, want in expected["files"].items():
        if "--normals" in want.get("args", []) or name.endswith(".json"):
            continue  # options Python has no counterpart for; cases fix their size
        w, h = want["size"]
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            img = polyshade.render(str(corpus / name), size=(w, h))
        assert img.shape == (h, w, 4), name
        said = [str(c.message) for c in caught if issubclass(c.category, polyshade.PolyshadeWarning)]
        for piece in want.get("warnings", []):
            assert any(piece in s for s in said), (name, piece, said)


def test_missing_file_is_an_oserror(tmp_path):
    with pytest.raises(OSError, match="No such file"):
        polyshade.render(tmp_path / "none.obj")
    with pytest.raises(polyshade.FileError):
        polyshade.load_scene(tmp_path / "none.toml")
    with pytest.raises(OSError, match="is a directory"):
        polyshade.render(tmp_path / "")


def test_bad_arrays_are_value_errors():
    v = np.zeros((4, 3), np.float32)
    cases = [
        ((np.zeros((4, 2)), [[0, 1, 2]]), "vertices: expected an array of shape (n, 3)"),
        ((v, [[0, 1, 4]]), "faces[0, 2]: vertex index 4 is out of range (the mesh has 4 vertices)"),
        ((v, [[0, -1, 2]]), "faces[0, 1]: vertex index -1 is out of range"),
        ((v, [[0.0, 1.0, 2.0]]), "faces: expected integer vertex indices"),
        ((v, [[0, 1]]), "faces: expected an integer array of shape (m, 3)"),
        ((v, [[0, 1, 2]], np.zeros((3, 3))), "normals: 3 rows for 4 vertices"),
        ((v, [[0, 1, 2]], None, np.full((4, 3), 2.0)), "colors[0]: each channel must be in [0, 1]"),
        ((v, [["a", "b", "c"]]), "faces: expected integer vertex indices"),
    ]
    for args, message in cases:
        with pytest.raises(polyshade.MeshError) as e:
            polyshade.render(args)
        assert isinstance(e.value, ValueError)
        assert message in str(e.value), (args, str(e.value))
    with pytest.raises(polyshade.SceneError, match="expected a path, a polyshade.Mesh"):
        polyshade.render(42)


def test_bad_state_names_the_field():
    cube = polyshade.Object(generate={"cube": {}})
    cases = [
        (polyshade.Scene(lights=[polyshade.Light(type="spot", spot_cutoff=120)], objects=[cube]),
         "lights[0].spot_cutoff: must be in [0, 90] or exactly 180, got 120"),
        (polyshade.Scene(lights=[polyshade.Light(type="point", spot_cutoff=30)], objects=[cube]),
         "lights[0].spot_cutoff"),
        (polyshade.Scene(objects=[polyshade.Object(generate={"cube": {}}, material="gould")]),
         "objects[0].material: unknown material \"gould\""),
        (polyshade.Scene(objects=[polyshade.Object(generate={"cube": {}}, shading="smooth")]),
         "objects[0].shading"),
        (polyshade.Scene(materials={"m": polyshade.Material(shininess=200)}, objects=[cube]),
         "materials.m.shininess: must be in [0, 128], got 200"),
        (polyshade.Scene(size=(0, 10), objects=[cube]), "image.size"),
        (polyshade.Scene(objects=[polyshade.Object(generate={"uv_sphere": {"slices": 2, "stacks": 2}})]),
         "slices"),
        (polyshade.Scene(background=(float("nan"), 0, 0), objects=[cube]), "image.background"),
    ]
    for scene, message in cases:
        with pytest.raises(polyshade.SceneError) as e:
            scene.render()
        assert isinstance(e.value, ValueError)
        assert message in str(e.value), (message, str(e.value))
        # the synthetic text's lines are not the user's: no "<state>:3:5:" prefix
        assert not str(e.value).startswith("<state>")


def test_size_limits_are_render_errors():
    cube = polyshade.Mesh.generate("cube")
    with pytest.raises(polyshade.SceneError, match="size"):
        polyshade.render(cube, size=(20000, 10))
    with pytest.raises(polyshade.RenderError, match="the most that fits is aa=2"):
        polyshade.render(cube, size=(8192, 8192), aa=3)
    with pytest.raises(polyshade.RenderError, match="aa: must be at least 1"):
        polyshade.render(cube, size=(8, 8), aa=0)


def test_scene_file_errors_name_file_line_and_field(tmp_path):
    p = tmp_path / "bad.toml"
    p.write_text("[image]\nsize = [10, 10]\n\n[[lights]]\ntype = \"spot\"\nspot_cutoff = 120\n")
    for call in (polyshade.load_scene, polyshade.render):
        with pytest.raises(polyshade.SceneError) as e:
            call(p)
        assert f"{p}:6:15: lights[0].spot_cutoff: must be in [0, 90] or exactly 180, got 120" in str(e.value)

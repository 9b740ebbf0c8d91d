"""Every public name has a docstring, and the extension module's stub covers every
name the module has."""

from __future__ import annotations

import ast
import inspect
from pathlib import Path

import polyshade
from polyshade import _native, brdf, errors, optics


def public_members(obj):
    for name, member in inspect.getmembers(obj):
        if name.startswith("_"):
            continue
        yield name, member


def test_every_public_name_has_a_docstring():
    missing = []
    for module in (polyshade, optics, brdf, errors):
        assert module.__doc__, module.__name__
        for name in module.__all__:
            obj = getattr(module, name)
            if isinstance(obj, (int, float)):
                continue  # constants: documented beside them in the source
            if not (getattr(obj, "__doc__", None) or "").strip():
                missing.append(f"{module.__name__}.{name}")
            if inspect.isclass(obj) and obj.__module__.startswith("polyshade"):
                for mname, member in public_members(obj):
                    if mname in dir(OSError) or mname in dir(object):
                        continue
                    if isinstance(obj, type) and issubclass(obj, __import__("numpy").ndarray) and hasattr(
                        __import__("numpy").ndarray, mname
                    ):
                        continue  # numpy's own
                    if callable(member) or isinstance(member, property) or type(member).__name__ == "getset_descriptor":
                        if not (getattr(member, "__doc__", None) or "").strip():
                            missing.append(f"{module.__name__}.{name}.{mname}")
    assert not missing, missing


def test_the_stub_covers_the_extension():
    stub = Path(_native.__file__).with_name("_native.pyi")
    if not stub.exists():
        stub = Path(__file__).resolve().parents[1] / "polyshade" / "_native.pyi"
    tree = ast.parse(stub.read_text())
    declared = set()
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            declared.add(node.name)
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            declared.add(node.target.id)
    names = {n for n in dir(_native) if not n.startswith("__")}
    assert names <= declared, names - declared
    mesh_stub = next(n for n in tree.body if isinstance(n, ast.ClassDef) and n.name == "Mesh")
    stub_members = {n.name for n in mesh_stub.body if isinstance(n, ast.FunctionDef)}
    real = {n for n in dir(_native.Mesh) if not n.startswith("_")}
    assert real <= stub_members, real - stub_members

"""The state polyshade renders, in the scene file's terms (docs/scene-format.md), and
``render``/``figure``/``load_scene``.

A state is written as a scene file's text (:meth:`Scene.to_toml`) and handed to the
library's own parser, so every check, default and message is the one
``polyshade render scene.toml`` applies; in-memory meshes travel beside the text.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import re
import warnings
from dataclasses import dataclass, field
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import _native
from ._image import Image
from .errors import PolyshadeWarning, SceneError

Color = Sequence[float]
Vec3 = Sequence[float]
PathLike = Union[str, "os.PathLike[str]"]

__all__ = [
    "Material",
    "Light",
    "Camera",
    "Orbit",
    "LightModel",
    "Object",
    "Scene",
    "Mesh",
    "load_scene",
    "render",
    "figure",
    "material_presets",
    "translate",
    "rotate",
    "scale",
]

Mesh = _native.Mesh

SHADINGS = ("flat", "flat_gl", "gouraud", "phong")
SPECULARS = ("blinn", "phong")
FIGURE_KINDS = ("terms", "shading", "specular", "tessellation", "wireframe", "normals")


def _color(c: Color, name: str) -> Tuple[float, ...]:
    try:
        t = tuple(float(x) for x in c)
    except TypeError:
        raise SceneError(f"{name}: expected a color [r, g, b] or [r, g, b, a], got {c!r}") from None
    if len(t) not in (3, 4):
        raise SceneError(f"{name}: expected a color [r, g, b] or [r, g, b, a], got {len(t)} numbers")
    return t


def _vec3(v: Vec3, name: str) -> Tuple[float, float, float]:
    try:
        t = tuple(float(x) for x in v)
    except TypeError:
        raise SceneError(f"{name}: expected [x, y, z], got {v!r}") from None
    if len(t) != 3:
        raise SceneError(f"{name}: expected [x, y, z], got {len(t)} numbers")
    return t  # type: ignore[return-value]


@dataclass
class Material:
    """Surface reflectance as ``glMaterial`` defines it; the defaults are OpenGL's
    default material (``ambient (0.2, 0.2, 0.2, 1)``, ``diffuse (0.8, 0.8, 0.8, 1)``,
    black ``specular`` and ``emission``, ``shininess 0``).

    Colors are ``(r, g, b)`` or ``(r, g, b, a)`` in [0, 1]; the diffuse alpha is the
    fragment's alpha. ``shininess`` is GL_SHININESS in [0, 128].
    ``Material.preset("gold")`` gives a preset's values (see
    :func:`material_presets`); anywhere a material is taken, a preset's name is too.
    """

    ambient: Color = (0.2, 0.2, 0.2, 1.0)
    diffuse: Color = (0.8, 0.8, 0.8, 1.0)
    specular: Color = (0.0, 0.0, 0.0, 1.0)
    emission: Color = (0.0, 0.0, 0.0, 1.0)
    shininess: float = 0.0

    @classmethod
    def preset(cls, name: str, **changes: Any) -> "Material":
        """The preset ``name`` (e.g. ``"gold"``, ``"ruby"``, ``"white_plastic"``), with
        any field replaced by ``changes`` (``Material.preset("gold", shininess=90)``)."""
        values = _native.preset(name)
        if values is None:
            raise SceneError(
                f"unknown material preset {name!r} (expected one of: {', '.join(_native.preset_names())})"
            )
        return dataclasses.replace(cls(**values), **changes)

    @classmethod
    def bare_mesh(cls) -> "Material":
        """The light clay a bare mesh gets (``polyshade render mesh.obj``)."""
        return cls(**_native.bare_mesh_material())

    def _table(self, name: str) -> Dict[str, Any]:
        return {
            "ambient": _color(self.ambient, f"{name}.ambient"),
            "diffuse": _color(self.diffuse, f"{name}.diffuse"),
            "specular": _color(self.specular, f"{name}.specular"),
            "emission": _color(self.emission, f"{name}.emission"),
            "shininess": float(self.shininess),
        }


def material_presets() -> List[str]:
    """The names of the material presets (the classic OpenGL material table)."""
    return list(_native.preset_names())


@dataclass
class Light:
    """A light as ``glLight`` defines it, in world space.

    ``type`` is ``"directional"`` (``direction`` points towards the light), ``"point"``
    or ``"spot"`` (at ``position``). A field left ``None`` takes OpenGL's default for
    the light's place in the list: **the first light (GL_LIGHT0) has white diffuse and
    specular colors, every other light black ones**; ambient is black; ``direction``
    and ``position`` (0, 0, 1); ``attenuation`` (1, 0, 0) as ``(kc, kl, kq)``;
    ``spot_direction`` (0, 0, -1); ``spot_exponent`` 0 in [0, 128]; ``spot_cutoff``
    180 (no cone), else in [0, 90] degrees.
    """

    type: str = "directional"
    direction: Optional[Vec3] = None
    position: Optional[Vec3] = None
    ambient: Optional[Color] = None
    diffuse: Optional[Color] = None
    specular: Optional[Color] = None
    attenuation: Optional[Vec3] = None
    spot_direction: Optional[Vec3] = None
    spot_exponent: Optional[float] = None
    spot_cutoff: Optional[float] = None

    @classmethod
    def directional(cls, direction: Vec3, color: Color = (1.0, 1.0, 1.0), **more: Any) -> "Light":
        """A directional light shining from ``direction`` (towards the light) with
        diffuse and specular ``color``."""
        return cls(type="directional", direction=direction, diffuse=color, specular=color, **more)

    @classmethod
    def point(cls, position: Vec3, color: Color = (1.0, 1.0, 1.0), **more: Any) -> "Light":
        """A point light at ``position`` with diffuse and specular ``color``."""
        return cls(type="point", position=position, diffuse=color, specular=color, **more)

    @classmethod
    def spot(
        cls,
        position: Vec3,
        direction: Vec3,
        cutoff: float,
        exponent: float = 0.0,
        color: Color = (1.0, 1.0, 1.0),
        **more: Any,
    ) -> "Light":
        """A spot light at ``position`` pointing along ``direction`` (away from the
        light), its cone ``cutoff`` degrees wide from the axis."""
        return cls(
            type="spot",
            position=position,
            spot_direction=direction,
            spot_cutoff=cutoff,
            spot_exponent=exponent,
            diffuse=color,
            specular=color,
            **more,
        )

    def _table(self, name: str) -> Dict[str, Any]:
        t: Dict[str, Any] = {"type": self.type}
        for key in ("direction", "position", "attenuation", "spot_direction"):
            v = getattr(self, key)
            if v is not None:
                t[key] = _vec3(v, f"{name}.{key}")
        for key in ("ambient", "diffuse", "specular"):
            v = getattr(self, key)
            if v is not None:
                t[key] = _color(v, f"{name}.{key}")
        for key in ("spot_exponent", "spot_cutoff"):
            v = getattr(self, key)
            if v is not None:
                t[key] = float(v)
        return t


@dataclass
class Camera:
    """``gluLookAt(eye, center, up)`` and a projection: ``gluPerspective`` with
    ``fovy`` degrees (the default, 45) or ``glOrtho`` with ``ortho = (left, right,
    bottom, top)``. The defaults are OpenGL's initial view (eye at the origin looking
    down -z); ``near``/``far`` default to 0.1/100 (perspective) or -1/1 (ortho)."""

    eye: Vec3 = (0.0, 0.0, 0.0)
    center: Vec3 = (0.0, 0.0, -1.0)
    up: Vec3 = (0.0, 1.0, 0.0)
    fovy: Optional[float] = None
    ortho: Optional[Sequence[float]] = None
    near: Optional[float] = None
    far: Optional[float] = None

    def _table(self) -> Dict[str, Any]:
        t: Dict[str, Any] = {
            "eye": _vec3(self.eye, "camera.eye"),
            "center": _vec3(self.center, "camera.center"),
            "up": _vec3(self.up, "camera.up"),
        }
        if self.fovy is not None:
            t["fovy"] = float(self.fovy)
        if self.ortho is not None:
            t["ortho"] = [float(x) for x in self.ortho]
        if self.near is not None:
            t["near"] = float(self.near)
        if self.far is not None:
            t["far"] = float(self.far)
        return t


@dataclass
class Orbit:
    """The camera ``polyshade render mesh.obj`` frames a bare mesh with: from
    ``azimuth`` degrees about +y (from +z towards +x) and ``elevation`` degrees above
    the horizontal, at ``distance`` from the bounding sphere's center (``None``: the
    sphere fills the view), with a vertical field of view of ``fovy`` degrees. Only a
    bare mesh takes it (``render(mesh, camera=Orbit(...))``)."""

    azimuth: float = 35.0
    elevation: float = 25.0
    distance: Optional[float] = None
    fovy: float = 35.0


@dataclass
class LightModel:
    """``glLightModel``: the scene's ``ambient`` light, ``local_viewer``,
    ``two_side`` lighting, ``separate_specular`` color. The defaults are OpenGL's;
    a bare mesh without a light model gets ``ambient (0.25, 0.25, 0.28, 1)`` and
    ``two_side=True`` instead, as on the command line."""

    ambient: Color = (0.2, 0.2, 0.2, 1.0)
    local_viewer: bool = False
    two_side: bool = False
    separate_specular: bool = False


def translate(x: float, y: float, z: float) -> Dict[str, Any]:
    """``glTranslate(x, y, z)``, an element of :attr:`Object.transform`."""
    return {"translate": [float(x), float(y), float(z)]}


def rotate(angle: float, x: float, y: float, z: float) -> Dict[str, Any]:
    """``glRotate(angle, x, y, z)`` (degrees, counter-clockwise about the axis)."""
    return {"rotate": [float(angle), float(x), float(y), float(z)]}


def scale(x: float, y: Optional[float] = None, z: Optional[float] = None) -> Dict[str, Any]:
    """``glScale(x, y, z)``; ``scale(s)`` scales uniformly."""
    if y is None and z is None:
        return {"scale": float(x)}
    return {"scale": [float(x), float(y if y is not None else x), float(z if z is not None else x)]}


MaterialLike = Union[str, Material, None]


@dataclass
class Object:
    """One ``[[objects]]`` entry: a mesh placed in the scene.

    ``mesh`` is a file path (any format ``polyshade render`` reads), a
    :class:`Mesh`, a ``(vertices, faces)`` pair of arrays, or any object with
    ``.vertices`` and ``.faces`` (a ``trimesh.Trimesh``); or give ``generate`` instead,
    a generator table such as ``{"uv_sphere": {"slices": 32, "stacks": 16}}``.
    ``material`` is a :class:`Material`, a preset's or a :attr:`Scene.materials`
    name, or ``None`` (the file's material, else OpenGL's default). ``shading`` is
    ``"flat"``, ``"flat_gl"``, ``"gouraud"`` (the default, GL_SMOOTH) or ``"phong"``;
    ``cull`` ``"none"``, ``"back"`` or ``"front"``; ``transform`` a list of
    :func:`translate`, :func:`rotate`, :func:`scale` in GL call order. The optics
    beyond OpenGL (``reflectivity``, ``ior``, ``fresnel``, ``tint``, ``anisotropy``)
    are those of docs/optics.md.
    """

    mesh: Any = None
    generate: Optional[Mapping[str, Any]] = None
    material: MaterialLike = None
    back_material: MaterialLike = None
    shading: str = "gouraud"
    cull: str = "none"
    normalize: bool = False
    color_material: bool = True
    transform: List[Mapping[str, Any]] = field(default_factory=list)
    reflectivity: Optional[float] = None
    ior: Optional[float] = None
    fresnel: Optional[str] = None
    tint: Optional[Color] = None
    anisotropy: Optional[Mapping[str, Any]] = None


def as_mesh(mesh: Any) -> Union[str, "Mesh"]:
    """A mesh input as the renderer takes it: a path (kept, the loader reads it as the
    command line does) or a :class:`Mesh`."""
    if isinstance(mesh, Mesh):
        return mesh
    if isinstance(mesh, (str, os.PathLike)):
        return os.fspath(mesh)
    if isinstance(mesh, (tuple, list)):
        if not 2 <= len(mesh) <= 4:
            raise SceneError(
                "mesh: a tuple must be (vertices, faces[, normals[, colors]]), "
                f"got {len(mesh)} items"
            )
        return Mesh(*mesh)
    if hasattr(mesh, "vertices") and hasattr(mesh, "faces"):
        return Mesh(np.asarray(mesh.vertices), np.asarray(mesh.faces))
    raise SceneError(
        "mesh: expected a path, a polyshade.Mesh, a (vertices, faces) pair of arrays "
        f"or an object with .vertices and .faces, got {type(mesh).__name__}"
    )


@dataclass
class Scene:
    """A whole state, as a scene file (docs/scene-format.md) describes it.

    ``size`` is ``(width, height)`` (``None``: 800 x 600); ``background`` the clear
    color (``None``: transparent black); ``camera`` a :class:`Camera` (``None``: framed
    on the objects' bounding sphere from +z); ``light_model`` a :class:`LightModel`;
    ``specular`` ``"blinn"`` (OpenGL's ``(n.h)^s``) or ``"phong"`` (``(r.v)^s``);
    ``materials`` named :class:`Material`\\ s the objects refer to; ``lights`` a list
    of :class:`Light`; ``objects`` a list of :class:`Object`; ``environment`` the
    ``[environment]`` table as a dict (beyond OpenGL). ``load_scene(path)`` reads a
    scene file into one, ``save(path)`` writes one.
    """

    size: Optional[Tuple[int, int]] = None
    background: Optional[Color] = None
    camera: Optional[Camera] = None
    light_model: LightModel = field(default_factory=LightModel)
    specular: str = "blinn"
    materials: Dict[str, Material] = field(default_factory=dict)
    lights: List[Light] = field(default_factory=list)
    objects: List[Object] = field(default_factory=list)
    environment: Optional[Mapping[str, Any]] = None

    def to_toml(self) -> str:
        """The scene file of this state. An in-memory mesh is written as a
        placeholder path (``save`` refuses it)."""
        return _write(self, {})[0]

    def save(self, path: PathLike) -> None:
        """Writes the scene file (mesh paths absolute), whole or not at all. In-memory
        meshes cannot be written: give the object a mesh file."""
        text, meshes = _write(self, {}, absolute=True)
        for i, m in enumerate(meshes):
            if m is not None:
                raise SceneError(
                    f"objects[{i}].mesh: an in-memory mesh cannot be saved in a scene file; give a mesh file"
                )
        _write_atomic(os.fspath(path), text.encode("utf-8"))

    def validate(self) -> None:
        """Raises :class:`SceneError` if the state is not valid (without rendering)."""
        _native.check_scene_text(self.to_toml())

    def render(
        self,
        *,
        size: Optional[Tuple[int, int]] = None,
        aa: Optional[int] = None,
        keep_alpha: bool = False,
        threads: Optional[int] = None,
    ) -> Image:
        """Renders the scene as ``polyshade render scene.toml`` does; see
        :func:`render`."""
        return _render_state(self, bare=None, size=size, aa=aa, keep_alpha=keep_alpha, threads=threads)


# --- writing a state as a scene file ------------------------------------------------

_BARE_KEY = re.compile(r"^[A-Za-z0-9_-]+$")


def _key(k: str) -> str:
    return k if _BARE_KEY.match(k) else _value(k)


def _value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        f = float(v)
        if math.isnan(f):
            return "nan"
        if math.isinf(f):
            return "inf" if f > 0 else "-inf"
        return repr(f)
    if isinstance(v, str):
        return json.dumps(v, ensure_ascii=False).replace("\x7f", "\\u007f")
    if isinstance(v, Mapping):
        return "{ " + ", ".join(f"{_key(str(k))} = {_value(x)}" for k, x in v.items()) + " }"
    if isinstance(v, (list, tuple, np.ndarray)):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    raise SceneError(f"cannot write {v!r} ({type(v).__name__}) in a scene file")


def _table(lines: List[str], header: str, values: Mapping[str, Any]) -> None:
    lines.append("")
    lines.append(header)
    for k, v in values.items():
        lines.append(f"{_key(k)} = {_value(v)}")


def _material_value(m: MaterialLike, name: str) -> Any:
    if isinstance(m, str):
        return m
    if isinstance(m, Material):
        return m._table(name)
    raise SceneError(f"{name}: expected a Material or a material name, got {type(m).__name__}")


def _write(
    scene: Scene, extra: Mapping[str, Any], absolute: bool = False
) -> Tuple[str, List[Optional["Mesh"]]]:
    lines = ["# written by polyshade (Python)"]
    image: Dict[str, Any] = {}
    if scene.size is not None:
        w, h = scene.size
        image["size"] = [int(w), int(h)]
    if scene.background is not None:
        image["background"] = _color(scene.background, "image.background")
    if image:
        _table(lines, "[image]", image)
    if scene.camera is not None:
        if isinstance(scene.camera, Orbit):
            raise SceneError("camera: an Orbit frames a bare mesh only; a Scene takes a Camera")
        _table(lines, "[camera]", scene.camera._table())
    lm = scene.light_model if scene.light_model is not None else LightModel()
    _table(
        lines,
        "[light_model]",
        {
            "ambient": _color(lm.ambient, "light_model.ambient"),
            "local_viewer": bool(lm.local_viewer),
            "two_side": bool(lm.two_side),
            "separate_specular": bool(lm.separate_specular),
            "specular": scene.specular,
        },
    )
    for name, m in scene.materials.items():
        if not isinstance(m, Material):
            raise SceneError(f"materials.{name}: expected a Material, got {type(m).__name__}")
        _table(lines, f"[materials.{_key(name)}]", m._table(f"materials.{name}"))
    for i, light in enumerate(scene.lights):
        if not isinstance(light, Light):
            raise SceneError(f"lights[{i}]: expected a Light, got {type(light).__name__}")
        _table(lines, "[[lights]]", light._table(f"lights[{i}]"))
    meshes: List[Optional[Mesh]] = []
    for i, o in enumerate(scene.objects):
        if not isinstance(o, Object):
            raise SceneError(f"objects[{i}]: expected an Object, got {type(o).__name__}")
        t: Dict[str, Any] = {}
        mesh: Optional[Mesh] = None
        if o.mesh is not None:
            m = as_mesh(o.mesh)
            if isinstance(m, str):
                t["mesh"] = os.path.abspath(m) if absolute else m
            else:
                mesh = m
                t["mesh"] = f"<in-memory mesh of objects[{i}]>"
        if o.generate is not None:
            t["generate"] = dict(o.generate)
        meshes.append(mesh)
        if o.material is not None:
            t["material"] = _material_value(o.material, f"objects[{i}].material")
        if o.back_material is not None:
            t["back_material"] = _material_value(o.back_material, f"objects[{i}].back_material")
        t["shading"] = o.shading
        t["cull"] = o.cull
        t["normalize"] = bool(o.normalize)
        t["color_material"] = bool(o.color_material)
        if o.transform:
            t["transform"] = [dict(x) for x in o.transform]
        for key in ("reflectivity", "ior"):
            v = getattr(o, key)
            if v is not None:
                t[key] = float(v)
        if o.fresnel is not None:
            t["fresnel"] = o.fresnel
        if o.tint is not None:
            t["tint"] = _color(o.tint, f"objects[{i}].tint")
        if o.anisotropy is not None:
            t["anisotropy"] = dict(o.anisotropy)
        _table(lines, "[[objects]]", t)
    if scene.environment is not None:
        env = dict(scene.environment)
        if absolute and isinstance(env.get("image"), (str, os.PathLike)):
            env["image"] = os.path.abspath(env["image"])
        _table(lines, "[environment]", env)
    return "\n".join(lines) + "\n", meshes


def _write_atomic(path: str, data: bytes) -> None:
    """Writes ``data`` to ``path`` through a temporary file beside it, so the file is
    whole or not there at all."""
    directory = os.path.dirname(os.path.abspath(path))
    tmp = os.path.join(directory, f".{os.path.basename(path)}.tmp{os.getpid()}")
    try:
        with open(tmp, "wb") as f:
            f.write(data)
        os.replace(tmp, path)
    except OSError as e:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        from .errors import FileError

        raise FileError(f"cannot write {path}: {e.strerror or e}") from e


# --- reading a scene file -------------------------------------------------------------


def _material_of(d: Optional[Mapping[str, Any]]) -> Optional[Material]:
    return None if d is None else Material(**d)


def load_scene(path: PathLike) -> Scene:
    """Reads and validates a scene file (``.toml``, docs/scene-format.md) into a
    :class:`Scene`, every value explicit and mesh paths resolved against the file's
    directory. Errors name the file, line, column and field, as
    ``polyshade render`` does."""
    d = _native.read_scene_file(os.fspath(path))
    lm = d["light_model"]
    lights = []
    for ld in d["lights"]:
        lights.append(Light(**ld))
    objects = []
    for od in d["objects"]:
        od = dict(od)
        od["material"] = _material_of(od.get("material"))
        od["back_material"] = _material_of(od.get("back_material"))
        objects.append(Object(**od))
    cam = d["camera"]
    return Scene(
        size=tuple(d["size"]) if d["size"] is not None else None,  # type: ignore[arg-type]
        background=d["background"],
        camera=Camera(**cam) if cam is not None else None,
        light_model=LightModel(
            ambient=lm["ambient"],
            local_viewer=lm["local_viewer"],
            two_side=lm["two_side"],
            separate_specular=lm["separate_specular"],
        ),
        specular=lm["specular"],
        materials={k: Material(**v) for k, v in d["materials"].items()},
        lights=lights,
        objects=objects,
        environment=d["environment"],
    )


# --- rendering ------------------------------------------------------------------------


def _bare_tuple(
    frame: bool, orbit: Orbit, default_lights: bool, default_light_model: bool
) -> Tuple[Any, ...]:
    return (
        frame,
        float(orbit.azimuth),
        float(orbit.elevation),
        None if orbit.distance is None else float(orbit.distance),
        float(orbit.fovy),
        default_lights,
        default_light_model,
    )


def _warn(messages: Sequence[str]) -> None:
    for m in messages:
        warnings.warn(m, PolyshadeWarning, stacklevel=4)


def _size(size: Any) -> Optional[Tuple[int, int]]:
    if size is None:
        return None
    try:
        w, h = size
        return (int(w), int(h))
    except (TypeError, ValueError):
        raise SceneError(f"size: expected (width, height), got {size!r}") from None


def _render_state(
    scene: Scene,
    bare: Optional[Tuple[Any, ...]],
    size: Optional[Tuple[int, int]],
    aa: Optional[int],
    keep_alpha: bool,
    threads: Optional[int],
) -> Image:
    text, meshes = _write(scene, {})
    pixels, stats, messages = _native.render_state(
        text,
        "<state>",
        # relative mesh paths stay relative (to the working directory), as the
        # command line's messages name them
        "scene.toml",
        meshes,
        bare=bare,
        size=_size(size),
        aa=aa,
        keep_alpha=keep_alpha,
        threads=threads,
        synthetic=True,
    )
    _warn(messages)
    image = pixels.view(Image)
    image.stats = stats
    return image


def _render_file(
    path: str,
    size: Optional[Tuple[int, int]],
    aa: Optional[int],
    keep_alpha: bool,
    threads: Optional[int],
) -> Image:
    """A scene file rendered from its own text, as ``polyshade render scene.toml``
    (messages with the file's lines and columns)."""
    from .errors import FileError

    if os.path.isdir(path):
        raise FileError(f"{path}: is a directory, not an input file")
    try:
        with open(path, "r", encoding="utf-8") as f:
            text = f.read()
    except (OSError, UnicodeDecodeError) as e:
        raise FileError(f"cannot read {path}: {e}") from e
    pixels, stats, messages = _native.render_state(
        text,
        path,
        path,
        [],
        bare=None,
        size=_size(size),
        aa=aa,
        keep_alpha=keep_alpha,
        threads=threads,
        synthetic=False,
    )
    _warn(messages)
    image = pixels.view(Image)
    image.stats = stats
    return image


_PLACEHOLDER_CAMERA = Camera(eye=(0.0, 0.0, 1.0), center=(0.0, 0.0, 0.0))


def _bare_state(
    mesh: Any,
    size: Optional[Tuple[int, int]],
    shading: Optional[str],
    specular: Optional[str],
    material: MaterialLike,
    lights: Optional[Sequence[Light]],
    camera: Union[Camera, Orbit, None],
    light_model: Optional[LightModel],
    background: Optional[Color],
) -> Tuple[Scene, Tuple[Any, ...]]:
    """The state ``polyshade render MESH`` renders: the mesh framed from an orbit, two
    default lights, the clay material, two-sided lighting, Phong shading, 1024 x 768."""
    orbit = camera if isinstance(camera, Orbit) else Orbit()
    frame = not isinstance(camera, Camera)
    scene = Scene(
        size=_size(size) or (1024, 768),
        background=background,
        # framed from the orbit: the file's camera is a placeholder the renderer
        # replaces (so the scene file's own framing is not computed first)
        camera=camera if isinstance(camera, Camera) else _PLACEHOLDER_CAMERA,
        light_model=light_model if light_model is not None else LightModel(),
        specular=specular or "blinn",
        lights=list(lights) if lights is not None else [],
        objects=[
            Object(
                mesh=mesh,
                material=material,
                shading=shading or "phong",
                normalize=True,
            )
        ],
    )
    return scene, _bare_tuple(frame, orbit, lights is None, light_model is None)


def render(
    mesh: Any = None,
    size: Optional[Tuple[int, int]] = None,
    shading: Optional[str] = None,
    specular: Optional[str] = None,
    material: MaterialLike = None,
    lights: Optional[Sequence[Light]] = None,
    camera: Union[Camera, Orbit, None] = None,
    light_model: Optional[LightModel] = None,
    aa: Optional[int] = None,
    background: Optional[Color] = None,
    *,
    keep_alpha: bool = False,
    threads: Optional[int] = None,
) -> Image:
    """Renders a mesh or a scene into an :class:`Image`, a ``(h, w, 4)`` uint8 numpy
    array (RGBA, top row first, straight alpha) that owns the renderer's buffer.

    ``mesh`` is a mesh file's path (OBJ, PLY, STL, glTF, GLB; a ``.toml`` path is a
    scene file, a ``.json`` path a conformance case), a :class:`Mesh`, a ``(vertices, faces[, normals[, colors]])`` tuple of
    arrays, any object with ``.vertices`` and ``.faces``, or a :class:`Scene`.

    A bare mesh renders as ``polyshade render MESH`` does: ``size`` (1024, 768),
    framed from :class:`Orbit` (or ``camera``), two default lights (or ``lights``), the
    clay material (or ``material``, a :class:`Material` or a preset's name), two-sided
    lighting (or ``light_model``), ``shading="phong"``, ``specular="blinn"``. For a
    scene, each argument given replaces the scene's, as the command line's options do.
    ``aa`` is the supersampling factor (default 2, lowered to fit the size limits);
    ``background`` the clear color (opaque: an opaque image, unless ``keep_alpha``).
    The GIL is released while rendering; ``threads`` defaults to one per core.
    """
    if mesh is None:
        raise SceneError("render: give a mesh (a path, a Mesh, arrays) or a Scene")
    if isinstance(mesh, (str, os.PathLike)) and os.fspath(mesh).lower().endswith(".json"):
        given = [shading, specular, material, lights, camera, light_model, background, size]
        if any(x is not None for x in given) or keep_alpha:
            raise SceneError(
                "a conformance case fixes the whole GL state: only aa and threads apply to it"
            )
        pixels, stats, messages = _native.render_case(os.fspath(mesh), aa=aa, threads=threads)
        _warn(messages)
        image = pixels.view(Image)
        image.stats = stats
        return image
    if isinstance(mesh, (str, os.PathLike)) and os.fspath(mesh).lower().endswith(".toml"):
        given = [shading, specular, material, lights, camera, light_model, background]
        if all(x is None for x in given):
            return _render_file(os.fspath(mesh), size, aa, keep_alpha, threads)
        mesh = load_scene(mesh)
    if isinstance(mesh, Scene):
        scene = dataclasses.replace(mesh, objects=[dataclasses.replace(o) for o in mesh.objects])
        if shading is not None:
            for o in scene.objects:
                o.shading = shading
        if specular is not None:
            scene.specular = specular
        if material is not None:
            for o in scene.objects:
                o.material = material
                o.back_material = None
        if lights is not None:
            scene.lights = list(lights)
        if isinstance(camera, Orbit):
            raise SceneError("camera: an Orbit frames a bare mesh only; a Scene takes a Camera")
        if camera is not None:
            scene.camera = camera
        if light_model is not None:
            scene.light_model = light_model
        if background is not None:
            scene.background = background
        return _render_state(scene, None, size, aa, keep_alpha, threads)
    scene, bare = _bare_state(
        mesh, size, shading, specular, material, lights, camera, light_model, background
    )
    return _render_state(scene, bare, None, aa, keep_alpha, threads)


def figure(
    kind: str,
    mesh: Any = None,
    *,
    size: Optional[Tuple[int, int]] = None,
    shading: Optional[str] = None,
    specular: Optional[str] = None,
    material: MaterialLike = None,
    lights: Optional[Sequence[Light]] = None,
    camera: Union[Camera, Orbit, None] = None,
    light_model: Optional[LightModel] = None,
    background: Optional[Color] = None,
    aa: Optional[int] = None,
    exponents: Optional[Sequence[float]] = None,
    diff: bool = False,
    crease: Optional[float] = None,
    threads: Optional[int] = None,
) -> Image:
    """One of the lecture's figures, as ``polyshade figure KIND [MESH]`` makes it: the
    sheet as an :class:`Image`, its panels in ``image.panels`` (a dict from the panel's
    file stem to an :class:`Image` whose ``label`` is its title).

    ``kind`` is ``"terms"`` (ambient, diffuse, specular and their sum),
    ``"shading"`` (flat, GL_FLAT, Gouraud, Phong; ``diff=True`` adds heat maps),
    ``"specular"`` (Phong against Blinn-Phong for ``exponents``), ``"tessellation"``,
    ``"wireframe"`` or ``"normals"`` (face, vertex and creased normals at ``crease``
    degrees). Without ``mesh``, the figure's own scene (``size``, ``shading`` and
    ``specular`` apply); with one, the mesh framed as :func:`render` frames it, at the
    panel size unless ``size``.
    """
    if kind not in FIGURE_KINDS:
        raise SceneError(f"unknown figure kind {kind!r} (expected one of: {', '.join(FIGURE_KINDS)})")
    if mesh is None:
        if any(x is not None for x in (material, lights, camera, light_model, background)):
            raise SceneError(
                "figure: material, lights, camera, light_model and background apply to a given mesh; "
                "the figure's own scene takes size, shading and specular"
            )
        sheet, panels = _native.make_figure(
            kind,
            None,
            [],
            size=_size(size),
            shading=shading,
            specular=specular,
            aa=aa,
            exponents=None if exponents is None else [float(e) for e in exponents],
            diff=diff,
            crease=crease,
            threads=threads,
        )
    else:
        scene, bare = _bare_state(
            mesh, None, shading, specular, material, lights, camera, light_model, background
        )
        scene.size = None
        text, meshes = _write(scene, {})
        sheet, panels = _native.make_figure(
            kind,
            text,
            meshes,
            bare=bare,
            size=_size(size),
            aa=aa,
            exponents=None if exponents is None else [float(e) for e in exponents],
            diff=diff,
            crease=crease,
            threads=threads,
        )
    image = sheet.view(Image)
    image.panels = {}
    for name, label, pixels in panels:
        p = pixels.view(Image)
        p.label = label
        image.panels[name] = p
    return image

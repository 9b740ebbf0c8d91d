"""polyshade: polygon meshes rendered on the CPU exactly as OpenGL's fixed-function
lighting renders them (pixel for pixel as Mesa's llvmpipe), headless, into numpy.

>>> import polyshade
>>> img = polyshade.render("bunny.obj")          # a (768, 1024, 4) uint8 array
>>> img = polyshade.render((vertices, faces), size=(640, 480), material="gold")

:func:`render` takes a mesh (a file, a :class:`Mesh`, numpy arrays, a trimesh) or a
:class:`Scene` (the scene file's terms: :class:`Camera`, :class:`Light`,
:class:`Material`, :class:`LightModel`, :class:`Object`); :func:`figure` makes the
lecture's figures; :mod:`polyshade.optics` and :mod:`polyshade.brdf` are the optics and
BRDF models over numpy arrays.
"""

from __future__ import annotations

from . import brdf, optics
from ._image import Image
from ._scene import (
    Camera,
    Light,
    LightModel,
    Material,
    Mesh,
    Object,
    Orbit,
    Scene,
    figure,
    load_scene,
    material_presets,
    render,
    rotate,
    scale,
    translate,
)
from .errors import (
    FileError,
    InternalError,
    MeshError,
    PolyshadeError,
    PolyshadeWarning,
    RenderError,
    SceneError,
)

__version__ = "0.1.0"

__all__ = [
    "render",
    "figure",
    "load_scene",
    "material_presets",
    "Image",
    "Mesh",
    "Scene",
    "Object",
    "Material",
    "Light",
    "Camera",
    "Orbit",
    "LightModel",
    "translate",
    "rotate",
    "scale",
    "optics",
    "brdf",
    "PolyshadeError",
    "SceneError",
    "MeshError",
    "FileError",
    "RenderError",
    "InternalError",
    "PolyshadeWarning",
]

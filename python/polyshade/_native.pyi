"""Type stubs of the extension module (the Rust half of polyshade). The public API is
the Python half (``polyshade``); these are its building blocks."""

from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np
import numpy.typing as npt

DEFAULT_CREASE_DEG: float
MAX_IMAGE_SIDE: int

_Bare = Tuple[float, float, Optional[float], float, bool, bool]
_Pixels = npt.NDArray[np.uint8]

class Mesh:
    """A triangle mesh for ``polyshade.render``: from arrays, ``Mesh.load(path)`` or
    ``Mesh.generate(name, **params)``. Without normals it gets the command line's
    (uniform-weighted, split at creases sharper than 60 degrees)."""

    def __init__(
        self,
        vertices: npt.ArrayLike,
        faces: npt.ArrayLike,
        normals: Optional[npt.ArrayLike] = None,
        colors: Optional[npt.ArrayLike] = None,
    ) -> None: ...
    @staticmethod
    def load(path: "str | Any") -> "Mesh":
        """Loads a mesh file (OBJ with MTL, PLY, STL, glTF, GLB)."""
    @staticmethod
    def generate(name: str, **params: Any) -> "Mesh":
        """A generated shape: ``uv_sphere``, ``torus``, ``cube``, ``open_box``,
        ``plane_grid``, ``icosphere`` with the scene format's parameters."""
    @property
    def vertices(self) -> npt.NDArray[np.float32]:
        """Vertex positions ``(n, 3)`` (a copy)."""
    @property
    def normals(self) -> npt.NDArray[np.float32]:
        """Vertex normals ``(n, 3)`` (a copy)."""
    @property
    def colors(self) -> Optional[npt.NDArray[np.float32]]:
        """Vertex colors ``(n, 4)`` in [0, 1], or None."""
    @property
    def faces(self) -> npt.NDArray[np.uint32]:
        """Triangles ``(m, 3)`` as vertex indices (a copy)."""
    @property
    def triangle_count(self) -> int:
        """Number of triangles."""
    @property
    def vertex_count(self) -> int:
        """Number of vertices."""
    @property
    def part_count(self) -> int:
        """Number of parts (a file's groups or glTF meshes)."""
    @property
    def path(self) -> Optional[str]:
        """The file the mesh was loaded from, or None."""
    @property
    def warnings(self) -> List[str]:
        """What the loader ignored or approximated."""
    @property
    def bounds(self) -> Optional[Tuple[Tuple[float, float, float], Tuple[float, float, float]]]:
        """``(low, high)`` corners of the bounding box, or None."""

def render_state(
    text: str,
    file_name: str,
    scene_path: str,
    meshes: Sequence[Optional[Mesh]],
    bare: Optional[_Bare] = None,
    size: Optional[Tuple[int, int]] = None,
    aa: Optional[int] = None,
    keep_alpha: bool = False,
    threads: Optional[int] = None,
    synthetic: bool = True,
) -> Tuple[_Pixels, Dict[str, int], List[str]]:
    """Renders a state (a scene file's text and in-memory meshes)."""

def render_case(
    path: str, aa: Optional[int] = None, threads: Optional[int] = None
) -> Tuple[_Pixels, Dict[str, int], List[str]]:
    """Renders a conformance case."""

def time_render(
    text: str,
    meshes: Sequence[Optional[Mesh]],
    bare: Optional[_Bare] = None,
    aa: Optional[int] = None,
    frames: int = 10,
    threads: Optional[int] = None,
) -> List[float]:
    """Seconds of each of ``frames`` renders in Rust alone."""

def read_scene_file(path: str) -> Dict[str, Any]:
    """A scene file's contents as plain dicts."""

def check_scene_text(text: str) -> None:
    """Raises SceneError if the text is not a valid scene."""

def make_figure(
    kind: str,
    text: Optional[str],
    meshes: Sequence[Optional[Mesh]],
    bare: Optional[_Bare] = None,
    size: Optional[Tuple[int, int]] = None,
    shading: Optional[str] = None,
    specular: Optional[str] = None,
    aa: Optional[int] = None,
    exponents: Optional[Sequence[float]] = None,
    diff: bool = False,
    crease: Optional[float] = None,
    threads: Optional[int] = None,
) -> Tuple[_Pixels, List[Tuple[str, str, _Pixels]]]:
    """A figure's sheet and its panels (name, label, pixels)."""

def encode_png(pixels: _Pixels) -> bytes:
    """PNG bytes of an ``(h, w, 4)`` uint8 array."""

def preset(name: str) -> Optional[Dict[str, Any]]:
    """A material preset's fields, or None."""

def preset_names() -> List[str]:
    """The material preset names."""

def bare_mesh_material() -> Dict[str, Any]:
    """The material of a bare mesh."""

def _reflect(s: npt.NDArray[np.float64], n: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]: ...
def _refract(
    s: npt.NDArray[np.float64],
    n: npt.NDArray[np.float64],
    n1: npt.NDArray[np.float64],
    n2: npt.NDArray[np.float64],
) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.bool_]]: ...
def _scalar(
    name: str, a: npt.NDArray[np.float64], b: npt.NDArray[np.float64], c: npt.NDArray[np.float64]
) -> npt.NDArray[np.float64]: ...
def _fresnel_polarized(
    cos_i: npt.NDArray[np.float64], n1: npt.NDArray[np.float64], n2: npt.NDArray[np.float64]
) -> npt.NDArray[np.float64]: ...
def _brdf(
    name: str,
    color: Tuple[float, float, float],
    shininess: float,
    conv: str,
    normalization: str,
    alpha_x: float,
    alpha_y: float,
    variant: str,
    l: npt.NDArray[np.float64],
    v: npt.NDArray[np.float64],
    n: npt.NDArray[np.float64],
    t: Optional[npt.NDArray[np.float64]] = None,
) -> npt.NDArray[np.float64]: ...

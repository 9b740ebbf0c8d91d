"""The exceptions polyshade raises.

Every error is a :class:`PolyshadeError`, and also a :class:`ValueError` (bad input)
or an :class:`OSError` (a file that cannot be read), so ``except ValueError`` works
as it does elsewhere. The messages are those of the ``polyshade`` command line,
naming the file, line and field where there is one.
"""

from __future__ import annotations

__all__ = [
    "PolyshadeError",
    "SceneError",
    "MeshError",
    "FileError",
    "RenderError",
    "InternalError",
    "PolyshadeWarning",
]


class PolyshadeError(Exception):
    """Base class of every polyshade error."""


class SceneError(PolyshadeError, ValueError):
    """A state that is not valid: a field out of range, an unknown name or key, a
    scene file's syntax (``scene.toml:14:15: lights[1].spot_cutoff: ...``)."""


class MeshError(PolyshadeError, ValueError):
    """A mesh that is not valid: a file's contents (``bunny.obj:12: ...``), arrays of
    the wrong shape, an index out of range."""


class FileError(PolyshadeError, OSError):
    """A file that cannot be read or written."""


class RenderError(PolyshadeError, ValueError):
    """A frame that cannot be rendered: its size or samples past the limits."""


class InternalError(PolyshadeError, RuntimeError):
    """A bug in polyshade (a Rust panic caught before it reached Python)."""


class PolyshadeWarning(UserWarning):
    """What ``polyshade render`` prints as a warning: a loader's approximation, a
    scene without lights, triangles dropped for non-finite coordinates."""

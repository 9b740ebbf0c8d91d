"""``polyshade.Image``: a rendered frame as a numpy array."""

from __future__ import annotations

import os
from typing import Any, Dict, Optional

import numpy as np

from . import _native

__all__ = ["Image"]


class Image(np.ndarray):
    """A rendered frame: a ``(h, w, 4)`` uint8 numpy array, RGBA, top row first,
    straight (not premultiplied) alpha. It is a view of the renderer's own buffer (no
    copy was made). In Jupyter it shows itself (``_repr_png_``).

    ``stats`` holds the render's counts (``triangles``, ``dropped_nonfinite``,
    ``culled``, ``pixels_shaded``, ``aa``); a figure's sheet has ``panels``, a panel a
    ``label``.
    """

    stats: Optional[Dict[str, int]]
    panels: Dict[str, "Image"]
    label: Optional[str]

    def __array_finalize__(self, obj: Any) -> None:
        self.stats = getattr(obj, "stats", None)
        self.panels = getattr(obj, "panels", {})
        self.label = getattr(obj, "label", None)

    @property
    def width(self) -> int:
        """Width in pixels."""
        return int(self.shape[1])

    @property
    def height(self) -> int:
        """Height in pixels."""
        return int(self.shape[0])

    def to_png(self) -> bytes:
        """The image as an 8-bit RGBA PNG, encoded as ``polyshade render -o x.png``
        encodes it (the same bytes)."""
        if self.ndim != 3 or self.shape[2] != 4 or self.dtype != np.uint8:
            raise ValueError(f"a PNG needs an (h, w, 4) uint8 array, got {self.shape} {self.dtype}")
        return bytes(_native.encode_png(np.ascontiguousarray(self.view(np.ndarray))))

    def save(self, path: "str | os.PathLike[str]") -> None:
        """Writes the image as a PNG file, whole or not at all."""
        from ._scene import _write_atomic

        _write_atomic(os.fspath(path), self.to_png())

    def _repr_png_(self) -> Optional[bytes]:
        if self.ndim != 3 or self.shape[2] != 4 or self.dtype != np.uint8 or self.size == 0:
            return None
        return self.to_png()

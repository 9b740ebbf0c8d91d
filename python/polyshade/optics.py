"""Reflection, refraction and Fresnel reflectance over numpy arrays.

The library's ``polyshade::optics`` functions, in float64, broadcast over their
arguments like numpy ufuncs: vectors are arrays whose last axis has 3 elements,
scalars any shape. Directions point **away from the surface** (``s`` towards where
the light comes from, ``n`` the unit normal on its side), as in docs/optics.md.

>>> import numpy as np, polyshade.optics as op
>>> theta = np.radians(np.linspace(0, 90, 91))
>>> rs, rp = op.fresnel_polarized(np.cos(theta), 1.0, 1.5)
"""

from __future__ import annotations

from typing import Tuple

import numpy as np
from numpy.typing import ArrayLike

from . import _native

__all__ = [
    "IOR_AIR",
    "IOR_GLASS",
    "reflect",
    "refract",
    "critical_angle",
    "brewster_angle",
    "transmitted_cos",
    "fresnel_dielectric",
    "fresnel_polarized",
    "fresnel_schlick",
    "fresnel_r0",
]

IOR_AIR = 1.0
"""The refractive index of air (the library's ``IOR_AIR``)."""
IOR_GLASS = 1.5
"""A crown glass's refractive index (the library's ``IOR_GLASS``)."""


def _vectors(*arrays: ArrayLike) -> Tuple[Tuple[int, ...], list]:
    arrs = [np.asarray(a, dtype=np.float64) for a in arrays]
    for a in arrs:
        if a.ndim == 0 or a.shape[-1] != 3:
            raise ValueError(f"expected vectors (an array whose last axis is 3), got shape {a.shape}")
    shape = np.broadcast_shapes(*(a.shape for a in arrs))
    flat = [np.ascontiguousarray(np.broadcast_to(a, shape).reshape(-1, 3)) for a in arrs]
    return shape[:-1], flat


def _scalars(shape: Tuple[int, ...], *arrays: ArrayLike) -> list:
    return [
        np.ascontiguousarray(np.broadcast_to(np.asarray(a, dtype=np.float64), shape).reshape(-1))
        for a in arrays
    ]


def reflect(s: ArrayLike, n: ArrayLike) -> np.ndarray:
    """Mirror reflection ``r = 2 (s.n) n - s`` of ``s`` about the unit normal ``n``
    (both away from the surface); shape ``(..., 3)``."""
    shape, (s2, n2) = _vectors(s, n)
    return _native._reflect(s2, n2).reshape(shape + (3,))


def refract(
    s: ArrayLike, n: ArrayLike, n1: ArrayLike = IOR_AIR, n2: ArrayLike = IOR_GLASS
) -> Tuple[np.ndarray, np.ndarray]:
    """Snell's law: the unit transmitted direction of light arriving from ``s`` (away
    from the surface) through the interface with unit normal ``n`` from index ``n1``
    into ``n2``, pointing into the second medium. Returns ``(t, tir)``: ``t`` is
    ``(..., 3)`` with NaN where ``tir`` (total internal reflection) is True."""
    s = np.asarray(s, dtype=np.float64)
    n = np.asarray(n, dtype=np.float64)
    vshape, _ = _vectors(s, n)
    shape = np.broadcast_shapes(vshape, np.shape(n1), np.shape(n2))
    _, (s2, nn) = _vectors(np.broadcast_to(s, shape + (3,)), np.broadcast_to(n, shape + (3,)))
    a, b = _scalars(shape, n1, n2)
    t, tir = _native._refract(s2, nn, a, b)
    return t.reshape(shape + (3,)), tir.reshape(shape)


def _scalar(name: str, a: ArrayLike, b: ArrayLike, c: ArrayLike) -> np.ndarray:
    shape = np.broadcast_shapes(np.shape(a), np.shape(b), np.shape(c))
    x, y, z = _scalars(shape, a, b, c)
    out = _native._scalar(name, x, y, z).reshape(shape)
    return out if shape else out[()]


def critical_angle(n1: ArrayLike, n2: ArrayLike) -> np.ndarray:
    """The critical angle in radians, ``asin(n2 / n1)``, from index ``n1`` into
    ``n2``; NaN where there is none (``n1 <= n2``)."""
    return _scalar("critical_angle", 0.0, n1, n2)


def brewster_angle(n1: ArrayLike, n2: ArrayLike) -> np.ndarray:
    """Brewster's angle in radians, ``atan(n2 / n1)``: where Rp vanishes."""
    return _scalar("brewster_angle", 0.0, n1, n2)


def transmitted_cos(cos_i: ArrayLike, n1: ArrayLike, n2: ArrayLike) -> np.ndarray:
    """The cosine of the refraction angle for an incidence cosine ``cos_i``; NaN
    under total internal reflection."""
    return _scalar("transmitted_cos", cos_i, n1, n2)


def fresnel_dielectric(cos_i: ArrayLike, n1: ArrayLike = IOR_AIR, n2: ArrayLike = IOR_GLASS) -> np.ndarray:
    """The Fresnel reflectance of unpolarized light, ``(Rs + Rp) / 2``, at incidence
    cosine ``cos_i``; 1 under total internal reflection."""
    return _scalar("fresnel_dielectric", cos_i, n1, n2)


def fresnel_schlick(cos_i: ArrayLike, n1: ArrayLike = IOR_AIR, n2: ArrayLike = IOR_GLASS) -> np.ndarray:
    """Schlick's approximation ``R0 + (1 - R0)(1 - cos)^5`` (with the transmitted
    cosine when ``n1 > n2``; 1 under total internal reflection)."""
    return _scalar("fresnel_schlick", cos_i, n1, n2)


def fresnel_r0(n1: ArrayLike, n2: ArrayLike) -> np.ndarray:
    """The reflectance at normal incidence, ``((n1 - n2) / (n1 + n2))^2``."""
    return _scalar("fresnel_r0", 0.0, n1, n2)


def fresnel_polarized(
    cos_i: ArrayLike, n1: ArrayLike = IOR_AIR, n2: ArrayLike = IOR_GLASS
) -> Tuple[np.ndarray, np.ndarray]:
    """The Fresnel reflectances ``(Rs, Rp)`` of s- and p-polarized light at incidence
    cosine ``cos_i``; both 1 under total internal reflection."""
    shape = np.broadcast_shapes(np.shape(cos_i), np.shape(n1), np.shape(n2))
    a, b, c = _scalars(shape, cos_i, n1, n2)
    out = _native._fresnel_polarized(a, b, c)
    rs, rp = out[:, 0].reshape(shape), out[:, 1].reshape(shape)
    return (rs, rp) if shape else (rs[()], rp[()])

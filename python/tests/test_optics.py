"""polyshade.optics and polyshade.brdf over numpy arrays, against the values
`polyshade brdf check` prints (its analytic references and its Monte Carlo albedos)."""

from __future__ import annotations

import re

import numpy as np
import pytest

import polyshade
from polyshade import brdf, optics
from conftest import run_cli


@pytest.fixture(scope="module")
def check_rows(cli):
    """`polyshade brdf check` as {(subject, check): (computed, note)}."""
    r = run_cli(cli, "brdf", "check")
    assert r.returncode == 0, r.stderr
    rows = {}
    for line in r.stdout.splitlines()[2:]:
        cols = re.split(r"\s{2,}", line.strip())
        if len(cols) < 4:
            continue
        try:
            computed = float(cols[2])
        except ValueError:
            continue
        rows[(cols[0], cols[1])] = (computed, cols[-1])
    assert len(rows) > 50
    return rows


def se_of(note: str) -> float:
    return float(re.search(r"se ([0-9.e-]+)", note).group(1))


def albedo(f, v, n_theta=600, n_phi=600):
    """rho(v) = integral of f(l, v) (n.l) over the hemisphere, by the midpoint rule."""
    th = (np.arange(n_theta) + 0.5) * (np.pi / 2) / n_theta
    ph = (np.arange(n_phi) + 0.5) * (2 * np.pi) / n_phi
    t, p = np.meshgrid(th, ph, indexing="ij")
    l = np.stack([np.sin(t) * np.cos(p), np.sin(t) * np.sin(p), np.cos(t)], -1)
    w = np.cos(t) * np.sin(t) * (np.pi / 2 / n_theta) * (2 * np.pi / n_phi)
    return (f(l, np.broadcast_to(v, l.shape)) * w[..., None]).sum(axis=(0, 1))


def test_optics_references(check_rows):
    rows = check_rows
    c, _ = rows[("optics glass->air n=1.5", "critical angle (deg)")]
    assert np.degrees(optics.critical_angle(1.5, 1.0)) == pytest.approx(c, abs=1e-6)
    assert np.isnan(optics.critical_angle(1.0, 1.5))
    ref = {
        "fresnel exact at normal incidence": optics.fresnel_dielectric(1.0, 1.0, 1.5),
        "fresnel schlick at normal incidence": optics.fresnel_schlick(1.0, 1.0, 1.5),
        "fresnel exact at grazing": optics.fresnel_dielectric(0.0, 1.0, 1.5),
    }
    for check, value in ref.items():
        assert value == pytest.approx(rows[("optics air->glass", check)][0], abs=1e-6), check
    beyond = np.cos(np.radians(c) + 0.01)
    assert optics.fresnel_dielectric(beyond, 1.5, 1.0) == rows[("optics glass->air", "fresnel beyond critical angle")][0]
    # Schlick's worst error over many cosines: the check's random sample cannot exceed it
    cos = np.linspace(0, 1, 200001)
    worst = np.abs(optics.fresnel_schlick(cos, 1.0, 1.5) - optics.fresnel_dielectric(cos, 1.0, 1.5)).max()
    sampled = rows[("optics air->glass", "max|schlick - exact|")][0]
    assert sampled <= worst + 1e-6 and worst < 0.04


def test_snell_and_total_internal_reflection():
    rng = np.random.default_rng(1)
    n = np.array([0.0, 0.0, 1.0])
    theta = rng.uniform(0, np.pi / 2, 20000)
    phi = rng.uniform(0, 2 * np.pi, 20000)
    s = np.stack([np.sin(theta) * np.cos(phi), np.sin(theta) * np.sin(phi), np.cos(theta)], -1)
    n1 = rng.uniform(1, 2.5, 20000)
    n2 = rng.uniform(1, 2.5, 20000)
    t, tir = optics.refract(s, n, n1, n2)
    # total internal reflection exactly where sin t would exceed 1
    assert np.array_equal(tir, n1 * np.sin(theta) / n2 > 1)
    ok = ~tir
    sin_t = np.linalg.norm(np.cross(t[ok], n), axis=-1)
    assert np.abs(n1[ok] * np.sin(theta[ok]) - n2[ok] * sin_t).max() < 1e-12
    assert np.isnan(t[tir]).all()
    assert (t[ok][:, 2] < 0).all()  # into the second medium
    r = optics.reflect(s, n)
    assert np.allclose(r[:, 2], s[:, 2]) and np.allclose(r[:, :2], -s[:, :2])
    # polarized reflectances average to the unpolarized one; Rp vanishes at Brewster
    rs, rp = optics.fresnel_polarized(np.cos(theta), 1.0, 1.5)
    assert np.allclose((rs + rp) / 2, optics.fresnel_dielectric(np.cos(theta), 1.0, 1.5))
    b = optics.brewster_angle(1.0, 1.5)
    assert optics.fresnel_polarized(np.cos(b), 1.0, 1.5)[1] == pytest.approx(0, abs=1e-12)
    # broadcasting: a grid of cosines against two indices
    grid = optics.fresnel_dielectric(np.linspace(0, 1, 5)[:, None], 1.0, np.array([1.33, 1.5]))
    assert grid.shape == (5, 2)


def test_brdf_albedos_match_the_check(check_rows):
    rows = check_rows
    n = np.array([0.0, 0.0, 1.0])
    v0 = n
    cases = [
        ("phong ks=1 a=1", "albedo at 0 deg", lambda l, v: brdf.phong(l, v, shininess=1), v0),
        ("phong ks=1 a=20 /n.l", "albedo at 0 deg",
         lambda l, v: brdf.phong(l, v, shininess=20, convention="lecture"), v0),
        ("phong-norm ks=1 a=20", "albedo at 0 deg = ks", lambda l, v: brdf.normalized_phong(l, v, shininess=20), v0),
        ("phong ks=1 a=20", "max albedo rho(v)", lambda l, v: brdf.phong(l, v, shininess=20), v0),
        ("blinn-phong ks=1 a=20", "max albedo rho(v)", lambda l, v: brdf.blinn_phong(l, v, shininess=20), v0),
        ("blinn-norm exact@0 ks=1 a=20", "max albedo rho(v)",
         lambda l, v: brdf.normalized_blinn_phong(l, v, shininess=20, normalization="normal_incidence"), v0),
        ("lambert kd=(0.8,0.5,0.2)", "albedo R at 50 deg = kd",
         lambda l, v: brdf.lambert(l, v, kd=(0.8, 0.5, 0.2)), brdf.direction(50, 0)),
    ]
    for subject, check, f, v in cases:
        computed, note = rows[(subject, check)]
        ours = albedo(f, v)[0]
        # the check's Monte Carlo estimate, within four of its standard errors
        assert abs(ours - computed) <= 4 * se_of(note) + 1e-6, (subject, check, ours, computed)
    # and the analytic values the check states
    assert albedo(lambda l, v: brdf.phong(l, v, shininess=1), v0)[0] == pytest.approx(2 * np.pi / 3, rel=1e-4)
    assert albedo(lambda l, v: brdf.lambert(l, v, kd=0.8), v0)[0] == pytest.approx(0.8, rel=1e-4)


def test_brdf_properties():
    rng = np.random.default_rng(2)
    th_l, th_v = rng.uniform(0, 89, (2, 1000))
    ph_l, ph_v = rng.uniform(0, 360, (2, 1000))
    l, v = brdf.direction(th_l, ph_l), brdf.direction(th_v, ph_v)
    for f in (brdf.lambert, brdf.phong, brdf.blinn_phong, brdf.normalized_phong,
              brdf.normalized_blinn_phong, brdf.ward):
        a, b = f(l, v), f(v, l)
        assert a.shape == (1000, 3) and (a >= 0).all()
        assert np.allclose(a, b, rtol=1e-9, atol=1e-12), f.__name__  # reciprocity
    below = brdf.direction(100, 0)
    assert (brdf.phong(below, brdf.direction(0)) == 0).all()
    # the lecture's convention is the BRDF divided by n.l
    assert np.allclose(brdf.phong(l, v, convention="lecture") * l[:, 2:], brdf.phong(l, v))
    # Ward is anisotropic: turning the tangent changes it
    assert not np.allclose(brdf.ward(l, v, t=(1, 0, 0)), brdf.ward(l, v, t=(0, 1, 0)))
    with pytest.raises(ValueError):
        brdf.phong(l, v, convention="nope")
    with pytest.raises(ValueError, match="last axis is 3"):
        brdf.phong(np.zeros((4, 2)), v[:4])


def test_direction():
    assert np.allclose(brdf.direction(0), [0, 0, 1])
    assert np.allclose(brdf.direction(90, 90), [0, 1, 0])
    assert brdf.direction(np.zeros((2, 3))).shape == (2, 3, 3)

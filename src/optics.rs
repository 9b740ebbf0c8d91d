//! Geometric optics at a smooth interface: mirror reflection, Snell refraction, the
//! critical angle, and Fresnel reflectance (exact and Schlick's approximation).
//!
//! Pure functions on `f64` vectors ([`DVec3`]); nothing here knows about materials,
//! lights or pixels.
//!
//! # Direction convention (the only one used in this module)
//!
//! The same as [`crate::lighting`]: **every direction points away from the surface**
//! and is unit length.
//!
//! - `s` points from the surface point *towards where the light comes from* (the
//!   reverse of the direction the light travels), in the medium of index `n1`;
//! - `n` is the unit surface normal, on the side of `s` (`s.n >= 0`), i.e. pointing
//!   into the medium `n1`. [`refract`] also accepts a normal on the other side and
//!   flips it, so the caller does not have to know which way a mesh's normal faces;
//! - the reflected direction `r` points away from the surface into medium `n1`
//!   (`r.n = s.n`), the transmitted direction `t` away from the surface into medium
//!   `n2` (`t.n <= 0`).
//!
//! Angles are measured from the normal, in radians; `cos_i = s.n` is the cosine of
//! the angle of incidence.
//!
//! Sources: Snell's law and the Fresnel equations as in Hecht, *Optics* (4th ed.,
//! sec. 4.4 and 4.6); the vector form of refraction as in Glassner, *An Introduction
//! to Ray Tracing* (1989) / Pharr, Jakob & Humphreys, *PBRT* (3rd ed., sec. 8.2);
//! Schlick, "An Inexpensive BRDF Model for Physically-based Rendering", Computer
//! Graphics Forum 13(3), 1994.

use glam::DVec3;

/// Index of refraction of air (to the precision that matters here).
pub const IOR_AIR: f64 = 1.0;
/// A typical crown glass, the textbook `n = 1.5`.
pub const IOR_GLASS: f64 = 1.5;
/// Water at 20 degrees C, visible light.
pub const IOR_WATER: f64 = 1.333;

/// The outcome of [`refract`]: a transmitted direction, or total internal reflection
/// (all light is reflected; there is no transmitted ray, and no zero vector stands in
/// for one).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Refraction {
    /// The unit transmitted direction, pointing away from the surface into medium
    /// `n2` (on the opposite side of the normal from `s`).
    Transmitted(DVec3),
    /// `sin(theta_t) = (n1 / n2) sin(theta_i) > 1`: no transmitted ray.
    TotalInternalReflection,
}

impl Refraction {
    /// The transmitted direction, or `None` under total internal reflection.
    pub fn direction(self) -> Option<DVec3> {
        match self {
            Refraction::Transmitted(t) => Some(t),
            Refraction::TotalInternalReflection => None,
        }
    }

    /// True under total internal reflection.
    pub fn is_total_internal_reflection(self) -> bool {
        matches!(self, Refraction::TotalInternalReflection)
    }
}

/// Mirror reflection of `s` about the unit normal `n`: `r = 2(s.n)n - s`.
///
/// Both `s` and `r` point away from the surface; the angle of reflection equals the
/// angle of incidence (`r.n = s.n`) and `|r| = |s|`. Same formula as
/// [`crate::lighting::reflect`], in `f64`.
pub fn reflect(s: DVec3, n: DVec3) -> DVec3 {
    2.0 * s.dot(n) * n - s
}

/// Snell refraction of the light arriving from `s` (unit, pointing away from the
/// surface into medium `n1`) through the interface with unit normal `n` into medium
/// `n2`.
///
/// With `eta = n1 / n2`, `cos_i = s.n` and `sin^2(t) = eta^2 (1 - cos_i^2)`:
///
/// ```text
/// t = -eta s + (eta cos_i - cos_t) n,   cos_t = sqrt(1 - sin^2(t))
/// ```
///
/// so that `n1 sin(theta_i) = n2 sin(theta_t)`, `t` lies in the plane of `s` and `n`,
/// on the other side of the interface. If `s.n < 0` the normal is flipped first (the
/// light is still taken to come from medium `n1`). Returns
/// [`Refraction::TotalInternalReflection`] when `sin^2(t) > 1`.
pub fn refract(s: DVec3, n: DVec3, n1: f64, n2: f64) -> Refraction {
    let (n, cos_i) = {
        let c = s.dot(n);
        if c < 0.0 {
            (-n, -c)
        } else {
            (n, c)
        }
    };
    let cos_i = cos_i.min(1.0);
    let eta = n1 / n2;
    let sin2_t = eta * eta * (1.0 - cos_i * cos_i).max(0.0);
    if sin2_t > 1.0 {
        return Refraction::TotalInternalReflection;
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    Refraction::Transmitted(-eta * s + (eta * cos_i - cos_t) * n)
}

/// The critical angle (radians) for light going from medium `n1` into medium `n2`:
/// `sin(theta_c) = n2 / n1`. Beyond it, light is totally internally reflected.
///
/// `None` when `n1 <= n2` (going into an optically denser or equal medium there is
/// always a transmitted ray).
pub fn critical_angle(n1: f64, n2: f64) -> Option<f64> {
    (n1 > n2).then(|| (n2 / n1).asin())
}

/// Brewster's angle (radians) from medium `n1` into `n2`: `tan(theta_B) = n2 / n1`,
/// where the p-polarized reflectance of [`fresnel_polarized`] is zero.
pub fn brewster_angle(n1: f64, n2: f64) -> f64 {
    (n2 / n1).atan()
}

/// The cosine of the transmitted angle for incidence cosine `cos_i`, or `None` under
/// total internal reflection.
pub fn transmitted_cos(cos_i: f64, n1: f64, n2: f64) -> Option<f64> {
    let cos_i = cos_i.abs().min(1.0);
    let eta = n1 / n2;
    let sin2_t = eta * eta * (1.0 - cos_i * cos_i);
    (sin2_t <= 1.0).then(|| (1.0 - sin2_t).sqrt())
}

/// Exact Fresnel reflectance of a smooth dielectric interface for unpolarized light:
/// the mean of the s- and p-polarized reflectances,
///
/// ```text
/// r_s = (n1 cos_i - n2 cos_t) / (n1 cos_i + n2 cos_t)
/// r_p = (n2 cos_i - n1 cos_t) / (n2 cos_i + n1 cos_t)
/// R   = (r_s^2 + r_p^2) / 2
/// ```
///
/// `cos_i` is the cosine of the angle of incidence in medium `n1` (its absolute value
/// is used, clamped to 1). Returns 1 under total internal reflection and at grazing
/// incidence (`cos_i = 0`), and 0 when `n1 == n2` (no interface). The transmittance is
/// `1 - R`.
pub fn fresnel_dielectric(cos_i: f64, n1: f64, n2: f64) -> f64 {
    let (rs, rp) = fresnel_polarized(cos_i, n1, n2);
    0.5 * (rs + rp)
}

/// The s- and p-polarized Fresnel reflectances `(R_s, R_p) = (r_s^2, r_p^2)` of
/// [`fresnel_dielectric`] (whose result is their mean), for incidence cosine `cos_i`
/// in medium `n1` (absolute value, clamped to 1). Both are 1 under total internal
/// reflection and at grazing incidence, and 0 when `n1 == n2`.
pub fn fresnel_polarized(cos_i: f64, n1: f64, n2: f64) -> (f64, f64) {
    if n1 == n2 {
        return (0.0, 0.0);
    }
    let cos_i = cos_i.abs().min(1.0);
    let Some(cos_t) = transmitted_cos(cos_i, n1, n2) else {
        return (1.0, 1.0);
    };
    let rs = (n1 * cos_i - n2 * cos_t) / (n1 * cos_i + n2 * cos_t);
    let rp = (n2 * cos_i - n1 * cos_t) / (n2 * cos_i + n1 * cos_t);
    (rs * rs, rp * rp)
}

/// Fresnel reflectance at normal incidence: `R0 = ((n1 - n2) / (n1 + n2))^2`.
pub fn fresnel_r0(n1: f64, n2: f64) -> f64 {
    let r = (n1 - n2) / (n1 + n2);
    r * r
}

/// Schlick's (1994) approximation of [`fresnel_dielectric`]:
/// `R = R0 + (1 - R0)(1 - c)^5` with `R0` from [`fresnel_r0`].
///
/// `c = cos_i` when `n1 <= n2`; when `n1 > n2` (leaving the denser medium) `c` is the
/// cosine of the *transmitted* angle, as is standard, and the result is 1 under total
/// internal reflection. `cos_i` is taken in absolute value.
pub fn fresnel_schlick(cos_i: f64, n1: f64, n2: f64) -> f64 {
    let cos_i = cos_i.abs().min(1.0);
    let c = if n1 <= n2 {
        cos_i
    } else {
        match transmitted_cos(cos_i, n1, n2) {
            Some(cos_t) => cos_t,
            None => return 1.0,
        }
    };
    let r0 = fresnel_r0(n1, n2);
    r0 + (1.0 - r0) * (1.0 - c).powi(5)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_pcg::Pcg64;

    /// A uniformly distributed unit vector.
    fn random_unit(rng: &mut Pcg64) -> DVec3 {
        let z: f64 = rng.gen_range(-1.0..1.0);
        let phi: f64 = rng.gen_range(0.0..std::f64::consts::TAU);
        let r = (1.0 - z * z).sqrt();
        DVec3::new(r * phi.cos(), r * phi.sin(), z)
    }

    /// A uniformly distributed direction on the side of `n`.
    fn random_on_side(rng: &mut Pcg64, n: DVec3) -> DVec3 {
        let d = random_unit(rng);
        if d.dot(n) < 0.0 {
            -d
        } else {
            d
        }
    }

    fn sin_of(v: DVec3, n: DVec3) -> f64 {
        v.cross(n).length()
    }

    #[test]
    fn glass_to_air_critical_angle_is_41_81_degrees() {
        let c = critical_angle(IOR_GLASS, IOR_AIR).unwrap().to_degrees();
        assert!((c - 41.81).abs() < 0.005, "{c}");
        assert!((c - (1.0f64 / 1.5).asin().to_degrees()).abs() < 1e-12);
        assert_eq!(critical_angle(IOR_AIR, IOR_GLASS), None);
        assert_eq!(critical_angle(1.5, 1.5), None);
    }

    #[test]
    fn normal_incidence_reflectance_of_glass_is_4_percent() {
        assert!((fresnel_dielectric(1.0, IOR_AIR, IOR_GLASS) - 0.04).abs() < 1e-12);
        assert!((fresnel_dielectric(1.0, IOR_GLASS, IOR_AIR) - 0.04).abs() < 1e-12);
        assert!((fresnel_schlick(1.0, IOR_AIR, IOR_GLASS) - 0.04).abs() < 1e-12);
        assert!((fresnel_r0(IOR_AIR, IOR_GLASS) - 0.04).abs() < 1e-12);
        assert_eq!(fresnel_dielectric(0.3, 1.5, 1.5), 0.0);
    }

    #[test]
    fn snell_law_holds_on_random_directions() {
        let mut rng = Pcg64::seed_from_u64(0x5e11);
        let mut checked = 0;
        for _ in 0..2000 {
            let n = random_unit(&mut rng);
            let s = random_on_side(&mut rng, n);
            let n1 = rng.gen_range(1.0..2.5);
            let n2 = rng.gen_range(1.0..2.5);
            match refract(s, n, n1, n2) {
                Refraction::Transmitted(t) => {
                    checked += 1;
                    assert!((t.length() - 1.0).abs() < 1e-12);
                    assert!(t.dot(n) <= 1e-12, "t on the far side");
                    // coplanar with s and n
                    assert!(t.dot(s.cross(n)).abs() < 1e-12);
                    let lhs = n1 * sin_of(s, n);
                    let rhs = n2 * sin_of(t, n);
                    assert!((lhs - rhs).abs() < 1e-11, "{lhs} vs {rhs}");
                    // the normal from the other side gives the same ray
                    assert!(refract(s, -n, n1, n2).direction().unwrap().distance(t) < 1e-12);
                }
                Refraction::TotalInternalReflection => {
                    assert!(n1 > n2);
                    assert!(n1 * sin_of(s, n) > n2 - 1e-12);
                }
            }
        }
        assert!(checked > 1000);
    }

    #[test]
    fn refraction_is_reversible_and_straight_at_normal_incidence() {
        let mut rng = Pcg64::seed_from_u64(7);
        for _ in 0..500 {
            let n = random_unit(&mut rng);
            let s = random_on_side(&mut rng, n);
            let t = refract(s, n, 1.0, 1.5).direction().unwrap();
            // light going back along t (from medium 2) leaves along s
            let back = refract(t, n, 1.5, 1.0).direction().unwrap();
            assert!(back.distance(s) < 1e-10);
        }
        let t = refract(DVec3::Z, DVec3::Z, 1.0, 1.5).direction().unwrap();
        assert!(t.distance(-DVec3::Z) < 1e-15);
        // equal media: straight through
        let s = DVec3::new(0.6, 0.0, 0.8);
        assert!(
            refract(s, DVec3::Z, 1.3, 1.3)
                .direction()
                .unwrap()
                .distance(-s)
                < 1e-15
        );
    }

    #[test]
    fn reflect_preserves_angle_and_length() {
        let mut rng = Pcg64::seed_from_u64(42);
        for _ in 0..1000 {
            let n = random_unit(&mut rng);
            let s = random_on_side(&mut rng, n) * rng.gen_range(0.1..10.0);
            let r = reflect(s, n);
            assert!((r.length() - s.length()).abs() < 1e-12 * s.length());
            assert!((r.dot(n) - s.dot(n)).abs() < 1e-12 * s.length());
            // in the plane of incidence, on the other side of the normal
            assert!(r.dot(s.cross(n)).abs() < 1e-10 * s.length());
            assert!((r + s).cross(n).length() < 1e-10 * s.length());
            // an involution
            assert!(reflect(r, n).distance(s) < 1e-12 * s.length());
        }
    }

    #[test]
    fn total_internal_reflection_beyond_the_critical_angle() {
        let c = critical_angle(IOR_GLASS, IOR_AIR).unwrap();
        let at = |theta: f64| DVec3::new(theta.sin(), 0.0, theta.cos());
        for deg in [0.0, 10.0, 30.0, 41.0] {
            let theta = f64::to_radians(deg);
            assert!(!refract(at(theta), DVec3::Z, 1.5, 1.0).is_total_internal_reflection());
            assert!(fresnel_dielectric(theta.cos(), 1.5, 1.0) < 1.0);
        }
        for theta in [c + 1e-6, c + 0.1, 1.2, std::f64::consts::FRAC_PI_2] {
            assert_eq!(
                refract(at(theta), DVec3::Z, 1.5, 1.0),
                Refraction::TotalInternalReflection
            );
            assert_eq!(fresnel_dielectric(theta.cos(), 1.5, 1.0), 1.0);
            assert_eq!(fresnel_schlick(theta.cos(), 1.5, 1.0), 1.0);
        }
        // never from the rarer medium
        assert!(refract(at(1.5), DVec3::Z, 1.0, 1.5).direction().is_some());
        // just below the critical angle the transmitted ray grazes the surface
        let t = refract(at(c - 1e-9), DVec3::Z, 1.5, 1.0)
            .direction()
            .unwrap();
        assert!(t.z.abs() < 1e-3);
    }

    #[test]
    fn fresnel_is_one_at_grazing_and_monotone_from_the_rarer_side() {
        assert_eq!(fresnel_dielectric(0.0, 1.0, 1.5), 1.0);
        assert_eq!(fresnel_schlick(0.0, 1.0, 1.5), 1.0);
        assert!(fresnel_dielectric(1e-6, 1.0, 1.5) > 0.999);
        // Brewster's angle: r_p = 0, so R = r_s^2 / 2
        let brewster = (1.5f64).atan();
        let (ci, ct) = (
            brewster.cos(),
            transmitted_cos(brewster.cos(), 1.0, 1.5).unwrap(),
        );
        let rs = (ci - 1.5 * ct) / (ci + 1.5 * ct);
        assert!((fresnel_dielectric(ci, 1.0, 1.5) - 0.5 * rs * rs).abs() < 1e-12);
        // from air the reflectance grows from R0 to 1 (it dips only in r_p, not in R)
        let mut last = 0.0;
        for k in 0..=90 {
            let r = fresnel_dielectric(f64::to_radians(90.0 - k as f64).cos(), 1.0, 1.5);
            let r = 1.0 - r; // transmittance, increasing as the angle decreases
            assert!(r >= last - 1e-12);
            last = r;
        }
        // energy: R in [0, 1]
        let mut rng = Pcg64::seed_from_u64(3);
        for _ in 0..1000 {
            let c: f64 = rng.gen_range(0.0..=1.0);
            let (a, b) = (rng.gen_range(1.0..3.0), rng.gen_range(1.0..3.0));
            let r = fresnel_dielectric(c, a, b);
            assert!((0.0..=1.0).contains(&r));
        }
    }

    #[test]
    fn polarized_reflectances_average_to_the_exact_one_and_p_vanishes_at_brewster() {
        for (n1, n2) in [(IOR_AIR, IOR_GLASS), (IOR_GLASS, IOR_AIR), (1.0, IOR_WATER)] {
            for k in 0..=100 {
                let c = k as f64 / 100.0;
                let (rs, rp) = fresnel_polarized(c, n1, n2);
                assert!(rs >= rp - 1e-15, "{n1}->{n2} cos {c}: {rs} {rp}");
                assert!((0.5 * (rs + rp) - fresnel_dielectric(c, n1, n2)).abs() < 1e-15);
            }
            let b = brewster_angle(n1, n2);
            let (rs, rp) = fresnel_polarized(b.cos(), n1, n2);
            assert!(rp < 1e-20 && rs > 0.01, "{n1}->{n2}: {rs} {rp}");
        }
        assert_eq!(fresnel_polarized(0.5, 1.2, 1.2), (0.0, 0.0));
    }

    #[test]
    fn schlick_is_close_to_exact() {
        // Schlick's error is largest near grazing incidence: measured maxima 0.036 for
        // glass (at ~85 deg) and 0.059 for water (~84 deg); up to 45 deg it is under 0.01.
        for (n1, n2, worst) in [
            (IOR_AIR, IOR_GLASS, 0.04),
            (IOR_AIR, IOR_WATER, 0.065),
            (IOR_GLASS, IOR_AIR, 0.04),
        ] {
            let mut sum = 0.0;
            for k in 0..=1000 {
                let c = k as f64 / 1000.0;
                let exact = fresnel_dielectric(c, n1, n2);
                let approx = fresnel_schlick(c, n1, n2);
                let err = (exact - approx).abs();
                sum += err;
                assert!(err < worst, "{n1}->{n2} cos {c}: {exact} {approx}");
                // away from grazing (and, leaving glass, away from the critical angle)
                let c_eff = if n1 > n2 {
                    transmitted_cos(c, n1, n2).unwrap_or(1.0)
                } else {
                    c
                };
                if c_eff >= std::f64::consts::FRAC_1_SQRT_2 {
                    assert!(err < 0.01, "{n1}->{n2} cos {c}: {exact} {approx}");
                }
            }
            assert!(
                sum / 1001.0 < 0.02,
                "{n1}->{n2} mean error {}",
                sum / 1001.0
            );
        }
    }
}

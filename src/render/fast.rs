//! The SIMD fragment stage: per-pixel Phong shading eight fragments at a time with
//! AVX2, through the same [`crate::lighting::shade_lanes`] code as the scalar
//! reference, so the bytes are the same (a test says so).
//!
//! Measured on the 1080p grid with four point lights (`polyshade bench
//! grid_phong_4point_1080p.json --threads 1`): the scalar fragment stage is
//! dominated by the lighting; eight lanes divide that part by about six.

use super::{NORMAL_EYE, POS_EYE};
use crate::lighting::{shade_lanes, Lighting, Material};
use crate::scene::Object;

/// Fragments waiting to be shaded together: where they go and their weights.
pub struct Batch {
    pub len: usize,
    pub at: [usize; 8],
    pub weights: [[f32; 8]; 3],
}

impl Batch {
    pub fn new() -> Batch {
        Batch {
            len: 0,
            at: [0; 8],
            weights: [[0.0; 8]; 3],
        }
    }

    #[inline]
    pub fn push(&mut self, at: usize, w: &[f32; 3]) {
        let k = self.len;
        self.at[k] = at;
        for (v, wv) in w.iter().enumerate() {
            self.weights[v][k] = *wv;
        }
        self.len += 1;
    }

    #[inline]
    pub fn is_full(&self) -> bool {
        self.len == 8
    }

    /// The weights as lanes, unused lanes repeating the last fragment (their results
    /// are not written). Only for AVX2 functions (it is inlined into them).
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    fn lane_weights(&mut self) -> [crate::lanes::avx2::F32x8; 3] {
        let len = self.len.max(1);
        for v in 0..3 {
            for k in len..8 {
                self.weights[v][k] = self.weights[v][len - 1];
            }
        }
        std::array::from_fn(|v| crate::lanes::avx2::F32x8::load(&self.weights[v]))
    }
}

impl Default for Batch {
    fn default() -> Self {
        Batch::new()
    }
}

/// True when the AVX2 fragment path can run here.
pub fn available() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        crate::lanes::avx2::available()
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// Eight lanes from `f(0..8)` (the closure is inlined: no indirect calls).
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn lanes_v3(f: impl Fn(usize) -> glam::Vec3) -> crate::lanes::V3<crate::lanes::avx2::F32x8> {
    use crate::lanes::avx2::F32x8;
    let v: [glam::Vec3; 8] = std::array::from_fn(f);
    crate::lanes::V3::new(
        F32x8::load(&std::array::from_fn(|k| v[k].x)),
        F32x8::load(&std::array::from_fn(|k| v[k].y)),
        F32x8::load(&std::array::from_fn(|k| v[k].z)),
    )
}

/// Shades the batch's fragments of one Phong triangle and writes their colors.
/// `vary` holds the triangle's three vertices' varyings.
/// Unused lanes repeat the last fragment and are not written.
///
/// # Safety
/// The CPU must support AVX2 ([`available`]).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
pub unsafe fn flush_phong(
    batch: &mut Batch,
    object: &Object,
    lighting: &Lighting,
    vary: &[&[f32]; 3],
    back_lit: bool,
    color: &mut [u8],
) {
    use crate::lanes::avx2::F32x8;
    use crate::lanes::{Real, V3};
    let len = batch.len;
    if len == 0 {
        return;
    }
    let w = batch.lane_weights();
    let corner = |v: usize, at: usize| {
        V3::<F32x8>::new(
            F32x8::splat(vary[v][at]),
            F32x8::splat(vary[v][at + 1]),
            F32x8::splat(vary[v][at + 2]),
        )
    };
    let interp = |at: usize| {
        corner(0, at)
            .scale(w[0])
            .add(corner(1, at).scale(w[1]))
            .add(corner(2, at).scale(w[2]))
    };
    let pos_eye = interp(POS_EYE);
    let mut normal = interp(NORMAL_EYE).normalize_or_zero();
    let material: &Material = if back_lit {
        normal = normal.neg();
        &object.back_material
    } else {
        &object.material
    };
    let s = shade_lanes::<F32x8>(material, lighting, pos_eye, normal);
    let c = s.primary.add(s.secondary).clamp01();
    let q = |x: F32x8| {
        let mut out = [0.0f32; 8];
        (x * F32x8::splat(255.0)).round().store(&mut out);
        out
    };
    let (r, g, b) = (q(c.x), q(c.y), q(c.z));
    let a = (s.alpha * 255.0).round_ties_even() as u8; // alpha is already in [0, 1]
    for k in 0..len {
        let c = batch.at[k] * 4;
        color[c..c + 4].copy_from_slice(&[r[k] as u8, g[k] as u8, b[k] as u8, a]);
    }
    batch.len = 0;
}

/// Gouraud's vertex lighting for eight vertices at their (eye position, normal):
/// front (and back under two-sided lighting) colors into their varyings (`stride`
/// floats a vertex), as
/// `render::light_vertices` does one at a time.
///
/// # Safety
/// The CPU must support AVX2 ([`available`]).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
pub(crate) unsafe fn light_8_vertices(
    object: &Object,
    lighting: &Lighting,
    two_side: bool,
    eye: &[(glam::Vec3, glam::Vec3)],
    vary: &mut [f32],
    stride: usize,
) {
    let pos: [glam::Vec3; 8] = std::array::from_fn(|k| eye[k].0);
    let normal: [glam::Vec3; 8] = std::array::from_fn(|k| eye[k].1);
    let front = shade_8(&object.material, lighting, &pos, &normal);
    for (v, s) in vary.chunks_exact_mut(stride).zip(&front) {
        super::put_shade(v, super::PRIMARY, s);
    }
    if two_side {
        let neg: [glam::Vec3; 8] = std::array::from_fn(|k| -normal[k]);
        let back = shade_8(&object.back_material, lighting, &pos, &neg);
        for (v, s) in vary.chunks_exact_mut(stride).zip(&back) {
            super::put_shade(v, super::BACK, s);
        }
    }
}

/// [`crate::lighting::shade`] at eight points at once.
///
/// # Safety
/// The CPU must support AVX2 ([`available`]).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
pub(crate) unsafe fn shade_8(
    material: &Material,
    lighting: &Lighting,
    pos: &[glam::Vec3; 8],
    normal: &[glam::Vec3; 8],
) -> [crate::lighting::Shade; 8] {
    use crate::lanes::avx2::F32x8;
    let p = lanes_v3(|k| pos[k]);
    let n = lanes_v3(|k| normal[k]);
    let s = shade_lanes::<F32x8>(material, lighting, p, n);
    let mut c = [[0.0f32; 8]; 6];
    s.primary.x.store(&mut c[0]);
    s.primary.y.store(&mut c[1]);
    s.primary.z.store(&mut c[2]);
    s.secondary.x.store(&mut c[3]);
    s.secondary.y.store(&mut c[4]);
    s.secondary.z.store(&mut c[5]);
    std::array::from_fn(|k| crate::lighting::Shade {
        primary: glam::Vec4::new(c[0][k], c[1][k], c[2][k], s.alpha),
        secondary: glam::Vec3::new(c[3][k], c[4][k], c[5][k]),
    })
}

/// Gouraud fragments eight at a time: the interpolated primary and secondary colors,
/// summed and clamped, as `Shade::weighted(..).color()` and `to_rgba8` do one at a
/// time. `at` is the offset of the colors in the varyings (front or back).
///
/// # Safety
/// The CPU must support AVX2 ([`available`]).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
pub unsafe fn flush_gouraud(batch: &mut Batch, vary: &[&[f32]; 3], at: usize, color: &mut [u8]) {
    use crate::lanes::avx2::F32x8;
    use crate::lanes::{Real, V3};
    let len = batch.len;
    if len == 0 {
        return;
    }
    let w = batch.lane_weights();
    let interp = |i: usize| {
        F32x8::splat(vary[0][at + i]) * w[0]
            + F32x8::splat(vary[1][at + i]) * w[1]
            + F32x8::splat(vary[2][at + i]) * w[2]
    };
    let primary = V3::new(interp(0), interp(1), interp(2));
    let alpha = interp(3);
    let secondary = V3::new(interp(4), interp(5), interp(6));
    let c = primary.add(secondary).clamp01();
    let q = |x: F32x8| {
        let mut out = [0.0f32; 8];
        (x.max(F32x8::splat(0.0)).min(F32x8::splat(1.0)) * F32x8::splat(255.0))
            .round()
            .store(&mut out);
        out
    };
    let (r, g, b, a) = (q(c.x), q(c.y), q(c.z), q(alpha));
    for k in 0..len {
        let p = batch.at[k] * 4;
        color[p..p + 4].copy_from_slice(&[r[k] as u8, g[k] as u8, b[k] as u8, a[k] as u8]);
    }
    batch.len = 0;
}

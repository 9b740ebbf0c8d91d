//! The SIMD fragment stage: per-pixel Phong shading up to 64 fragments at a time
//! with AVX-512 (four chains of 16 lanes) or 32 with AVX2 (four of 8), through the
//! same [`crate::lighting::shade_lanes`] code as the scalar reference, so the bytes
//! are the same (tests say so); and Gouraud's vertex lighting and fragments with AVX2.
//!
//! Phong fragments are gathered across triangles ([`Fragments`]): their eye-space
//! position and normal are interpolated when they are pushed, in the scalar
//! reference's arithmetic, so a batch is full however small the triangles are.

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

/// Independent chains a Phong batch is shaded in: the lighting is one long chain of
/// dependent operations per light (sqrt, divide, log2, exp2), so the core is kept
/// busy by shading several register-wide groups of fragments side by side
/// ([`crate::lanes::X2`]). Measured on the 1080p grid with four point lights, one
/// thread: 1, 2 and 4 chains of AVX-512 took about 74, 62 and 56 ms a frame; of
/// AVX2 about 103, 78 and 66 ms.
pub const CHAINS: usize = 4;

/// The most fragments in a batch (four chains of AVX-512's sixteen lanes).
pub const MAX_LANES: usize = CHAINS * 16;

/// A SIMD width whose instructions this CPU has been checked to run. Only
/// [`Width::detect`] makes one, so holding one is the proof that the functions
/// compiled for its target features may be called.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Width(Isa);

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
enum Isa {
    /// 8 lanes a register (AVX2).
    Avx2,
    /// 16 lanes a register (AVX-512F, and AVX2 for the paths without a 16-lane form).
    Avx512,
}

impl Width {
    /// The widest SIMD this CPU runs with at most `max_lanes` f32 lanes a register
    /// (`None`: no limit); `None` where that is fewer than AVX2's eight.
    pub fn detect(max_lanes: Option<usize>) -> Option<Width> {
        let max = max_lanes.unwrap_or(usize::MAX);
        #[cfg(target_arch = "x86_64")]
        {
            use crate::lanes::{avx2, avx512};
            if max >= 16 && avx512::available() && avx2::available() {
                return Some(Width(Isa::Avx512));
            }
            if max >= 8 && avx2::available() {
                return Some(Width(Isa::Avx2));
            }
        }
        let _ = max;
        None
    }

    /// The number of f32 lanes a register.
    pub fn lanes(self) -> usize {
        match self.0 {
            Isa::Avx2 => 8,
            Isa::Avx512 => 16,
        }
    }

    /// The most fragments a Phong batch holds: [`CHAINS`] registers' worth.
    pub fn batch(self) -> usize {
        CHAINS * self.lanes()
    }
}

/// Phong fragments of any triangles of one object waiting to be shaded together:
/// where each goes, and its interpolated eye-space position and (not yet normalized)
/// normal, one lane each. All of them are front-lit or all back-lit
/// ([`Fragments::set_back_lit`] flushes when that changes).
pub struct Fragments {
    width: Width,
    len: usize,
    back_lit: bool,
    /// Pixel offsets into the color buffer (in pixels).
    at: [u32; MAX_LANES],
    pos: [[f32; MAX_LANES]; 3],
    normal: [[f32; MAX_LANES]; 3],
}

impl Fragments {
    pub fn new(width: Width) -> Fragments {
        Fragments {
            width,
            len: 0,
            back_lit: false,
            at: [0; MAX_LANES],
            pos: [[0.0; MAX_LANES]; 3],
            normal: [[0.0; MAX_LANES]; 3],
        }
    }

    /// Adds a fragment for pixel `at` (an index into `color` in pixels, below 2^32);
    /// flushes (shades and writes the batch) when that fills it.
    #[inline]
    pub fn push(
        &mut self,
        at: usize,
        pos: glam::Vec3,
        normal: glam::Vec3,
        object: &Object,
        lighting: &Lighting,
        color: &mut [u8],
    ) {
        let k = self.len;
        self.at[k] = at as u32;
        for (c, (p, n)) in pos
            .to_array()
            .into_iter()
            .zip(normal.to_array())
            .enumerate()
        {
            self.pos[c][k] = p;
            self.normal[c][k] = n;
        }
        self.len = k + 1;
        if self.len == self.width.batch() {
            self.flush(object, lighting, color);
        }
    }

    /// Makes the following fragments front-lit (`false`) or back-lit, flushing the
    /// waiting ones if that changes.
    #[inline]
    pub fn set_back_lit(
        &mut self,
        back_lit: bool,
        object: &Object,
        lighting: &Lighting,
        color: &mut [u8],
    ) {
        if back_lit != self.back_lit {
            self.flush(object, lighting, color);
            self.back_lit = back_lit;
        }
    }

    /// Shades the waiting fragments and writes their colors, in the order they came
    /// (so of two fragments of one pixel the later stays, as when drawn one by one).
    pub fn flush(&mut self, object: &Object, lighting: &Lighting, color: &mut [u8]) {
        if self.len == 0 {
            return;
        }
        match self.width.0 {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: `Width(Isa::Avx2)` is only made after detecting AVX2.
            Isa::Avx2 => unsafe { flush_phong_avx2(self, object, lighting, color) },
            #[cfg(target_arch = "x86_64")]
            // SAFETY: `Width(Isa::Avx512)` is only made after detecting AVX-512F.
            Isa::Avx512 => unsafe { flush_phong_avx512(self, object, lighting, color) },
            #[cfg(not(target_arch = "x86_64"))]
            _ => unreachable!("no SIMD width is detected off x86-64"),
        }
        self.len = 0;
    }
}

/// The Phong fragment shader over `L`'s lanes: normalize, negate for back-lit,
/// [`shade_lanes`], clamp and quantize, as `fragment_color` and `to_rgba8` do one
/// fragment at a time. Unused lanes repeat the last fragment and are not written.
#[inline(always)]
fn shade_fragments<L: crate::lanes::Lanes>(
    f: &mut Fragments,
    object: &Object,
    lighting: &Lighting,
    color: &mut [u8],
) {
    use crate::lanes::V3;
    let len = f.len;
    debug_assert!(len >= 1 && len <= L::N);
    for lane in f.pos.iter_mut().chain(f.normal.iter_mut()) {
        let last = lane[len - 1];
        lane[len..L::N].fill(last);
    }
    let load = |v: &[[f32; MAX_LANES]; 3]| {
        V3::new(
            L::load_lanes(&v[0]),
            L::load_lanes(&v[1]),
            L::load_lanes(&v[2]),
        )
    };
    let pos_eye = load(&f.pos);
    let mut normal = load(&f.normal).normalize_or_zero();
    let material: &Material = if f.back_lit {
        normal = normal.neg();
        &object.back_material
    } else {
        &object.material
    };
    let s = shade_lanes::<L>(material, lighting, pos_eye, normal);
    let c = s.primary.add(s.secondary).clamp01();
    let q = |x: L| (x * L::splat(255.0)).round();
    // alpha is already in [0, 1]
    let a = L::splat((s.alpha * 255.0).round_ties_even());
    let mut px = [0u32; MAX_LANES];
    L::pack_rgba8(q(c.x), q(c.y), q(c.z), a, &mut px);
    for (&at, px) in f.at[..len].iter().zip(px) {
        let at = at as usize * 4;
        color[at..at + 4].copy_from_slice(&px.to_le_bytes());
    }
}

/// [`shade_fragments`] with AVX2: one, two or four chains of eight lanes, the
/// fewest that hold the batch (a partial batch costs no more than it needs).
///
/// # Safety
/// The CPU must support AVX2 ([`available`]).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn flush_phong_avx2(
    f: &mut Fragments,
    object: &Object,
    lighting: &Lighting,
    color: &mut [u8],
) {
    use crate::lanes::{avx2::F32x8, X2};
    match f.len {
        0..=8 => shade_fragments::<F32x8>(f, object, lighting, color),
        9..=16 => shade_fragments::<X2<F32x8>>(f, object, lighting, color),
        _ => shade_fragments::<X2<X2<F32x8>>>(f, object, lighting, color),
    }
}

/// [`shade_fragments`] with AVX-512: one, two or four chains of sixteen lanes, the
/// fewest that hold the batch.
///
/// # Safety
/// The CPU must support AVX-512F ([`crate::lanes::avx512::available`]).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn flush_phong_avx512(
    f: &mut Fragments,
    object: &Object,
    lighting: &Lighting,
    color: &mut [u8],
) {
    use crate::lanes::{avx512::F32x16, X2};
    match f.len {
        0..=16 => shade_fragments::<F32x16>(f, object, lighting, color),
        17..=32 => shade_fragments::<X2<F32x16>>(f, object, lighting, color),
        _ => shade_fragments::<X2<X2<F32x16>>>(f, object, lighting, color),
    }
}

/// Gouraud's vertex lighting for eight vertices: front (and back under two-sided
/// lighting) colors into the varyings, as `render::light_vertices` does one at a time.
///
/// # Safety
/// The CPU must support AVX2 ([`available`]).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
pub(crate) unsafe fn light_8_vertices(
    object: &Object,
    lighting: &Lighting,
    two_side: bool,
    verts: &mut [super::VertexOut],
) {
    let pos: [glam::Vec3; 8] = std::array::from_fn(|k| verts[k].eye);
    let normal: [glam::Vec3; 8] = std::array::from_fn(|k| verts[k].normal);
    let front = shade_8(&object.material, lighting, &pos, &normal);
    for (v, s) in verts.iter_mut().zip(&front) {
        super::put_shade(&mut v.clip.varyings, super::PRIMARY, s);
    }
    if two_side {
        let neg: [glam::Vec3; 8] = std::array::from_fn(|k| -normal[k]);
        let back = shade_8(&object.back_material, lighting, &pos, &neg);
        for (v, s) in verts.iter_mut().zip(&back) {
            super::put_shade(&mut v.clip.varyings, super::BACK, s);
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
    use crate::lanes::V3;
    let lanes = |f: &dyn Fn(usize) -> f32| F32x8::load(&std::array::from_fn(f));
    let p = V3::new(
        lanes(&|k| pos[k].x),
        lanes(&|k| pos[k].y),
        lanes(&|k| pos[k].z),
    );
    let n = V3::new(
        lanes(&|k| normal[k].x),
        lanes(&|k| normal[k].y),
        lanes(&|k| normal[k].z),
    );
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lighting::{shade, Light, LightModel, Specular};
    use glam::{Vec3, Vec4};

    /// Every batch length of every width here (so each of the one-, two- and
    /// four-chain kernels) against the scalar fragment shader, front and back lit.
    #[test]
    fn every_batch_length_gives_the_scalar_bytes() {
        let mut seed = 0x1234_5678u32;
        let mut next = move || {
            seed ^= seed << 13;
            seed ^= seed >> 17;
            seed ^= seed << 5;
            seed as f32 / u32::MAX as f32
        };
        let mut v3 = |s: f32| Vec3::new(next() - 0.5, next() - 0.5, next() - 0.5) * s;
        let lights: Vec<Light> = (0..3)
            .map(|k| Light {
                position: if k == 0 {
                    v3(2.0).extend(0.0)
                } else {
                    v3(4.0).extend(1.0)
                },
                ambient: Vec4::new(0.1, 0.05, 0.0, 1.0),
                specular: Vec4::ONE,
                spot_cutoff: if k == 2 { 60.0 } else { 180.0 },
                spot_exponent: 4.0,
                attenuation: [0.5, 0.3, 0.2],
                ..Light::point(Vec3::ZERO, Vec3::new(0.9, 0.7, 0.5))
            })
            .collect();
        let model = LightModel {
            local_viewer: true,
            two_side: true,
            ..LightModel::default()
        };
        let lighting = Lighting::new(&model, &lights, &glam::Mat4::IDENTITY, Specular::BlinnPhong);
        let material = Material {
            specular: Vec4::new(0.8, 0.6, 0.4, 1.0),
            shininess: 37.0,
            ..Material::default()
        };
        let mut object = Object::new(
            std::sync::Arc::new(crate::Mesh::default()),
            material,
            crate::scene::Shading::Phong,
        );
        object.back_material = Material {
            diffuse: Vec4::new(0.2, 0.9, 0.3, 0.5),
            shininess: 3.0,
            ..material
        };
        let widths: Vec<Width> = [Some(8), None]
            .into_iter()
            .filter_map(Width::detect)
            .collect();
        for width in widths {
            for len in 1..=width.batch() {
                for back_lit in [false, true] {
                    let frags: Vec<(Vec3, Vec3)> = (0..len)
                        .map(|k| {
                            let n = if k % 11 == 5 { Vec3::ZERO } else { v3(3.0) };
                            (v3(4.0) - Vec3::Z * 2.0, n)
                        })
                        .collect();
                    let mut color = vec![0u8; 4 * len];
                    let mut batch = Fragments::new(width);
                    batch.set_back_lit(back_lit, &object, &lighting, &mut color);
                    for (k, &(p, n)) in frags.iter().enumerate() {
                        batch.push(k, p, n, &object, &lighting, &mut color);
                    }
                    batch.flush(&object, &lighting, &mut color);
                    for (k, &(p, n)) in frags.iter().enumerate() {
                        let n = n.normalize_or_zero();
                        let s = if back_lit {
                            shade(&object.back_material, &lighting, p, -n)
                        } else {
                            shade(&object.material, &lighting, p, n)
                        };
                        let want = super::super::to_rgba8(s.color());
                        assert_eq!(
                            color[4 * k..4 * k + 4],
                            want,
                            "{width:?}, {len} fragments, back {back_lit}, fragment {k}"
                        );
                    }
                }
            }
        }
    }
}

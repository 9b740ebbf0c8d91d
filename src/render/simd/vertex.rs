//! The vertex stage 16 vertices at a time with AVX-512F or 8 with AVX2 and FMA: the
//! transform, the divide by w, the normal matrix and GL_NORMALIZE, the clip test,
//! the viewport map and snapping, and for Gouraud the lighting
//! ([`crate::lighting::shade_lanes`] on the same lanes), in the same IEEE operations
//! as the scalar reference (the per-vertex closure in [`crate::render::vertex_stage`]), so
//! the bits are the same (the tests below compare them on edge cases).
//!
//! The scalar reference is bound by its divides and square root (four divides and a
//! square root a vertex, one at a time) and by its branches; here they are a
//! register's worth at once. What is left is mostly writing the bytes of a vertex
//! (a 20-byte record, and Phong's six floats of varyings): with AVX-512 the
//! lanes are interleaved by two-table permutes into whole registers (sixteen records
//! in five stores), with AVX2 by 4x4 transposes (16-byte stores). On the flat bench
//! sphere (783k vertices, one thread) the permutes took the stage from 5.2 to 4.6
//! ms; the same bytes stored without interleaving took 3.4 ms, and the stage
//! without its stores 2.2 ms. (The flat modes have since stopped writing varyings.)
//!
//! [`Kernel::provoking_colors`] is GL_FLAT's polygon color on the same lanes: the
//! provoking vertex's eye position and normal, computed again from the mesh (the
//! same operations), and lit.

use super::fast::Width;
use crate::lanes::{Lanes, Real, V3};
use crate::lighting::{Lighting, Material};
use crate::render::buffers::{Transforms, VertexOut};
use crate::scene::{Object, Shading};
use glam::Vec3;

// The stores below write `VertexOut` field by field: its layout is asserted beside
// its definition.

/// What the SIMD vertex stage writes into the varyings besides the records.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Output {
    /// Nothing (the flat modes: the records only).
    Window,
    /// The eye-space position and normal at [`crate::render::buffers::POS_EYE`] and
    /// [`crate::render::buffers::NORMAL_EYE`] (Phong).
    EyeAndNormal,
    /// Gouraud: the lit colors at [`crate::render::buffers::PRIMARY`], and at [`crate::render::buffers::BACK`] under
    /// two-sided lighting.
    Lit { two_side: bool },
}

/// The SIMD vertex stage of one object, for the vertices of a group.
pub(crate) struct Kernel<'a> {
    width: Width,
    t: &'a Transforms,
    normalize: bool,
    output: Output,
    material: &'a Material,
    back_material: &'a Material,
    lighting: &'a Lighting,
    stride: usize,
}

impl<'a> Kernel<'a> {
    /// The kernel at `width`, or `None` where this CPU lacks FMA (every AVX-512F CPU
    /// has it; AVX2 ones practically all) or the target is not x86-64.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        width: Width,
        t: &'a Transforms,
        normalize: bool,
        output: Output,
        material: &'a Material,
        back_material: &'a Material,
        lighting: &'a Lighting,
        stride: usize,
    ) -> Option<Kernel<'a>> {
        let needs = match output {
            Output::Window => 0,
            Output::EyeAndNormal => crate::render::buffers::NORMAL_EYE + 3,
            Output::Lit { two_side: false } => crate::render::buffers::PRIMARY + 7,
            Output::Lit { two_side: true } => crate::render::buffers::BACK + 7,
        };
        assert!(stride >= needs, "{stride} varyings cannot hold {output:?}");
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("fma") {
            return Some(Kernel {
                width,
                t,
                normalize,
                output,
                material,
                back_material,
                lighting,
                stride,
            });
        }
        let _ = (width, t, normalize, material, back_material, lighting);
        None
    }

    /// Vertices `0..n` of the arrays, `n` the most lanes' multiple that all of them
    /// hold (the caller does the rest with the scalar reference); returns `n`.
    pub fn run(
        &self,
        positions: &[Vec3],
        normals: &[Vec3],
        out: &mut [VertexOut],
        vary: &mut [f32],
    ) -> usize {
        let lanes = self.width.lanes();
        let len = positions
            .len()
            .min(normals.len())
            .min(out.len())
            .min(vary.len().checked_div(self.stride).unwrap_or(usize::MAX));
        let n = len / lanes * lanes;
        #[cfg(target_arch = "x86_64")]
        {
            let (p, nrm) = (positions.as_ptr(), normals.as_ptr());
            let (o, v) = (out.as_mut_ptr(), vary.as_mut_ptr());
            // SAFETY: a `Width` proves AVX2 (8 lanes) or AVX-512F and AVX2 (16 lanes);
            // `new` checked FMA. The arrays hold `n` vertices (`n * stride` floats).
            unsafe {
                match lanes {
                    16 => avx512(self, p, nrm, o, v, n),
                    _ => avx2(self, p, nrm, o, v, n),
                }
            }
        }
        n
    }

    /// GL_FLAT's polygon colors (front, back) of the first triangles of `tris`, a
    /// register of them at a time, pushed onto `out`: `crate::render::reference::primitive::flat_colors` for
    /// `Shading::FlatProvoking` (without optics), the same bits. Returns how many it
    /// did, the most lanes' multiple; the caller does the rest.
    pub fn provoking_colors(
        &self,
        tris: &[[u32; 3]],
        positions: &[Vec3],
        normals: &[Vec3],
        two_side: bool,
        out: &mut Vec<([u8; 4], [u8; 4])>,
    ) -> usize {
        let lanes = self.width.lanes();
        let n = tris.len() / lanes * lanes;
        #[cfg(target_arch = "x86_64")]
        // SAFETY: a `Width` proves AVX2 (8 lanes) or AVX-512F and AVX2 (16 lanes);
        // `new` checked FMA.
        unsafe {
            match lanes {
                16 => provoking_avx512(self, &tris[..n], positions, normals, two_side, out),
                _ => provoking_avx2(self, &tris[..n], positions, normals, two_side, out),
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        let _ = (positions, normals, two_side, out);
        n
    }
}

/// # Safety
/// AVX-512F, AVX2 and FMA; `n` vertices at each pointer, a multiple of 16.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx2,fma")]
unsafe fn avx512(
    k: &Kernel,
    p: *const Vec3,
    nrm: *const Vec3,
    out: *mut VertexOut,
    vary: *mut f32,
    n: usize,
) {
    use crate::lanes::avx512::F32x16;
    let mut i = 0;
    while i < n {
        block::<F32x16>(k, p.add(i), nrm.add(i), out.add(i), vary.add(i * k.stride));
        i += 16;
    }
}

/// # Safety
/// AVX2 and FMA; `n` vertices at each pointer, a multiple of 8.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn avx2(
    k: &Kernel,
    p: *const Vec3,
    nrm: *const Vec3,
    out: *mut VertexOut,
    vary: *mut f32,
    n: usize,
) {
    use crate::lanes::avx2::F32x8;
    let mut i = 0;
    while i < n {
        block::<F32x8>(k, p.add(i), nrm.add(i), out.add(i), vary.add(i * k.stride));
        i += 8;
    }
}

/// What the vertex stage needs of a lane type beyond [`Real`]. Only for functions
/// compiled for the type's target features and FMA.
#[cfg(target_arch = "x86_64")]
trait VertexLanes: Lanes {
    /// `N` vectors from `p` (unaligned, 12 bytes apart), one lane each.
    ///
    /// # Safety
    /// `p` points at `N` readable `Vec3`.
    unsafe fn load_vec3(p: *const Vec3) -> V3<Self>;
    /// [`crate::render::raster::snap`] as i32 bits: `self * 256` (exact) rounded to the
    /// nearest integer, halves to even, for |self| < 2^22.
    fn snap(self) -> Self;
    /// `a - b` of the i32 bits, wrapping.
    fn sub_i32(a: Self, b: Self) -> Self;
    /// `N` records of `M` floats to `dst` and on: record `k` is lane `k` of each of
    /// `fields`.
    ///
    /// # Safety
    /// `N * M` floats writable at `dst`.
    unsafe fn store_records<const M: usize>(fields: [Self; M], dst: *mut f32);
    /// The position and normal of each of the first `N` triangles' provoking
    /// (last) vertex, one lane each; a zero position and normal for a vertex
    /// outside the arrays.
    ///
    /// # Safety
    /// `tris` holds at least `N` triangles.
    #[inline(always)]
    unsafe fn provoking_vertices(
        tris: &[[u32; 3]],
        positions: &[Vec3],
        normals: &[Vec3],
    ) -> (V3<Self>, V3<Self>) {
        copied_provoking_vertices(tris, positions, normals)
    }
}

/// [`VertexLanes::provoking_vertices`] vertex by vertex: each copied into a block,
/// then loaded a lane each.
///
/// # Safety
/// The target features of `R`.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn copied_provoking_vertices<R: VertexLanes>(
    tris: &[[u32; 3]],
    positions: &[Vec3],
    normals: &[Vec3],
) -> (V3<R>, V3<R>) {
    let mut p = [Vec3::ZERO; 16];
    let mut n = [Vec3::ZERO; 16];
    for j in 0..R::N.min(16).min(tris.len()) {
        let i = tris[j][2] as usize;
        p[j] = positions.get(i).copied().unwrap_or(Vec3::ZERO);
        n[j] = normals.get(i).copied().unwrap_or(Vec3::ZERO);
    }
    // SAFETY: 16 vectors each (at most `N`).
    (R::load_vec3(p.as_ptr()), R::load_vec3(n.as_ptr()))
}

#[cfg(target_arch = "x86_64")]
impl VertexLanes for crate::lanes::avx2::F32x8 {
    /// # Safety
    /// As [`VertexLanes::load_vec3`]: AVX2 and FMA, and 8 readable `Vec3` at `p`.
    #[inline(always)]
    unsafe fn load_vec3(p: *const Vec3) -> V3<Self> {
        use crate::lanes::avx2::F32x8;
        use std::arch::x86_64::*;
        // a = x0 y0 z0 x1 y1 z1 x2 y2, b = z2 x3 y3 z3 x4 y4 z4 x5,
        // c = y5 z5 x6 y6 z6 x7 y7 z7: two blends put each component's eight
        // values in distinct places, one permute puts them in order (on the flat
        // bench sphere 5.2 ms, against 5.5 with three gathers)
        let f = p.cast::<f32>();
        let (a, b, c) = (
            _mm256_loadu_ps(f),
            _mm256_loadu_ps(f.add(8)),
            _mm256_loadu_ps(f.add(16)),
        );
        let x = _mm256_blend_ps::<0x24>(_mm256_blend_ps::<0x92>(a, b), c);
        let y = _mm256_blend_ps::<0x49>(_mm256_blend_ps::<0x24>(a, b), c);
        let z = _mm256_blend_ps::<0x92>(_mm256_blend_ps::<0x49>(a, b), c);
        let perm = |v: __m256, i: [i32; 8]| {
            F32x8(_mm256_permutevar8x32_ps(
                v,
                _mm256_setr_epi32(i[0], i[1], i[2], i[3], i[4], i[5], i[6], i[7]),
            ))
        };
        V3::new(
            perm(x, [0, 3, 6, 1, 4, 7, 2, 5]),
            perm(y, [1, 4, 7, 2, 5, 0, 3, 6]),
            perm(z, [2, 5, 0, 3, 6, 1, 4, 7]),
        )
    }
    #[inline(always)]
    fn snap(self) -> Self {
        use std::arch::x86_64::*;
        // SAFETY: register operations only; AVX2 per the trait's rule.
        unsafe {
            let v = (self * Self::splat(256.0)).round();
            Self(_mm256_castsi256_ps(_mm256_cvttps_epi32(v.0)))
        }
    }
    #[inline(always)]
    fn sub_i32(a: Self, b: Self) -> Self {
        use std::arch::x86_64::*;
        // SAFETY: register operations only; AVX2 per the trait's rule.
        unsafe {
            Self(_mm256_castsi256_ps(_mm256_sub_epi32(
                _mm256_castps_si256(a.0),
                _mm256_castps_si256(b.0),
            )))
        }
    }
    /// # Safety
    /// As [`VertexLanes::store_records`]: AVX2 and FMA, and `8 * M` floats writable
    /// at `dst`.
    #[inline(always)]
    unsafe fn store_records<const M: usize>(fields: [Self; M], dst: *mut f32) {
        // four fields at a time by 4x4 transposes (16-byte stores), then two, then one
        let f = fields.map(|f| f.0);
        let mut c = 0;
        while c < M {
            match M - c {
                1 => store1(f[c], dst.add(c), M),
                2 => store2(f[c], f[c + 1], dst.add(c), M),
                3 => {
                    store2(f[c], f[c + 1], dst.add(c), M);
                    store1(f[c + 2], dst.add(c + 2), M);
                }
                _ => store4(f[c], f[c + 1], f[c + 2], f[c + 3], dst.add(c), M),
            }
            c += 4;
        }
    }
}

#[cfg(target_arch = "x86_64")]
impl VertexLanes for crate::lanes::avx512::F32x16 {
    /// # Safety
    /// As [`VertexLanes::load_vec3`]: AVX-512F and FMA, and 16 readable `Vec3` at
    /// `p`.
    #[inline(always)]
    unsafe fn load_vec3(p: *const Vec3) -> V3<Self> {
        use crate::lanes::avx512::F32x16;
        use std::arch::x86_64::*;
        // gathers: on the flat bench sphere 4.5 ms against 4.7 for three loads and
        // six two-table permutes (which compete with the stores' permutes)
        let f = p.cast::<f32>();
        let idx = _mm512_setr_epi32(0, 3, 6, 9, 12, 15, 18, 21, 24, 27, 30, 33, 36, 39, 42, 45);
        V3::new(
            F32x16(_mm512_i32gather_ps::<4>(idx, f.cast())),
            F32x16(_mm512_i32gather_ps::<4>(idx, f.add(1).cast())),
            F32x16(_mm512_i32gather_ps::<4>(idx, f.add(2).cast())),
        )
    }
    /// Gathered straight from the triangles and the arrays (the indices, then
    /// each component where the index is inside its array), instead of copied
    /// vertex by vertex into a block and gathered from there: on the faceted
    /// bench sphere (GL_FLAT) that copy was most of `provoking_avx512`.
    ///
    /// # Safety
    /// As [`VertexLanes::provoking_vertices`]: AVX-512F and FMA, and at least 16
    /// triangles in `tris`.
    #[inline(always)]
    unsafe fn provoking_vertices(
        tris: &[[u32; 3]],
        positions: &[Vec3],
        normals: &[Vec3],
    ) -> (V3<Self>, V3<Self>) {
        use crate::lanes::avx512::F32x16;
        use std::arch::x86_64::*;
        // (the gathers' i32 offsets: three floats a vertex)
        let fits = |a: &[Vec3]| a.len() <= (i32::MAX / 3) as usize;
        if tris.len() < 16 || !fits(positions) || !fits(normals) {
            return copied_provoking_vertices(tris, positions, normals);
        }
        // the last index of each of sixteen triangles (three u32 apart)
        let third = _mm512_setr_epi32(2, 5, 8, 11, 14, 17, 20, 23, 26, 29, 32, 35, 38, 41, 44, 47);
        let vi = _mm512_i32gather_epi32::<4>(third, tris.as_ptr().cast());
        let at = _mm512_add_epi32(_mm512_add_epi32(vi, vi), vi);
        let gather = |a: &[Vec3]| {
            // (indices past the end, unsigned, read nothing and give zero)
            let inside = _mm512_cmplt_epu32_mask(vi, _mm512_set1_epi32(a.len() as i32));
            let f = a.as_ptr().cast::<f32>();
            let c = |k: usize| {
                // SAFETY: only the lanes `inside` are read, at `3 i + k < 3 len`.
                F32x16(_mm512_mask_i32gather_ps::<4>(
                    _mm512_setzero_ps(),
                    inside,
                    at,
                    f.wrapping_add(k).cast(),
                ))
            };
            V3::new(c(0), c(1), c(2))
        };
        (gather(positions), gather(normals))
    }
    #[inline(always)]
    fn snap(self) -> Self {
        use std::arch::x86_64::*;
        // SAFETY: register operations only; AVX-512F per the trait's rule.
        unsafe {
            let v = (self * Self::splat(256.0)).round();
            Self(_mm512_castsi512_ps(_mm512_cvttps_epi32(v.0)))
        }
    }
    #[inline(always)]
    fn sub_i32(a: Self, b: Self) -> Self {
        use std::arch::x86_64::*;
        // SAFETY: register operations only; AVX-512F per the trait's rule.
        unsafe {
            Self(_mm512_castsi512_ps(_mm512_sub_epi32(
                _mm512_castps_si512(a.0),
                _mm512_castps_si512(b.0),
            )))
        }
    }
    /// # Safety
    /// As [`VertexLanes::store_records`]: AVX-512F and FMA, and `16 * M` floats
    /// writable at `dst`.
    #[inline(always)]
    unsafe fn store_records<const M: usize>(fields: [Self; M], dst: *mut f32) {
        use std::arch::x86_64::*;
        // the 16 M floats as M whole registers, each put together from the fields
        // two at a time (one two-table permute each) and blended
        let (index, take) = const { &interleave(M) };
        for r in 0..M {
            let mut reg = pair::<M>(&fields, 0, &index[r][0]);
            for c in (2..M).step_by(2) {
                reg = _mm512_mask_blend_ps(
                    take[r][c / 2],
                    reg,
                    pair::<M>(&fields, c, &index[r][c / 2]),
                );
            }
            _mm512_storeu_ps(dst.add(16 * r), reg);
        }
    }
}

/// Fields `c` and `c + 1` (or `c` alone, the last of an odd number) of
/// [`VertexLanes::store_records`] permuted by `index`.
///
/// # Safety
/// AVX-512F.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn pair<const M: usize>(
    fields: &[crate::lanes::avx512::F32x16; M],
    c: usize,
    index: &[i32; 16],
) -> std::arch::x86_64::__m512 {
    use std::arch::x86_64::*;
    let i = _mm512_loadu_si512(index.as_ptr().cast());
    match c + 1 < M {
        true => _mm512_permutex2var_ps(fields[c].0, i, fields[c + 1].0),
        false => _mm512_permutexvar_ps(i, fields[c].0),
    }
}

/// For [`store_records`] of `m` fields with AVX-512 (`m` at most [`MAX_FIELDS`]): for
/// each output register and pair of fields `2p`, `2p + 1`, the permute indices that
/// put their floats in place, and the lanes that they fill.
///
/// [`store_records`]: VertexLanes::store_records
#[cfg(target_arch = "x86_64")]
#[allow(clippy::type_complexity)]
const fn interleave(
    m: usize,
) -> (
    [[[i32; 16]; MAX_FIELDS / 2]; MAX_FIELDS],
    [[u16; MAX_FIELDS / 2]; MAX_FIELDS],
) {
    assert!(m <= MAX_FIELDS);
    let mut index = [[[0; 16]; MAX_FIELDS / 2]; MAX_FIELDS];
    let mut take = [[0; MAX_FIELDS / 2]; MAX_FIELDS];
    let mut r = 0;
    while r < m {
        let mut i = 0;
        while i < 16 {
            let f = 16 * r + i;
            let (record, field) = (f / m, f % m);
            // field 2p from the first table, 2p + 1 from the second
            index[r][field / 2][i] = (record + 16 * (field % 2)) as i32;
            take[r][field / 2] |= 1 << i;
            i += 1;
        }
        r += 1;
    }
    (index, take)
}

/// The most fields a record of [`VertexLanes::store_records`] has (Gouraud's two
/// colors).
#[cfg(target_arch = "x86_64")]
const MAX_FIELDS: usize = 14;

/// Eight rows of four floats, row `k` the lanes `k` of `a`, `b`, `c`, `d`, to
/// `dst + k * stride`.
///
/// # Safety
/// AVX2; the eight rows writable.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn store4(
    a: std::arch::x86_64::__m256,
    b: std::arch::x86_64::__m256,
    c: std::arch::x86_64::__m256,
    d: std::arch::x86_64::__m256,
    dst: *mut f32,
    stride: usize,
) {
    use std::arch::x86_64::*;
    // a 4x4 transpose in each 128-bit half: rows k and k + 4 in register k
    let (ab_lo, ab_hi) = (_mm256_unpacklo_ps(a, b), _mm256_unpackhi_ps(a, b));
    let (cd_lo, cd_hi) = (_mm256_unpacklo_ps(c, d), _mm256_unpackhi_ps(c, d));
    let rows = [
        _mm256_shuffle_ps::<0x44>(ab_lo, cd_lo),
        _mm256_shuffle_ps::<0xee>(ab_lo, cd_lo),
        _mm256_shuffle_ps::<0x44>(ab_hi, cd_hi),
        _mm256_shuffle_ps::<0xee>(ab_hi, cd_hi),
    ];
    for (k, r) in rows.into_iter().enumerate() {
        _mm_storeu_ps(dst.add(k * stride), _mm256_castps256_ps128(r));
        _mm_storeu_ps(dst.add((k + 4) * stride), _mm256_extractf128_ps::<1>(r));
    }
}

/// Eight rows of two floats (lanes `k` of `a` and `b`) to `dst + k * stride`.
///
/// # Safety
/// AVX2; the eight rows writable.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn store2(
    a: std::arch::x86_64::__m256,
    b: std::arch::x86_64::__m256,
    dst: *mut f32,
    stride: usize,
) {
    use std::arch::x86_64::*;
    // rows 0 1 | 4 5 and 2 3 | 6 7
    let pairs = [_mm256_unpacklo_ps(a, b), _mm256_unpackhi_ps(a, b)];
    for (k, r) in pairs.into_iter().enumerate() {
        let lo = _mm256_castpd256_pd128(_mm256_castps_pd(r));
        let hi = _mm256_extractf128_pd::<1>(_mm256_castps_pd(r));
        let row = |j: usize| dst.add((2 * k + j) * stride).cast::<f64>();
        _mm_storel_pd(row(0), lo);
        _mm_storeh_pd(row(1), lo);
        _mm_storel_pd(row(4), hi);
        _mm_storeh_pd(row(5), hi);
    }
}

/// Eight rows of one float (lane `k` of `a`) to `dst + k * stride`.
///
/// # Safety
/// AVX2; the eight rows writable.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn store1(a: std::arch::x86_64::__m256, dst: *mut f32, stride: usize) {
    let mut v = [0.0f32; 8];
    std::arch::x86_64::_mm256_storeu_ps(v.as_mut_ptr(), a);
    for (k, v) in v.into_iter().enumerate() {
        dst.add(k * stride).write(v);
    }
}

/// The four rows of `m * (x, y, z, 1)` ([`transform`] for each).
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn transform4<R: Real>(m: &glam::Mat4, p: V3<R>) -> [R; 4] {
    [
        transform(m, 0, p),
        transform(m, 1, p),
        transform(m, 2, p),
        transform(m, 3, p),
    ]
}

/// Row `j` of `m * n`, in glam's order: `(c0 x + c1 y) + c2 z`.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn mat3_row<R: Real>(m: &glam::Mat3, j: usize, n: V3<R>) -> R {
    R::splat(m.x_axis[j]) * n.x + R::splat(m.y_axis[j]) * n.y + R::splat(m.z_axis[j]) * n.z
}

/// `m * (x, y, z, 1)` for the rows `rows` of a column-major 4x4 matrix, in glam's
/// order: `((c0 x + c1 y) + c2 z) + c3` (the `* 1.0` is exact).
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn transform<R: Real>(m: &glam::Mat4, row: usize, p: V3<R>) -> R {
    let c = |axis: glam::Vec4| R::splat(axis[row]);
    c(m.x_axis) * p.x + c(m.y_axis) * p.y + c(m.z_axis) * p.z + c(m.w_axis)
}

/// One register of vertices: the scalar reference's operations lane by lane.
///
/// # Safety
/// The target features of `R` and FMA; `R::N` vertices at `p`, `nrm`, `out` and
/// `R::N * k.stride` floats at `vary`.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn block<R: VertexLanes>(
    k: &Kernel,
    p: *const Vec3,
    nrm: *const Vec3,
    out: *mut VertexOut,
    vary: *mut f32,
) {
    let t = k.t;
    let zero = R::splat(0.0);
    let pos = R::load_vec3(p);
    let normal = R::load_vec3(nrm);

    // No closures for the heavy parts here: `block` has no target features of its
    // own, so a closure it does not inline is compiled without them, and every lane
    // operation in it becomes a call (ten times slower, seen on the faceted bench
    // sphere when `array::from_fn` made the rows). `#[inline(always)]` fns inline.
    let clip = transform4(&t.mvp, pos);

    // clip::inside: each plane's dot product reduces to one add or subtract (the
    // zero and unit coefficients are exact on finite coordinates), `>= 0`
    let all = |m: &[R::Mask]| m.iter().fold(m[0], |a, &b| R::and(a, b));
    let finite = all(&[
        pos.x.is_finite(),
        pos.y.is_finite(),
        pos.z.is_finite(),
        normal.x.is_finite(),
        normal.y.is_finite(),
        normal.z.is_finite(),
        clip[0].is_finite(),
        clip[1].is_finite(),
        clip[2].is_finite(),
        clip[3].is_finite(),
    ]);
    let [x, y, z, w] = clip;
    let gw = R::splat(t.guard) * w;
    let inside = R::and(
        finite,
        all(&[
            zero.le(z + w),
            zero.le(w - z),
            zero.le(gw - x),
            zero.le(gw + x),
            zero.le(gw - y),
            zero.le(gw + y),
        ]),
    );

    // window_vertex_body
    let inv_w = R::splat(1.0) / w;
    let map = |c: R, s: f32| (c * inv_w).mul_add(R::splat(s), R::splat(s));
    let x_win = map(x, t.half_w);
    let y_down = map(-y, t.half_h);
    let z_win = map(z, 0.5);
    let limit = R::splat((1u64 << 22) as f32);
    let within = |v: R| R::and(limit.gt(v), v.gt(-limit));
    let snapped = R::and(
        inside,
        all(&[within(x_win), within(y_down), inv_w.is_finite()]),
    );
    let fixed_height = R::splat(f32::from_bits(
        ((t.height as i64) << crate::render::raster::SUBPIXEL_BITS) as i32 as u32,
    ));
    let fx = R::select(snapped, x_win.snap(), zero);
    let fy = R::select(snapped, R::sub_i32(fixed_height, y_down.snap()), zero);
    let z_out = R::select(inside, z_win, zero);
    let inv_w_out = R::select(snapped, inv_w, zero);
    let (x_out, y_out) = (
        R::select(snapped, x_win, zero),
        R::select(snapped, y_down, zero),
    );
    // the flags of the record's last word: `finite` in its first byte, `inside` in
    // its second (inside implies finite)
    let word = |w: u32| R::splat(f32::from_bits(w));
    let flags = R::select(inside, word(0x101), R::select(finite, word(1), zero));
    R::store_records(
        [fx, fy, z_out, inv_w_out, x_out, y_out, flags],
        out.cast::<f32>(),
    );

    match k.output {
        // the records only: no eye position or normal to compute
        Output::Window => {}
        Output::EyeAndNormal => {
            debug_assert_eq!(
                (
                    crate::render::buffers::POS_EYE,
                    crate::render::buffers::NORMAL_EYE,
                    k.stride
                ),
                (0, 3, 6)
            );
            let (pos_eye, normal_eye) = eye_space(k, pos, normal);
            let fields = [
                pos_eye.x,
                pos_eye.y,
                pos_eye.z,
                normal_eye.x,
                normal_eye.y,
                normal_eye.z,
            ];
            R::store_records(fields, vary);
        }
        Output::Lit { two_side } => {
            debug_assert_eq!(
                (
                    crate::render::buffers::PRIMARY,
                    crate::render::buffers::BACK
                ),
                (0, 7)
            );
            let (pos_eye, normal_eye) = eye_space(k, pos, normal);
            let front = lit::<R>(k, k.material, pos_eye, normal_eye);
            if two_side {
                let back = lit::<R>(k, k.back_material, pos_eye, normal_eye.neg());
                debug_assert_eq!(k.stride, 14);
                let [r, g, b, a, sr, sg, sb] = front;
                let [br, bg, bb, ba, bsr, bsg, bsb] = back;
                let both = [r, g, b, a, sr, sg, sb, br, bg, bb, ba, bsr, bsg, bsb];
                R::store_records(both, vary);
            } else {
                debug_assert_eq!(k.stride, 7);
                R::store_records(front, vary);
            }
        }
    }
}

/// [`crate::render::reference::vertex::eye_and_normal`] on a register of vertices: the eye-space position and
/// normal (normalized under GL_NORMALIZE).
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn eye_space<R: Real>(k: &Kernel, pos: V3<R>, normal: V3<R>) -> (V3<R>, V3<R>) {
    let t = k.t;
    let eye = transform4(&t.mv, pos);
    let pos_eye = V3::new(eye[0] / eye[3], eye[1] / eye[3], eye[2] / eye[3]);
    let nm = &t.normal_matrix;
    let normal_eye = V3::new(
        mat3_row(nm, 0, normal),
        mat3_row(nm, 1, normal),
        mat3_row(nm, 2, normal),
    );
    match k.normalize {
        true => (pos_eye, normal_eye.normalize_or_zero()),
        false => (pos_eye, normal_eye),
    }
}

/// GL_FLAT's colors (front, back) of `R::N` triangles, RGBA8 in memory order: each
/// lit at its provoking (last) vertex, as `crate::render::reference::primitive::flat_colors` lights it, pushed
/// onto `out`. A vertex index outside the arrays (never, after `Mesh::validate`)
/// reads a zero position and normal.
///
/// # Safety
/// The target features of `R` and FMA; `tris` holds `R::N` triangles.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn provoking_block<R: VertexLanes>(
    k: &Kernel,
    tris: &[[u32; 3]],
    positions: &[Vec3],
    normals: &[Vec3],
    two_side: bool,
    out: &mut Vec<([u8; 4], [u8; 4])>,
) {
    // SAFETY: `tris` holds `R::N` triangles (the caller's contract).
    let (pos, normal) = R::provoking_vertices(tris, positions, normals);
    let (pos_eye, normal_eye) = eye_space(k, pos, normal);
    let s = crate::lighting::shade_lanes::<R>(k.material, k.lighting, pos_eye, normal_eye);
    let mut front = [0u32; 16];
    super::fast::shade_rgba8(&s, &mut front);
    let mut back = front;
    if two_side {
        let m = k.back_material;
        let s = crate::lighting::shade_lanes::<R>(m, k.lighting, pos_eye, normal_eye.neg());
        super::fast::shade_rgba8(&s, &mut back);
    }
    for j in 0..R::N.min(16) {
        out.push((front[j].to_ne_bytes(), back[j].to_ne_bytes()));
    }
}

/// # Safety
/// AVX-512F, AVX2 and FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx2,fma")]
unsafe fn provoking_avx512(
    k: &Kernel,
    tris: &[[u32; 3]],
    positions: &[Vec3],
    normals: &[Vec3],
    two_side: bool,
    out: &mut Vec<([u8; 4], [u8; 4])>,
) {
    for g in tris.chunks_exact(16) {
        provoking_block::<crate::lanes::avx512::F32x16>(k, g, positions, normals, two_side, out);
    }
}

/// # Safety
/// AVX2 and FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn provoking_avx2(
    k: &Kernel,
    tris: &[[u32; 3]],
    positions: &[Vec3],
    normals: &[Vec3],
    two_side: bool,
    out: &mut Vec<([u8; 4], [u8; 4])>,
) {
    for g in tris.chunks_exact(8) {
        provoking_block::<crate::lanes::avx2::F32x8>(k, g, positions, normals, two_side, out);
    }
}

/// Gouraud: the lighting equation at a register of vertices, as the varyings hold
/// it (primary rgba, secondary rgb). A function, not a closure, so that it is
/// inlined into the caller's target features.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn lit<R: VertexLanes>(k: &Kernel, m: &Material, pos_eye: V3<R>, normal: V3<R>) -> [R; 7] {
    let s = crate::lighting::shade_lanes::<R>(m, k.lighting, pos_eye, normal);
    [
        s.primary.x,
        s.primary.y,
        s.primary.z,
        R::splat(s.alpha),
        s.secondary.x,
        s.secondary.y,
        s.secondary.z,
    ]
}

/// The SIMD vertex stage's kernel for a plain GL object (`None` without FMA): its
/// output is what the shading mode needs in `stride` varyings.
pub(crate) fn kernel<'a>(
    object: &'a Object,
    t: &'a Transforms,
    lighting: &'a Lighting,
    two_side: bool,
    width: Width,
    stride: usize,
) -> Option<Kernel<'a>> {
    let output = match object.shading {
        Shading::Gouraud => Output::Lit { two_side },
        Shading::Phong => Output::EyeAndNormal,
        Shading::Flat | Shading::FlatProvoking => Output::Window,
    };
    Kernel::new(
        width,
        t,
        object.normalize,
        output,
        &object.material,
        &object.back_material,
        lighting,
        stride,
    )
}

#[cfg(test)]
mod tests {
    use crate::lighting::{Light, LightModel, Lighting, Material, Specular};
    use crate::mesh::Mesh;
    use crate::render::buffers::{Transforms, Vertices};
    use crate::render::simd::fast::Width;
    use crate::render::vertex_stage;
    use crate::scene::{look_at, ortho, perspective, Object, Shading};
    use glam::{DMat3, DMat4, DVec3, Vec3, Vec4};
    use std::sync::Arc;

    /// A xorshift generator of test values.
    struct Rng(crate::test_rng::XorShift64);

    impl Rng {
        fn next(&mut self) -> u64 {
            self.0.next()
        }
        /// Uniform in [-s, s].
        fn uniform(&mut self, s: f32) -> f32 {
            ((self.next() >> 40) as f32 / (1u64 << 23) as f32 - 1.0) * s
        }
        /// A coordinate, now and then an edge case.
        fn coordinate(&mut self, scale: f32) -> f32 {
            match self.next() % 64 {
                0 => f32::NAN,
                1 => f32::INFINITY,
                2 => f32::NEG_INFINITY,
                3 => 0.0,
                4 => -0.0,
                5 => self.uniform(1.0) * 1e30,
                6 => self.uniform(1.0) * f32::MAX,
                7 => self.uniform(1.0) * 1e-30,
                8 => f32::from_bits(self.next() as u32), // any bits at all
                9 => (self.uniform(scale) * 1024.0).round() / 1024.0, // snapping ties
                _ => self.uniform(scale),
            }
        }
        fn vec3(&mut self, scale: f32) -> Vec3 {
            Vec3::new(
                self.coordinate(scale),
                self.coordinate(scale),
                self.coordinate(scale),
            )
        }
        fn normal(&mut self) -> Vec3 {
            match self.next() % 16 {
                0 => Vec3::ZERO,
                1 => Vec3::splat(1e-25), // its squared length underflows
                2 => Vec3::splat(1e25),  // overflows
                _ => self.vec3(1.0),
            }
        }
    }

    fn transforms(modelview: DMat4, proj: DMat4, w: u32, h: u32, guard: Option<f32>) -> Transforms {
        Transforms {
            mv: modelview.as_mat4(),
            mvp: (proj * modelview).as_mat4(),
            normal_matrix: DMat3::from_mat4(modelview).inverse().transpose().as_mat3(),
            guard: guard.unwrap_or(((1u32 << 22) as f32 / w.max(h) as f32 - 1.0).max(1.0)),
            half_w: w as f32 * 0.5,
            half_h: h as f32 * 0.5,
            width: w,
            height: h,
        }
    }

    fn lighting(local_viewer: bool, separate_specular: bool) -> Lighting {
        let mut spot = Light::point(Vec3::new(1.0, 2.0, 3.0), Vec3::new(0.9, 0.8, 0.7));
        spot.spot_cutoff = 40.0;
        spot.spot_exponent = 7.5;
        spot.spot_direction = Vec3::new(-0.2, -0.5, -1.0);
        spot.attenuation = [1.0, 0.1, 0.02];
        let lights = [
            Light::directional(Vec3::new(0.3, 0.5, 1.0), Vec3::new(0.6, 0.6, 0.5)),
            Light::point(Vec3::new(-2.0, 1.0, 0.5), Vec3::new(0.2, 0.4, 0.9)),
            spot,
        ];
        let model = LightModel {
            local_viewer,
            separate_specular,
            ..LightModel::default()
        };
        let view = look_at(DVec3::new(0.5, 1.0, 4.0), DVec3::ZERO, DVec3::Y).as_mat4();
        Lighting::new(&model, &lights, &view, Specular::BlinnPhong)
    }

    /// The bits of `v`, every NaN alike: Rust does not fix the sign and payload of a
    /// NaN that an operation on NaNs gives (LLVM may swap the operands of an add or
    /// a multiply), in the scalar code either, and no pixel depends on them.
    fn bits(v: f32) -> u32 {
        if v.is_nan() {
            f32::NAN.to_bits()
        } else {
            v.to_bits()
        }
    }

    fn assert_same(a: &Vertices, b: &Vertices, what: &str) {
        assert_eq!(a.v.len(), b.v.len(), "{what}");
        for (i, (a, b)) in a.v.iter().zip(&b.v).enumerate() {
            let fields = |v: &super::VertexOut| {
                let xy = (bits(v.x), bits(v.y));
                (v.fx, v.fy, bits(v.z), bits(v.inv_w), xy, v.finite, v.inside)
            };
            assert_eq!(fields(a), fields(b), "{what}: vertex {i}");
        }
        assert_eq!(a.varyings.len(), b.varyings.len(), "{what}");
        for (i, (a, b)) in a.varyings.iter().zip(&b.varyings).enumerate() {
            assert_eq!(bits(*a), bits(*b), "{what}: varying {i} ({a} vs {b})");
        }
    }

    #[test]
    fn the_simd_vertex_stage_gives_the_scalar_bits() {
        let widths: Vec<Width> = [None, Some(8)]
            .into_iter()
            .filter_map(Width::detect)
            .collect();
        if !crate::lanes::isa_or_skip(!widths.is_empty(), "AVX2", "the_simd_vertex_stage") {
            return;
        }
        crate::lanes::isa_or_skip(
            widths.iter().any(|w| w.is_avx512()),
            "AVX-512",
            "the_simd_vertex_stage at 16 lanes",
        );
        let mut rng = Rng(crate::test_rng::XorShift64(0x9e37_79b9_7f4a_7c15));
        let view = look_at(DVec3::new(0.5, 1.0, 4.0), DVec3::ZERO, DVec3::Y);
        let model = DMat4::from_scale_rotation_translation(
            DVec3::new(1.5, 0.7, 1.1),
            glam::DQuat::from_axis_angle(DVec3::new(1.0, 2.0, 0.5).normalize(), 0.7),
            DVec3::new(0.2, -0.3, 0.1),
        );
        let cameras = [
            // the eye inside the vertex cloud: w <= 0 and guard-band cases
            transforms(
                view * model,
                perspective(50.0, 1.6, 0.1, 100.0),
                1920,
                1080,
                None,
            ),
            // a narrow guard band
            transforms(view, perspective(70.0, 1.0, 0.5, 20.0), 640, 640, Some(1.0)),
            // w = 1: window coordinates on the snapping grid's ties
            transforms(
                DMat4::IDENTITY,
                ortho(-2.0, 2.0, -2.0, 2.0, -2.0, 2.0),
                512,
                256,
                None,
            ),
            // a guard band too wide for the window limit of 2^22 pixels
            transforms(
                view,
                perspective(50.0, 1.0, 0.1, 100.0),
                800,
                600,
                Some(1e9),
            ),
            // window coordinates on both sides of the limit
            transforms(
                DMat4::IDENTITY,
                ortho(-1e-4, 1e-4, -2e-4, 2e-4, -2.0, 2.0),
                512,
                256,
                Some(1e30),
            ),
            // every clip position zero (inside every plane, 1/w infinite)
            transforms(view * model, DMat4::ZERO, 64, 64, None),
            // w subnormal: 1/w overflows
            transforms(
                view,
                perspective(50.0, 1.0, 0.1, 100.0) * 1e-39,
                64,
                64,
                Some(1e30),
            ),
        ];
        let mut compared = 0;
        for (c, t) in cameras.iter().enumerate() {
            for n in (0..=33).chain([4096 + 45]) {
                let positions: Vec<Vec3> = (0..n).map(|_| rng.vec3(3.0)).collect();
                let normals: Vec<Vec3> = (0..n).map(|_| rng.normal()).collect();
                let mesh = Arc::new(Mesh {
                    positions,
                    normals: normals.clone(),
                    texcoords: Vec::new(),
                    colors: Vec::new(),
                    triangles: Vec::new(),
                });
                let shadings = [
                    Shading::Flat,
                    Shading::FlatProvoking,
                    Shading::Phong,
                    Shading::Gouraud,
                ];
                for (s, shading) in shadings.into_iter().enumerate() {
                    let mut object = Object::new(mesh.clone(), Material::default(), shading);
                    object.material.specular = Vec4::new(0.5, 0.6, 0.7, 1.0);
                    object.material.shininess = 20.0 + n as f32;
                    object.back_material.diffuse = Vec4::new(0.1, 0.9, 0.3, 0.5);
                    for flags in 0..8 {
                        object.normalize = flags & 1 == 0;
                        let two_side = flags & 2 != 0;
                        let lighting = lighting(flags & 4 != 0, (n + s) % 2 == 0);
                        let stride = match shading {
                            Shading::Gouraud if two_side => 14,
                            Shading::Gouraud => 7,
                            Shading::Phong => 6,
                            // the flat modes write no varyings
                            Shading::Flat | Shading::FlatProvoking => 0,
                        };
                        let run = |width| {
                            vertex_stage(
                                &object,
                                &normals,
                                t,
                                &lighting,
                                two_side,
                                width,
                                None,
                                (stride, None),
                                (Vec::new(), Vec::new()),
                            )
                        };
                        let scalar = run(None);
                        for &width in &widths {
                            let what = format!(
                                "camera {c}, {n} vertices, {shading:?}, flags {flags}, {} lanes",
                                width.lanes()
                            );
                            assert_same(&scalar, &run(Some(width)), &what);
                            compared += 1;
                        }
                    }
                }
            }
        }
        assert!(compared > 0);
    }

    /// The AVX-512 provoking vertices, gathered straight from the triangles and
    /// the arrays, are each triangle's last vertex, or zeros for an index past an
    /// array's end (here often; never after `Mesh::validate`), and the blocks of
    /// fewer than sixteen triangles take the same values the other way.
    #[test]
    #[allow(clippy::needless_range_loop)] // (lane j of six registers, and triangle j)
    fn gathered_provoking_vertices_are_the_last_ones_needs_avx512() {
        if !crate::lanes::isa_or_skip(
            crate::lanes::avx512::available(),
            "AVX-512",
            "gathered_provoking_vertices_are_the_last_ones",
        ) {
            return;
        }
        #[target_feature(enable = "avx512f,avx2,fma")]
        /// # Safety
        /// the CPU must support AVX-512F, AVX2 and FMA (checked by the test before the call); `t` holds at least sixteen triangles.
        unsafe fn gathered(t: &[[u32; 3]], p: &[Vec3], n: &[Vec3]) -> [[f32; 16]; 6] {
            use crate::lanes::avx512::F32x16;
            let (a, b) = <F32x16 as super::VertexLanes>::provoking_vertices(t, p, n);
            let mut out = [[0.0; 16]; 6];
            for (o, v) in out.iter_mut().zip([a.x, a.y, a.z, b.x, b.y, b.z]) {
                v.store(o);
            }
            out
        }
        let mut rng = Rng(crate::test_rng::XorShift64(0x6a09_e667_f3bc_c909));
        for trial in 0..2000 {
            let (np, nn) = (rng.next() % 40, rng.next() % 40);
            let positions: Vec<Vec3> = (0..np).map(|_| rng.vec3(3.0)).collect();
            let normals: Vec<Vec3> = (0..nn).map(|_| rng.normal()).collect();
            let count = [16, 16, 16, 5][trial % 4];
            let tris: Vec<[u32; 3]> = (0..count)
                .map(|_| {
                    let last = match rng.next() % 8 {
                        0 => u32::MAX - (rng.next() % 4) as u32,
                        _ => (rng.next() % 48) as u32,
                    };
                    [rng.next() as u32, rng.next() as u32, last]
                })
                .collect();
            // SAFETY: AVX-512F checked above (AVX2 and FMA with it here).
            let got = unsafe { gathered(&tris, &positions, &normals) };
            for j in 0..16 {
                let want = |a: &[Vec3]| {
                    let i = tris.get(j).map_or(usize::MAX, |t| t[2] as usize);
                    a.get(i).copied().unwrap_or(Vec3::ZERO)
                };
                let (p, n) = (want(&positions), want(&normals));
                let lane: [f32; 6] = std::array::from_fn(|c| got[c][j]);
                let want = [p.x, p.y, p.z, n.x, n.y, n.z];
                assert_eq!(
                    lane.map(f32::to_bits),
                    want.map(f32::to_bits),
                    "trial {trial}, lane {j}"
                );
            }
        }
    }
}

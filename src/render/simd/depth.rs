//! The depth plane and its quantization on eight and sixteen lanes, as
//! [`crate::render::raster::plane_depth`] and [`crate::render::raster::quantize_depth`]
//! compute them one pixel at a time: shared by the row kernels ([`super::small`]),
//! the packets ([`super::packet`]) and the Phong batch ([`super::fast`]).

#![cfg(target_arch = "x86_64")]

use crate::render::raster::{Setup, DEPTH_MAX};
use std::arch::x86_64::*;

/// The depth plane of `s` ([`crate::render::raster::DepthPlane::at`]) at the eight pixels
/// from column `x` of GL row `j`: the same two fused multiply-adds per lane.
///
/// # Safety
/// Only for functions compiled for AVX2 and FMA.
#[inline(always)]
pub(crate) unsafe fn plane_depth_8(s: &Setup, x: i64, j: i64) -> __m256 {
    use crate::lanes::{avx2::F32x8, Real};
    let d = &s.depth;
    // the columns are integers far below 2^24: exact in f32, as the scalar `x as f32`
    let lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
    let xs = _mm256_cvtepi32_ps(_mm256_add_epi32(_mm256_set1_epi32(x as i32), lane));
    let y = F32x8::splat((d.top - j as i32) as f32);
    let plane = [d.dzdx, d.dzdy, d.a0].map(F32x8::splat);
    crate::render::raster::plane_depth(plane, F32x8(xs), y).0
}

/// [`plane_depth_8`] at sixteen pixels (AVX-512F).
///
/// # Safety
/// Only for functions compiled for AVX-512F.
#[inline(always)]
pub(crate) unsafe fn plane_depth_16(s: &Setup, x: i64, j: i64) -> __m512 {
    use crate::lanes::{avx512::F32x16, Real};
    let d = &s.depth;
    let lane = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
    let xs = _mm512_cvtepi32_ps(_mm512_add_epi32(_mm512_set1_epi32(x as i32), lane));
    let y = F32x16::splat((d.top - j as i32) as f32);
    let plane = [d.dzdx, d.dzdy, d.a0].map(F32x16::splat);
    crate::render::raster::plane_depth(plane, F32x16(xs), y).0
}

/// [`crate::render::raster::quantize_depth`] in eight lanes: `round(clamp(z, 0, 1) * (2^24 -
/// 1))`, halves to even: the conversion rounds in the current mode, which Rust
/// leaves at nearest-even.
#[inline(always)]
///
/// # Safety
/// the CPU must support AVX2 (register operations only).
pub(crate) unsafe fn quantize_depth(z: __m256) -> __m256i {
    // clamp as f32::clamp: max then min (a NaN becomes 0 here, as the scalar
    // code's conversion to u32 makes it 0)
    let c = _mm256_min_ps(_mm256_max_ps(z, _mm256_setzero_ps()), _mm256_set1_ps(1.0));
    let v = _mm256_mul_ps(c, _mm256_set1_ps(DEPTH_MAX as f32));
    let q = _mm256_cvtps_epi32(v);
    // stored plus DEPTH_BASE
    _mm256_add_epi32(
        q,
        _mm256_set1_epi32(crate::render::raster::DEPTH_BASE as i32),
    )
}

/// [`quantize_depth`] in sixteen lanes (AVX-512F).
///
/// # Safety
/// Only for functions compiled for AVX-512F.
#[inline(always)]
pub(crate) unsafe fn quantize_depth_16(z: __m512) -> __m512i {
    let c = _mm512_min_ps(_mm512_max_ps(z, _mm512_setzero_ps()), _mm512_set1_ps(1.0));
    let v = _mm512_mul_ps(c, _mm512_set1_ps(DEPTH_MAX as f32));
    let q = _mm512_cvt_roundps_epi32::<{ _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC }>(v);
    _mm512_add_epi32(
        q,
        _mm512_set1_epi32(crate::render::raster::DEPTH_BASE as i32),
    )
}

//! The SIMD side of the pipeline, the only place with `cfg(target_arch)`, intrinsics
//! and `unsafe`: the kernels, and the stage loops that choose, triangle by
//! triangle, a kernel or the reference ([`crate::render::reference`], which the
//! fallbacks call). Every kernel gives the reference's bytes.
//!
//! - [`fast`]: `Width`, the ISA token chosen once per frame (AVX2, or AVX-512F),
//!   which every kernel below needs; the Phong fragments batched across triangles
//!   and shaded light by light over the lane trait;
//! - [`vertex`]: the vertex stage 8 or 16 vertices at a time (one generic body),
//!   Gouraud and GL_FLAT colors included;
//! - [`primitive`]: the primitive stage's loop, with the flat colors a register at
//!   a time and the unclipped triangles' tests eight at a time;
//! - [`band`]: the raster stage's loop over a band's bins, compiled for AVX2 and FMA
//!   where the CPU has them, with the tiny triangles in packets ([`packet`]) and the
//!   flat and Gouraud triangles a row a register ([`small`]);
//! - `depth`: the depth plane and its quantization on 8 and 16 lanes, shared by the
//!   kernels (x86_64);
//! - here: the viewport map with FMA instructions, and the prefetch hint.
//!
//! On a target without x86 SIMD (wasm32) no `Width` is ever detected, and the loops
//! run the reference for every triangle.

// Off x86_64 every kernel is compiled (the generic bodies are portable) but none is
// ever chosen, so their code and the choices' inputs are unused there: allowed here
// once, for this module, rather than a cfg on each item.
#![cfg_attr(
    not(target_arch = "x86_64"),
    allow(dead_code, unused_imports, unused_variables, unused_mut)
)]

pub(crate) mod band;
mod depth;
pub(crate) mod fast;
mod packet;
pub(crate) mod primitive;
pub(crate) mod small;
pub(crate) mod vertex;

use crate::render::raster::WindowVertex;
use crate::render::reference;
use glam::Vec4;

/// [`reference::vertex::window_vertex`], with FMA instructions where the CPU has
/// them.
#[inline]
pub(crate) fn window_vertex(pos_clip: Vec4, half_w: f32, half_h: f32, height: u32) -> WindowVertex {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("fma") {
        // SAFETY: the CPU has FMA (checked just above).
        return unsafe { window_vertex_fma(pos_clip, half_w, half_h, height) };
    }
    reference::vertex::window_vertex(pos_clip, half_w, half_h, height)
}

/// [`window_vertex`] where `mul_add` is the FMA instruction instead of a call to the
/// library's `fmaf` (4% of the flat bench case): the same result, as a fused
/// multiply-add rounds once either way.
///
/// # Safety
/// The CPU must support FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "fma")]
unsafe fn window_vertex_fma(pos_clip: Vec4, half_w: f32, half_h: f32, height: u32) -> WindowVertex {
    reference::vertex::window_vertex(pos_clip, half_w, half_h, height)
}

/// Asks the cache for `p`'s first line (a hint: no effect on results).
#[inline(always)]
fn prefetch<T: ?Sized>(p: &T) {
    #[cfg(target_arch = "x86_64")]
    // SAFETY: a prefetch is a hint: it reads nothing into the program, cannot
    // fault, and `p` is a valid reference anyway.
    unsafe {
        use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
        _mm_prefetch::<_MM_HINT_T0>((p as *const T).cast());
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = p;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_fma_viewport_map_gives_the_library_bits() {
        let mut rng = crate::test_rng::XorShift32(0x2545_f491);
        let mut next = move || {
            let s = rng.next();
            f32::from_bits(s % 0x4f00_0000) * if s & 1 == 0 { 1.0 } else { -1.0 }
        };
        for _ in 0..100_000 {
            let p = Vec4::new(next(), next(), next(), next().abs() + 1e-3);
            let (w, h) = (1 + (next().to_bits() % 4096), 1 + (next().to_bits() % 4096));
            let (hw, hh) = (w as f32 * 0.5, h as f32 * 0.5);
            assert_eq!(
                window_vertex(p, hw, hh, h),
                reference::vertex::window_vertex(p, hw, hh, h),
                "{p}"
            );
        }
    }
}

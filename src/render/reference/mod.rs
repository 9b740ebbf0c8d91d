//! The reference pipeline: the readable, scalar implementation of each stage, the
//! oracle the SIMD kernels are checked against byte for byte. Plain code on every
//! target: no intrinsics, no `unsafe`, nothing chosen by the CPU.
//!
//! - [`vertex`]: the transforms of a vertex and Gouraud's per-vertex lighting;
//! - [`primitive`]: flat colors, facing, culling, triangle setup and binning;
//! - [`band`]: the fragment stage (the color of a covered pixel);
//! - [`raster`]: snapping, edge functions and the fill rule, and the planes of
//!   depth and of the varyings;
//! - [`clip`]: homogeneous clipping of a triangle's varyings;
//! - [`surface`]: the optics beyond OpenGL (environment, anisotropic highlights).

pub(crate) mod band;
pub(crate) mod clip;
pub(crate) mod primitive;
pub mod raster;
pub(crate) mod surface;
pub(crate) mod vertex;

use glam::Vec4;

/// A color in [0, 1] to 8-bit unorm, rounding to nearest, halves to even (as
/// llvmpipe stores it, and as the SIMD paths round).
/// NaN becomes 0.
pub fn to_rgba8(c: Vec4) -> [u8; 4] {
    #[allow(clippy::manual_clamp)] // max/min: NaN becomes 0 rather than NaN
    // + 1.5 * 2^23 and back rounds [0, 255] to an integer, ties to even, like
    // `round_ties_even` (and the SIMD paths' vroundps) without a libm call
    let q = |v: f32| ((v.max(0.0).min(1.0) * 255.0 + 12582912.0) - 12582912.0) as u8;
    [q(c.x), q(c.y), q(c.z), q(c.w)]
}

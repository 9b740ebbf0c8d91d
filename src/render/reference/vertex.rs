//! The vertex stage's reference: a vertex's clip and eye position and eye normal,
//! the viewport map, and Gouraud's lighting one vertex at a time.

use crate::lighting::{shade, Lighting, Material};
use crate::render::buffers::{put_shade, Transforms, BACK, PRIMARY};
use crate::render::raster::{self, WindowVertex};
use crate::scene::Object;
use glam::{Vec3, Vec4, Vec4Swizzles};

/// A vertex's clip-space position (the vertex stage's and the clipper's, the same
/// bits).
#[inline]
pub(crate) fn clip_position(mvp: &glam::Mat4, p: Vec3) -> Vec4 {
    *mvp * p.extend(1.0)
}

/// A vertex's eye-space position ([`eye_and_normal`]'s).
#[inline]
pub(crate) fn eye_position(t: &Transforms, p: Vec3) -> Vec3 {
    let pe = t.mv * p.extend(1.0);
    pe.xyz() / pe.w
}

/// A vertex's eye-space position and normal (the vertex stage's and the flat
/// colors', the same bits; `simd::vertex` computes them in the same order).
#[inline]
pub(crate) fn eye_and_normal(t: &Transforms, normalize: bool, p: Vec3, n: Vec3) -> (Vec3, Vec3) {
    (eye_position(t, p), eye_normal(t, normalize, n))
}

/// A normal in eye space ([`eye_and_normal`]'s), normalized under GL_NORMALIZE.
#[inline]
pub(crate) fn eye_normal(t: &Transforms, normalize: bool, n: Vec3) -> Vec3 {
    let normal_eye = t.normal_matrix * n;
    match normalize {
        true => normal_eye.normalize_or_zero(),
        false => normal_eye,
    }
}

/// Gouraud's per-vertex lighting, into the vertices' varyings, one vertex at a time:
/// the scalar reference, and the SIMD kernel's leftovers (fewer than a register).
pub(crate) fn light_vertices(
    object: &Object,
    lighting: &Lighting,
    two_side: bool,
    (eye, colors): (&[(Vec3, Vec3)], Option<&[Vec4]>),
    vary: &mut [f32],
    stride: usize,
) {
    for (k, &(p, n)) in eye.iter().enumerate() {
        let vary = &mut vary[k * stride..(k + 1) * stride];
        let front = shade(&colored(&object.material, colors, k), lighting, p, n);
        put_shade(vary, PRIMARY, &front);
        if two_side {
            let back = shade(&colored(&object.back_material, colors, k), lighting, p, -n);
            put_shade(vary, BACK, &back);
        }
    }
}

/// `material` with vertex `i`'s color for its ambient and diffuse
/// ([`Material::with_color`]) where there are vertex colors, else itself.
#[inline]
pub(crate) fn colored(material: &Material, colors: Option<&[Vec4]>, i: usize) -> Material {
    match colors.and_then(|c| c.get(i)) {
        Some(&c) => material.with_color(c),
        None => *material,
    }
}

/// The viewport transform and snapping, in the arithmetic llvmpipe uses: x and y are
/// multiplied by 1/w, then scaled and translated with a fused multiply-add. Its
/// framebuffer has y down, so y is mapped as `-y_ndc * h/2 + h/2` and snapped there;
/// the snapped value is then turned into GL's y-up fixed point exactly, and the
/// float one kept for the depth plane.
/// Non-finite or far out of range positions give `inv_w = 0` (the caller drops them).
#[inline(always)]
pub(crate) fn window_vertex(pos_clip: Vec4, half_w: f32, half_h: f32, height: u32) -> WindowVertex {
    let inv_w = 1.0 / pos_clip.w;
    let map = |c: f32, scale: f32, translate: f32| (c * inv_w).mul_add(scale, translate);
    let x = map(pos_clip.x, half_w, half_w);
    let y_down = map(-pos_clip.y, half_h, half_h);
    let z = map(pos_clip.z, 0.5, 0.5);
    // the guard band keeps |x|, |y| below 2^21 pixels (2^29 in fixed point);
    // anything beyond 2^22 is garbage
    let limit = (1u64 << 22) as f32;
    if !(x.abs() < limit && y_down.abs() < limit && inv_w.is_finite()) {
        return WindowVertex {
            z,
            ..WindowVertex::default()
        };
    }
    WindowVertex {
        fx: raster::snap(x),
        fy: ((height as i64) << raster::SUBPIXEL_BITS) - raster::snap(y_down),
        x,
        y: y_down,
        z,
        inv_w,
    }
}

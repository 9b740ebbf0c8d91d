//! The fragment stage's reference: the varyings of a triangle's corners, the
//! color of one covered pixel (flat, Gouraud or Phong, optics included), and a
//! triangle drawn into a band with them ([`draw_flat`], [`draw_shaded`]): what the
//! band loop falls back to where no SIMD kernel takes a triangle.

use super::raster;
use super::surface::SurfaceShader;
use super::to_rgba8;
use crate::lighting::{Lighting, Shade};
use crate::render::buffers::{
    get_shade, Chunk, Corners, Prepared, PreparedObject, BACK, NORMAL_EYE, POS_EYE, PRIMARY,
    TANGENT_EYE,
};
use crate::scene::{Object, Shading};
use glam::{Vec3, Vec4, Vec4Swizzles};

/// The varyings of a prepared triangle's three corners (original vertex order).
#[inline]
pub(crate) fn corner_varyings<'a>(
    prepared: &'a PreparedObject,
    chunk: &'a Chunk,
    tri: &Prepared,
) -> [&'a [f32]; 3] {
    let n = prepared.n_varyings;
    match tri.corners {
        Corners::Vertices(ids) => ids.map(|i| prepared.verts.varyings(i as usize)),
        Corners::Clipped(at) => {
            let at = at as usize;
            [0, 1, 2].map(|v| &chunk.varyings[at + v * n..at + (v + 1) * n])
        }
    }
}

/// The fragment stage: the color of one covered pixel.
pub(crate) fn fragment_color(
    object: &Object,
    lighting: &Lighting,
    (surface, color_at): (Option<&SurfaceShader>, Option<usize>),
    tri: &Prepared,
    vary: &[&[f32]; 3],
    wt: &[f32; 3],
) -> Vec4 {
    match object.shading {
        Shading::Flat | Shading::FlatProvoking => {
            Vec4::from_array(tri.flat_rgba.map(|v| v as f32 / 255.0))
        }
        Shading::Gouraud => {
            let at = if tri.back_lit { BACK } else { PRIMARY };
            let s0 = get_shade(vary[0], at);
            let s1 = get_shade(vary[1], at);
            let s2 = get_shade(vary[2], at);
            Shade::weighted(&s0, wt[0], &s1, wt[1], &s2, wt[2]).color()
        }
        Shading::Phong => {
            let interp = |at: usize| {
                let c = [0, 1, 2].map(|v| Vec3::from_slice(&vary[v][at..at + 3]));
                raster::interpolate(&c, wt)
            };
            let pos_eye = interp(POS_EYE);
            let normal = interp(NORMAL_EYE);
            // GL_COLOR_MATERIAL: the vertex color interpolated (perspective-correct,
            // as every varying) drives both materials at this fragment
            let color = color_at.map(|at| {
                let c = [0, 1, 2].map(|v| Vec4::from_slice(&vary[v][at..at + 4]));
                let alpha = c[2].w.mul_add(wt[2], c[1].w.mul_add(wt[1], c[0].w * wt[0]));
                raster::interpolate(&c.map(|c| c.xyz()), wt).extend(alpha)
            });
            let material = match (color, tri.back_lit) {
                (Some(c), false) => object.material.with_color(c),
                (Some(c), true) => object.back_material.with_color(c),
                (None, false) => object.material,
                (None, true) => object.back_material,
            };
            // the geometry's varyings end where the color's begin
            let geometry = color_at.unwrap_or(vary[0].len());
            // ---- Optics (beyond OpenGL; see surface.rs): environment reflection and
            // refraction, anisotropic highlights. Objects without optics skip this.
            if let Some(s) = surface {
                let normal = normal.normalize_or_zero();
                let tangent = if geometry > TANGENT_EYE {
                    interp(TANGENT_EYE)
                } else {
                    Vec3::ZERO
                };
                let lit = if tri.back_lit { -normal } else { normal };
                return s
                    .shade(&material, lighting, pos_eye, lit, normal, tangent)
                    .color();
            }
            // ---- end of optics
            crate::lighting::shade_fragment(&material, lighting, pos_eye, normal, tri.back_lit)
                .color()
        }
    }
}

/// Where a band's pixels are: `width` pixels wide, GL rows [`y0`, `y0 + rows`),
/// depth in GL row order, color in image row order (the band's color rows run from
/// GL row `y0 + rows - 1` down to `y0`).
#[derive(Clone, Copy, Debug)]
pub(crate) struct BandRows {
    pub(crate) width: usize,
    pub(crate) y0: u32,
    pub(crate) rows: u32,
}

impl BandRows {
    /// The band as a pixel rectangle `[x0, y0, x1, y1)` in GL rows.
    #[inline(always)]
    pub(crate) fn rect(self) -> [u32; 4] {
        [0, self.y0, self.width as u32, self.y0 + self.rows]
    }

    /// The index of pixel (`x`, GL row `y`) in the band's depth.
    #[inline(always)]
    pub(crate) fn depth_index(self, x: u32, y: u32) -> usize {
        (y - self.y0) as usize * self.width + x as usize
    }

    /// The index (in pixels) of pixel (`x`, GL row `y`) in the band's color.
    #[inline(always)]
    pub(crate) fn color_index(self, x: u32, y: u32) -> usize {
        (self.y0 + self.rows - 1 - y) as usize * self.width + x as usize
    }
}

/// Draws a flat-shaded triangle into a band: one color, written in the depth test,
/// no weights needed. Returns the number of fragments shaded.
#[inline(always)]
pub(crate) fn draw_flat(
    setup: &raster::Setup,
    rgba: [u8; 4],
    band: BandRows,
    depth: &mut [u32],
    color: &mut [u8],
) -> u64 {
    let mut shaded = 0;
    raster::scan_tested(
        setup,
        band.rect(),
        |x, y, z| {
            let d = &mut depth[band.depth_index(x, y)];
            if z < *d {
                *d = z;
                let c = band.color_index(x, y) * 4;
                color[c..c + 4].copy_from_slice(&rgba);
                shaded += 1;
            }
            false
        },
        |_| {},
    );
    shaded
}

/// Draws a Gouraud or Phong triangle into a band (as [`draw_flat`]): the depth test,
/// then [`fragment_color`] of each fragment that passes. Returns the number of
/// fragments shaded.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(crate) fn draw_shaded(
    object: &Object,
    lighting: &Lighting,
    optics: (Option<&SurfaceShader>, Option<usize>),
    tri: &Prepared,
    vary: &[&[f32]; 3],
    band: BandRows,
    depth: &mut [u32],
    color: &mut [u8],
) -> u64 {
    let mut shaded = 0;
    let mut test = |x: u32, y: u32, z: u32| {
        let d = &mut depth[band.depth_index(x, y)];
        let pass = z < *d;
        if pass {
            *d = z;
        }
        pass
    };
    raster::scan_tested(&tri.setup, band.rect(), &mut test, |f| {
        let rgba = to_rgba8(fragment_color(
            object, lighting, optics, tri, vary, &f.weights,
        ));
        let c = band.color_index(f.x, f.y) * 4;
        color[c..c + 4].copy_from_slice(&rgba);
        shaded += 1;
    });
    shaded
}

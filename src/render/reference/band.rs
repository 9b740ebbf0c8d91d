//! The fragment stage's reference: the varyings of a triangle's corners, the
//! color of one covered pixel (flat, Gouraud or Phong, optics included), and a
//! triangle drawn into a band with them ([`draw_flat`], [`draw_shaded`]): what the
//! band loop falls back to where no SIMD kernel takes a triangle.

use super::raster;
use super::surface::SurfaceShader;
use super::to_rgba8;
use crate::lighting::Lighting;
use crate::render::buffers::{
    get_shade, Chunk, Corners, Prepared, PreparedObject, BACK, NORMAL_EYE, POS_EYE, PRIMARY,
    TANGENT_EYE,
};
use crate::scene::{Object, Shading};
use glam::{Vec3, Vec4};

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

/// The fragment stage: the color of one covered pixel, from the varyings `v` there
/// (laid out as a vertex's, interpolated as [`raster::Varyings`]; Gouraud reads
/// only the set of the face it shows).
pub(crate) fn fragment_color(
    object: &Object,
    lighting: &Lighting,
    (surface, color_at): (Option<&SurfaceShader>, Option<usize>),
    tri: &Prepared,
    v: &[f32],
) -> Vec4 {
    match object.shading {
        Shading::Flat | Shading::FlatProvoking => {
            Vec4::from_array(tri.flat_rgba.map(|v| v as f32 / 255.0))
        }
        Shading::Gouraud => get_shade(v, gouraud_set(tri)).color(),
        Shading::Phong => {
            let pos_eye = Vec3::from_slice(&v[POS_EYE..POS_EYE + 3]);
            let normal = Vec3::from_slice(&v[NORMAL_EYE..NORMAL_EYE + 3]);
            // GL_COLOR_MATERIAL: the vertex color interpolated (perspective-correct,
            // as every varying) drives both materials at this fragment
            let color = color_at.map(|at| Vec4::from_slice(&v[at..at + 4]));
            let material = match (color, tri.back_lit) {
                (Some(c), false) => object.material.with_color(c),
                (Some(c), true) => object.back_material.with_color(c),
                (None, false) => object.material,
                (None, true) => object.back_material,
            };
            // the geometry's varyings end where the color's begin
            let geometry = color_at.unwrap_or(v.len());
            // ---- Optics (beyond OpenGL; see surface.rs): environment reflection and
            // refraction, anisotropic highlights. Objects without optics skip this.
            if let Some(s) = surface {
                let normal = normal.normalize_or_zero();
                let tangent = if geometry > TANGENT_EYE {
                    Vec3::from_slice(&v[TANGENT_EYE..TANGENT_EYE + 3])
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

/// The varyings where a Gouraud triangle's colors are: the back face's under
/// two-sided lighting, else the front's.
#[inline(always)]
pub(crate) fn gouraud_set(tri: &Prepared) -> usize {
    if tri.back_lit {
        BACK
    } else {
        PRIMARY
    }
}

/// The planes of what [`fragment_color`] reads of a triangle's varyings: Gouraud's
/// seven colors of the face it shows, or all of Phong's.
#[inline(always)]
pub(crate) fn varying_planes(
    object: &Object,
    tri: &Prepared,
    vary: &[&[f32]; 3],
) -> raster::Varyings {
    match object.shading {
        Shading::Gouraud => raster::Varyings::new(&tri.setup, vary, gouraud_set(tri), 7),
        _ => raster::Varyings::new(&tri.setup, vary, 0, vary[0].len()),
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
/// no varyings needed. Returns the number of fragments shaded.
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
    let planes = varying_planes(object, tri, vary);
    let mut v = [0.0; raster::MAX_PLANES];
    let v = &mut v[..vary[0].len().min(raster::MAX_PLANES)];
    raster::scan_tested(&tri.setup, band.rect(), &mut test, |f| {
        planes.at(f.x, f.y, tri.setup.depth.top, v);
        let rgba = to_rgba8(fragment_color(object, lighting, optics, tri, v));
        let c = band.color_index(f.x, f.y) * 4;
        color[c..c + 4].copy_from_slice(&rgba);
        shaded += 1;
    });
    shaded
}

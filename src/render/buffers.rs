//! What the stages hand each other: the frame's buffers, the vertex stage's records
//! and varyings, the primitive stage's chunks of prepared triangles and their bins
//! of bands, and the layout of the varyings. Data and its accessors only; the
//! stages themselves are in [`super::reference`] and [`super::simd`].

use super::clip::{ClipVertex, MAX_VARYINGS};
use super::raster;
use super::raster::WindowVertex;
use super::reference::primitive::setup_corners;
use super::surface::SurfaceShader;
use super::to_rgba8;
use super::Stats;
use crate::image::Image;
use crate::lighting::Shade;
use crate::scene::Object;
use glam::{Mat3, Vec3, Vec4};

/// The color buffer in image order (rows top to bottom, RGBA8: it becomes the
/// [`Image`] without a copy) and the depth buffer in GL order (rows bottom to top).
pub(crate) struct Frame {
    pub(crate) width: u32,
    pub(crate) height: u32,
    pub(crate) color: Vec<u8>,
    /// The whole frame's depth, for scenes of several objects (the depth an object
    /// leaves is the next one's test); a one-object scene's bands use
    /// `band_depths` instead, and leave this untouched.
    pub(crate) depth: Vec<u32>,
    /// Depth buffers of one band each, taken by a band being drawn and given back
    /// after (as many as bands are drawn at once): a band's depth stays in the
    /// core's cache, where the frame's would be written out to memory and read back
    /// (about 7% of the grid's frame on two threads).
    pub(crate) band_depths: std::sync::Mutex<Vec<Vec<u32>>>,
    /// The clear color (RGBA8 in memory order) while the buffers are not cleared
    /// yet: the first object's raster stage clears each band just before drawing
    /// into it ([`clear_band`]), while its rows are in cache, where a pass of its
    /// own wrote the whole frame out to memory and the bands read it back.
    pub(crate) pending: Option<u32>,
}

impl Frame {
    /// A frame of `width` x `height`, to be cleared to `clear` (pending).
    pub(crate) fn new(width: u32, height: u32, clear: Vec4) -> Frame {
        let n = width as usize * height as usize;
        Frame {
            width,
            height,
            color: vec![0; n * 4],
            depth: vec![0; n],
            band_depths: Default::default(),
            pending: Some(u32::from_ne_bytes(to_rgba8(clear))),
        }
    }

    /// Starts a new frame in the same buffers (reallocated only if they grow): the
    /// clear is pending.
    pub(crate) fn reset(&mut self, width: u32, height: u32, clear: Vec4) {
        let n = width as usize * height as usize;
        self.width = width;
        self.height = height;
        self.color.resize(n * 4, 0);
        self.depth.resize(n, 0);
        self.pending = Some(u32::from_ne_bytes(to_rgba8(clear)));
    }

    /// Does a pending clear now, in parallel (in the caller's pool).
    pub(crate) fn clear_now(&mut self) {
        use rayon::prelude::*;
        let Some(rgba) = self.pending.take() else {
            return;
        };
        const PIXELS: usize = 1 << 16;
        self.color
            .par_chunks_mut(PIXELS * 4)
            .zip(self.depth.par_chunks_mut(PIXELS))
            .for_each(|(color, depth)| clear_band(rgba, color, depth));
    }

    pub(crate) fn into_image(self) -> Image {
        Image {
            width: self.width,
            height: self.height,
            data: self.color,
        }
    }
}

/// Clears a band's color (to `rgba`, RGBA8 in memory order) and depth (to the far
/// plane).
pub(crate) fn clear_band(rgba: u32, color: &mut [u8], depth: &mut [u32]) {
    clear_color(rgba, color);
    depth.fill(raster::DEPTH_CLEAR); // every byte 0xff: a memset
}

/// Clears color rows to `rgba` (RGBA8 in memory order).
pub(crate) fn clear_color(rgba: u32, color: &mut [u8]) {
    match rgba.to_ne_bytes() {
        // one byte repeated (black, white): a memset, whose string stores do not
        // read the lines they overwrite
        [r, g, b, a] if [g, b, a] == [r; 3] => color.fill(r),
        bytes => {
            for px in color.chunks_exact_mut(4) {
                px.copy_from_slice(&bytes);
            }
        }
    }
}

/// The arrays the stages fill, kept between frames.
#[derive(Default)]
pub(crate) struct Scratch {
    pub(crate) vertices: Vec<VertexOut>,
    pub(crate) varyings: Vec<f32>,
    pub(crate) chunks: Vec<Chunk>,
}

/// How the varyings of a clip vertex are laid out for each shading mode.
pub(crate) const PRIMARY: usize = 0; // primary rgba, then secondary rgb

pub(crate) const BACK: usize = 7; // back primary rgba + back secondary rgb

pub(crate) const POS_EYE: usize = 0; // xyz

pub(crate) const NORMAL_EYE: usize = 3; // xyz

pub(crate) const TANGENT_EYE: usize = 6; // xyz, Phong with optics' texture-coordinate tangents only
                                         // Phong with vertex colors under GL_COLOR_MATERIAL: the rgba color after the
                                         // geometry's varyings (`PreparedObject::color_at`)

pub(crate) fn put_shade(v: &mut [f32], at: usize, s: &Shade) {
    v[at..at + 4].copy_from_slice(&s.primary.to_array());
    v[at + 4..at + 7].copy_from_slice(&s.secondary.to_array());
}

pub(crate) fn get_shade(v: &[f32], at: usize) -> Shade {
    Shade {
        primary: Vec4::from_slice(&v[at..at + 4]),
        secondary: Vec3::from_slice(&v[at + 4..at + 7]),
    }
}

/// Rows per band of the parallel raster stage.
pub(crate) const BAND_ROWS: u32 = 32;

/// Triangles per chunk of the parallel primitive stage.
pub(crate) const CHUNK_TRIANGLES: usize = 16384;

/// Where a prepared triangle's three vertices' varyings are.
#[derive(Clone, Copy)]
pub(crate) enum Corners {
    /// An unclipped triangle: its vertices in the object's vertex array.
    Vertices([u32; 3]),
    /// A triangle cut by clipping: `3 * n_varyings` floats at this offset of
    /// [`Chunk::varyings`].
    Clipped(u32),
}

/// A clipped, snapped, visible triangle with what its fragments need.
#[derive(Clone, Copy)]
pub(crate) struct Prepared {
    pub(crate) setup: raster::Setup,
    pub(crate) corners: Corners,
    /// The polygon's color for the flat modes, quantized.
    pub(crate) flat_rgba: [u8; 4],
    /// Back-facing under two-sided lighting: back material, negated normal.
    pub(crate) back_lit: bool,
}

/// The visible triangles of a run of consecutive input triangles.
///
/// A bin entry names an unclipped triangle by its index among the chunk's input
/// triangles (the raster stage sets it up again from its three vertices: cheaper
/// than writing and reading back an 88-byte [`Prepared`] for each of a dense mesh's
/// million triangles), or, with [`CLIPPED`] set, a triangle cut by clipping by its
/// index in [`Chunk::clipped`].
#[derive(Default)]
pub(crate) struct Chunk {
    /// The index of the chunk's first triangle in the mesh.
    pub(crate) first: usize,
    /// The pieces of clipped triangles.
    pub(crate) clipped: Vec<Prepared>,
    /// The varyings of clipped triangles' new vertices.
    pub(crate) varyings: Vec<f32>,
    /// The flat modes: the color of each input triangle (of the face it shows).
    pub(crate) flat: Vec<[u8; 4]>,
    /// For each band of rows, the chunk's triangles that touch it, in order.
    pub(crate) bins: Vec<Vec<u32>>,
    pub(crate) stats: Stats,
}

/// The bin entry flag of a clipped triangle (see [`Chunk`]).
pub(crate) const CLIPPED: u32 = 1 << 31;

/// The bin entry flag of an unclipped triangle small enough for the raster stage's
/// packets of eight ([`packet`]); the index is the entry without it. (A chunk's
/// triangle indices are far below it.)
pub(crate) const SMALL: u32 = 1 << 30;

const _: () = assert!(CHUNK_TRIANGLES < SMALL as usize);

impl Chunk {
    /// The triangle a bin entry names, set up as the primitive stage set it up (the
    /// same function of the same vertices); `None` never happens for an entry the
    /// primitive stage wrote, but costs nothing to handle.
    #[inline(always)]
    pub(crate) fn triangle(
        &self,
        entry: u32,
        object: &Object,
        verts: &Vertices,
        two_side: bool,
    ) -> Option<Prepared> {
        if entry & CLIPPED != 0 {
            return self.clipped.get((entry & !CLIPPED) as usize).copied();
        }
        let k = (entry & !SMALL) as usize;
        let ids = *object.mesh.triangles.get(self.first + k)?;
        let setup = setup_corners(ids.map(|i| &verts.v[i as usize]), verts.height)?;
        Some(Prepared {
            setup,
            corners: Corners::Vertices(ids),
            flat_rgba: self.flat.get(k).copied().unwrap_or([0; 4]),
            // `setup` swaps corners 1 and 2 of a clockwise (back-facing) triangle
            back_lit: two_side && setup.order[1] == 2,
        })
    }
}

/// An object after the vertex and primitive stages: chunks in submission order.
pub(crate) struct PreparedObject {
    pub(crate) chunks: Vec<Chunk>,
    pub(crate) verts: Vertices,
    pub(crate) n_varyings: usize,
    /// Two-sided lighting (back faces lit with the back material).
    pub(crate) two_side: bool,
    /// The object's optics (beyond OpenGL), `None` for plain GL lighting.
    pub(crate) surface: Option<SurfaceShader>,
    /// Phong with vertex colors: where the interpolated rgba color is in a
    /// vertex's varyings.
    pub(crate) color_at: Option<usize>,
}

/// One vertex after the vertex stage: what the primitive stage needs of every
/// vertex, in 28 bytes (the stage is bound by memory traffic on big meshes). Its
/// varyings are in [`Vertices::varyings`]; its clip position is computed again for
/// the few triangles that need clipping ([`clip_position`]).
#[derive(Clone, Copy, Debug, Default)]
#[repr(C)] // the SIMD vertex stage writes it field by field (`simd::vertex`)
pub(crate) struct VertexOut {
    /// The viewport-mapped, snapped position (meaningful where `inside`): the fields
    /// of a [`WindowVertex`], x and y narrowed (the guard band bounds them by 2^30).
    pub(crate) fx: i32,
    pub(crate) fy: i32,
    pub(crate) z: f32,
    pub(crate) inv_w: f32,
    /// The exact float window position (x, and y down), which the depth plane is
    /// set up from: [`WindowVertex`]'s `x` and `y`.
    pub(crate) x: f32,
    pub(crate) y: f32,
    /// Position and normal finite.
    pub(crate) finite: bool,
    /// Inside every clip plane: a triangle of three such vertices is not clipped.
    pub(crate) inside: bool,
}

// The record layout the SIMD kernels rely on: `simd::vertex` stores it field by
// field and `simd::packet` loads seven words of it whole and transposes them.
const _: () = {
    assert!(std::mem::size_of::<VertexOut>() == 28);
    assert!(std::mem::offset_of!(VertexOut, fx) == 0);
    assert!(std::mem::offset_of!(VertexOut, fy) == 4);
    assert!(std::mem::offset_of!(VertexOut, z) == 8);
    assert!(std::mem::offset_of!(VertexOut, inv_w) == 12);
    assert!(std::mem::offset_of!(VertexOut, x) == 16);
    assert!(std::mem::offset_of!(VertexOut, y) == 20);
    assert!(std::mem::offset_of!(VertexOut, finite) == 24);
    assert!(std::mem::offset_of!(VertexOut, inside) == 25);
};

impl VertexOut {
    /// The record of a vertex at `window`, its x and y narrowed (the guard band
    /// bounds them by 2^30).
    #[inline(always)]
    pub(crate) fn new(window: WindowVertex, finite: bool, inside: bool) -> VertexOut {
        VertexOut {
            fx: window.fx as i32,
            fy: window.fy as i32,
            z: window.z,
            inv_w: window.inv_w,
            x: window.x,
            y: window.y,
            finite,
            inside,
        }
    }

    #[cfg(test)]
    pub(crate) fn window(&self) -> WindowVertex {
        WindowVertex {
            fx: self.fx as i64,
            fy: self.fy as i64,
            x: self.x,
            y: self.y,
            z: self.z,
            inv_w: self.inv_w,
        }
    }
}

/// The per-vertex data of one object: the vertices, and their varyings in one flat
/// array (`stride` floats a vertex). Both arrays are reused
/// from frame to frame and written in place by the parallel vertex stage.
pub(crate) struct Vertices {
    pub(crate) v: Vec<VertexOut>,
    pub(crate) varyings: Vec<f32>,
    pub(crate) stride: usize,
    /// The frame's height (the depth planes count rows down from its top).
    pub(crate) height: u32,
    /// Eye-space texture-coordinate tangents (optics only; else empty).
    pub(crate) tangents: Vec<Vec3>,
}

impl Vertices {
    pub(crate) fn varyings(&self, i: usize) -> &[f32] {
        &self.varyings[i * self.stride..(i + 1) * self.stride]
    }

    /// Vertex `i`, at `pos_clip`, as the clipper takes it.
    pub(crate) fn clip_vertex(&self, i: usize, pos_clip: Vec4) -> ClipVertex {
        let mut varyings = [0.0; MAX_VARYINGS];
        varyings[..self.stride].copy_from_slice(self.varyings(i));
        ClipVertex { pos_clip, varyings }
    }

    pub(crate) fn tangent(&self, i: usize) -> Vec3 {
        self.tangents.get(i).copied().unwrap_or(Vec3::ZERO)
    }
}

/// Vertices per work item of the parallel vertex stage.
pub(crate) const VERTEX_GROUP: usize = 4096;

pub(crate) struct Transforms {
    pub(crate) mv: glam::Mat4,
    pub(crate) mvp: glam::Mat4,
    pub(crate) normal_matrix: Mat3,
    pub(crate) guard: f32,
    pub(crate) half_w: f32,
    pub(crate) half_h: f32,
    pub(crate) width: u32,
    pub(crate) height: u32,
}

/// Splits the vertex and varying arrays into matching groups of `VERTEX_GROUP`
/// vertices: (index of the first vertex, its vertices, their varyings).
pub(crate) fn vertex_groups<'a>(
    mut v: &'a mut [VertexOut],
    mut vary: &'a mut [f32],
    stride: usize,
) -> Vec<(usize, &'a mut [VertexOut], &'a mut [f32])> {
    let mut groups = Vec::with_capacity(v.len().div_ceil(VERTEX_GROUP));
    let mut start = 0;
    while !v.is_empty() {
        let n = v.len().min(VERTEX_GROUP);
        let (a, rest_v) = std::mem::take(&mut v).split_at_mut(n);
        let (b, rest_vary) = std::mem::take(&mut vary).split_at_mut(n * stride);
        groups.push((start, a, b));
        (v, vary) = (rest_v, rest_vary);
        start += n;
    }
    groups
}

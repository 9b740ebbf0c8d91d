//! The reference pipeline: the readable, scalar implementation of the whole frame that
//! later fast paths are checked against byte for byte.
//!
//! Per object, as OpenGL 1.x does it: vertices go to clip space through
//! projection * view * model and to eye space through view * model; normals through
//! the inverse transpose of the modelview's upper 3x3 (renormalized under
//! GL_NORMALIZE). Gouraud and GL-flat shading light every vertex here; Phong carries
//! the eye-space position and normal to the fragments. Triangles are clipped in
//! homogeneous space ([`clip`]), mapped to the viewport, culled by window-space
//! winding and rasterized with GL's rules ([`raster`]).
//!
//! Arithmetic is f32 throughout, as in Mesa, in an order a SIMD path can reproduce
//! exactly (multiply-adds fused only where the lanes' `mul_add` is written, on every
//! path alike).
//!
//! The kernel modules (`fast`, `small`, `packet`, `vertex_fast`, `clip`, `surface`)
//! are the crate's own: the public API is [`Renderer`], [`RenderOptions`],
//! [`render_with`] and the scalar [`raster`] rules, the same on every architecture.

pub(crate) mod clip;
mod clock;
pub(crate) mod fast;
mod packet;
pub mod raster;
pub(crate) mod small;
pub(crate) mod surface;
mod vertex_fast;

use crate::image::Image;
use crate::lighting::{shade, Lighting, Material, Shade};
use crate::mesh::{vertex_normals, NormalWeighting};
use crate::scene::{Cull, Object, Scene, Shading, MAX_IMAGE_SIDE};
use clip::{clip_triangle, ClipVertex, MAX_VARYINGS};
use clock::Clock;
use glam::{DMat3, Mat3, Vec3, Vec4, Vec4Swizzles};
use raster::{facing, setup, WindowVertex};
use std::borrow::Cow;
use surface::SurfaceShader;

/// The most pixels an image may have (at any supersampling factor): 2^28, e.g.
/// 16384 x 16384; the frame needs 8 bytes per pixel.
pub const MAX_PIXELS: u64 = 1 << 28;

/// Why a frame could not be rendered.
#[derive(Debug, thiserror::Error, PartialEq, Eq)]
#[non_exhaustive]
pub enum RenderError {
    #[error("image size {width}x{height}: each side must be at least 1")]
    EmptySize { width: u32, height: u32 },
    #[error("image size {width}x{height} is too large: at most {max_side} pixels a side and {max_pixels} pixels in all")]
    TooLarge {
        width: u64,
        height: u64,
        max_side: u32,
        max_pixels: u64,
    },
    #[error("object {object}: {message}")]
    InvalidMesh { object: usize, message: String },
}

/// Counts gathered while rendering.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Stats {
    /// Triangles submitted (all objects).
    pub triangles: u64,
    /// Triangles dropped because a position or normal was NaN or infinite.
    pub dropped_nonfinite: u64,
    /// Triangles (after clipping) discarded by face culling.
    pub culled: u64,
    /// Fragments that passed the depth test and were shaded.
    pub pixels_shaded: u64,
}

/// A rendered frame.
#[derive(Clone, Debug)]
pub struct Rendered {
    pub image: Image,
    pub stats: Stats,
}

/// Checks an image size against the documented limits.
pub fn check_size(width: u64, height: u64) -> Result<(), RenderError> {
    if width == 0 || height == 0 {
        return Err(RenderError::EmptySize {
            width: width as u32,
            height: height as u32,
        });
    }
    if width > MAX_IMAGE_SIDE as u64
        || height > MAX_IMAGE_SIDE as u64
        || width * height > MAX_PIXELS
    {
        return Err(RenderError::TooLarge {
            width,
            height,
            max_side: MAX_IMAGE_SIDE,
            max_pixels: MAX_PIXELS,
        });
    }
    Ok(())
}

/// The color buffer in image order (rows top to bottom, RGBA8: it becomes the
/// [`Image`] without a copy) and the depth buffer in GL order (rows bottom to top).
struct Frame {
    width: u32,
    height: u32,
    color: Vec<u8>,
    /// The whole frame's depth, for scenes of several objects (the depth an object
    /// leaves is the next one's test); a one-object scene's bands use
    /// `band_depths` instead, and leave this untouched.
    depth: Vec<u32>,
    /// Depth buffers of one band each, taken by a band being drawn and given back
    /// after (as many as bands are drawn at once): a band's depth stays in the
    /// core's cache, where the frame's would be written out to memory and read back
    /// (about 7% of the grid's frame on two threads).
    band_depths: std::sync::Mutex<Vec<Vec<u32>>>,
    /// The clear color (RGBA8 in memory order) while the buffers are not cleared
    /// yet: the first object's raster stage clears each band just before drawing
    /// into it ([`clear_band`]), while its rows are in cache, where a pass of its
    /// own wrote the whole frame out to memory and the bands read it back.
    pending: Option<u32>,
}

impl Frame {
    /// A frame of `width` x `height`, to be cleared to `clear` (pending).
    fn new(width: u32, height: u32, clear: Vec4) -> Frame {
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
    fn reset(&mut self, width: u32, height: u32, clear: Vec4) {
        let n = width as usize * height as usize;
        self.width = width;
        self.height = height;
        self.color.resize(n * 4, 0);
        self.depth.resize(n, 0);
        self.pending = Some(u32::from_ne_bytes(to_rgba8(clear)));
    }

    /// Does a pending clear now, in parallel (in the caller's pool).
    fn clear_now(&mut self) {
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

    fn into_image(self) -> Image {
        Image {
            width: self.width,
            height: self.height,
            data: self.color,
        }
    }
}

/// Clears a band's color (to `rgba`, RGBA8 in memory order) and depth (to the far
/// plane).
fn clear_band(rgba: u32, color: &mut [u8], depth: &mut [u32]) {
    clear_color(rgba, color);
    depth.fill(raster::DEPTH_CLEAR); // every byte 0xff: a memset
}

/// Clears color rows to `rgba` (RGBA8 in memory order).
fn clear_color(rgba: u32, color: &mut [u8]) {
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

/// How to render: the pixels do not depend on any of this.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RenderOptions {
    /// Worker threads; `None` uses one per core.
    pub threads: Option<usize>,
    /// Use the scalar reference code everywhere, even where a SIMD path exists
    /// (the bytes are the same either way; this is the oracle for tests).
    pub scalar_only: bool,
    /// The most f32 lanes a vector register of the SIMD paths may have: `None` for
    /// the widest this CPU has (16 with AVX-512, else 8 with AVX2); `Some(8)` keeps
    /// to AVX2, and fewer than 8 is [`RenderOptions::scalar_only`]. The bytes are the
    /// same at every width (tests use this to check each path on one machine).
    pub max_lanes: Option<usize>,
}

impl RenderOptions {
    /// The number of worker threads these options give.
    pub fn effective_threads(&self) -> usize {
        self.threads
            .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
            .max(1)
    }
}

/// Renders `scene` with the reference pipeline on one thread per core.
pub fn render(scene: &Scene) -> Result<Rendered, RenderError> {
    render_with(scene, &RenderOptions::default())
}

/// Renders `scene` with the reference pipeline. The image is the same, byte for byte,
/// for every thread count: threads split the frame into bands of rows, and each band
/// draws the triangles that touch it in submission order.
pub fn render_with(scene: &Scene, options: &RenderOptions) -> Result<Rendered, RenderError> {
    let mut renderer = Renderer::new();
    let stats = renderer.render(scene, options)?;
    Ok(Rendered {
        image: renderer
            .take_image()
            .unwrap_or_else(|| Image::filled(0, 0, [0; 4])),
        stats,
    })
}

/// A renderer that keeps its buffers and thread pool from frame to frame, for
/// rendering many frames (animation, benchmarks) without allocating and faulting in
/// the frame, vertex and triangle arrays each time. The pixels are those of
/// [`render_with`].
#[derive(Default)]
pub struct Renderer {
    frame: Option<Frame>,
    scratch: Scratch,
    pool: Option<(usize, rayon::ThreadPool)>,
    times: StageTimes,
}

/// The arrays the stages fill, kept between frames.
#[derive(Default)]
struct Scratch {
    vertices: Vec<VertexOut>,
    varyings: Vec<f32>,
    chunks: Vec<Chunk>,
}

/// Where the last frame's time went, stage by stage (summed over objects), for
/// benchmarks; the pixels never depend on it.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StageTimes {
    /// Clearing the color and depth buffers (and drawing an environment background).
    pub clear: std::time::Duration,
    /// Transforming (and for Gouraud, lighting) the vertices.
    pub vertex: std::time::Duration,
    /// Flat colors, clipping, culling, triangle setup and binning.
    pub primitive: std::time::Duration,
    /// Rasterization, depth test and fragment shading.
    pub raster: std::time::Duration,
}

impl Renderer {
    pub fn new() -> Renderer {
        Renderer::default()
    }

    /// The last frame rendered, moved out (the next frame allocates a new one).
    pub fn take_image(&mut self) -> Option<Image> {
        self.frame.take().map(Frame::into_image)
    }

    /// The last frame's pixels (RGBA8, top row first), if any.
    pub fn pixels(&self) -> Option<&[u8]> {
        self.frame.as_ref().map(|f| f.color.as_slice())
    }

    /// Runs `f` in the renderer's pool of `threads` workers (built on first use), so
    /// that every parallel stage inside uses exactly that many threads, one included
    /// (outside a pool, rayon's iterators would use the global pool).
    fn install<R: Send>(&mut self, threads: usize, f: impl FnOnce() -> R + Send) -> R {
        // wasm32 without threads: no pool can be built (rayon's global pool runs its
        // work on the calling thread there)
        if cfg!(all(target_arch = "wasm32", not(target_feature = "atomics"))) {
            return f();
        }
        if self.pool.as_ref().is_none_or(|(n, _)| *n != threads) {
            self.pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .ok()
                .map(|p| (threads, p));
        }
        match &self.pool {
            Some((_, pool)) => pool.install(f),
            None => f(),
        }
    }

    /// Renders `scene` into the renderer's buffers.
    pub fn render(&mut self, scene: &Scene, options: &RenderOptions) -> Result<Stats, RenderError> {
        let threads = options.effective_threads();
        // in the pool: a big mesh's index check is parallel (`Mesh::validate`)
        self.install(threads, || check_scene(scene))?;
        let mut frame = self.frame.take();
        let mut scratch = std::mem::take(&mut self.scratch);
        let mut times = StageTimes::default();
        let work = || {
            let start = Clock::now();
            let mut frame = match frame.take() {
                Some(mut f) => {
                    f.reset(scene.width, scene.height, scene.clear_color);
                    f
                }
                None => Frame::new(scene.width, scene.height, scene.clear_color),
            };
            times.clear = start.elapsed();
            let stats = draw_scene(
                scene,
                options,
                threads,
                &mut frame,
                &mut scratch,
                &mut times,
            );
            (frame, stats)
        };
        let (frame, stats) = self.install(threads, work);
        self.scratch = scratch;
        self.frame = Some(frame);
        self.times = times;
        Ok(stats)
    }

    /// Where the last frame's time went.
    pub fn stage_times(&self) -> StageTimes {
        self.times
    }
}

/// Checks a scene before any work: the image size and every mesh.
fn check_scene(scene: &Scene) -> Result<(), RenderError> {
    check_size(scene.width as u64, scene.height as u64)?;
    for (index, object) in scene.objects.iter().enumerate() {
        object
            .mesh
            .validate()
            .map_err(|message| RenderError::InvalidMesh {
                object: index,
                message,
            })?;
        // Optics (beyond OpenGL): texture-coordinate tangents need texture coordinates.
        if let Some(crate::scene::SurfaceOptics {
            anisotropy:
                Some(crate::scene::Anisotropy {
                    tangent: crate::scene::TangentSource::FromTexcoords,
                    ..
                }),
            ..
        }) = object.optics
        {
            if object.mesh.texcoords.len() != object.mesh.positions.len() {
                return Err(RenderError::InvalidMesh {
                    object: index,
                    message: "anisotropy with tangents from texture coordinates, but the mesh has no texture coordinates (give a tangent direction or \"radial\")".to_string(),
                });
            }
        }
    }
    Ok(())
}

/// One frame: every object through the pipeline into `frame`.
fn draw_scene(
    scene: &Scene,
    options: &RenderOptions,
    threads: usize,
    frame: &mut Frame,
    scratch: &mut Scratch,
    times: &mut StageTimes,
) -> Stats {
    let start = Clock::now();
    // Optics (beyond OpenGL): the environment as the background.
    if let Some(env) = scene.environment.as_ref().filter(|e| e.background) {
        frame.clear_now(); // (the depth; the background covers every pixel)
        let bg = surface::background(scene, env, scene.width, scene.height);
        let w = scene.width as usize;
        for (y, row) in bg.chunks(w).enumerate() {
            // `bg` is in GL order, the frame in image order
            let at = (scene.height as usize - 1 - y) * w * 4;
            for (x, c) in row.iter().enumerate() {
                frame.color[at + x * 4..at + x * 4 + 4].copy_from_slice(&to_rgba8(*c));
            }
        }
    }
    times.clear += start.elapsed();
    let mut stats = Stats::default();
    let view = scene.camera.view();
    let proj = scene.projection_matrix();
    let lighting = Lighting::new(
        &scene.light_model,
        &scene.lights,
        &view.as_mat4(),
        scene.specular,
    );
    // the widest SIMD here, if any: all of `width` for the Phong fragments and the
    // vertex stage, `width.is_some()` for the AVX2 flat and Gouraud paths (every
    // `Width` has AVX2)
    let width = (!options.scalar_only)
        .then(|| fast::Width::detect(options.max_lanes))
        .flatten();
    for object in &scene.objects {
        // Vertex colors under GL_COLOR_MATERIAL take the scalar reference path
        // (a material per vertex or fragment, `Material::with_color`), as optics
        // do: the SIMD kernels light with one material an object.
        let width = width.filter(|_| object.vertex_colors().is_none());
        let prepared = prepare_object(
            scene,
            object,
            &view,
            &proj,
            &lighting,
            width,
            std::mem::take(scratch),
            times,
        );
        for c in &prepared.chunks {
            stats.triangles += c.stats.triangles;
            stats.dropped_nonfinite += c.stats.dropped_nonfinite;
            stats.culled += c.stats.culled;
        }
        let start = Clock::now();
        // one object: no other reads the depth it leaves, and it starts from a
        // cleared one
        let band_depth = scene.objects.len() == 1;
        stats.pixels_shaded += draw_prepared(
            &prepared,
            object,
            &lighting,
            frame,
            (threads, band_depth),
            width,
        );
        times.raster += start.elapsed();
        *scratch = Scratch {
            vertices: prepared.verts.v,
            varyings: prepared.verts.varyings,
            chunks: prepared.chunks,
        };
    }
    // a scene without objects: the clear no band did
    let start = Clock::now();
    frame.clear_now();
    times.clear += start.elapsed();
    stats
}

/// Renders at `factor` times the scene's size in each direction and averages each
/// `factor x factor` block (supersampling anti-aliasing). `factor` 1 is [`render_with`].
pub fn render_supersampled(
    scene: &Scene,
    factor: u32,
    options: &RenderOptions,
) -> Result<Rendered, RenderError> {
    let factor = factor.max(1);
    check_size(scene.width as u64, scene.height as u64)?;
    if factor == 1 {
        return render_with(scene, options);
    }
    let (w, h) = (
        scene.width as u64 * factor as u64,
        scene.height as u64 * factor as u64,
    );
    check_size(w, h)?;
    let mut big = scene.clone();
    big.width = w as u32;
    big.height = h as u32;
    // one renderer, so the downsampling runs in the same thread pool as the render
    let mut renderer = Renderer::new();
    let stats = renderer.render(&big, options)?;
    let samples = renderer
        .take_image()
        .unwrap_or_else(|| Image::filled(0, 0, [0; 4]));
    let image = renderer.install(options.effective_threads(), || downsample(&samples, factor));
    Ok(Rendered { image, stats })
}

/// Box-filters an image by an integer factor into straight (not premultiplied)
/// alpha, as PNG stores it: each output pixel's alpha is the rounded mean of its
/// `factor x factor` block's, its color the alpha-weighted mean `sum(c a) / sum(a)`
/// (the plain mean where the block is wholly transparent). Where every sample has
/// the same alpha (an opaque image) this is the plain rounded mean.
pub fn downsample(img: &Image, factor: u32) -> Image {
    use rayon::prelude::*;
    let (w, h) = (img.width / factor, img.height / factor);
    let f = factor as usize;
    let n = (f * f) as u32;
    let mut data = vec![0u8; w as usize * h as usize * 4];
    // rows in parallel: each output row depends only on its own input rows
    data.par_chunks_mut((w as usize * 4).max(1))
        .enumerate()
        .for_each(|(y, out)| {
            for (x, px) in out.chunks_exact_mut(4).enumerate() {
                let mut sum = [0u32; 4];
                let mut weighted = [0u32; 3];
                for dy in 0..f {
                    let row = (y * f + dy) * img.width as usize;
                    for dx in 0..f {
                        let p = (row + x * f + dx) * 4;
                        let a = img.data[p + 3] as u32;
                        for (c, s) in sum.iter_mut().enumerate() {
                            *s += img.data[p + c] as u32;
                        }
                        for (c, w) in weighted.iter_mut().enumerate() {
                            *w += img.data[p + c] as u32 * a;
                        }
                    }
                }
                let alpha = sum[3];
                for c in 0..3 {
                    // with equal alphas a, (sum c * a + sum a / 2) / sum a rounds to
                    // the same level as (sum c + n / 2) / n
                    px[c] = (weighted[c] + alpha / 2)
                        .checked_div(alpha)
                        .unwrap_or((sum[c] + n / 2) / n) as u8;
                }
                px[3] = ((alpha + n / 2) / n) as u8;
            }
        });
    Image {
        width: w,
        height: h,
        data,
    }
}

/// How the varyings of a clip vertex are laid out for each shading mode.
pub(crate) const PRIMARY: usize = 0; // primary rgba, then secondary rgb
pub(crate) const BACK: usize = 7; // back primary rgba + back secondary rgb
pub(crate) const POS_EYE: usize = 0; // xyz
pub(crate) const NORMAL_EYE: usize = 3; // xyz
const TANGENT_EYE: usize = 6; // xyz, Phong with optics' texture-coordinate tangents only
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
const BAND_ROWS: u32 = 32;

/// Triangles per chunk of the parallel primitive stage.
const CHUNK_TRIANGLES: usize = 16384;

/// Where a prepared triangle's three vertices' varyings are.
#[derive(Clone, Copy)]
enum Corners {
    /// An unclipped triangle: its vertices in the object's vertex array.
    Vertices([u32; 3]),
    /// A triangle cut by clipping: `3 * n_varyings` floats at this offset of
    /// [`Chunk::varyings`].
    Clipped(u32),
}

/// A clipped, snapped, visible triangle with what its fragments need.
#[derive(Clone, Copy)]
struct Prepared {
    setup: raster::Setup,
    corners: Corners,
    /// The polygon's color for the flat modes, quantized.
    flat_rgba: [u8; 4],
    /// Back-facing under two-sided lighting: back material, negated normal.
    back_lit: bool,
}

/// The visible triangles of a run of consecutive input triangles.
///
/// A bin entry names an unclipped triangle by its index among the chunk's input
/// triangles (the raster stage sets it up again from its three vertices: cheaper
/// than writing and reading back an 88-byte [`Prepared`] for each of a dense mesh's
/// million triangles), or, with [`CLIPPED`] set, a triangle cut by clipping by its
/// index in [`Chunk::clipped`].
#[derive(Default)]
struct Chunk {
    /// The index of the chunk's first triangle in the mesh.
    first: usize,
    /// The pieces of clipped triangles.
    clipped: Vec<Prepared>,
    /// The varyings of clipped triangles' new vertices.
    varyings: Vec<f32>,
    /// The flat modes: the color of each input triangle (of the face it shows).
    flat: Vec<[u8; 4]>,
    /// For each band of rows, the chunk's triangles that touch it, in order.
    bins: Vec<Vec<u32>>,
    stats: Stats,
}

/// The bin entry flag of a clipped triangle (see [`Chunk`]).
const CLIPPED: u32 = 1 << 31;

/// The bin entry flag of an unclipped triangle small enough for the raster stage's
/// packets of eight ([`packet`]); the index is the entry without it. (A chunk's
/// triangle indices are far below it.)
const SMALL: u32 = 1 << 30;
const _: () = assert!(CHUNK_TRIANGLES < SMALL as usize);

impl Chunk {
    /// The triangle a bin entry names, set up as the primitive stage set it up (the
    /// same function of the same vertices); `None` never happens for an entry the
    /// primitive stage wrote, but costs nothing to handle.
    #[inline(always)]
    fn triangle(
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
struct PreparedObject {
    chunks: Vec<Chunk>,
    verts: Vertices,
    n_varyings: usize,
    /// Two-sided lighting (back faces lit with the back material).
    two_side: bool,
    /// The object's optics (beyond OpenGL), `None` for plain GL lighting.
    surface: Option<SurfaceShader>,
    /// Phong with vertex colors: where the interpolated rgba color is in a
    /// vertex's varyings.
    color_at: Option<usize>,
}

/// One vertex after the vertex stage: what the primitive stage needs of every
/// vertex, in 28 bytes (the stage is bound by memory traffic on big meshes). Its
/// varyings are in [`Vertices::varyings`]; its clip position is computed again for
/// the few triangles that need clipping ([`clip_position`]).
#[derive(Clone, Copy, Debug, Default)]
#[repr(C)] // the SIMD vertex stage writes it field by field (`vertex_fast`)
pub(crate) struct VertexOut {
    /// The viewport-mapped, snapped position (meaningful where `inside`): the fields
    /// of a [`WindowVertex`], x and y narrowed (the guard band bounds them by 2^30).
    fx: i32,
    fy: i32,
    z: f32,
    inv_w: f32,
    /// The exact float window position (x, and y down), which the depth plane is
    /// set up from: [`WindowVertex`]'s `x` and `y`.
    x: f32,
    y: f32,
    /// Position and normal finite.
    finite: bool,
    /// Inside every clip plane: a triangle of three such vertices is not clipped.
    inside: bool,
}

// The record layout the SIMD kernels rely on: `vertex_fast` stores it field by
// field and `packet` loads seven words of it whole and transposes them.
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
    #[cfg(test)]
    fn window(&self) -> WindowVertex {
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

/// Twice the signed window-space area of three vertices (`raster::facing`'s, on
/// their 32-bit corners): positive counter-clockwise.
#[inline(always)]
fn signed_area2([a, b, c]: [&VertexOut; 3]) -> i64 {
    (b.fx as i64 - a.fx as i64) * (c.fy as i64 - a.fy as i64)
        - (c.fx as i64 - a.fx as i64) * (b.fy as i64 - a.fy as i64)
}

/// Whether `cull` drops a triangle of this facing.
#[inline(always)]
fn culled(cull: Cull, front_facing: bool) -> bool {
    match cull {
        Cull::None => false,
        Cull::Back => !front_facing,
        Cull::Front => front_facing,
    }
}

/// `raster::setup` of three unclipped vertices of a frame `height` rows high, on
/// their 32-bit corners: the same Setup without widening them to a
/// [`WindowVertex`] and narrowing them back.
#[inline(always)]
fn setup_corners([a, b, c]: [&VertexOut; 3], height: u32) -> Option<raster::Setup> {
    let area = signed_area2([a, b, c]);
    let depth = raster::DepthPlane::new(
        [a.x, b.x, c.x],
        [a.y, b.y, c.y],
        [a.z, b.z, c.z],
        area < 0,
        height as i32 - 1,
    );
    // clockwise: corners 1 and 2 swapped, as `raster::setup` does
    let (b, c, order) = match area.cmp(&0) {
        std::cmp::Ordering::Equal => return None,
        std::cmp::Ordering::Greater => (b, c, [0, 1, 2]),
        std::cmp::Ordering::Less => (c, b, [0, 2, 1]),
    };
    Some(raster::Setup {
        fx: [a.fx, b.fx, c.fx],
        fy: [a.fy, b.fy, c.fy],
        area2: area.abs(),
        depth,
        inv_w: [a.inv_w, b.inv_w, c.inv_w],
        order,
    })
}

/// A vertex's clip-space position (the vertex stage's and the clipper's, the same
/// bits).
#[inline]
fn clip_position(mvp: &glam::Mat4, p: Vec3) -> Vec4 {
    *mvp * p.extend(1.0)
}

/// A vertex's eye-space position ([`eye_and_normal`]'s).
#[inline]
fn eye_position(t: &Transforms, p: Vec3) -> Vec3 {
    let pe = t.mv * p.extend(1.0);
    pe.xyz() / pe.w
}

/// A vertex's eye-space position and normal (the vertex stage's and the flat
/// colors', the same bits; `vertex_fast` computes them in the same order).
#[inline]
fn eye_and_normal(t: &Transforms, normalize: bool, p: Vec3, n: Vec3) -> (Vec3, Vec3) {
    (eye_position(t, p), eye_normal(t, normalize, n))
}

/// A normal in eye space ([`eye_and_normal`]'s), normalized under GL_NORMALIZE.
#[inline]
fn eye_normal(t: &Transforms, normalize: bool, n: Vec3) -> Vec3 {
    let normal_eye = t.normal_matrix * n;
    match normalize {
        true => normal_eye.normalize_or_zero(),
        false => normal_eye,
    }
}

/// The per-vertex data of one object: the vertices, and their varyings in one flat
/// array (`stride` floats a vertex). Both arrays are reused
/// from frame to frame and written in place by the parallel vertex stage.
struct Vertices {
    v: Vec<VertexOut>,
    varyings: Vec<f32>,
    stride: usize,
    /// The frame's height (the depth planes count rows down from its top).
    height: u32,
    /// Eye-space texture-coordinate tangents (optics only; else empty).
    tangents: Vec<Vec3>,
}

impl Vertices {
    fn varyings(&self, i: usize) -> &[f32] {
        &self.varyings[i * self.stride..(i + 1) * self.stride]
    }

    /// Vertex `i`, at `pos_clip`, as the clipper takes it.
    fn clip_vertex(&self, i: usize, pos_clip: Vec4) -> ClipVertex {
        let mut varyings = [0.0; MAX_VARYINGS];
        varyings[..self.stride].copy_from_slice(self.varyings(i));
        ClipVertex { pos_clip, varyings }
    }

    fn tangent(&self, i: usize) -> Vec3 {
        self.tangents.get(i).copied().unwrap_or(Vec3::ZERO)
    }
}

/// Vertices per work item of the parallel vertex stage.
const VERTEX_GROUP: usize = 4096;

struct Transforms {
    mv: glam::Mat4,
    mvp: glam::Mat4,
    normal_matrix: Mat3,
    guard: f32,
    half_w: f32,
    half_h: f32,
    width: u32,
    height: u32,
}

/// Splits the vertex and varying arrays into matching groups of `VERTEX_GROUP`
/// vertices: (index of the first vertex, its vertices, their varyings).
fn vertex_groups<'a>(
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

/// The SIMD vertex stage's kernel for a plain GL object (`None` without FMA): its
/// output is what the shading mode needs in `stride` varyings.
fn vertex_kernel<'a>(
    object: &'a Object,
    t: &'a Transforms,
    lighting: &'a Lighting,
    two_side: bool,
    width: fast::Width,
    stride: usize,
) -> Option<vertex_fast::Kernel<'a>> {
    let output = match object.shading {
        Shading::Gouraud => vertex_fast::Output::Lit { two_side },
        Shading::Phong => vertex_fast::Output::EyeAndNormal,
        Shading::Flat | Shading::FlatProvoking => vertex_fast::Output::Window,
    };
    vertex_fast::Kernel::new(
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

#[allow(clippy::too_many_arguments)]
fn vertex_stage(
    object: &Object,
    normals: &[Vec3],
    t: &Transforms,
    lighting: &Lighting,
    two_side: bool,
    width: Option<fast::Width>,
    surface: Option<(&SurfaceShader, Option<&[Vec3]>)>,
    (stride, color_at): (usize, Option<usize>),
    scratch: (Vec<VertexOut>, Vec<f32>),
) -> Vertices {
    use rayon::prelude::*;
    let mesh = &object.mesh;
    let colors = object.vertex_colors();
    let (mut all, mut varyings) = scratch;
    // Optics (beyond OpenGL): the eye-space texture-coordinate tangents.
    let mv3 = Mat3::from_mat4(t.mv);
    let tangents: Vec<Vec3> = match surface {
        Some((_, Some(tg))) => tg.par_iter().map(|v| mv3 * *v).collect(),
        _ => Vec::new(),
    };
    // every entry is overwritten below; resizing only allocates when the mesh grew
    all.resize(mesh.positions.len(), VertexOut::default());
    varyings.resize(mesh.positions.len() * stride, 0.0);
    // vertex i into `out` and its varyings; returns its eye position and normal
    let one = |i: usize, out: &mut VertexOut, vary: &mut [f32]| {
        let (p, n) = (mesh.positions[i], normals[i]);
        let pos_clip = clip_position(&t.mvp, p);
        let (pos_eye, normal_eye) = eye_and_normal(t, object.normalize, p, n);
        match object.shading {
            // Optics (beyond OpenGL): lit at the vertices, environment included.
            // (Plain GL Gouraud lighting is done by `light_vertices`.)
            Shading::Gouraud => {
                if let Some((s, _)) = surface {
                    let tangent_eye = tangents.get(i).copied().unwrap_or(Vec3::ZERO);
                    let lit = |m: &Material, n: Vec3| {
                        let m = colored(m, colors, i);
                        s.shade(&m, lighting, pos_eye, n, normal_eye, tangent_eye)
                    };
                    put_shade(vary, PRIMARY, &lit(&object.material, normal_eye));
                    if two_side {
                        put_shade(vary, BACK, &lit(&object.back_material, -normal_eye));
                    }
                }
            }
            // Phong's varyings
            Shading::Phong => {
                vary[POS_EYE..POS_EYE + 3].copy_from_slice(&pos_eye.to_array());
                vary[NORMAL_EYE..NORMAL_EYE + 3].copy_from_slice(&normal_eye.to_array());
                if let Some(tangent) = tangents.get(i) {
                    vary[TANGENT_EYE..TANGENT_EYE + 3].copy_from_slice(&tangent.to_array());
                }
                if let (Some(at), Some(c)) = (color_at, colors) {
                    vary[at..at + 4].copy_from_slice(&c[i].to_array());
                }
            }
            // none: the primitive stage lights each polygon from the mesh
            // (`flat_input`), once, where writing six floats for every vertex here
            // and reading them back there cost more
            Shading::Flat | Shading::FlatProvoking => {}
        }
        let finite = p.is_finite() && n.is_finite() && pos_clip.is_finite();
        let inside = finite && clip::inside(pos_clip, t.guard);
        let window = if inside {
            window_vertex(pos_clip, t.half_w, t.half_h, t.height)
        } else {
            WindowVertex::default()
        };
        *out = VertexOut {
            fx: window.fx as i32,
            fy: window.fy as i32,
            z: window.z,
            inv_w: window.inv_w,
            x: window.x,
            y: window.y,
            finite,
            inside,
        };
        (pos_eye, normal_eye)
    };
    let gouraud = object.shading == Shading::Gouraud && surface.is_none();
    // The SIMD path, for plain GL objects (optics' shading and tangents stay scalar):
    // the same bits as `one`, which does the group's last few vertices.
    let kernel = width
        .filter(|_| surface.is_none())
        .and_then(|width| vertex_kernel(object, t, lighting, two_side, width, stride));
    vertex_groups(&mut all, &mut varyings, stride)
        .into_par_iter()
        .for_each(|(start, verts, vary)| {
            let done = kernel.as_ref().map_or(0, |k| {
                let end = start + verts.len();
                k.run(
                    &mesh.positions[start..end],
                    &normals[start..end],
                    verts,
                    vary,
                )
            });
            let (verts, vary) = (&mut verts[done..], &mut vary[done * stride..]);
            let start = start + done;
            if gouraud {
                // lit from the group's eye positions and normals, kept only here
                let mut eye = Vec::with_capacity(verts.len());
                for (k, v) in verts.iter_mut().enumerate() {
                    eye.push(one(start + k, v, &mut vary[k * stride..(k + 1) * stride]));
                }
                let colors = colors.map(|c| &c[start..start + verts.len()]);
                light_vertices(object, lighting, two_side, (&eye, colors), vary, stride);
            } else {
                for (k, v) in verts.iter_mut().enumerate() {
                    one(start + k, v, &mut vary[k * stride..(k + 1) * stride]);
                }
            }
        });
    Vertices {
        v: all,
        varyings,
        stride,
        height: t.height,
        tangents,
    }
}

/// Gouraud's per-vertex lighting, into the vertices' varyings, one vertex at a time:
/// the scalar reference, and the SIMD kernel's leftovers (fewer than a register).
fn light_vertices(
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
fn colored(material: &Material, colors: Option<&[Vec4]>, i: usize) -> Material {
    match colors.and_then(|c| c.get(i)) {
        Some(&c) => material.with_color(c),
        None => *material,
    }
}

/// The vertex color a flat-shaded polygon is lit with, where there are vertex
/// colors: GL_FLAT's provoking (last) vertex's, as GL takes it; the centroid
/// mode's polygon is lit at its centroid, so it takes the color there, the mean
/// of its three corners' (one color for a face whose corners share it, as STL
/// facet colors do).
fn flat_vertex_color(object: &Object, idx: &[usize; 3]) -> Option<Vec4> {
    let c = object.vertex_colors()?;
    match object.shading {
        Shading::FlatProvoking => Some(c[idx[2]]),
        _ => Some((c[idx[0]] + c[idx[1]] + c[idx[2]]) / 3.0),
    }
}

#[allow(clippy::too_many_arguments)]
fn prepare_object(
    scene: &Scene,
    object: &Object,
    view: &glam::DMat4,
    proj: &glam::DMat4,
    lighting: &Lighting,
    width: Option<fast::Width>,
    scratch: Scratch,
    times: &mut StageTimes,
) -> PreparedObject {
    use rayon::prelude::*;
    let simd = width.is_some();
    let start = Clock::now();
    let Scratch {
        vertices,
        varyings,
        mut chunks,
    } = scratch;
    let mesh = &object.mesh;
    let modelview = *view * object.model;
    let (w, h) = (scene.width, scene.height);
    let t = Transforms {
        mv: modelview.as_mat4(),
        mvp: (*proj * modelview).as_mat4(),
        normal_matrix: DMat3::from_mat4(modelview).inverse().transpose().as_mat3(),
        guard: ((1u32 << 22) as f32 / w.max(h) as f32 - 1.0).max(1.0),
        half_w: w as f32 * 0.5,
        half_h: h as f32 * 0.5,
        width: w,
        height: h,
    };
    let two_side = scene.light_model.two_side;
    let normals: Cow<[Vec3]> = if mesh.has_normals() {
        Cow::Borrowed(&mesh.normals)
    } else {
        Cow::Owned(vertex_normals(
            &mesh.positions,
            &mesh.triangles,
            NormalWeighting::Uniform,
        ))
    };
    // Optics (beyond OpenGL): the object's shader and its texture-coordinate tangents.
    let surface = SurfaceShader::new(scene, object, view);
    let tangents = match &surface {
        Some(s) if s.needs_texcoord_tangents() => crate::mesh::texcoord_tangents(mesh),
        _ => None,
    };
    let n_varyings = match object.shading {
        Shading::Gouraud if two_side => 14,
        Shading::Gouraud => 7,
        Shading::Phong if tangents.is_some() => 9,
        Shading::Phong => 6,
        Shading::Flat | Shading::FlatProvoking => 0,
    };
    // Phong's vertex colors are interpolated after the geometry's varyings
    let color_at = (object.shading == Shading::Phong && object.vertex_colors().is_some())
        .then_some(n_varyings);
    let n_varyings = n_varyings + if color_at.is_some() { 4 } else { 0 };
    let verts = vertex_stage(
        object,
        &normals,
        &t,
        lighting,
        two_side,
        width,
        surface.as_ref().map(|s| (s, tangents.as_deref())),
        (n_varyings, color_at),
        (vertices, varyings),
    );
    let vertex_done = Clock::now();
    times.vertex += vertex_done - start;
    // GL_FLAT's polygon colors on the vertex stage's lanes (plain GL objects)
    let flat_kernel = width
        .filter(|_| surface.is_none() && object.shading == Shading::FlatProvoking)
        .and_then(|width| vertex_kernel(object, &t, lighting, two_side, width, n_varyings));
    let n_chunks = mesh.triangles.len().div_ceil(CHUNK_TRIANGLES);
    chunks.truncate(n_chunks);
    chunks.resize_with(n_chunks, Chunk::default);
    chunks
        .par_iter_mut()
        .zip(mesh.triangles.par_chunks(CHUNK_TRIANGLES))
        .enumerate()
        .for_each(|(c, (chunk, tris))| {
            chunk.first = c * CHUNK_TRIANGLES;
            prepare_chunk(
                chunk,
                tris,
                object,
                &verts,
                &normals,
                &t,
                lighting,
                two_side,
                n_varyings,
                surface.as_ref(),
                simd,
                flat_kernel.as_ref(),
            )
        });
    times.primitive += vertex_done.elapsed();
    PreparedObject {
        chunks,
        verts,
        n_varyings,
        two_side,
        surface,
        color_at,
    }
}

/// The primitive stage for a run of triangles: flat colors, clipping, viewport,
/// facing, culling, setup and binning.
#[allow(clippy::too_many_arguments)]
fn prepare_chunk(
    out: &mut Chunk,
    tris: &[[u32; 3]],
    object: &Object,
    verts: &Vertices,
    normals: &[Vec3],
    t: &Transforms,
    lighting: &Lighting,
    two_side: bool,
    n_varyings: usize,
    surface: Option<&SurfaceShader>,
    simd: bool,
    flat_kernel: Option<&vertex_fast::Kernel>,
) {
    let h = t.height;
    // reuse the chunk's arrays from the last frame
    out.clipped.clear();
    out.varyings.clear();
    out.flat.clear();
    let n_bands = h.div_ceil(BAND_ROWS) as usize;
    out.bins.truncate(n_bands);
    out.bins.resize_with(n_bands, Vec::new);
    for bin in &mut out.bins {
        bin.clear();
    }
    out.stats = Stats::default();
    let mut poly = Vec::with_capacity(12);
    // The flat colors a register at a time (`flat_colors_simd`), a block of
    // triangles ahead (small enough that their vertices are still in cache for the
    // loop below).
    const FLAT_BLOCK: usize = 256;
    let flat_simd = cfg!(target_arch = "x86_64")
        && simd
        && surface.is_none()
        && matches!(object.shading, Shading::Flat | Shading::FlatProvoking);
    let mut flat_block = Vec::with_capacity(if flat_simd { FLAT_BLOCK } else { 0 });
    // triangle k's flat colors (front, back): from the block, or one at a time
    let flat_of = |flat_block: &[([u8; 4], [u8; 4])], k: usize, idx: &[usize; 3]| match flat_simd {
        true => Some(flat_block[k % FLAT_BLOCK]),
        false => flat_colors(object, idx, verts, normals, t, lighting, two_side, surface),
    };
    // the unclipped triangles' tests eight at a time (`packet::classify`)
    #[cfg(target_arch = "x86_64")]
    let classify = simd;
    #[cfg(target_arch = "x86_64")]
    let mut classes = packet::Classes {
        kind: [packet::SCALAR; packet::LANES],
        y0: [0; packet::LANES],
        y1: [0; packet::LANES],
    };
    for (k, tri) in tris.iter().enumerate() {
        #[cfg(target_arch = "x86_64")]
        if flat_simd && k % FLAT_BLOCK == 0 {
            let block = &tris[k..(k + FLAT_BLOCK).min(tris.len())];
            flat_colors_simd(
                block,
                object,
                normals,
                t,
                lighting,
                two_side,
                flat_kernel,
                &mut flat_block,
            );
        }
        #[cfg(target_arch = "x86_64")]
        if classify && k % packet::LANES == 0 {
            let group = &tris[k..(k + packet::LANES).min(tris.len())];
            // SAFETY: `simd` means a detected `fast::Width` (AVX2).
            classes = unsafe { packet::classify(group, &verts.v, t.width, h, object.cull) };
        }
        out.stats.triangles += 1;
        // the vertices of the triangle 16 on, which the vertex stage wrote out to
        // memory (a mesh without shared vertices, like the faceted sphere, reads
        // each once and otherwise waits on it)
        if let Some(ahead) = tris.get(k + 16) {
            for &i in ahead {
                if let Some(v) = verts.v.get(i as usize) {
                    prefetch(v);
                }
            }
        }
        // the kind `packet::classify` found (`SCALAR`: the tests below)
        #[cfg(target_arch = "x86_64")]
        let kind = match classify {
            true => classes.kind[k % packet::LANES],
            false => packet::SCALAR,
        };
        #[cfg(target_arch = "x86_64")]
        match kind {
            packet::DROPPED => {
                out.stats.dropped_nonfinite += 1;
                continue;
            }
            packet::CULLED => {
                out.stats.culled += 1;
                continue;
            }
            packet::EMPTY => continue,
            _ => {}
        }
        let idx = tri.map(|i| i as usize);
        #[cfg(target_arch = "x86_64")]
        let tested = kind != packet::SCALAR;
        #[cfg(not(target_arch = "x86_64"))]
        let tested = false;
        if !tested && !idx.iter().all(|&i| verts.v[i].finite) {
            out.stats.dropped_nonfinite += 1;
            continue;
        }
        let flat = flat_of(&flat_block, k, &idx);
        #[cfg(target_arch = "x86_64")]
        if tested {
            // binned (every other kind went above)
            let lane = k % packet::LANES;
            let back = two_side && kind & packet::FRONT == 0;
            let rows = (classes.y0[lane] as u32, classes.y1[lane] as u32);
            bin_unclipped(out, k, flat, back, kind & packet::FITS != 0, rows);
            continue;
        }
        let corner = idx.map(|i| &verts.v[i]);
        if corner.iter().all(|v| v.inside) {
            // What `emit` does with an unclipped triangle, on its integer corners
            // (no setup: the raster stage makes it): the same tests in the same
            // order, so the same triangles are binned.
            let [a, b, c] = corner;
            if !(a.inv_w > 0.0 && b.inv_w > 0.0 && c.inv_w > 0.0) {
                continue;
            }
            let area = signed_area2(corner);
            if area == 0 {
                continue;
            }
            let front_facing = area > 0;
            if culled(object.cull, front_facing) {
                out.stats.culled += 1;
                continue;
            }
            // raster::row_span and raster::spans_a_column
            let (y0, y1) = raster::centers([a.fy, b.fy, c.fy], 0, h as i64);
            let (x0, x1) = raster::centers([a.fx, b.fx, c.fx], 0, t.width as i64);
            if y0 >= y1 || x0 >= x1 {
                continue;
            }
            #[cfg(target_arch = "x86_64")]
            let small = packet::fits([a.fx, b.fx, c.fx], [a.fy, b.fy, c.fy]);
            #[cfg(not(target_arch = "x86_64"))]
            let small = false;
            let back = two_side && !front_facing;
            bin_unclipped(out, k, flat, back, small, (y0 as u32, y1 as u32));
            continue;
        }
        let emit = |clipped: Option<[&ClipVertex; 3]>, win: [WindowVertex; 3], out: &mut Chunk| {
            if !win.iter().all(|v| v.inv_w > 0.0) {
                return;
            }
            let Some(front_facing) = facing(&win) else {
                return;
            };
            if culled(object.cull, front_facing) {
                out.stats.culled += 1;
                return;
            }
            let Some(s) = setup(&win, h) else { return };
            let Some((y0, y1)) = raster::row_span(&s, h) else {
                return;
            };
            if !raster::spans_a_column(&s, t.width) {
                return;
            }
            let back_lit = two_side && !front_facing;
            let flat_rgba = flat
                .map(|(f, b)| if back_lit { b } else { f })
                .unwrap_or([0; 4]);
            let entry = match clipped {
                None => k as u32,
                Some(_) => CLIPPED | out.clipped.len() as u32,
            };
            for band in (y0 / BAND_ROWS)..=((y1 - 1) / BAND_ROWS) {
                out.bins[band as usize].push(entry);
            }
            let Some(clipped) = clipped else {
                if flat.is_some() {
                    out.flat.resize(k, [0; 4]);
                    out.flat.push(flat_rgba);
                }
                return;
            };
            let at = out.varyings.len() as u32;
            for v in clipped {
                out.varyings.extend_from_slice(&v.varyings[..n_varyings]);
            }
            out.clipped.push(Prepared {
                setup: s,
                corners: Corners::Clipped(at),
                flat_rgba,
                back_lit,
            });
        };
        let input =
            idx.map(|i| verts.clip_vertex(i, clip_position(&t.mvp, object.mesh.positions[i])));
        clip_triangle(&input, t.guard, n_varyings, &mut poly);
        for k in 1..poly.len().saturating_sub(1) {
            let sub = [&poly[0], &poly[k], &poly[k + 1]];
            let win = sub.map(|v| window_vertex(v.pos_clip, t.half_w, t.half_h, h));
            emit(Some(sub), win, out);
        }
    }
}

/// Bins unclipped triangle `k` of the chunk into the bands of its rows of pixel
/// centers `[y0, y1)`, marked [`SMALL`] where it fits a packet, with the flat color
/// of the face it shows (`back`: the back color).
#[inline(always)]
fn bin_unclipped(
    out: &mut Chunk,
    k: usize,
    flat: Option<([u8; 4], [u8; 4])>,
    back: bool,
    small: bool,
    (y0, y1): (u32, u32),
) {
    if let Some((f, b)) = flat {
        out.flat.resize(k, [0; 4]);
        out.flat.push(if back { b } else { f });
    }
    let entry = if small { k as u32 | SMALL } else { k as u32 };
    for band in (y0 / BAND_ROWS)..=((y1 - 1) / BAND_ROWS) {
        out.bins[band as usize].push(entry);
    }
}

/// The viewport transform and snapping, in the arithmetic llvmpipe uses: x and y are
/// multiplied by 1/w, then scaled and translated with a fused multiply-add. Its
/// framebuffer has y down, so y is mapped as `-y_ndc * h/2 + h/2` and snapped there;
/// the snapped value is then turned into GL's y-up fixed point exactly, and the
/// float one kept for the depth plane.
/// Non-finite or far out of range positions give `inv_w = 0` (the caller drops them).
#[inline]
pub(crate) fn window_vertex(pos_clip: Vec4, half_w: f32, half_h: f32, height: u32) -> WindowVertex {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("fma") {
        // SAFETY: the CPU has FMA (checked just above).
        return unsafe { window_vertex_fma(pos_clip, half_w, half_h, height) };
    }
    window_vertex_body(pos_clip, half_w, half_h, height)
}

/// [`window_vertex`] where `mul_add` is the FMA instruction instead of a call to the
/// library's `fmaf` (4% of the flat bench case): the same result, as a fused
/// multiply-add rounds once either way.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "fma")]
unsafe fn window_vertex_fma(pos_clip: Vec4, half_w: f32, half_h: f32, height: u32) -> WindowVertex {
    window_vertex_body(pos_clip, half_w, half_h, height)
}

#[inline(always)]
fn window_vertex_body(pos_clip: Vec4, half_w: f32, half_h: f32, height: u32) -> WindowVertex {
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

/// Where and with which normal a flat-shaded polygon is lit: its provoking vertex
/// (GL_FLAT), or its centroid with the face normal; `None` for smooth shading.
fn flat_input(
    object: &Object,
    idx: &[usize; 3],
    normals: &[Vec3],
    t: &Transforms,
) -> Option<(Vec3, Vec3)> {
    let mesh = &object.mesh;
    let eye = |i: usize| {
        let n = normals.get(i).copied().unwrap_or(Vec3::ZERO);
        eye_and_normal(t, object.normalize, mesh.positions[i], n)
    };
    match object.shading {
        Shading::FlatProvoking => Some(eye(idx[2])), // GL's provoking vertex: the last
        Shading::Flat => {
            let p = idx.map(|i| mesh.positions[i]);
            let n = crate::mesh::face_normal(p[0], p[1], p[2]).unwrap_or(Vec3::ZERO);
            let n_eye = eye_normal(t, object.normalize, n);
            let eye = idx.map(|i| eye_position(t, mesh.positions[i]));
            let centroid = (eye[0] + eye[1] + eye[2]) / 3.0;
            Some((centroid, n_eye))
        }
        Shading::Gouraud | Shading::Phong => None,
    }
}

/// The flat colors (front, back) of a run of triangles a register at a time: GL_FLAT
/// on `kernel`'s lanes (the vertex stage's, 16 with AVX-512), the centroid mode
/// eight at a time with AVX2; the same bits as [`flat_colors`] one at a time.
#[cfg(target_arch = "x86_64")]
#[allow(clippy::too_many_arguments)]
fn flat_colors_simd(
    tris: &[[u32; 3]],
    object: &Object,
    normals: &[Vec3],
    t: &Transforms,
    lighting: &Lighting,
    two_side: bool,
    kernel: Option<&vertex_fast::Kernel>,
    out: &mut Vec<([u8; 4], [u8; 4])>,
) {
    let input = |tri: &[u32; 3]| {
        let idx = tri.map(|i| i as usize);
        flat_input(object, &idx, normals, t).unwrap_or_default()
    };
    out.clear();
    // GL_FLAT: the vertex stage's lanes (16 with AVX-512), transform included
    let done = match (object.shading, kernel) {
        (Shading::FlatProvoking, Some(k)) => {
            k.provoking_colors(tris, &object.mesh.positions, normals, two_side, out)
        }
        _ => 0,
    };
    let mut groups = tris[done..].chunks_exact(8);
    for g in &mut groups {
        let inputs: [(Vec3, Vec3); 8] = std::array::from_fn(|k| input(&g[k]));
        let pos: [Vec3; 8] = std::array::from_fn(|k| inputs[k].0);
        let n: [Vec3; 8] = std::array::from_fn(|k| inputs[k].1);
        // SAFETY: only called when a `fast::Width` was detected (AVX2).
        let front = unsafe { fast::shade_8_rgba(&object.material, lighting, &pos, &n) };
        let back = if two_side {
            let neg: [Vec3; 8] = std::array::from_fn(|k| -n[k]);
            // SAFETY: as above.
            unsafe { fast::shade_8_rgba(&object.back_material, lighting, &pos, &neg) }
        } else {
            front
        };
        out.extend(front.into_iter().zip(back));
    }
    for (p, n) in groups.remainder().iter().map(input) {
        let front = shade(&object.material, lighting, p, n);
        let back = if two_side {
            shade(&object.back_material, lighting, p, -n)
        } else {
            front
        };
        out.push((to_rgba8(front.color()), to_rgba8(back.color())));
    }
}

/// One color per polygon for the flat modes, RGBA8: (front, back).
#[allow(clippy::too_many_arguments)]
fn flat_colors(
    object: &Object,
    idx: &[usize; 3],
    verts: &Vertices,
    normals: &[Vec3],
    t: &Transforms,
    lighting: &Lighting,
    two_side: bool,
    surface: Option<&SurfaceShader>,
) -> Option<([u8; 4], [u8; 4])> {
    let (pos_eye, normal_eye) = flat_input(object, idx, normals, t)?;
    let color = flat_vertex_color(object, idx);
    let (material, back_material) = match color {
        Some(c) => (
            object.material.with_color(c),
            object.back_material.with_color(c),
        ),
        None => (object.material, object.back_material),
    };
    // Optics (beyond OpenGL): lit once per polygon, environment included; the
    // tangent is the provoking vertex's or the mean of the three.
    if let Some(s) = surface {
        let tangent = match (object.shading, verts.tangents.is_empty()) {
            (_, true) => Vec3::ZERO,
            (Shading::FlatProvoking, false) => verts.tangent(idx[2]),
            _ => idx.iter().map(|&i| verts.tangent(i)).sum::<Vec3>(),
        };
        let lit = |m: &Material, n: Vec3| s.shade(m, lighting, pos_eye, n, normal_eye, tangent);
        let front = lit(&material, normal_eye);
        let back = if two_side {
            lit(&back_material, -normal_eye)
        } else {
            front
        };
        return Some((to_rgba8(front.color()), to_rgba8(back.color())));
    }
    let front = shade(&material, lighting, pos_eye, normal_eye);
    let back = if two_side {
        shade(&back_material, lighting, pos_eye, -normal_eye)
    } else {
        front
    };
    Some((to_rgba8(front.color()), to_rgba8(back.color())))
}

/// The raster and fragment stages: bands of rows in parallel, each drawing its
/// triangles in order. With `band_depth` (where the frame's depth is all at the
/// far plane, cleared or pending, and nothing reads what this object leaves in it)
/// each band tests against a depth buffer of its own, cleared, from
/// `frame.band_depths`, and the frame's depth is left as it was. Returns the
/// number of fragments shaded.
fn draw_prepared(
    prepared: &PreparedObject,
    object: &Object,
    lighting: &Lighting,
    frame: &mut Frame,
    (threads, band_depth): (usize, bool),
    width: Option<fast::Width>,
) -> u64 {
    use rayon::prelude::*;
    // the SIMD paths cover GL lighting; optics take the scalar path
    let gl = prepared.surface.is_none();
    let phong_width = width.filter(|_| object.shading == Shading::Phong && gl);
    let batched_gouraud = width.is_some() && object.shading == Shading::Gouraud && gl;
    let flat = matches!(object.shading, Shading::Flat | Shading::FlatProvoking);
    // small flat and Gouraud triangles a row of eight pixels at a time
    let small_simd = width.is_some() && gl;
    // packets of sixteen with AVX-512
    let wide_packets = width.is_some_and(|w| w.is_avx512());
    let width = frame.width as usize;
    let band_px = BAND_ROWS as usize * width;
    let n_bands = (frame.height.div_ceil(BAND_ROWS)) as usize;
    let ctx = BandContext {
        prepared,
        object,
        lighting,
        width,
        phong_width,
        batched_gouraud,
        flat,
        small_simd,
        wide_packets,
    };
    // the first object clears each band before drawing into it
    let clear = frame.pending.take();
    let draw = |b: usize, color: &mut [u8], depth: &mut [u32]| -> u64 {
        #[cfg(target_arch = "x86_64")]
        if small_simd {
            // SAFETY: `small_simd` implies a detected `fast::Width` (AVX2 and FMA).
            return unsafe { draw_band_avx2(&ctx, b, color, depth) };
        }
        draw_band(&ctx, b, color, depth)
    };
    let band_depths = &frame.band_depths;
    let band = |(b, (color, depth)): (usize, (&mut [u8], Option<&mut [u32]>))| -> u64 {
        let Some(depth) = depth else {
            // a band depth buffer (if another band's was given back, it is in
            // this core's cache or the other's)
            let taken = band_depths.lock().ok().and_then(|mut v| v.pop());
            let mut own = taken.unwrap_or_default();
            own.clear();
            own.resize(color.len() / 4, raster::DEPTH_CLEAR);
            if let Some(rgba) = clear {
                clear_color(rgba, color);
            }
            let shaded = draw(b, color, &mut own);
            if let Ok(mut v) = band_depths.lock() {
                v.push(own);
            }
            return shaded;
        };
        if let Some(rgba) = clear {
            clear_band(rgba, color, depth);
        }
        draw(b, color, depth)
    };
    // (the bands bottom to top: the color rows from the end, the depth's in order)
    let mut depths = (!band_depth).then(|| frame.depth.chunks_mut(band_px));
    let bands = frame
        .color
        .rchunks_mut(band_px * 4)
        .map(move |color| (color, depths.as_mut().and_then(|d| d.next())))
        .enumerate();
    if threads <= 1 || n_bands <= 1 {
        bands.map(band).sum()
    } else {
        // one band a task: the bands of a mesh in the middle of the frame differ
        // in cost, and halving ranges of them left one thread idle at the end
        bands
            .collect::<Vec<_>>()
            .into_par_iter()
            .with_max_len(1)
            .map(band)
            .sum()
    }
}

/// What every band of an object's draw needs (see [`draw_prepared`]).
struct BandContext<'a> {
    prepared: &'a PreparedObject,
    object: &'a Object,
    lighting: &'a Lighting,
    width: usize,
    phong_width: Option<fast::Width>,
    batched_gouraud: bool,
    flat: bool,
    small_simd: bool,
    /// Tiny triangles sixteen at a time ([`packet::MAX_LANES`], AVX-512).
    wide_packets: bool,
}

/// [`draw_band`] compiled for AVX2 and FMA: the band loop with its scans and
/// closures inlined and the SIMD kernels inlined into it. No result changes: Rust
/// never fuses a multiply and an add by itself, and `mul_add` is one rounding
/// either way.
///
/// # Safety
/// The CPU must support AVX2 and FMA (every [`fast::Width`] has them).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn draw_band_avx2(ctx: &BandContext, b: usize, color: &mut [u8], depth: &mut [u32]) -> u64 {
    draw_band(ctx, b, color, depth)
}

/// Draws band `b` of the frame: GL rows [32 b, 32 b + rows), depth in GL order,
/// color in image order (so the band's color rows run from GL row y0 + rows - 1
/// down to y0). Returns the number of fragments shaded.
#[inline(always)]
fn draw_band(ctx: &BandContext, b: usize, color: &mut [u8], depth: &mut [u32]) -> u64 {
    let BandContext {
        prepared,
        object,
        lighting,
        width,
        phong_width,
        batched_gouraud,
        flat,
        small_simd,
        wide_packets,
    } = *ctx;
    let y0 = b as u32 * BAND_ROWS;
    let rows = (depth.len() / width) as u32;
    let rect = [0, y0, width as u32, y0 + rows];
    let depth_at = |x: u32, y: u32| (y - y0) as usize * width + x as usize;
    let color_at = |x: u32, y: u32| (y0 + rows - 1 - y) as usize * width + x as usize;
    let mut shaded = 0;
    // Phong fragments of this band's triangles, shaded a batch at a time
    let mut phong = phong_width.map(fast::Fragments::new);
    #[cfg(target_arch = "x86_64")]
    let packets = small_simd
        && (flat || batched_gouraud)
        && packet::takes(prepared.verts.v.len(), prepared.verts.varyings.len());
    #[cfg(target_arch = "x86_64")]
    let mut packet = packet::Packet::new(wide_packets);
    #[cfg(target_arch = "x86_64")]
    let packet_colors = match flat {
        true => packet::Colors::Flat,
        false => packet::Colors::Gouraud {
            varyings: &prepared.verts.varyings,
            stride: prepared.verts.stride,
            front: PRIMARY,
            back: prepared.two_side.then_some(BACK),
        },
    };
    #[cfg(target_arch = "x86_64")]
    let draw_packet = |packet: &mut packet::Packet, depth: &mut [u32], color: &mut [u8]| {
        let mut target = small::Band {
            depth,
            color,
            width: width as u32,
            y0,
            rows,
            top: prepared.verts.height as i32 - 1,
        };
        // SAFETY: `packets` implies `small_simd`, so a detected `fast::Width` (AVX2).
        unsafe { packet.draw(&prepared.verts.v, packet_colors, &mut target) }
    };
    for (chunk, (i, &entry)) in prepared
        .chunks
        .iter()
        .flat_map(|c| c.bins[b].iter().enumerate().map(move |t| (c, t)))
    {
        #[cfg(target_arch = "x86_64")]
        if packets {
            // the tiny triangles eight at a time; any other drawn after the packet
            if entry & (SMALL | CLIPPED) == SMALL {
                let k = (entry & !SMALL) as usize;
                if let Some(&ids) = object.mesh.triangles.get(chunk.first + k) {
                    packet.push(ids, chunk.flat.get(k).copied().unwrap_or([0; 4]));
                    if packet.is_full() {
                        shaded += draw_packet(&mut packet, depth, color);
                    }
                }
                continue;
            }
            shaded += draw_packet(&mut packet, depth, color);
        }
        prefetch_ahead(prepared, object, chunk, &chunk.bins[b], i);
        let Some(tri) = chunk.triangle(entry, object, &prepared.verts, prepared.two_side) else {
            continue;
        };
        let tri = &tri;
        #[cfg(target_arch = "x86_64")]
        if small_simd && (flat || batched_gouraud) {
            let paint = if flat {
                small::Paint::Flat(tri.flat_rgba)
            } else {
                small::Paint::Gouraud {
                    vary: corner_varyings(prepared, chunk, tri),
                    at: if tri.back_lit { BACK } else { PRIMARY },
                }
            };
            let mut target = small::Band {
                depth: &mut *depth,
                color: &mut *color,
                width: width as u32,
                y0,
                rows,
                top: prepared.verts.height as i32 - 1,
            };
            // SAFETY: `small_simd` implies a detected `fast::Width` (AVX2), and
            // `wide_packets` one with AVX-512F.
            let drawn = unsafe {
                small::draw(&tri.setup, &mut target, paint)
                    .or_else(|| small::draw_wide(&tri.setup, &mut target, paint))
                    .or_else(|| small::draw_runs(&tri.setup, &mut target, paint, wide_packets))
            };
            if let Some(n) = drawn {
                shaded += n;
                continue;
            }
        }
        if flat {
            // one color: write it in the depth test, no weights needed
            raster::scan_tested(
                &tri.setup,
                rect,
                |x, y, z| {
                    let d = &mut depth[depth_at(x, y)];
                    if z < *d {
                        *d = z;
                        let c = color_at(x, y) * 4;
                        color[c..c + 4].copy_from_slice(&tri.flat_rgba);
                        shaded += 1;
                    }
                    false
                },
                |_| {},
            );
            continue;
        }
        let vary = corner_varyings(prepared, chunk, tri);
        if let Some(batch) = phong.as_mut() {
            batch.set_back_lit(tri.back_lit, object, lighting, color);
            let corners = |at: usize| [0, 1, 2].map(|v| Vec3::from_slice(&vary[v][at..at + 3]));
            let t = fast::PhongTriangle {
                setup: &tri.setup,
                inv_area: raster::inv_area(&tri.setup),
                pos: corners(POS_EYE),
                normal: corners(NORMAL_EYE),
            };
            let mut band = fast::PhongBand {
                depth: &mut *depth,
                width,
                y0,
                rows,
            };
            shaded += batch.push_triangle(&t, rect, &mut band, object, lighting, color);
            continue;
        }
        let mut test = |x: u32, y: u32, z: u32| {
            let d = &mut depth[depth_at(x, y)];
            let pass = z < *d;
            if pass {
                *d = z;
            }
            pass
        };
        raster::scan_tested(&tri.setup, rect, &mut test, |f| {
            let rgba = to_rgba8(fragment_color(
                object,
                lighting,
                (prepared.surface.as_ref(), prepared.color_at),
                tri,
                &vary,
                &f.weights,
            ));
            let c = color_at(f.x, f.y) * 4;
            color[c..c + 4].copy_from_slice(&rgba);
            shaded += 1;
        });
    }
    #[cfg(target_arch = "x86_64")]
    if packets {
        shaded += draw_packet(&mut packet, depth, color);
    }
    if let Some(batch) = phong.as_mut() {
        batch.flush(object, lighting, color);
    }
    shaded
}

/// The varyings of a prepared triangle's three corners (original vertex order).
#[inline]
fn corner_varyings<'a>(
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

/// Asks the cache for what the band loop will read soon: the corners of the
/// triangle 8 places on in the band's bin, and the vertices and corner varyings of
/// the one 4 places on (whose corners were asked for 4 triangles ago). Small
/// triangles scattered over a big mesh (the bunny) otherwise wait on memory for
/// every one.
#[inline(always)]
fn prefetch_ahead(
    prepared: &PreparedObject,
    object: &Object,
    chunk: &Chunk,
    bin: &[u32],
    i: usize,
) {
    let triangles = &object.mesh.triangles;
    let corners = |entry: u32| match entry & CLIPPED {
        0 => triangles.get(chunk.first + (entry & !SMALL) as usize),
        _ => None,
    };
    match bin.get(i + 8) {
        Some(&e) if e & CLIPPED != 0 => {
            if let Some(p) = chunk.clipped.get((e & !CLIPPED) as usize) {
                prefetch(p);
            }
        }
        Some(&e) => {
            if let Some(c) = corners(e) {
                prefetch(c);
            }
        }
        None => {}
    }
    let Some(&e) = bin.get(i + 4) else { return };
    match corners(e) {
        Some(ids) => {
            for &id in ids {
                if let Some(v) = prepared.verts.v.get(id as usize) {
                    prefetch(v);
                }
                if let Some(v) = prepared
                    .verts
                    .varyings
                    .get(id as usize * prepared.n_varyings)
                {
                    prefetch(v);
                }
            }
        }
        None => {
            if let Some(Corners::Clipped(at)) = chunk
                .clipped
                .get((e & !CLIPPED) as usize)
                .map(|p| p.corners)
            {
                if let Some(v) = chunk.varyings.get(at as usize) {
                    prefetch(v);
                }
            }
        }
    }
}

/// The fragment stage: the color of one covered pixel.
fn fragment_color(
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn downsampling_writes_straight_alpha() {
        // half a block opaque orange, half transparent black: orange at half alpha,
        // not the premultiplied dark orange a plain mean gives
        let mut img = Image::filled(2, 2, [0, 0, 0, 0]);
        img.set_pixel(0, 0, [255, 128, 0, 255]);
        img.set_pixel(1, 0, [255, 128, 0, 255]);
        assert_eq!(downsample(&img, 2).pixel(0, 0), [255, 128, 0, 128]);
        // opaque blocks keep the plain rounded mean
        let mut img = Image::filled(2, 2, [10, 20, 30, 255]);
        img.set_pixel(0, 0, [11, 22, 33, 255]);
        assert_eq!(downsample(&img, 2).pixel(0, 0), [10, 21, 31, 255]);
        // wholly transparent: the plain mean of the colors
        let img = Image::filled(3, 3, [9, 9, 9, 0]);
        assert_eq!(downsample(&img, 3).pixel(0, 0), [9, 9, 9, 0]);
    }

    #[test]
    fn setup_corners_is_raster_setup() {
        let mut rng = crate::test_rng::XorShift64(0x51ed_270b);
        let mut next = move || rng.next();
        for trial in 0..20000 {
            // small, huge and degenerate triangles (a shared coordinate now and then)
            let range = [1 << 10, 1 << 30][trial % 2];
            let mut coord = || (next() % range) as i32 - (range / 2) as i32;
            let mut v: [VertexOut; 3] = std::array::from_fn(|k| VertexOut {
                fx: coord(),
                fy: coord(),
                z: k as f32 * 0.25,
                inv_w: 1.0 + k as f32,
                x: coord() as f32 / 256.0,
                y: coord() as f32 / 256.0,
                finite: true,
                inside: true,
            });
            if trial % 7 == 0 {
                v[2].fx = v[0].fx;
                v[2].fy = v[1].fy;
            }
            if trial % 11 == 0 {
                v[1] = v[0];
            }
            let want = raster::setup(&v.map(|v| v.window()), 600);
            let got = setup_corners([&v[0], &v[1], &v[2]], 600);
            assert_eq!(format!("{got:?}"), format!("{want:?}"), "trial {trial}");
        }
    }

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
                window_vertex_body(p, hw, hh, h),
                "{p}"
            );
        }
    }
}

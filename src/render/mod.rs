//! The pipeline's orchestrator: [`Renderer`], [`RenderOptions`], the stage order and
//! the threads.
//!
//! Per object, as OpenGL 1.x does it: the vertex stage takes vertices to clip space
//! through projection * view * model and to eye space through view * model, normals
//! through the inverse transpose of the modelview's upper 3x3 (renormalized under
//! GL_NORMALIZE); Gouraud shading lights every vertex there, Phong carries the
//! eye-space position and normal to the fragments. The primitive stage gives the
//! flat modes their polygon colors, clips in homogeneous space, maps to the
//! viewport, culls by window-space winding and bins the triangles into bands of
//! rows; the raster stage draws the bands in parallel, each its triangles in
//! submission order, so the image is the same for every thread count.
//!
//! What each stage computes is written once, plainly, in [`reference`] (the oracle);
//! the data the stages hand each other is in [`buffers`]; the SIMD kernels and the
//! choice between them and the reference are in [`simd`], the only module with
//! `cfg(target_arch)`, intrinsics and `unsafe`; the threads and the stage clock of
//! each target are in `target`.
//! Arithmetic is f32 throughout, as in Mesa, in an order the SIMD kernels reproduce
//! exactly (multiply-adds fused only where the lanes' `mul_add` is written, on every
//! path alike), so the bytes are the same on every path.
//!
//! The public API is [`Renderer`], [`RenderOptions`], [`render_with`] and the scalar
//! [`raster`] rules, the same on every architecture.

mod buffers;
pub(crate) mod reference;
pub(crate) mod simd;
mod target;

pub(crate) use reference::{clip, surface};
pub use reference::{raster, to_rgba8};
pub(crate) use simd::window_vertex;

use crate::image::Image;
use crate::lighting::{Lighting, Material};
use crate::mesh::{vertex_normals, NormalWeighting};
use crate::scene::{Object, Scene, Shading, MAX_IMAGE_SIDE};
use buffers::*;
use glam::{DMat3, Mat3, Vec3};
use raster::WindowVertex;
use reference::vertex::*;
use simd::fast;
use std::borrow::Cow;
use surface::SurfaceShader;
use target::Clock;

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
        // no pool can be built without threads (wasm32)
        if !target::THREADS {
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
            simd::window_vertex(pos_clip, t.half_w, t.half_h, t.height)
        } else {
            WindowVertex::default()
        };
        *out = VertexOut::new(window, finite, inside);
        (pos_eye, normal_eye)
    };
    let gouraud = object.shading == Shading::Gouraud && surface.is_none();
    // The SIMD path, for plain GL objects (optics' shading and tangents stay scalar):
    // the same bits as `one`, which does the group's last few vertices.
    let kernel = width
        .filter(|_| surface.is_none())
        .and_then(|width| simd::vertex::kernel(object, t, lighting, two_side, width, stride));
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
        .and_then(|width| simd::vertex::kernel(object, &t, lighting, two_side, width, n_varyings));
    let n_chunks = mesh.triangles.len().div_ceil(CHUNK_TRIANGLES);
    chunks.truncate(n_chunks);
    chunks.resize_with(n_chunks, Chunk::default);
    chunks
        .par_iter_mut()
        .zip(mesh.triangles.par_chunks(CHUNK_TRIANGLES))
        .enumerate()
        .for_each(|(c, (chunk, tris))| {
            chunk.first = c * CHUNK_TRIANGLES;
            simd::primitive::prepare_chunk(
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
    let ctx = simd::band::BandContext {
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
        simd::band::draw(&ctx, b, color, depth)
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
}

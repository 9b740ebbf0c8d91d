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
//! choice between them and the reference are in the crate's own kernel modules.
//! Arithmetic is f32 throughout, as in Mesa, in an order the SIMD kernels reproduce
//! exactly (multiply-adds fused only where the lanes' `mul_add` is written, on every
//! path alike), so the bytes are the same on every path.
//!
//! The public API is [`Renderer`], [`RenderOptions`], [`render_with`] and the scalar
//! [`raster`] rules, the same on every architecture.

mod buffers;
mod clock;
pub(crate) mod fast;
mod packet;
pub(crate) mod reference;
pub(crate) mod small;
mod vertex_fast;

pub(crate) use reference::{clip, surface};
pub use reference::{raster, to_rgba8};

use crate::image::Image;
use crate::lighting::{shade, Lighting, Material};
use crate::mesh::{vertex_normals, NormalWeighting};
use crate::scene::{Object, Scene, Shading, MAX_IMAGE_SIDE};
use buffers::*;
use clip::{clip_triangle, ClipVertex};
use clock::Clock;
use glam::{DMat3, Mat3, Vec3, Vec4};
use raster::{facing, setup, WindowVertex};
use reference::band::*;
use reference::primitive::*;
use reference::vertex::*;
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
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "fma")]
unsafe fn window_vertex_fma(pos_clip: Vec4, half_w: f32, half_h: f32, height: u32) -> WindowVertex {
    reference::vertex::window_vertex(pos_clip, half_w, half_h, height)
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

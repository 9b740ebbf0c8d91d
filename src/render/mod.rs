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
//! Arithmetic is f32 throughout, as in Mesa, with no fused multiply-adds, in an order
//! a SIMD path can reproduce exactly.

pub mod clip;
pub mod raster;
pub mod surface;

use crate::image::Image;
use crate::lighting::{shade, Lighting, Material, Shade};
use crate::mesh::{vertex_normals, NormalWeighting};
use crate::scene::{Cull, Object, Scene, Shading, MAX_IMAGE_SIDE};
use clip::{clip_triangle, ClipVertex, MAX_VARYINGS};
use glam::{DMat3, Mat3, Vec3, Vec4, Vec4Swizzles};
use raster::{facing, scan, setup, WindowVertex};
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

/// The color and depth buffers, rows bottom to top (GL window coordinates).
struct Frame {
    width: u32,
    height: u32,
    color: Vec<[u8; 4]>,
    depth: Vec<u32>,
}

impl Frame {
    fn new(width: u32, height: u32, clear: Vec4) -> Frame {
        let n = width as usize * height as usize;
        Frame {
            width,
            height,
            color: vec![to_rgba8(clear); n],
            depth: vec![raster::DEPTH_MAX; n],
        }
    }

    fn into_image(self) -> Image {
        let w = self.width as usize;
        let mut data = Vec::with_capacity(self.color.len() * 4);
        for row in self.color.chunks_exact(w.max(1)).rev() {
            for px in row {
                data.extend_from_slice(px);
            }
        }
        Image {
            width: self.width,
            height: self.height,
            data,
        }
    }
}

/// A color in [0, 1] to 8-bit unorm, rounding to nearest (as llvmpipe stores it).
/// NaN becomes 0.
pub fn to_rgba8(c: Vec4) -> [u8; 4] {
    #[allow(clippy::manual_clamp)] // max/min: NaN becomes 0 rather than NaN
    let q = |v: f32| (v.max(0.0).min(1.0) * 255.0).round() as u8;
    [q(c.x), q(c.y), q(c.z), q(c.w)]
}

/// How to render: the pixels do not depend on any of this.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RenderOptions {
    /// Worker threads; `None` uses one per core.
    pub threads: Option<usize>,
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
    let threads = options.effective_threads();
    let work = || {
        let mut frame = Frame::new(scene.width, scene.height, scene.clear_color);
        // Optics (beyond OpenGL): the environment as the background.
        if let Some(env) = scene.environment.as_ref().filter(|e| e.background) {
            let bg = surface::background(scene, env, scene.width, scene.height);
            for (px, c) in frame.color.iter_mut().zip(bg) {
                *px = to_rgba8(c);
            }
        }
        let mut stats = Stats::default();
        let view = scene.camera.view();
        let proj = scene.projection_matrix();
        let lighting = Lighting::new(
            &scene.light_model,
            &scene.lights,
            &view.as_mat4(),
            scene.specular,
        );
        for object in &scene.objects {
            let prepared = prepare_object(scene, object, &view, &proj, &lighting, &mut stats);
            stats.pixels_shaded += draw_prepared(&prepared, object, &lighting, &mut frame, threads);
        }
        Rendered {
            image: frame.into_image(),
            stats,
        }
    };
    if threads == 1 {
        return Ok(work());
    }
    match rayon::ThreadPoolBuilder::new().num_threads(threads).build() {
        Ok(pool) => Ok(pool.install(work)),
        Err(_) => Ok(work()),
    }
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
    let rendered = render_with(&big, options)?;
    Ok(Rendered {
        image: downsample(&rendered.image, factor),
        stats: rendered.stats,
    })
}

/// Box-filters an image by an integer factor (each output pixel is the rounded mean
/// of a `factor x factor` block).
pub fn downsample(img: &Image, factor: u32) -> Image {
    let (w, h) = (img.width / factor, img.height / factor);
    let f = factor as usize;
    let n = (f * f) as u32;
    let mut data = Vec::with_capacity(w as usize * h as usize * 4);
    for y in 0..h as usize {
        for x in 0..w as usize {
            let mut sum = [0u32; 4];
            for dy in 0..f {
                let row = (y * f + dy) * img.width as usize;
                for dx in 0..f {
                    let p = (row + x * f + dx) * 4;
                    for (c, s) in sum.iter_mut().enumerate() {
                        *s += img.data[p + c] as u32;
                    }
                }
            }
            for s in sum {
                data.push(((s + n / 2) / n) as u8);
            }
        }
    }
    Image {
        width: w,
        height: h,
        data,
    }
}

/// How the varyings of a clip vertex are laid out for each shading mode.
const PRIMARY: usize = 0; // primary rgba, then secondary rgb
const BACK: usize = 7; // back primary rgba + back secondary rgb
const POS_EYE: usize = 0; // xyz
const NORMAL_EYE: usize = 3; // xyz
const TANGENT_EYE: usize = 6; // xyz, Phong with optics' texture-coordinate tangents only

fn put_shade(v: &mut [f32; MAX_VARYINGS], at: usize, s: &Shade) {
    v[at..at + 4].copy_from_slice(&s.primary.to_array());
    v[at + 4..at + 7].copy_from_slice(&s.secondary.to_array());
}

fn get_shade(v: &[f32], at: usize) -> Shade {
    Shade {
        primary: Vec4::from_slice(&v[at..at + 4]),
        secondary: Vec3::from_slice(&v[at + 4..at + 7]),
    }
}

/// Rows per band of the parallel raster stage.
const BAND_ROWS: u32 = 16;

/// A clipped, snapped, visible triangle with what its fragments need.
struct Prepared {
    setup: raster::Setup,
    /// Offset of its 3 x n_varyings attributes in [`PreparedObject::varyings`].
    varyings_at: usize,
    /// The polygon's color for the flat modes.
    flat_color: Vec4,
    /// Back-facing under two-sided lighting: back material, negated normal.
    back_lit: bool,
}

/// An object after the vertex and primitive stages.
struct PreparedObject {
    triangles: Vec<Prepared>,
    varyings: Vec<f32>,
    n_varyings: usize,
    /// For each band of rows, the triangles that touch it, in submission order.
    bins: Vec<Vec<u32>>,
    /// The object's optics (beyond OpenGL), `None` for plain GL lighting.
    surface: Option<SurfaceShader>,
}

/// The per-vertex data of one object: clip position, varyings and what flat shading
/// needs.
struct Vertices {
    clip: Vec<ClipVertex>,
    eye: Vec<Vec3>,
    normal: Vec<Vec3>,
    finite: Vec<bool>,
    /// Eye-space texture-coordinate tangents (optics only; else empty).
    tangent: Vec<Vec3>,
}

#[allow(clippy::too_many_arguments)]
fn vertex_stage(
    object: &Object,
    normals: &[Vec3],
    mv: &glam::Mat4,
    mvp: &glam::Mat4,
    normal_matrix: &Mat3,
    lighting: &Lighting,
    two_side: bool,
    surface: Option<(&SurfaceShader, Option<&[Vec3]>)>,
) -> Vertices {
    use rayon::prelude::*;
    let mesh = &object.mesh;
    let mv3 = Mat3::from_mat4(*mv);
    let one = |(i, (p, n)): (usize, (&Vec3, &Vec3))| {
        let p4 = p.extend(1.0);
        let pos_clip = *mvp * p4;
        let pe = *mv * p4;
        let pos_eye = pe.xyz() / pe.w;
        let mut normal_eye = *normal_matrix * *n;
        if object.normalize {
            normal_eye = normal_eye.normalize_or_zero();
        }
        let mut varyings = [0.0; MAX_VARYINGS];
        // Optics (beyond OpenGL): the eye-space texture-coordinate tangent.
        let tangent_eye = match surface {
            Some((_, Some(t))) => mv3 * t[i],
            _ => Vec3::ZERO,
        };
        match object.shading {
            // Optics (beyond OpenGL): lit at the vertices, environment included.
            Shading::Gouraud if surface.is_some() => {
                let s = surface.unwrap().0;
                let lit = |m: &Material, n: Vec3| {
                    s.shade(m, lighting, pos_eye, n, normal_eye, tangent_eye)
                };
                put_shade(&mut varyings, PRIMARY, &lit(&object.material, normal_eye));
                if two_side {
                    put_shade(
                        &mut varyings,
                        BACK,
                        &lit(&object.back_material, -normal_eye),
                    );
                }
            }
            Shading::Gouraud => {
                let front = shade(&object.material, lighting, pos_eye, normal_eye);
                put_shade(&mut varyings, PRIMARY, &front);
                if two_side {
                    let back = shade(&object.back_material, lighting, pos_eye, -normal_eye);
                    put_shade(&mut varyings, BACK, &back);
                }
            }
            Shading::Phong => {
                varyings[POS_EYE..POS_EYE + 3].copy_from_slice(&pos_eye.to_array());
                varyings[NORMAL_EYE..NORMAL_EYE + 3].copy_from_slice(&normal_eye.to_array());
                if matches!(surface, Some((_, Some(_)))) {
                    varyings[TANGENT_EYE..TANGENT_EYE + 3].copy_from_slice(&tangent_eye.to_array());
                }
            }
            Shading::Flat | Shading::FlatProvoking => {}
        }
        let finite = p.is_finite() && n.is_finite() && pos_clip.is_finite();
        (
            ClipVertex { pos_clip, varyings },
            pos_eye,
            normal_eye,
            finite,
            tangent_eye,
        )
    };
    let all: Vec<_> = mesh
        .positions
        .par_iter()
        .zip(normals.par_iter())
        .enumerate()
        .with_min_len(4096)
        .map(one)
        .collect();
    let mut v = Vertices {
        clip: Vec::with_capacity(all.len()),
        eye: Vec::with_capacity(all.len()),
        normal: Vec::with_capacity(all.len()),
        finite: Vec::with_capacity(all.len()),
        tangent: Vec::new(),
    };
    let keep_tangents = matches!(surface, Some((_, Some(_))));
    for (c, e, n, f, t) in all {
        v.clip.push(c);
        v.eye.push(e);
        v.normal.push(n);
        v.finite.push(f);
        if keep_tangents {
            v.tangent.push(t);
        }
    }
    v
}

fn prepare_object(
    scene: &Scene,
    object: &Object,
    view: &glam::DMat4,
    proj: &glam::DMat4,
    lighting: &Lighting,
    stats: &mut Stats,
) -> PreparedObject {
    let mesh = &object.mesh;
    let modelview = *view * object.model;
    let mv = modelview.as_mat4();
    let mvp = (*proj * modelview).as_mat4();
    let normal_matrix: Mat3 = DMat3::from_mat4(modelview).inverse().transpose().as_mat3();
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
    let verts = vertex_stage(
        object,
        &normals,
        &mv,
        &mvp,
        &normal_matrix,
        lighting,
        two_side,
        surface.as_ref().map(|s| (s, tangents.as_deref())),
    );

    let (w, h) = (scene.width, scene.height);
    let guard = ((1u32 << 22) as f32 / w.max(h) as f32 - 1.0).max(1.0);
    let half_w = w as f32 * 0.5;
    let half_h = h as f32 * 0.5;
    let n_bands = h.div_ceil(BAND_ROWS) as usize;
    let mut out = PreparedObject {
        triangles: Vec::new(),
        varyings: Vec::new(),
        n_varyings,
        bins: vec![Vec::new(); n_bands],
        surface: None,
    };
    let mut poly = Vec::with_capacity(12);
    for tri in &mesh.triangles {
        stats.triangles += 1;
        let idx = tri.map(|i| i as usize);
        if !idx.iter().all(|&i| verts.finite[i]) {
            stats.dropped_nonfinite += 1;
            continue;
        }
        let flat = flat_colors(
            object,
            mesh,
            &idx,
            &verts,
            &normal_matrix,
            lighting,
            two_side,
            surface.as_ref(),
        );
        let input = idx.map(|i| verts.clip[i]);
        clip_triangle(&input, guard, n_varyings, &mut poly);
        for k in 1..poly.len().saturating_sub(1) {
            let sub = [poly[0], poly[k], poly[k + 1]];
            let win = sub.map(|v| {
                let inv_w = 1.0 / v.pos_clip.w;
                WindowVertex {
                    x: v.pos_clip.x * inv_w * half_w + half_w,
                    y: v.pos_clip.y * inv_w * half_h + half_h,
                    z: v.pos_clip.z * inv_w * 0.5 + 0.5,
                    inv_w,
                }
            });
            if !win
                .iter()
                .all(|v| v.inv_w > 0.0 && v.x.is_finite() && v.y.is_finite())
            {
                continue;
            }
            let Some(front_facing) = facing(&win) else {
                continue;
            };
            let culled = match object.cull {
                Cull::None => false,
                Cull::Back => !front_facing,
                Cull::Front => front_facing,
            };
            if culled {
                stats.culled += 1;
                continue;
            }
            let Some(s) = setup(&win) else { continue };
            let Some((y0, y1)) = raster::row_span(&s, h) else {
                continue;
            };
            let back_lit = two_side && !front_facing;
            let index = out.triangles.len() as u32;
            for band in (y0 / BAND_ROWS)..=((y1 - 1) / BAND_ROWS) {
                out.bins[band as usize].push(index);
            }
            let varyings_at = out.varyings.len();
            for v in &sub {
                out.varyings.extend_from_slice(&v.varyings[..n_varyings]);
            }
            out.triangles.push(Prepared {
                setup: s,
                varyings_at,
                flat_color: flat
                    .map(|(f, b)| if back_lit { b } else { f }.color())
                    .unwrap_or(Vec4::ZERO),
                back_lit,
            });
        }
    }
    out.surface = surface;
    out
}

/// One color per polygon for the flat modes: (front, back).
#[allow(clippy::too_many_arguments)]
fn flat_colors(
    object: &Object,
    mesh: &crate::mesh::Mesh,
    idx: &[usize; 3],
    verts: &Vertices,
    normal_matrix: &Mat3,
    lighting: &Lighting,
    two_side: bool,
    surface: Option<&SurfaceShader>,
) -> Option<(Shade, Shade)> {
    let (pos_eye, normal_eye) = match object.shading {
        Shading::FlatProvoking => {
            let k = idx[2]; // GL's provoking vertex: the last
            (verts.eye[k], verts.normal[k])
        }
        Shading::Flat => {
            let p = idx.map(|i| mesh.positions[i]);
            let n = crate::mesh::face_normal(p[0], p[1], p[2]).unwrap_or(Vec3::ZERO);
            let mut n_eye = *normal_matrix * n;
            if object.normalize {
                n_eye = n_eye.normalize_or_zero();
            }
            let centroid = (verts.eye[idx[0]] + verts.eye[idx[1]] + verts.eye[idx[2]]) / 3.0;
            (centroid, n_eye)
        }
        Shading::Gouraud | Shading::Phong => return None,
    };
    // Optics (beyond OpenGL): lit once per polygon, environment included; the
    // tangent is the provoking vertex's or the mean of the three.
    if let Some(s) = surface {
        let tangent = match (object.shading, verts.tangent.is_empty()) {
            (_, true) => Vec3::ZERO,
            (Shading::FlatProvoking, false) => verts.tangent[idx[2]],
            _ => idx.iter().map(|&i| verts.tangent[i]).sum::<Vec3>(),
        };
        let lit = |m: &Material, n: Vec3| s.shade(m, lighting, pos_eye, n, normal_eye, tangent);
        let front = lit(&object.material, normal_eye);
        let back = if two_side {
            lit(&object.back_material, -normal_eye)
        } else {
            front
        };
        return Some((front, back));
    }
    let front = shade(&object.material, lighting, pos_eye, normal_eye);
    let back = if two_side {
        shade(&object.back_material, lighting, pos_eye, -normal_eye)
    } else {
        front
    };
    Some((front, back))
}

/// The raster and fragment stages: bands of rows in parallel, each drawing its
/// triangles in order. Returns the number of fragments shaded.
fn draw_prepared(
    prepared: &PreparedObject,
    object: &Object,
    lighting: &Lighting,
    frame: &mut Frame,
    threads: usize,
) -> u64 {
    use rayon::prelude::*;
    let width = frame.width;
    let band_px = (BAND_ROWS * width) as usize;
    let n_bands = prepared.bins.len();
    let band = |(b, (color, depth)): (usize, (&mut [[u8; 4]], &mut [u32]))| -> u64 {
        let y0 = b as u32 * BAND_ROWS;
        let rows = (color.len() / width as usize) as u32;
        let rect = [0, y0, width, y0 + rows];
        let mut shaded = 0;
        for &t in &prepared.bins[b] {
            let tri = &prepared.triangles[t as usize];
            let n = prepared.n_varyings;
            let vary = &prepared.varyings[tri.varyings_at..tri.varyings_at + 3 * n];
            scan(&tri.setup, rect, |f| {
                let at = (f.y - y0) as usize * width as usize + f.x as usize;
                if f.depth >= depth[at] {
                    return;
                }
                depth[at] = f.depth;
                let c = fragment_color(
                    object,
                    lighting,
                    prepared.surface.as_ref(),
                    tri,
                    vary,
                    n,
                    &f.weights,
                );
                color[at] = to_rgba8(c);
                shaded += 1;
            });
        }
        shaded
    };
    let bands = frame
        .color
        .chunks_mut(band_px)
        .zip(frame.depth.chunks_mut(band_px))
        .enumerate();
    if threads <= 1 || n_bands <= 1 {
        bands.map(band).sum()
    } else {
        bands.collect::<Vec<_>>().into_par_iter().map(band).sum()
    }
}

/// The fragment stage: the color of one covered pixel.
fn fragment_color(
    object: &Object,
    lighting: &Lighting,
    surface: Option<&SurfaceShader>,
    tri: &Prepared,
    vary: &[f32],
    n: usize,
    wt: &[f32; 3],
) -> Vec4 {
    match object.shading {
        Shading::Flat | Shading::FlatProvoking => tri.flat_color,
        Shading::Gouraud => {
            let at = if tri.back_lit { BACK } else { PRIMARY };
            let s0 = get_shade(&vary[at..], 0);
            let s1 = get_shade(&vary[n + at..], 0);
            let s2 = get_shade(&vary[2 * n + at..], 0);
            Shade::weighted(&s0, wt[0], &s1, wt[1], &s2, wt[2]).color()
        }
        Shading::Phong => {
            let interp = |at: usize| {
                let a = Vec3::from_slice(&vary[at..at + 3]);
                let b = Vec3::from_slice(&vary[n + at..n + at + 3]);
                let c = Vec3::from_slice(&vary[2 * n + at..2 * n + at + 3]);
                a * wt[0] + b * wt[1] + c * wt[2]
            };
            let pos_eye = interp(POS_EYE);
            let mut normal = interp(NORMAL_EYE).normalize_or_zero();
            // ---- Optics (beyond OpenGL; see surface.rs): environment reflection and
            // refraction, anisotropic highlights. Objects without optics skip this.
            if let Some(s) = surface {
                let tangent = if n > TANGENT_EYE {
                    interp(TANGENT_EYE)
                } else {
                    Vec3::ZERO
                };
                let (material, lit) = if tri.back_lit {
                    (&object.back_material, -normal)
                } else {
                    (&object.material, normal)
                };
                return s
                    .shade(material, lighting, pos_eye, lit, normal, tangent)
                    .color();
            }
            // ---- end of optics
            let material: &Material = if tri.back_lit {
                normal = -normal;
                &object.back_material
            } else {
                &object.material
            };
            shade(material, lighting, pos_eye, normal).color()
        }
    }
}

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

use crate::image::Image;
use crate::lighting::{shade, Lighting, Material, Shade};
use crate::mesh::{vertex_normals, NormalWeighting};
use crate::scene::{Cull, Object, Scene, Shading, MAX_IMAGE_SIDE};
use clip::{clip_triangle, ClipVertex, MAX_VARYINGS};
use glam::{DMat3, Mat3, Vec3, Vec4, Vec4Swizzles};
use raster::{facing, scan, setup, WindowVertex};
use std::borrow::Cow;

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
    let q = |v: f32| (v.max(0.0).min(1.0) * 255.0).round() as u8;
    [q(c.x), q(c.y), q(c.z), q(c.w)]
}

/// Renders `scene` with the reference pipeline.
pub fn render(scene: &Scene) -> Result<Rendered, RenderError> {
    check_size(scene.width as u64, scene.height as u64)?;
    let mut frame = Frame::new(scene.width, scene.height, scene.clear_color);
    let mut stats = Stats::default();
    let view = scene.camera.view();
    let proj = scene.projection_matrix();
    let lighting = Lighting::new(
        &scene.light_model,
        &scene.lights,
        &view.as_mat4(),
        scene.specular,
    );
    for (index, object) in scene.objects.iter().enumerate() {
        object
            .mesh
            .validate()
            .map_err(|message| RenderError::InvalidMesh {
                object: index,
                message,
            })?;
        draw_object(
            scene, object, &view, &proj, &lighting, &mut frame, &mut stats,
        );
    }
    Ok(Rendered {
        image: frame.into_image(),
        stats,
    })
}

/// Renders at `factor` times the scene's size in each direction and averages each
/// `factor x factor` block (supersampling anti-aliasing). `factor` 1 is [`render`].
pub fn render_supersampled(scene: &Scene, factor: u32) -> Result<Rendered, RenderError> {
    let factor = factor.max(1);
    if factor == 1 {
        return render(scene);
    }
    check_size(scene.width as u64, scene.height as u64)?;
    let (w, h) = (
        scene.width as u64 * factor as u64,
        scene.height as u64 * factor as u64,
    );
    check_size(w, h)?;
    let mut big = scene.clone();
    big.width = w as u32;
    big.height = h as u32;
    let rendered = render(&big)?;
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
                    for c in 0..4 {
                        sum[c] += img.data[p + c] as u32;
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

fn draw_object(
    scene: &Scene,
    object: &Object,
    view: &glam::DMat4,
    proj: &glam::DMat4,
    lighting: &Lighting,
    frame: &mut Frame,
    stats: &mut Stats,
) {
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

    // Per-vertex stage.
    let n_varyings = match object.shading {
        Shading::Gouraud => {
            if two_side {
                14
            } else {
                7
            }
        }
        Shading::Phong => 6,
        Shading::Flat | Shading::FlatProvoking => 0,
    };
    let mut verts = Vec::with_capacity(mesh.positions.len());
    let mut eye = Vec::with_capacity(mesh.positions.len());
    let mut eye_normals = Vec::with_capacity(mesh.positions.len());
    let mut finite = Vec::with_capacity(mesh.positions.len());
    for (p, n) in mesh.positions.iter().zip(normals.iter()) {
        let p4 = p.extend(1.0);
        let pos_clip = mvp * p4;
        let pe = mv * p4;
        let pos_eye = pe.xyz() / pe.w;
        let mut normal_eye = normal_matrix * *n;
        if object.normalize {
            normal_eye = normal_eye.normalize_or_zero();
        }
        let mut varyings = [0.0; MAX_VARYINGS];
        match object.shading {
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
            }
            Shading::Flat | Shading::FlatProvoking => {}
        }
        finite.push(p.is_finite() && n.is_finite() && pos_clip.is_finite());
        verts.push(ClipVertex { pos_clip, varyings });
        eye.push(pos_eye);
        eye_normals.push(normal_eye);
    }

    let (w, h) = (frame.width, frame.height);
    let guard = ((1u32 << 22) as f32 / w.max(h) as f32 - 1.0).max(1.0);
    let half_w = w as f32 * 0.5;
    let half_h = h as f32 * 0.5;
    let mut poly = Vec::with_capacity(12);
    for tri in &mesh.triangles {
        stats.triangles += 1;
        let idx = tri.map(|i| i as usize);
        if !idx.iter().all(|&i| finite[i]) {
            stats.dropped_nonfinite += 1;
            continue;
        }
        // One color per polygon for the flat modes: (front, back).
        let flat: Option<(Shade, Shade)> = match object.shading {
            Shading::FlatProvoking => {
                let k = idx[2]; // GL's provoking vertex: the last
                let front = shade(&object.material, lighting, eye[k], eye_normals[k]);
                let back = if two_side {
                    shade(&object.back_material, lighting, eye[k], -eye_normals[k])
                } else {
                    front
                };
                Some((front, back))
            }
            Shading::Flat => {
                let p = idx.map(|i| mesh.positions[i]);
                let n = crate::mesh::face_normal(p[0], p[1], p[2]).unwrap_or(Vec3::ZERO);
                let mut n_eye = normal_matrix * n;
                if object.normalize {
                    n_eye = n_eye.normalize_or_zero();
                }
                let centroid = (eye[idx[0]] + eye[idx[1]] + eye[idx[2]]) / 3.0;
                let front = shade(&object.material, lighting, centroid, n_eye);
                let back = if two_side {
                    shade(&object.back_material, lighting, centroid, -n_eye)
                } else {
                    front
                };
                Some((front, back))
            }
            _ => None,
        };
        let input = idx.map(|i| verts[i]);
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
            let back_lit = two_side && !front_facing;
            let material: &Material = if back_lit {
                &object.back_material
            } else {
                &object.material
            };
            let flat_color = flat.map(|(f, b)| if back_lit { b } else { f }.color());
            let width = frame.width as usize;
            let (color_buf, depth_buf) = (&mut frame.color, &mut frame.depth);
            scan(&s, [0, 0, w, h], |f| {
                let at = f.y as usize * width + f.x as usize;
                if f.depth >= depth_buf[at] {
                    return;
                }
                depth_buf[at] = f.depth;
                let wt = f.weights;
                let color = match object.shading {
                    Shading::Flat | Shading::FlatProvoking => flat_color.unwrap_or(Vec4::ZERO),
                    Shading::Gouraud => {
                        let at_v = if back_lit { BACK } else { PRIMARY };
                        let s0 = get_shade(&sub[0].varyings, at_v);
                        let s1 = get_shade(&sub[1].varyings, at_v);
                        let s2 = get_shade(&sub[2].varyings, at_v);
                        Shade::weighted(&s0, wt[0], &s1, wt[1], &s2, wt[2]).color()
                    }
                    Shading::Phong => {
                        let interp = |at: usize| {
                            let a = Vec3::from_slice(&sub[0].varyings[at..at + 3]);
                            let b = Vec3::from_slice(&sub[1].varyings[at..at + 3]);
                            let c = Vec3::from_slice(&sub[2].varyings[at..at + 3]);
                            a * wt[0] + b * wt[1] + c * wt[2]
                        };
                        let pos_eye = interp(POS_EYE);
                        let mut n = interp(NORMAL_EYE).normalize_or_zero();
                        if back_lit {
                            n = -n;
                        }
                        shade(material, lighting, pos_eye, n).color()
                    }
                };
                color_buf[at] = to_rgba8(color);
                stats.pixels_shaded += 1;
            });
        }
    }
}

//! Lines drawn over a render (triangle edges, normals), depth-tested against it.
//!
//! The depth comes from a depth-only pass over the scene with the renderer's own
//! rules, [`depth_pass`]: the same clip positions (`proj * view * model` in f64,
//! rounded once), the same homogeneous clipping ([`clip_triangle`]), the viewport
//! map and snapping of llvmpipe, [`raster::setup`] and [`raster::scan`] with the
//! fill rule, the 24-bit quantization and GL_LESS; so a line hides exactly behind
//! the pixels the image shows in front of it. It runs at the render's supersampled
//! size, and the lines are drawn there with a smooth one-pixel profile and averaged
//! down as the image is: anti-aliased.

use crate::image::Image;
use crate::render::clip::{clip_triangle, inside, ClipVertex, MAX_VARYINGS};
use crate::render::raster::{self, facing, quantize_depth, setup, WindowVertex, DEPTH_CLEAR};
use crate::scene::{Cull, Scene};
use glam::{DMat4, Vec3, Vec4};

/// A depth buffer in GL order (row 0 at the bottom), as the renderer's.
#[derive(Clone, Debug, PartialEq)]
pub struct Depth {
    pub width: u32,
    pub height: u32,
    /// Quantized depth plus [`raster::DEPTH_BASE`]; [`DEPTH_CLEAR`] where nothing is.
    pub data: Vec<u32>,
}

impl Depth {
    fn at(&self, x: i64, y: i64) -> Option<u32> {
        (x >= 0 && y >= 0 && x < self.width as i64 && y < self.height as i64)
            .then(|| self.data[y as usize * self.width as usize + x as usize])
    }
}

/// The renderer's clip-space transform of one object.
fn mvp(scene: &Scene, model: &DMat4) -> glam::Mat4 {
    (scene.projection_matrix() * (scene.camera.view() * *model)).as_mat4()
}

/// The renderer's guard band for a `width` x `height` frame.
fn guard(width: u32, height: u32) -> f32 {
    ((1u32 << 22) as f32 / width.max(height) as f32 - 1.0).max(1.0)
}

/// The renderer's own viewport map and snapping; `None` where the renderer drops
/// the vertex (outside its fixed-point range), which it marks with `inv_w = 0`.
fn window_vertex(pos_clip: Vec4, width: u32, height: u32) -> Option<WindowVertex> {
    let v = crate::render::window_vertex(pos_clip, width as f32 * 0.5, height as f32 * 0.5, height);
    (v.inv_w != 0.0).then_some(v)
}

/// The depth the scene leaves in a frame of its size.
pub fn depth_pass(scene: &Scene) -> Depth {
    let (w, h) = (scene.width, scene.height);
    let mut depth = Depth {
        width: w,
        height: h,
        data: vec![DEPTH_CLEAR; w as usize * h as usize],
    };
    let g = guard(w, h);
    let mut poly = Vec::new();
    for object in &scene.objects {
        let t = mvp(scene, &object.model);
        let mesh = &object.mesh;
        for tri in &mesh.triangles {
            let Some(p) = tri
                .map(|i| mesh.positions.get(i as usize).copied())
                .iter()
                .copied()
                .collect::<Option<Vec<Vec3>>>()
            else {
                continue;
            };
            if p.iter().any(|p| !p.is_finite()) {
                continue;
            }
            let clip = [0, 1, 2].map(|k| t * p[k].extend(1.0));
            let mut draw = |win: [WindowVertex; 3]| {
                let Some(front) = facing(&win) else {
                    return;
                };
                let dropped = match object.cull {
                    Cull::None => false,
                    Cull::Back => !front,
                    Cull::Front => front,
                };
                if dropped {
                    return;
                }
                let Some(s) = setup(&win, h) else {
                    return;
                };
                raster::scan(&s, [0, 0, w, h], |f| {
                    let at = f.y as usize * w as usize + f.x as usize;
                    if f.depth < depth.data[at] {
                        depth.data[at] = f.depth;
                    }
                });
            };
            if clip.iter().all(|&c| inside(c, g)) {
                let win = clip.map(|c| window_vertex(c, w, h));
                if let [Some(a), Some(b), Some(c)] = win {
                    draw([a, b, c]);
                }
                continue;
            }
            let input = clip.map(|pos_clip| ClipVertex {
                pos_clip,
                varyings: [0.0; MAX_VARYINGS],
            });
            clip_triangle(&input, g, 0, &mut poly);
            for k in 1..poly.len().saturating_sub(1) {
                let win = [0, k, k + 1].map(|i| window_vertex(poly[i].pos_clip, w, h));
                if let [Some(a), Some(b), Some(c)] = win {
                    draw([a, b, c]);
                }
            }
        }
    }
    depth
}

/// A line segment in world space, in one color.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment {
    pub from: Vec3,
    pub to: Vec3,
    pub color: [u8; 3],
}

/// Draws `segments` over `image` (the render of `scene` at `aa` x `aa`
/// supersampling), each `width` pixels wide, depth-tested against the scene.
pub fn draw_lines(image: &mut Image, scene: &Scene, aa: u32, segments: &[Segment], width: f32) {
    let aa = aa.max(1);
    let mut big = scene.clone();
    big.width = scene.width * aa;
    big.height = scene.height * aa;
    let depth = depth_pass(&big);
    let (w, h) = (big.width, big.height);
    // coverage and color of the lines at the sample size (last line drawn wins)
    let mut cover = vec![0f32; w as usize * h as usize];
    let mut color = vec![[0u8; 3]; w as usize * h as usize];
    let t = mvp(&big, &DMat4::IDENTITY);
    let half = width * aa as f32 * 0.5;
    for s in segments {
        let (Some(a), Some(b)) = (
            window_point(&t, s.from, s.to, w, h),
            window_point(&t, s.to, s.from, w, h),
        ) else {
            continue;
        };
        let (lo_x, hi_x) = (a.x.min(b.x) - half - 1.0, a.x.max(b.x) + half + 1.0);
        let (lo_y, hi_y) = (a.y.min(b.y) - half - 1.0, a.y.max(b.y) + half + 1.0);
        let (x0, x1) = (
            lo_x.floor().max(0.0) as i64,
            hi_x.ceil().min(w as f32) as i64,
        );
        let (y0, y1) = (
            lo_y.floor().max(0.0) as i64,
            hi_y.ceil().min(h as f32) as i64,
        );
        let d = b - a;
        let len2 = (d.x * d.x + d.y * d.y).max(1e-12);
        for y in y0..y1 {
            for x in x0..x1 {
                let (px, py) = (x as f32 + 0.5, y as f32 + 0.5);
                let u = (((px - a.x) * d.x + (py - a.y) * d.y) / len2).clamp(0.0, 1.0);
                let (cx, cy) = (a.x + u * d.x, a.y + u * d.y);
                let dist = ((px - cx).powi(2) + (py - cy).powi(2)).sqrt();
                let c = (half + 0.5 - dist).clamp(0.0, 1.0);
                if c == 0.0 {
                    continue;
                }
                let z = a.z + u * d.z;
                if !visible(&depth, x, y, quantize_depth(z)) {
                    continue;
                }
                let at = y as usize * w as usize + x as usize;
                if c >= cover[at] {
                    cover[at] = c;
                    color[at] = s.color;
                }
            }
        }
    }
    // averaged down to the image as the render's samples are, then over it
    for oy in 0..scene.height {
        for ox in 0..scene.width {
            let (mut sum, mut rgb) = (0f32, [0f32; 3]);
            for sy in 0..aa {
                for sx in 0..aa {
                    // GL rows are bottom up, the image's top down
                    let gy = h - 1 - (oy * aa + sy);
                    let at = gy as usize * w as usize + (ox * aa + sx) as usize;
                    sum += cover[at];
                    for k in 0..3 {
                        rgb[k] += cover[at] * color[at][k] as f32;
                    }
                }
            }
            if sum == 0.0 {
                continue;
            }
            let a = sum / (aa * aa) as f32;
            let p = image.pixel(ox, oy);
            let mix = |k: usize| ((rgb[k] / sum) * a + p[k] as f32 * (1.0 - a)).round() as u8;
            let alpha = (a * 255.0 + p[3] as f32 * (1.0 - a)).round() as u8;
            image.set_pixel(ox, oy, [mix(0), mix(1), mix(2), alpha]);
        }
    }
}

/// A line's depth passes where it is at most the surface's plus the surface's own
/// change over about a pixel (a line on the surface must not hide in it; one
/// behind it by more does).
fn visible(depth: &Depth, x: i64, y: i64, q: u32) -> bool {
    let Some(here) = depth.at(x, y) else {
        return false;
    };
    if here == DEPTH_CLEAR {
        return true;
    }
    let mut slope = 0u32;
    for (dx, dy) in [
        (1, 0),
        (-1, 0),
        (0, 1),
        (0, -1),
        (2, 0),
        (-2, 0),
        (0, 2),
        (0, -2),
    ] {
        if let Some(n) = depth.at(x + dx, y + dy).filter(|&n| n != DEPTH_CLEAR) {
            slope = slope.max(n.abs_diff(here));
        }
    }
    q <= here.saturating_add(slope + 64)
}

/// Window position (x right, y up, pixels) and depth of `p`, the segment clipped
/// at the near plane towards `other`; `None` when both are behind it.
fn window_point(t: &glam::Mat4, p: Vec3, other: Vec3, w: u32, h: u32) -> Option<Vec3> {
    let (mut c, o) = (*t * p.extend(1.0), *t * other.extend(1.0));
    let near = |c: Vec4| c.z + c.w;
    if near(c) < 0.0 {
        if near(o) < 0.0 {
            return None;
        }
        let s = near(c) / (near(c) - near(o));
        c = c + (o - c) * s;
    }
    if !(c.w > 0.0 && c.is_finite()) {
        return None;
    }
    let ndc = c.truncate() / c.w;
    Some(Vec3::new(
        (ndc.x + 1.0) * 0.5 * w as f32,
        (ndc.y + 1.0) * 0.5 * h as f32,
        ndc.z * 0.5 + 0.5,
    ))
}

/// Every triangle edge of the scene's objects once, in world space.
pub fn edges(scene: &Scene, color: [u8; 3]) -> Vec<Segment> {
    let mut out = Vec::new();
    for o in &scene.objects {
        let mut seen = std::collections::HashSet::new();
        let world = |i: u32| {
            o.mesh
                .positions
                .get(i as usize)
                .map(|p| (o.model * p.as_dvec3().extend(1.0)).truncate().as_vec3())
        };
        for t in &o.mesh.triangles {
            for (a, b) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
                let (pa, pb) = (world(a), world(b));
                let (Some(pa), Some(pb)) = (pa, pb) else {
                    continue;
                };
                // an edge by its end positions, so split vertices share it
                let key = |p: Vec3| p.to_array().map(f32::to_bits);
                let (ka, kb) = (key(pa), key(pb));
                if seen.insert(if ka < kb { (ka, kb) } else { (kb, ka) }) {
                    out.push(Segment {
                        from: pa,
                        to: pb,
                        color,
                    });
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::{render_with, RenderOptions};

    #[test]
    fn the_depth_pass_covers_the_pixels_the_render_covers() {
        for (slices, stacks) in [(6, 3), (24, 12)] {
            let scene = super::super::test_scene::sphere(slices, stacks, 57);
            let image = render_with(&scene, &RenderOptions::default())
                .unwrap()
                .image;
            let depth = depth_pass(&scene);
            for y in 0..scene.height {
                for x in 0..scene.width {
                    let covered = image.pixel(x, scene.height - 1 - y)[3] > 0;
                    let d = depth.data[(y * scene.width + x) as usize];
                    assert_eq!(covered, d != DEPTH_CLEAR, "({x}, {y})");
                }
            }
        }
    }

    #[test]
    fn edges_behind_the_surface_are_hidden() {
        let scene = super::super::test_scene::sphere(8, 4, 64);
        let image = render_with(&scene, &RenderOptions::default())
            .unwrap()
            .image;
        // a line across the sphere's far side, behind it: not drawn
        let back = Segment {
            from: glam::Vec3::new(-0.3, 0.0, 0.0) - scene.camera.eye.as_vec3() * 0.3,
            to: glam::Vec3::new(0.3, 0.0, 0.0) - scene.camera.eye.as_vec3() * 0.3,
            color: [255, 0, 0],
        };
        let mut hidden = image.clone();
        draw_lines(&mut hidden, &scene, 1, &[back], 1.5);
        assert!(hidden == image);
        // the edges: drawn, on covered pixels, red somewhere
        let mut wire = image.clone();
        draw_lines(&mut wire, &scene, 2, &edges(&scene, [255, 0, 0]), 1.0);
        assert!(wire != image);
        let red = wire
            .data
            .chunks(4)
            .filter(|p| p[0] > 200 && p[1] < 80)
            .count();
        assert!(red > 50, "{red}");
    }
}

//! One frame of the window: the state rendered by the library's [`Renderer`] (kept
//! from frame to frame: its buffers and thread pool), supersampled as `render` does
//! at rest, then the overlays (triangle edges, normals, split screen, light
//! markers, HUD, help) drawn over it at the window's size.

use super::state::{shading_name, ViewState};
use glam::DVec3;
use polyshade::figure::overlay::{self, Segment};
use polyshade::figure::text;
use polyshade::render::{downsample, RenderOptions, Renderer};
use polyshade::scene::Scene;
use polyshade::{Image, Specular};
use std::time::Instant;

/// How a frame is drawn: at rest the full `--aa`; while the camera moves no
/// supersampling, and half the resolution when even that was slow.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quality {
    Rest,
    Moving { half: bool },
}

/// A moving frame slower than this switches the next ones to half resolution.
pub const SLOW_FRAME_MS: f64 = 33.0;

pub const EDGE_COLOR: [u8; 3] = [20, 20, 24];
const NORMAL_COLOR: [u8; 3] = [60, 200, 255];

pub struct Painter {
    renderer: Renderer,
    pub options: RenderOptions,
    /// The supersampling at rest (`--aa`, or `render`'s default for the input).
    pub aa: u32,
    /// The last frame's time (render and overlays), in milliseconds.
    pub last_ms: f64,
    pub triangles: u64,
    /// The triangle edges and the normals, computed once (the geometry never
    /// changes in the window, only the camera).
    edges: Option<Vec<Segment>>,
    normals: Option<Vec<Segment>>,
}

impl Painter {
    pub fn new(options: RenderOptions, aa: u32) -> Painter {
        Painter {
            renderer: Renderer::new(),
            options,
            aa: aa.max(1),
            last_ms: 0.0,
            triangles: 0,
            edges: None,
            normals: None,
        }
    }

    /// `scene` at its size, supersampled `aa` x `aa`: the pixels of
    /// `render_supersampled`, in the kept renderer.
    pub fn render(&mut self, scene: &Scene, aa: u32) -> anyhow::Result<Image> {
        let aa = super::super::render::fit_aa(scene.width, scene.height, aa);
        let mut big = scene.clone();
        big.width = scene.width * aa;
        big.height = scene.height * aa;
        let stats = self.renderer.render(&big, &self.options)?;
        self.triangles = stats.triangles;
        let samples = Image {
            width: big.width,
            height: big.height,
            data: self.renderer.pixels().unwrap_or_default().to_vec(),
        };
        Ok(if aa == 1 {
            samples
        } else {
            downsample(&samples, aa)
        })
    }

    /// The frame for `state` at its scene's size.
    pub fn frame(&mut self, state: &ViewState, quality: Quality) -> anyhow::Result<Image> {
        let start = Instant::now();
        let (w, h) = (state.scene.width, state.scene.height);
        let (aa, half) = match quality {
            Quality::Rest => (self.aa, false),
            Quality::Moving { half } => (1, half && w >= 2 && h >= 2),
        };
        let sized = |mut s: Scene| {
            if half {
                s.width = w / 2;
                s.height = h / 2;
            }
            s
        };
        let base = sized(state.frame_scene(None));
        let mut image = if state.split {
            let left = self.render(&sized(state.frame_scene(Some(state.split_modes[0]))), aa)?;
            let right = self.render(&sized(state.frame_scene(Some(state.split_modes[1]))), aa)?;
            join_halves(left, &right)
        } else {
            self.render(&base, aa)?
        };
        if state.wireframe {
            let edges = self
                .edges
                .get_or_insert_with(|| overlay::edges(&state.scene, EDGE_COLOR));
            overlay::draw_lines(&mut image, &base, aa, edges, 1.0);
        }
        if state.normals {
            let normals = self
                .normals
                .get_or_insert_with(|| normal_lines(&state.scene, state.sphere.1));
            overlay::draw_lines(&mut image, &base, aa, normals, 1.0);
        }
        if half {
            image = upscale(&image, w, h);
        }
        if state.split {
            divider(&mut image);
        }
        self.last_ms = start.elapsed().as_secs_f64() * 1e3;
        Ok(image)
    }
}

/// The left half of `left` and the right half of `right` (same size).
fn join_halves(mut left: Image, right: &Image) -> Image {
    let w = left.width as usize;
    for (l, r) in left
        .data
        .chunks_exact_mut(w * 4)
        .zip(right.data.chunks_exact(w * 4))
    {
        l[w / 2 * 4..].copy_from_slice(&r[w / 2 * 4..]);
    }
    left
}

fn divider(image: &mut Image) {
    let x = image.width / 2;
    if x == 0 {
        return;
    }
    for y in 0..image.height {
        image.set_pixel(x - 1, y, [235, 235, 235, 255]);
    }
}

/// Nearest-neighbour enlargement to `w` x `h`.
fn upscale(img: &Image, w: u32, h: u32) -> Image {
    let mut out = Image::filled(w, h, [0, 0, 0, 255]);
    for y in 0..h {
        let sy = (y * img.height / h).min(img.height.saturating_sub(1));
        for x in 0..w {
            let sx = (x * img.width / w).min(img.width.saturating_sub(1));
            out.set_pixel(x, y, img.pixel(sx, sy));
        }
    }
    out
}

/// Each vertex normal as a line from its vertex, a fifth of the bounding radius
/// long (the mesh's mean edge where that is shorter), in world space.
fn normal_lines(scene: &Scene, radius: f64) -> Vec<Segment> {
    let mut out = Vec::new();
    let (mut sum, mut n) = (0.0f64, 0u64);
    for o in &scene.objects {
        let p = |i: u32| o.mesh.positions.get(i as usize).copied();
        for t in &o.mesh.triangles {
            if let (Some(a), Some(b)) = (p(t[0]), p(t[1])) {
                sum += a.distance(b) as f64;
                n += 1;
            }
        }
    }
    let mean = if n == 0 {
        f64::INFINITY
    } else {
        sum / n as f64
    };
    let length = (radius * 0.2).min(mean * 1.5) as f32;
    for o in &scene.objects {
        let model = o.model.as_mat4();
        let normal_matrix = glam::Mat3::from_mat4(model).inverse().transpose();
        for (p, nrm) in o.mesh.positions.iter().zip(&o.mesh.normals) {
            let from = model.transform_point3(*p);
            out.push(Segment {
                from,
                to: from + (normal_matrix * *nrm).normalize_or_zero() * length,
                color: NORMAL_COLOR,
            });
        }
    }
    out
}

/// Where a world point falls in the window (pixels, top-left origin), if in front
/// of the camera.
fn project(scene: &Scene, p: DVec3) -> Option<(f64, f64)> {
    let c = scene.projection_matrix() * scene.camera.view() * p.extend(1.0);
    if c.w <= 1e-9 {
        return None;
    }
    let (x, y) = (c.x / c.w, c.y / c.w);
    Some((
        (x + 1.0) * 0.5 * scene.width as f64,
        (1.0 - y) * 0.5 * scene.height as f64,
    ))
}

/// A ring for each light, the selected one filled.
pub fn light_markers(image: &mut Image, state: &ViewState, scale: f32) {
    for i in 0..state.scene.lights.len() {
        let Some((x, y)) = state.light_marker(i).and_then(|p| project(&state.scene, p)) else {
            continue;
        };
        let selected = i == state.light;
        let r = 7.0 * scale as f64;
        let color = if selected {
            [255, 220, 60]
        } else {
            [200, 200, 200]
        };
        let (x0, x1) = ((x - r - 2.0).floor() as i64, (x + r + 2.0).ceil() as i64);
        let (y0, y1) = ((y - r - 2.0).floor() as i64, (y + r + 2.0).ceil() as i64);
        for py in y0.max(0)..y1.min(image.height as i64) {
            for px in x0.max(0)..x1.min(image.width as i64) {
                let d = ((px as f64 + 0.5 - x).powi(2) + (py as f64 + 0.5 - y).powi(2)).sqrt();
                let a = if selected {
                    (r + 0.5 - d).clamp(0.0, 1.0)
                } else {
                    (1.5 * scale as f64 - (d - r).abs()).clamp(0.0, 1.0)
                };
                if a > 0.0 {
                    text::blend(image, px as u32, py as u32, color, a as f32);
                }
            }
        }
    }
}

fn rgb(c: glam::Vec4) -> String {
    format!("{:.2},{:.2},{:.2}", c.x, c.y, c.z)
}

/// The HUD's lines: the model, its terms, the material, the selected light, the
/// frame time and the triangles.
pub fn hud_lines(state: &ViewState, painter: &Painter, quality: Quality) -> Vec<String> {
    let s = &state.scene;
    let shading = if state.split {
        format!(
            "split: {} | {}",
            shading_name(state.split_modes[0]),
            shading_name(state.split_modes[1])
        )
    } else {
        state.shading().map_or("mixed shading".to_string(), |sh| {
            format!("{} shading", shading_name(sh))
        })
    };
    let spec = match s.specular {
        Specular::BlinnPhong => "Blinn-Phong (n.h)^s",
        Specular::Phong => "Phong (r.v)^s",
    };
    let t = state.terms;
    let on = |b: bool, name: &str| format!("{}{name}", if b { "+" } else { "-" });
    let mut lines = vec![
        format!("{shading}, {spec} specular"),
        format!(
            "terms {} {} {} {}",
            on(t.emission, "emission"),
            on(t.ambient, "ambient"),
            on(t.diffuse, "diffuse"),
            on(t.specular, "specular")
        ),
    ];
    if let Some(o) = s.objects.first() {
        let m = o.material;
        lines.push(format!(
            "{}: ka {} kd {} ks {} ke {} shininess {:.0}",
            state.preset_name().unwrap_or("material"),
            rgb(m.ambient),
            rgb(m.diffuse),
            rgb(m.specular),
            rgb(m.emission),
            m.shininess
        ));
    }
    if let Some(l) = s.lights.get(state.light) {
        let kind = if l.position.w == 0.0 {
            "directional"
        } else if l.spot_cutoff != 180.0 {
            "spot"
        } else {
            "point"
        };
        lines.push(format!(
            "light {}/{} {kind} at {:.2},{:.2},{:.2} diffuse {} specular {}",
            state.light + 1,
            s.lights.len(),
            l.position.x,
            l.position.y,
            l.position.z,
            rgb(l.diffuse),
            rgb(l.specular)
        ));
    } else {
        lines.push("no lights".into());
    }
    let lm = &s.light_model;
    let flag = |b: bool, name: &'static str| if b { Some(name) } else { None };
    let flags: Vec<&str> = [
        flag(lm.two_side, "two-sided"),
        flag(lm.local_viewer, "local viewer"),
        flag(lm.separate_specular, "separate specular"),
        flag(state.wireframe, "wireframe"),
        flag(state.normals, "normals"),
    ]
    .into_iter()
    .flatten()
    .collect();
    if !flags.is_empty() {
        lines.push(flags.join(", "));
    }
    let q = match quality {
        Quality::Rest => format!("aa {}", painter.aa),
        Quality::Moving { half: false } => "moving: aa 1".into(),
        Quality::Moving { half: true } => "moving: aa 1, half resolution".into(),
    };
    lines.push(format!(
        "{:.1} ms, {} triangles, {q}   ? help",
        painter.last_ms, painter.triangles
    ));
    lines
}

pub const HELP: &[(&str, &str)] = &[
    ("left drag", "orbit"),
    ("right/middle drag", "pan"),
    ("wheel", "zoom"),
    ("r / f", "reset the camera / frame the object"),
    ("1 2 3 4", "flat, flat-gl (GL_FLAT), gouraud, phong"),
    ("b", "Blinn-Phong / Phong specular"),
    ("e a d s", "emission, ambient, diffuse, specular on/off"),
    ("[ ]", "shininess down / up"),
    ("- =", "selected light dimmer / brighter"),
    ("l, shift drag", "next light, move it"),
    ("m / M", "next / previous material preset"),
    ("t v c", "two-sided, local viewer, separate specular"),
    ("w n", "wireframe, normals overlay"),
    ("x , .", "split screen, left / right half's mode"),
    ("p", "save a PNG of the window"),
    ("g", "print the state as a scene file and GL calls"),
    ("h ?", "HUD, this help"),
    ("q Esc", "quit"),
];

/// Darkens a box of the image (the background of text).
fn shade_box(image: &mut Image, x: i32, y: i32, w: i32, h: i32) {
    for py in y.max(0)..(y + h).min(image.height as i32) {
        for px in x.max(0)..(x + w).min(image.width as i32) {
            text::blend(image, px as u32, py as u32, [0, 0, 0], 0.6);
        }
    }
}

/// A dark translucent box with `lines` in it, at (`x`, `y`).
fn text_box(image: &mut Image, x: i32, y: i32, lines: &[String], px: f32) {
    let lh = text::line_height(px) as i32 + 2;
    let pad = (px * 0.5) as i32;
    let w = lines
        .iter()
        .map(|l| text::text_width(l, px) as i32)
        .max()
        .unwrap_or(0)
        + 2 * pad;
    let h = lh * lines.len() as i32 + 2 * pad;
    shade_box(image, x, y, w, h);
    for (i, l) in lines.iter().enumerate() {
        text::draw_text(
            image,
            x + pad,
            y + pad + i as i32 * lh,
            l,
            px,
            [235, 235, 235],
        );
    }
}

pub fn draw_hud(image: &mut Image, lines: &[String], scale: f32) {
    let px = 14.0 * scale;
    text_box(image, (8.0 * scale) as i32, (8.0 * scale) as i32, lines, px);
}

pub fn draw_help(image: &mut Image, scale: f32) {
    let px = 15.0 * scale;
    let gap = (px * 1.5) as i32;
    let pad = (px * 0.5) as i32;
    let lh = text::line_height(px) as i32 + 2;
    let width = |t: &str| text::text_width(t, px) as i32;
    let key_w = HELP.iter().map(|(k, _)| width(k)).max().unwrap_or(0);
    let what_w = HELP.iter().map(|(_, w)| width(w)).max().unwrap_or(0);
    let (w, h) = (
        key_w + gap + what_w + 2 * pad,
        lh * HELP.len() as i32 + 2 * pad,
    );
    let x = ((image.width as i32 - w) / 2).max(0);
    let y = ((image.height as i32 - h) / 2).max(0);
    shade_box(image, x, y, w, h);
    for (i, (key, what)) in HELP.iter().enumerate() {
        let ty = y + pad + i as i32 * lh;
        text::draw_text(image, x + pad, ty, key, px, [255, 220, 120]);
        text::draw_text(image, x + pad + key_w + gap, ty, what, px, [235, 235, 235]);
    }
}

/// The image as the window's 0RGB pixels.
pub fn to_xrgb(image: &Image, out: &mut [u32]) {
    for (o, p) in out.iter_mut().zip(image.data.chunks_exact(4)) {
        *o = (p[0] as u32) << 16 | (p[1] as u32) << 8 | p[2] as u32;
    }
}

/// The quality of a frame: moving or at rest, and whether moving frames were slow.
pub fn quality_of(moving: bool, slow: bool) -> Quality {
    if moving {
        Quality::Moving { half: slow }
    } else {
        Quality::Rest
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use polyshade::autoframe;
    use polyshade::scene::Shading;
    use std::sync::Arc;

    fn state() -> ViewState {
        let mesh = polyshade::generate::generate(&polyshade::generate::Generator::Icosphere {
            subdivisions: 1,
            faceted: false,
        })
        .unwrap();
        let mut scene = autoframe::framed_scene(
            vec![(Arc::new(mesh), None)],
            40,
            30,
            Shading::Phong,
            &autoframe::Orbit::default(),
            35.0,
        );
        scene.clear_color = glam::Vec4::new(0.1, 0.1, 0.1, 1.0);
        ViewState::new(scene, false)
    }

    #[test]
    fn the_resting_frame_is_render_supersampled() {
        let s = state();
        let mut p = Painter::new(RenderOptions::default(), 2);
        let frame = p.frame(&s, Quality::Rest).unwrap();
        let want = polyshade::render::render_supersampled(&s.scene, 2, &RenderOptions::default())
            .unwrap()
            .image;
        assert_eq!(frame.data, want.data);
        // the kept renderer gives the same bytes the second time
        assert_eq!(p.frame(&s, Quality::Rest).unwrap().data, want.data);
        let moving = p.frame(&s, Quality::Moving { half: false }).unwrap();
        let one = polyshade::render::render_with(&s.scene, &RenderOptions::default()).unwrap();
        assert_eq!(moving.data, one.image.data);
        let half = p.frame(&s, Quality::Moving { half: true }).unwrap();
        assert_eq!((half.width, half.height), (40, 30));
    }

    #[test]
    fn the_split_screen_joins_two_modes() {
        let mut s = state();
        s.key("x");
        let mut p = Painter::new(RenderOptions::default(), 1);
        let frame = p.frame(&s, Quality::Rest).unwrap();
        let gouraud = p.render(&s.frame_scene(Some(Shading::Gouraud)), 1).unwrap();
        let phong = p.render(&s.frame_scene(Some(Shading::Phong)), 1).unwrap();
        let w = 40usize * 4;
        for y in 0..30usize {
            let row = &frame.data[y * w..(y + 1) * w];
            assert_eq!(&row[..18 * 4], &gouraud.data[y * w..y * w + 18 * 4]);
            assert_eq!(&row[21 * 4..], &phong.data[y * w + 21 * 4..(y + 1) * w]);
        }
    }

    #[test]
    fn overlays_and_text_change_the_image() {
        let mut s = state();
        let mut p = Painter::new(RenderOptions::default(), 1);
        let plain = p.frame(&s, Quality::Rest).unwrap();
        s.key("w");
        let wire = p.frame(&s, Quality::Rest).unwrap();
        assert_ne!(plain.data, wire.data);
        s.key("w");
        s.key("n");
        assert_ne!(p.frame(&s, Quality::Rest).unwrap().data, plain.data);
        let mut hud = plain.clone();
        draw_hud(&mut hud, &hud_lines(&s, &p, Quality::Rest), 1.0);
        assert_ne!(hud.data, plain.data);
        let mut out = vec![0u32; 40 * 30];
        to_xrgb(&plain, &mut out);
        let p0 = plain.pixel(0, 0);
        assert_eq!(
            out[0],
            (p0[0] as u32) << 16 | (p0[1] as u32) << 8 | p0[2] as u32
        );
    }
}

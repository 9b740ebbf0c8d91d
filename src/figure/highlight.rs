//! `highlight`: Gouraud missing a highlight that Phong catches, in motion. A light
//! circles the view direction over a coarse sphere; each frame shows the Gouraud
//! and the Phong render side by side. Under Gouraud the highlight's peak can only
//! sit at a vertex (the largest of values interpolated across a triangle is at a
//! corner), so it jumps from vertex to vertex and pops; under Phong it glides.
//!
//! Frames are rendered in parallel (rayon), each with one render thread, so the
//! pixels are those of any thread count; [`encode_gif`] writes them with one
//! palette for the whole animation (NeuQuant over samples of every frame, from
//! `color_quant`), so colors do not flicker from frame to frame.

use super::shading::with_shading;
use super::sheet::{compose, Style};
use super::terms::{term_scene, Term};
use super::{describe, require_objects, Figure, FigureError, Panel, Renders, Row};
use crate::image::Image;
use crate::lighting::Light;
use crate::render::RenderOptions;
use crate::scene::{look_at, Scene, Shading};
use glam::{DVec4, Vec3};
use rayon::prelude::*;

/// The default coarse sphere (slices, stacks), frames and frame rate.
pub const SPHERE: (u32, u32) = (10, 5);
pub const FRAMES: u32 = 48;
pub const FPS: u32 = 12;

/// Where the specular term's peak is in one frame, in pixels (x right, y down) of
/// each panel: the centroid of the pixels within one level of the brightest.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Peak {
    pub gouraud: (f32, f32),
    pub phong: (f32, f32),
}

/// The animation: composed frames and the peak's path.
#[derive(Clone, Debug)]
pub struct Animation {
    pub frames: Vec<Image>,
    pub path: Vec<Peak>,
    /// The first frame's two panels (for `--panels`).
    pub panels: Vec<Panel>,
}

/// `base` with its first light (the key) moved to frame `i` of `n` of its orbit:
/// a circle of 25° around the view direction, in eye space, counter-clockwise.
pub fn frame_scene(base: &Scene, i: u32, n: u32) -> Scene {
    let mut s = base.clone();
    let t = std::f64::consts::TAU * i as f64 / n.max(1) as f64;
    let c = &s.camera;
    let to_world = look_at(c.eye, c.center, c.up).inverse();
    let r = 25f64.to_radians();
    let eye_dir = DVec4::new(r.sin() * t.cos(), r.sin() * t.sin(), r.cos(), 0.0);
    let dir = (to_world * eye_dir).truncate().normalize().as_vec3();
    let key = Light::directional(dir, Vec3::ONE);
    match s.lights.first_mut() {
        Some(l) => {
            l.position = dir.extend(0.0);
            l.spot_cutoff = 180.0;
        }
        None => s.lights.push(key),
    }
    s
}

/// The brightest channel's peak: the centroid of the pixels within one level of it.
fn peak(image: &Image) -> (f32, f32) {
    let value = |p: &[u8]| p[0].max(p[1]).max(p[2]);
    let top = image.data.chunks_exact(4).map(value).max().unwrap_or(0);
    let (mut sx, mut sy, mut n) = (0.0f64, 0.0f64, 0.0f64);
    for (i, p) in image.data.chunks_exact(4).enumerate() {
        if value(p) + 1 >= top {
            sx += (i as u32 % image.width) as f64 + 0.5;
            sy += (i as u32 / image.width) as f64 + 0.5;
            n += 1.0;
        }
    }
    ((sx / n) as f32, (sy / n) as f32)
}

/// Renders the `frames` frames of the animation of `base` (its objects Gouraud
/// on the left, Phong on the right), calling `progress` after each frame.
pub fn animate(
    base: &Scene,
    renders: &Renders,
    frames: u32,
    progress: &(dyn Fn() + Sync),
) -> Result<Animation, FigureError> {
    require_objects(base)?;
    if frames == 0 {
        return Err(FigureError::Invalid(
            "an animation needs at least one frame".into(),
        ));
    }
    // the frames in parallel, each render on one thread: the same pixels
    let one = Renders {
        options: RenderOptions {
            threads: Some(1),
            ..renders.options
        },
        ..*renders
    };
    let threads = renders.options.effective_threads();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| FigureError::Invalid(format!("no thread pool: {e}")))?;
    let caption = describe(base);
    let rendered: Result<Vec<(Image, Peak, Vec<Panel>)>, FigureError> = pool.install(|| {
        (0..frames)
            .into_par_iter()
            .map(|i| {
                let scene = frame_scene(base, i, frames);
                let spec = term_scene(&scene, Term::Specular);
                let mut panels = Vec::new();
                let mut peaks = Vec::new();
                for mode in [Shading::Gouraud, Shading::Phong] {
                    let name = super::shading_name(mode);
                    panels.push(one.panel(&with_shading(&scene, mode), None, name)?);
                    let s = Renders { aa: 1, ..one };
                    peaks.push(peak(&s.render(&with_shading(&spec, mode), name)?));
                }
                let figure = Figure {
                    title: "A moving highlight: Gouraud pops, Phong glides".into(),
                    rows: vec![Row {
                        label: None,
                        panels: panels.clone(),
                    }],
                    caption: caption.clone(),
                    color_bar: None,
                };
                progress();
                Ok((
                    compose(&figure, &Style::default()),
                    Peak {
                        gouraud: peaks[0],
                        phong: peaks[1],
                    },
                    panels,
                ))
            })
            .collect()
    });
    let rendered = rendered?;
    let panels = rendered.first().map(|r| r.2.clone()).unwrap_or_default();
    let (frames, path) = rendered.into_iter().map(|(f, p, _)| (f, p)).unzip();
    Ok(Animation {
        frames,
        path,
        panels,
    })
}

/// The animation as a looping GIF at `fps` frames a second, with one palette of
/// 256 colors for every frame.
pub fn encode_gif(frames: &[Image], fps: u32) -> Result<Vec<u8>, FigureError> {
    let bad = |e: gif::EncodingError| FigureError::Invalid(format!("GIF encoding: {e}"));
    let Some(first) = frames.first() else {
        return Err(FigureError::Invalid(
            "an animation needs at least one frame".into(),
        ));
    };
    let (w, h) = (first.width, first.height);
    if w > u16::MAX as u32
        || h > u16::MAX as u32
        || frames.iter().any(|f| (f.width, f.height) != (w, h))
    {
        return Err(FigureError::Invalid(format!(
            "GIF frames must be one size of at most 65535 a side, got {w}x{h}"
        )));
    }
    // the palette from every 7th pixel of every frame (opaque: the sheet is white)
    let mut sample = Vec::new();
    for f in frames {
        for p in f.data.chunks_exact(4).step_by(7) {
            sample.extend_from_slice(p);
        }
    }
    let quant = color_quant::NeuQuant::new(10, 256, &sample);
    let palette = quant.color_map_rgb();
    let mut out = Vec::new();
    {
        let mut encoder = gif::Encoder::new(&mut out, w as u16, h as u16, &palette).map_err(bad)?;
        encoder.set_repeat(gif::Repeat::Infinite).map_err(bad)?;
        for f in frames {
            let indices: Vec<u8> = f
                .data
                .chunks_exact(4)
                .map(|p| quant.index_of(p) as u8)
                .collect();
            let frame = gif::Frame {
                width: w as u16,
                height: h as u16,
                delay: (100 / fps.max(1)).max(2) as u16,
                buffer: std::borrow::Cow::Owned(indices),
                ..gif::Frame::default()
            };
            encoder.write_frame(&frame).map_err(bad)?;
        }
    }
    Ok(out)
}

/// The peak's path, a line per frame, and how far it moves between frames.
pub fn format_report(path: &[Peak]) -> String {
    let mut s = String::from("frame  gouraud_x  gouraud_y  phong_x  phong_y\n");
    for (i, p) in path.iter().enumerate() {
        s += &format!(
            "{i:>5}  {:>9.1}  {:>9.1}  {:>7.1}  {:>7.1}\n",
            p.gouraud.0, p.gouraud.1, p.phong.0, p.phong.1
        );
    }
    let (g, p) = (steps(path, |p| p.gouraud), steps(path, |p| p.phong));
    let line = |name: &str, s: &[f32]| {
        let moved = s.iter().filter(|&&d| d > 0.5).count();
        let max = s.iter().copied().fold(0.0, f32::max);
        let mean = s.iter().sum::<f32>() / s.len().max(1) as f32;
        format!(
            "{name}: moves in {moved} of {} steps, mean step {mean:.2} px, largest {max:.2} px\n",
            s.len()
        )
    };
    s += &line("gouraud", &g);
    s += &line("phong", &p);
    s
}

/// The distances the peak moves from frame to frame (the last to the first too:
/// the orbit loops).
pub fn steps(path: &[Peak], of: impl Fn(&Peak) -> (f32, f32)) -> Vec<f32> {
    (0..path.len())
        .map(|i| {
            let (a, b) = (of(&path[i]), of(&path[(i + 1) % path.len()]));
            ((a.0 - b.0).powi(2) + (a.1 - b.1).powi(2)).sqrt()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::super::test_scene::{renders, sphere};
    use super::*;

    #[test]
    fn the_gouraud_peak_jumps_between_vertices_and_the_phong_peak_glides() {
        let base = sphere(SPHERE.0, SPHERE.1, 120);
        let a = animate(&base, &renders(2), 32, &|| {}).unwrap();
        let (g, p) = (steps(&a.path, |p| p.gouraud), steps(&a.path, |p| p.phong));
        let report = format_report(&a.path);
        // Gouraud: the peak stays put for most steps, then jumps far
        let still = g.iter().filter(|&&d| d < 0.5).count();
        assert!(still * 2 > g.len(), "{report}");
        let (gmax, pmax) = (
            g.iter().copied().fold(0.0, f32::max),
            p.iter().copied().fold(0.0, f32::max),
        );
        // Phong: it moves every step, by about the same amount
        assert!(p.iter().all(|&d| d > 0.5), "{report}");
        let pmean = p.iter().sum::<f32>() / p.len() as f32;
        assert!(pmax < 2.0 * pmean, "{report}");
        assert!(gmax > 2.0 * pmax, "{report}");
    }

    #[test]
    fn frames_are_the_same_at_any_thread_count_and_encode_with_one_palette() {
        let base = sphere(SPHERE.0, SPHERE.1, 40);
        let a = animate(&base, &renders(1), 6, &|| {}).unwrap();
        let b = animate(&base, &renders(3), 6, &|| {}).unwrap();
        assert!(a.frames == b.frames);
        let gif = encode_gif(&a.frames, 12).unwrap();
        assert!(gif == encode_gif(&b.frames, 12).unwrap());
        assert_eq!(&gif[..6], b"GIF89a");
        let mut decoder = gif::DecodeOptions::new();
        decoder.set_color_output(gif::ColorOutput::Indexed);
        let mut d = decoder.read_info(std::io::Cursor::new(&gif)).unwrap();
        assert!(d.global_palette().is_some());
        let mut n = 0;
        while let Some(f) = d.read_next_frame().unwrap() {
            assert!(f.palette.is_none(), "a frame has its own palette");
            n += 1;
        }
        assert_eq!(n, 6);
    }
}

//! `highlight`: Gouraud missing a highlight that Phong catches, in motion. A light
//! (or the camera, [`Motion`]) circles the view direction over a coarse sphere; each
//! frame shows the Gouraud and the Phong render side by side. Under Gouraud the
//! highlight's peak can only sit at a vertex (the largest of values interpolated
//! across a triangle is at a corner), so it jumps from vertex to vertex and pops;
//! under Phong it glides.
//!
//! Frames are rendered in parallel (rayon), each with one render thread, so the
//! pixels are those of any thread count. [`encode_gif`] writes them with one
//! palette for the whole animation (NeuQuant over samples of every frame, from
//! `color_quant`), so colors do not flicker from frame to frame; [`encode_apng`]
//! writes them unquantized as an animated PNG.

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

/// The angle between the orbit's axis (the view direction) and the light or the
/// camera on it.
const ORBIT_DEG: f64 = 25.0;

/// What circles in the animation.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Motion {
    /// The key light (the scene's first light, or a white directional one) circles
    /// the view direction; the camera stays.
    #[default]
    Light,
    /// The camera circles its view direction around the point it looks at, at its
    /// own distance; the lights stay where the scene has them (a white directional
    /// key light from the camera's start if it has none).
    Camera,
}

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

/// `base` at frame `i` of `n` of its orbit: the key light ([`Motion::Light`]) or the
/// camera ([`Motion::Camera`]) moved on a circle 25° around the view direction, in
/// eye space, counter-clockwise.
pub fn frame_scene(base: &Scene, i: u32, n: u32, motion: Motion) -> Scene {
    let mut s = base.clone();
    let t = std::f64::consts::TAU * i as f64 / n.max(1) as f64;
    let c = &s.camera;
    let to_world = look_at(c.eye, c.center, c.up).inverse();
    let r = ORBIT_DEG.to_radians();
    let on_circle = DVec4::new(r.sin() * t.cos(), r.sin() * t.sin(), r.cos(), 0.0);
    let world = |v: DVec4| (to_world * v).truncate().normalize();
    match motion {
        Motion::Light => {
            let dir = world(on_circle).as_vec3();
            match s.lights.first_mut() {
                Some(l) => {
                    l.position = dir.extend(0.0);
                    l.spot_cutoff = 180.0;
                }
                None => s.lights.push(Light::directional(dir, Vec3::ONE)),
            }
        }
        Motion::Camera => {
            if s.lights.is_empty() {
                let key = world(DVec4::Z).as_vec3();
                s.lights.push(Light::directional(key, Vec3::ONE));
            }
            // the camera's own up (perpendicular to its view), so that the tilted
            // view is never parallel to it
            let (up, distance) = (world(DVec4::Y), (c.eye - c.center).length());
            s.camera.eye = c.center + world(on_circle) * distance;
            s.camera.up = up;
        }
    }
    s
}

/// The brightest channel's peak: the centroid of the pixels within one level of it.
fn peak(image: &Image) -> (f32, f32) {
    let value = |p: &[u8]| u16::from(p[0].max(p[1]).max(p[2]));
    let top = image.data.chunks_exact(4).map(value).max().unwrap_or(0);
    let (mut sx, mut sy, mut n) = (0.0f64, 0.0f64, 0.0f64);
    let row = (image.width as usize * 4).max(1);
    for (y, pixels) in image.data.chunks_exact(row).enumerate() {
        for (x, p) in pixels.chunks_exact(4).enumerate() {
            if value(p) + 1 >= top {
                sx += x as f64 + 0.5;
                sy += y as f64 + 0.5;
                n += 1.0;
            }
        }
    }
    ((sx / n) as f32, (sy / n) as f32)
}

/// Renders the `frames` frames of the animation of `base` under `motion` (its
/// objects Gouraud on the left, Phong on the right), calling `progress` after each
/// frame.
pub fn animate(
    base: &Scene,
    renders: &Renders,
    frames: u32,
    motion: Motion,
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
    let caption = describe(base);
    let rendered: Result<Vec<(Image, Peak, Vec<Panel>)>, FigureError> =
        pool(renders)?.install(|| {
            (0..frames)
                .into_par_iter()
                .map(|i| {
                    let scene = frame_scene(base, i, frames, motion);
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

/// A pool of the render options' thread count, for the per-frame work.
fn pool(renders: &Renders) -> Result<rayon::ThreadPool, FigureError> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(renders.options.effective_threads())
        .build()
        .map_err(|e| FigureError::Invalid(format!("no thread pool: {e}")))
}

/// How an animation is written.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// [`encode_gif`].
    Gif,
    /// [`encode_apng`].
    Apng,
}

/// The animation in `format`, its parallel work in a pool of the render options'
/// thread count (the bytes are the same at any).
pub fn encode(
    frames: &[Image],
    fps: u32,
    format: Format,
    renders: &Renders,
) -> Result<Vec<u8>, FigureError> {
    pool(renders)?.install(|| match format {
        Format::Gif => encode_gif(frames, fps),
        Format::Apng => encode_apng(frames, fps),
    })
}

/// The size every frame shares, checked against `max` a side.
fn frames_size(frames: &[Image], max: u32, format: &str) -> Result<(u32, u32), FigureError> {
    let Some(first) = frames.first() else {
        return Err(FigureError::Invalid(
            "an animation needs at least one frame".into(),
        ));
    };
    let (w, h) = (first.width, first.height);
    if w == 0
        || h == 0
        || w > max
        || h > max
        || frames.iter().any(|f| (f.width, f.height) != (w, h))
    {
        return Err(FigureError::Invalid(format!(
            "{format} frames must be one size of 1 to {max} a side, got {w}x{h}"
        )));
    }
    Ok((w, h))
}

/// The most pixels the palette is learnt from (NeuQuant's training is one thread).
const PALETTE_SAMPLES: usize = 1 << 20;

/// The animation as a looping GIF at `fps` frames a second, with one palette of
/// 256 colors for every frame. Each frame after the first holds only the rectangle
/// where its palette indices differ from the frame before (drawn over it), so the
/// title, caption and backdrop are stored once. The frames are mapped to the
/// palette and LZW-compressed in parallel (in the current rayon pool); the bytes do
/// not depend on the thread count.
pub fn encode_gif(frames: &[Image], fps: u32) -> Result<Vec<u8>, FigureError> {
    let bad = |e: gif::EncodingError| FigureError::Invalid(format!("GIF encoding: {e}"));
    let (w, h) = frames_size(frames, u16::MAX as u32, "GIF")?;
    // the palette from every 7th pixel of every frame (more apart on long or large
    // animations; never a multiple of the width, which would sample columns); the
    // sheet is opaque
    let total = frames.len() * w as usize * h as usize;
    let step = palette_step(total, w);
    let mut sample = Vec::with_capacity(4 * (total / step + frames.len()));
    for f in frames {
        for p in f.data.chunks_exact(4).step_by(step) {
            sample.extend_from_slice(p);
        }
    }
    let quant = color_quant::NeuQuant::new(10, 256, &sample);
    let palette = quant.color_map_rgb();
    let indexed: Vec<Vec<u8>> = frames
        .par_iter()
        .map(|f| palette_indices(&quant, &f.data))
        .collect();
    let delay = (100 / fps.max(1)).max(2) as u16;
    let encoded: Vec<gif::Frame<'static>> = (0..indexed.len())
        .into_par_iter()
        .map(|k| {
            let full = (0, 0, w, h);
            let (x, y, rw, rh) = match k {
                0 => full,
                _ => changed(&indexed[k - 1], &indexed[k], w, h),
            };
            let mut buffer = Vec::with_capacity(rw as usize * rh as usize);
            for row in y..y + rh {
                let at = (row * w + x) as usize;
                buffer.extend_from_slice(&indexed[k][at..at + rw as usize]);
            }
            let mut frame = gif::Frame {
                left: x as u16,
                top: y as u16,
                width: rw as u16,
                height: rh as u16,
                delay,
                dispose: gif::DisposalMethod::Keep,
                buffer: std::borrow::Cow::Owned(buffer),
                ..gif::Frame::default()
            };
            frame.make_lzw_pre_encoded();
            frame
        })
        .collect();
    let mut out = Vec::new();
    {
        let mut encoder = gif::Encoder::new(&mut out, w as u16, h as u16, &palette).map_err(bad)?;
        encoder.set_repeat(gif::Repeat::Infinite).map_err(bad)?;
        for frame in &encoded {
            encoder.write_lzw_pre_encoded_frame(frame).map_err(bad)?;
        }
    }
    Ok(out)
}

/// Every how many pixels the palette samples `total` pixels of frames `w` wide.
fn palette_step(total: usize, w: u32) -> usize {
    let mut step = total.div_ceil(PALETTE_SAMPLES).max(7);
    while step.is_multiple_of(w as usize) {
        step += 1;
    }
    step
}

/// The palette index of every RGBA pixel, as `quant.index_of` gives it. NeuQuant's
/// search is the cost, and a sheet repeats few colors over many pixels, so each
/// search is remembered in a small direct-mapped table (keyed by the whole color,
/// so a hit is exact) and a pixel equal to the one before reuses its index.
fn palette_indices(quant: &color_quant::NeuQuant, rgba: &[u8]) -> Vec<u8> {
    const BITS: u32 = 16;
    let mut table = vec![u64::MAX; 1 << BITS];
    let mut out = Vec::with_capacity(rgba.len() / 4);
    let mut last: Option<(u32, u8)> = None;
    for p in rgba.chunks_exact(4) {
        let key = u32::from_le_bytes([p[0], p[1], p[2], p[3]]);
        let index = match last {
            Some((k, i)) if k == key => i,
            _ => {
                let slot = (key.wrapping_mul(0x9E37_79B1) >> (32 - BITS)) as usize;
                let i = match table[slot] {
                    e if e >> 8 == u64::from(key) => e as u8,
                    _ => {
                        let i = quant.index_of(p) as u8;
                        table[slot] = u64::from(key) << 8 | u64::from(i);
                        i
                    }
                };
                last = Some((key, i));
                i
            }
        };
        out.push(index);
    }
    out
}

/// The smallest rectangle (x, y, width, height) holding every pixel where `a` and
/// `b` (`w` x `h` indices each) differ; the top-left pixel when none does.
fn changed(a: &[u8], b: &[u8], w: u32, h: u32) -> (u32, u32, u32, u32) {
    let (mut x0, mut y0, mut x1, mut y1) = (w, h, 0, 0);
    for y in 0..h {
        let at = (y * w) as usize..((y + 1) * w) as usize;
        let (ra, rb) = (&a[at.clone()], &b[at]);
        if ra == rb {
            continue;
        }
        let first = ra.iter().zip(rb).position(|(p, q)| p != q).unwrap_or(0) as u32;
        let last = w
            - 1
            - ra.iter()
                .rev()
                .zip(rb.iter().rev())
                .position(|(p, q)| p != q)
                .unwrap_or(0) as u32;
        (x0, x1) = (x0.min(first), x1.max(last));
        (y0, y1) = (y0.min(y), y1.max(y));
    }
    if x0 > x1 {
        return (0, 0, 1, 1);
    }
    (x0, y0, x1 - x0 + 1, y1 - y0 + 1)
}

/// The animation as a looping animated PNG (APNG) at `fps` frames a second: every
/// frame whole and unquantized, 8-bit RGBA, each shown for exactly 1/`fps` s.
pub fn encode_apng(frames: &[Image], fps: u32) -> Result<Vec<u8>, FigureError> {
    let bad = |e: png::EncodingError| FigureError::Invalid(format!("APNG encoding: {e}"));
    let (w, h) = frames_size(frames, i32::MAX as u32, "APNG")?;
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, w, h);
        enc.set_color(png::ColorType::Rgba);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_compression(png::Compression::Fast);
        enc.set_animated(frames.len() as u32, 0).map_err(bad)?;
        enc.set_frame_delay(1, fps.clamp(1, u16::MAX as u32) as u16)
            .map_err(bad)?;
        let mut writer = enc.write_header().map_err(bad)?;
        for f in frames {
            writer.write_image_data(&f.data).map_err(bad)?;
        }
        writer.finish().map_err(bad)?;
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

    /// Gouraud's peak stays put for most steps, then jumps far; Phong's moves every
    /// step by about the same amount.
    fn assert_pops_and_glides(path: &[Peak], gouraud_still: bool) {
        let (g, p) = (steps(path, |p| p.gouraud), steps(path, |p| p.phong));
        let report = format_report(path);
        if gouraud_still {
            let still = g.iter().filter(|&&d| d < 0.5).count();
            assert!(still * 2 > g.len(), "{report}");
        }
        let (gmax, pmax) = (
            g.iter().copied().fold(0.0, f32::max),
            p.iter().copied().fold(0.0, f32::max),
        );
        assert!(p.iter().all(|&d| d > 0.5), "{report}");
        let pmean = p.iter().sum::<f32>() / p.len() as f32;
        assert!(pmax < 2.0 * pmean, "{report}");
        assert!(gmax > 2.0 * pmax, "{report}");
    }

    #[test]
    fn the_gouraud_peak_jumps_between_vertices_and_the_phong_peak_glides() {
        let base = sphere(SPHERE.0, SPHERE.1, 120);
        let a = animate(&base, &renders(2), 32, Motion::Light, &|| {}).unwrap();
        assert_pops_and_glides(&a.path, true);
    }

    #[test]
    fn under_a_camera_orbit_too_the_gouraud_peak_jumps_and_the_phong_peak_glides() {
        let base = sphere(SPHERE.0, SPHERE.1, 120);
        let a = animate(&base, &renders(2), 32, Motion::Camera, &|| {}).unwrap();
        // the vertices move on screen with the camera, so Gouraud's peak is not
        // still between its jumps; it still jumps where Phong's glides
        assert_pops_and_glides(&a.path, false);
        let light = animate(&base, &renders(2), 32, Motion::Light, &|| {}).unwrap();
        assert!(a.frames != light.frames);
    }

    #[test]
    fn a_camera_orbit_keeps_the_lights_the_target_and_the_distance() {
        let base = sphere(SPHERE.0, SPHERE.1, 40);
        let c = &base.camera;
        let distance = (c.eye - c.center).length();
        let mut eyes = Vec::new();
        for i in 0..8 {
            let s = frame_scene(&base, i, 8, Motion::Camera);
            assert_eq!(s.lights, base.lights);
            assert_eq!(s.camera.center, c.center);
            assert!(((s.camera.eye - c.center).length() - distance).abs() < 1e-9);
            let angle = (s.camera.eye - c.center).angle_between(c.eye - c.center);
            assert!((angle.to_degrees() - ORBIT_DEG).abs() < 1e-6, "{angle}");
            eyes.push(s.camera.eye);
        }
        // eight distinct points on the circle
        for (i, a) in eyes.iter().enumerate() {
            for b in &eyes[i + 1..] {
                assert!((*a - *b).length() > 0.1 * distance);
            }
        }
        // the light orbit leaves the camera where it is
        let s = frame_scene(&base, 3, 8, Motion::Light);
        assert_eq!(s.camera, base.camera);
        assert_ne!(s.lights[0], base.lights[0]);
    }

    #[test]
    fn the_peak_counts_saturated_pixels() {
        let mut image = Image::filled(4, 2, [0, 0, 0, 255]);
        image.data[4..8].copy_from_slice(&[255, 255, 255, 255]);
        image.data[24..28].copy_from_slice(&[254, 0, 0, 255]);
        // pixels (1, 0) at 255 and (2, 1) at 254: the centroid of both
        assert_eq!(peak(&image), (2.0, 1.0));
    }

    #[test]
    fn frames_are_the_same_at_any_thread_count_and_encode_with_one_palette() {
        let base = sphere(SPHERE.0, SPHERE.1, 40);
        let a = animate(&base, &renders(1), 6, Motion::Light, &|| {}).unwrap();
        let b = animate(&base, &renders(3), 6, Motion::Light, &|| {}).unwrap();
        assert!(a.frames == b.frames);
        let in_pool = |threads: usize, f: &(dyn Fn() -> Vec<u8> + Sync)| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(f)
        };
        let gif = in_pool(1, &|| encode_gif(&a.frames, 12).unwrap());
        assert!(gif == in_pool(3, &|| encode_gif(&b.frames, 12).unwrap()));
        let apng = in_pool(1, &|| encode_apng(&a.frames, 12).unwrap());
        assert!(apng == in_pool(3, &|| encode_apng(&b.frames, 12).unwrap()));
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

    /// The frames of a GIF, each drawn over the ones before (as a viewer shows
    /// them), as palette indices, and each frame's delay.
    fn gif_screens(gif: &[u8]) -> (Vec<u8>, Vec<Vec<u8>>, Vec<u16>) {
        let mut decoder = gif::DecodeOptions::new();
        decoder.set_color_output(gif::ColorOutput::Indexed);
        let mut d = decoder.read_info(std::io::Cursor::new(gif)).unwrap();
        let palette = d.global_palette().unwrap().to_vec();
        let (w, h) = (d.width() as usize, d.height() as usize);
        let mut screen = vec![0u8; w * h];
        let (mut screens, mut delays) = (Vec::new(), Vec::new());
        while let Some(f) = d.read_next_frame().unwrap() {
            assert_eq!(f.dispose, gif::DisposalMethod::Keep);
            let (x, y, fw) = (f.left as usize, f.top as usize, f.width as usize);
            for (r, row) in f.buffer.chunks_exact(fw).enumerate() {
                screen[(y + r) * w + x..][..fw].copy_from_slice(row);
            }
            screens.push(screen.clone());
            delays.push(f.delay);
        }
        (palette, screens, delays)
    }

    #[test]
    fn each_gif_frame_is_its_render_mapped_to_the_palette_and_stores_only_what_changed() {
        let base = sphere(SPHERE.0, SPHERE.1, 48);
        let a = animate(&base, &renders(2), 5, Motion::Light, &|| {}).unwrap();
        let gif = encode_gif(&a.frames, 10).unwrap();
        let (palette, screens, delays) = gif_screens(&gif);
        assert_eq!(screens.len(), 5);
        assert_eq!(delays, vec![10; 5]);
        // the palette NeuQuant learnt, and each screen the frame's nearest colors
        let (w, h) = (a.frames[0].width, a.frames[0].height);
        let step = palette_step(5 * (w * h) as usize, w);
        assert!((7..9).contains(&step));
        let mut sample = Vec::new();
        for f in &a.frames {
            sample.extend(f.data.chunks_exact(4).step_by(step).flatten());
        }
        let quant = color_quant::NeuQuant::new(10, 256, &sample);
        assert_eq!(palette, quant.color_map_rgb());
        for (frame, screen) in a.frames.iter().zip(&screens) {
            let nearest: Vec<u8> = frame
                .data
                .chunks_exact(4)
                .map(|p| quant.index_of(p) as u8)
                .collect();
            assert!(*screen == nearest);
        }
        // the title and caption are stored once: later frames are smaller
        let r = changed(&screens[0], &screens[1], w, h);
        assert!(r.2 < w && r.3 < h, "{r:?}");
        assert_eq!(changed(&screens[0], &screens[0], w, h), (0, 0, 1, 1));
    }

    #[test]
    fn the_apng_has_every_frame_whole_with_its_delay() {
        let base = sphere(SPHERE.0, SPHERE.1, 48);
        let a = animate(&base, &renders(2), 4, Motion::Camera, &|| {}).unwrap();
        let apng = encode_apng(&a.frames, 8).unwrap();
        let mut reader = png::Decoder::new(std::io::Cursor::new(&apng))
            .read_info()
            .unwrap();
        let control = reader.info().animation_control().copied().unwrap();
        assert_eq!((control.num_frames, control.num_plays), (4, 0));
        let mut buf = vec![0; reader.output_buffer_size()];
        for (k, frame) in a.frames.iter().enumerate() {
            let out = reader.next_frame(&mut buf).unwrap();
            let fc = reader.info().frame_control().copied().unwrap();
            assert_eq!((fc.delay_num, fc.delay_den), (1, 8), "frame {k}");
            assert_eq!((out.width, out.height), (frame.width, frame.height));
            assert!(buf[..out.buffer_size()] == frame.data[..], "frame {k}");
        }
        assert!(reader.next_frame(&mut buf).is_err());
    }

    #[test]
    fn empty_or_ragged_animations_are_errors_not_panics() {
        assert!(encode_gif(&[], 12).is_err());
        assert!(encode_apng(&[], 12).is_err());
        let ragged = [Image::filled(4, 4, [0; 4]), Image::filled(4, 5, [0; 4])];
        assert!(encode_gif(&ragged, 12).is_err());
        assert!(encode_apng(&ragged, 12).is_err());
        assert!(encode_gif(&[Image::filled(0, 0, [0; 4])], 12).is_err());
    }
}

//! `polyshade view`: the illumination model live in a window. The input and options
//! are `render`'s and resolve through the same code ([`super::render::resolve`]), so
//! the first frame is the image `polyshade render` gives for them (on an opaque
//! background: a window has no alpha). Keys change the state ([`state`]), each frame
//! is drawn by the library's renderer kept between frames ([`draw`]) into a
//! softbuffer surface of a winit window ([`window`]); `g` prints the state as a
//! scene file and as OpenGL calls ([`export`]).

pub mod draw;
pub mod export;
pub mod state;
pub mod window;

use super::args::RenderArgs;
use super::inputs::{input_kind, Input};
use super::output::{write_atomic, Format};
use super::render::{fit_aa, resolve, Resolved};
use super::{options, print_out, usage};
use anyhow::{anyhow, Context, Result};
use clap::Args;
use export::Source;
use polyshade::Image;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

#[derive(Args, Debug)]
#[command(mut_arg("output", |a| a.hide(true)))]
pub struct ViewArgs {
    #[command(flatten)]
    pub render: RenderArgs,
    /// Start with the HUD (shading, terms, material, light, frame time) hidden;
    /// `h` shows it.
    #[arg(long)]
    pub no_hud: bool,
    /// Where `p` saves the PNG (replaced each time) [default: polyshade-view-N.png
    /// in the current directory, the first N free].
    #[arg(long, value_name = "PATH.png")]
    pub save: Option<PathBuf>,
    /// Benchmark without a window: N frames orbiting 3 degrees each at the moving
    /// quality (no supersampling, full resolution), then N at rest (full --aa),
    /// timed as the window draws them (render, overlays, conversion to the
    /// window's pixels; not the display's own copy).
    #[arg(long, value_name = "N", hide = true,
          value_parser = clap::value_parser!(u32).range(1..=100000))]
    pub bench_orbit: Option<u32>,
}

/// Where `p` writes.
pub struct Saver {
    path: Option<PathBuf>,
    /// Where object `i`'s mesh comes from, for the scene file `g` prints.
    pub sources: Vec<Source>,
}

impl Saver {
    /// Writes the PNG atomically and returns its path.
    pub fn save(&self, image: &Image) -> Result<PathBuf> {
        let path = match &self.path {
            Some(p) => p.clone(),
            None => (1..)
                .map(|n| PathBuf::from(format!("polyshade-view-{n}.png")))
                .find(|p| !p.exists())
                .unwrap_or_else(|| PathBuf::from("polyshade-view.png")),
        };
        let bytes = Format::Png
            .encode(image, [0, 0, 0])
            .map_err(|e| anyhow!("{e}"))?;
        write_atomic(&path, &bytes).with_context(|| format!("cannot write {}", path.display()))?;
        Ok(path)
    }
}

/// What `g` prints: the scene file, then the GL calls.
pub fn state_text(state: &state::ViewState, saver: &Saver) -> String {
    let scene = state.frame_scene(None);
    format!(
        "{}\n{}",
        export::scene_toml(&scene, &saver.sources),
        export::gl_calls(&scene)
    )
}

/// Where each object's mesh comes from, as a scene file writes it.
fn sources(args: &RenderArgs, objects: usize) -> Result<Vec<Source>> {
    let absolute = |p: &Path| std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf());
    Ok(match input_kind(args.input.as_deref())? {
        Input::Shape(g, _) => vec![Source::Generate(export::generator_toml(&g))],
        // one `mesh =` entry gives all of a file's parts
        Input::Mesh(p) => {
            let mut v = vec![Source::Unknown; objects];
            if let Some(first) = v.first_mut() {
                *first = Source::Mesh(absolute(&p));
            }
            v
        }
        Input::SceneFile(path) => {
            let text = std::fs::read_to_string(&path)
                .with_context(|| format!("cannot read {}", path.display()))?;
            let desc = polyshade::scene_file::parse(&text, &path.display().to_string())
                .map_err(|e| anyhow!("{e}"))?;
            if desc.objects.len() != objects {
                // a file's parts became several objects: which is which is lost
                vec![Source::Unknown; objects]
            } else {
                desc.objects
                    .iter()
                    .map(|o| match &o.source {
                        polyshade::scene_file::MeshSource::Generate(j) => {
                            Source::Generate(export::json_toml(j))
                        }
                        src => Source::Mesh(absolute(&src.path_from(&path).unwrap_or_default())),
                    })
                    .collect()
            }
        }
        Input::Builtin | Input::Case(_) => vec![Source::Unknown; objects],
    })
}

pub fn view_command(args: ViewArgs) -> Result<ExitCode> {
    let r = &args.render;
    if r.list_materials || r.list_shapes {
        return Err(usage!(
            "--list-materials and --list-shapes belong to `polyshade render`"
        ));
    }
    if r.output.is_some() {
        return Err(usage!(
            "view shows the image in a window: -o does not apply (`p` saves a PNG, to --save PATH.png)"
        ));
    }
    let Resolved {
        mut scene,
        default_aa,
    } = resolve(r)?;
    let asked = r.aa.unwrap_or(default_aa);
    let aa = fit_aa(scene.width, scene.height, asked);
    if aa < asked && r.aa.is_some() {
        return Err(usage!(
            "{}x{} at --aa {asked} is past the renderer's limits: the most that fits is --aa {aa}",
            scene.width,
            scene.height
        ));
    }
    // a window has no alpha: the background is opaque, and so, as `render` makes
    // an image on an opaque background, are the materials
    scene.clear_color.w = 1.0;
    for o in &mut scene.objects {
        o.material.diffuse.w = 1.0;
        o.back_material.diffuse.w = 1.0;
    }
    let saver = Saver {
        path: args.save.clone(),
        sources: sources(r, scene.objects.len())?,
    };
    let painter = draw::Painter::new(options(r.threads), aa);
    let state = state::ViewState::new(scene, !args.no_hud);
    if let Some(n) = args.bench_orbit {
        print_out(&bench(state, painter, n)?)?;
        return Ok(ExitCode::SUCCESS);
    }
    let title = match &r.input {
        Some(p) => format!("polyshade view: {}", p.display()),
        None => "polyshade view".to_string(),
    };
    window::run(state, painter, saver, title)?;
    Ok(ExitCode::SUCCESS)
}

/// `--bench-orbit N`: the frame times of an orbit, moving and at rest.
fn bench(mut state: state::ViewState, mut painter: draw::Painter, n: u32) -> Result<String> {
    let (w, h) = (state.scene.width, state.scene.height);
    let mut pixels = vec![0u32; w as usize * h as usize];
    let mut time =
        |state: &mut state::ViewState, quality: draw::Quality| -> Result<(Vec<f64>, f64)> {
            // 2 frames to warm the buffers and the thread pool
            let mut ms = Vec::new();
            let mut cpu_start = 0.0;
            for i in 0..n + 2 {
                if i == 2 {
                    cpu_start = cpu_seconds();
                }
                // 3 degrees of orbit a frame
                state.orbit(3f64.to_radians() / 0.01, 0.0);
                let start = Instant::now();
                let image = painter.frame(state, quality)?;
                draw::to_xrgb(&image, &mut pixels);
                if i >= 2 {
                    ms.push(start.elapsed().as_secs_f64() * 1e3);
                }
            }
            Ok((ms, (cpu_seconds() - cpu_start) * 1e3 / n as f64))
        };
    let (moving, moving_cpu) = time(&mut state, draw::Quality::Moving { half: false })?;
    let (rest, rest_cpu) = time(&mut state, draw::Quality::Rest)?;
    let stats = |v: &[f64]| {
        let mut s = v.to_vec();
        s.sort_by(f64::total_cmp);
        let mean = s.iter().sum::<f64>() / s.len() as f64;
        (
            mean,
            s[s.len() / 2],
            s[(s.len() * 95 / 100).min(s.len() - 1)],
        )
    };
    let (mm, md, mp) = stats(&moving);
    let (rm, rd, rp) = stats(&rest);
    let threads = painter.options.effective_threads();
    Ok(format!(
        "{w}x{h}, {} triangles, {threads} threads, {n} frames each\n\
         moving (aa 1):  mean {mm:.1} ms, median {md:.1} ms, p95 {mp:.1} ms ({:.1} frames/s); CPU {moving_cpu:.1} ms a frame\n\
         at rest (aa {}): mean {rm:.1} ms, median {rd:.1} ms, p95 {rp:.1} ms; CPU {rest_cpu:.1} ms a frame\n\
         (CPU: the process's user and system time, all threads, from /proc/self/stat: what the\n\
         frames cost whatever else the machine runs)\n",
        painter.triangles,
        1e3 / mm,
        painter.aa
    ))
}

/// The process's user and system CPU time in seconds (Linux `/proc/self/stat`,
/// in clock ticks of 1/100 s; 0 elsewhere).
fn cpu_seconds() -> f64 {
    let Ok(stat) = std::fs::read_to_string("/proc/self/stat") else {
        return 0.0;
    };
    // the fields after the command name, which is in parentheses
    let rest = stat.rsplit_once(')').map_or("", |(_, r)| r);
    let f: Vec<&str> = rest.split_whitespace().collect();
    let tick = |i: usize| f.get(i).and_then(|v| v.parse::<f64>().ok()).unwrap_or(0.0);
    // utime and stime are fields 14 and 15 of stat: 11 and 12 counted from the state (field 3)
    (tick(11) + tick(12)) / 100.0
}

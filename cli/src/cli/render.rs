//! `polyshade render`: resolve the input into a scene, render it, write the image.

use super::args::{RenderArgs, RenderCommand};
use super::checks::{energy_warnings, TypedMaterial};
use super::inputs::{
    case_scene, input_kind, mesh_scene_with, scene_file_scene, shape_scene, Input,
};
use super::output::Format;
use super::overrides::apply_overrides;
use super::{options, print_out, usage, warn};
use anyhow::{anyhow, Context, Result};
use polyshade::case::load_case_file;
use polyshade::render::{
    render_supersampled, RenderError, RenderOptions, Rendered, Renderer, Stats, MAX_PIXELS,
};
use polyshade::scene::{Scene, MAX_IMAGE_SIDE};
use std::io::IsTerminal;
use std::process::ExitCode;
use std::time::Instant;

// 2 x 2 supersampling by default: smooth edges at a quarter of 3 x 3's memory
// (a 1280x720 render of a 70k-triangle mesh stays under 50 MiB)
const DEFAULT_AA: u32 = 2;

/// `polyshade render`: many inputs (or a directory, `-`, a template, a batch option)
/// go to [`super::batch`], one input is rendered here.
pub fn run(command: RenderCommand) -> Result<ExitCode> {
    let RenderCommand {
        render: args,
        batch,
    } = command;
    if super::batch::is_batch(&args, &batch) {
        return super::batch::run(args, batch);
    }
    render_command(args).map(|()| ExitCode::SUCCESS)
}

pub fn render_command(args: RenderArgs) -> Result<()> {
    if args.list_materials || args.list_shapes {
        let mut text = String::new();
        if args.list_materials {
            for name in polyshade::materials::preset_names() {
                text.push_str(name);
                text.push('\n');
            }
        }
        if args.list_shapes {
            text.push_str(&super::shapes::listing());
        }
        print_out(&text)?;
        return Ok(());
    }
    let output = args.output.clone().ok_or_else(|| {
        usage!("-o/--output is required to render (-o - writes a PNG to standard output)")
    })?;
    let format = Format::for_path(&output).map_err(|e| usage!("{e}"))?;
    let started = Instant::now();
    let input = input_kind(args.input.as_deref())?;
    let prepared = prepare(input, &args, &mut |w| warn(w))?;
    let options = options(args.threads);
    let done = finish(
        prepared,
        &args,
        format,
        &mut |scene, aa| render_supersampled(scene, aa, &options),
        &mut |w| warn(w),
    )?;
    super::output::write_atomic(&output, &done.bytes)
        .with_context(|| format!("cannot write {}", output.display()))?;
    if std::io::stderr().is_terminal() {
        eprintln!(
            "polyshade: {}x{} ({} triangles, aa {}) in {:.0} ms -> {}",
            done.width,
            done.height,
            done.stats.triangles,
            done.aa,
            started.elapsed().as_secs_f64() * 1e3,
            output.display()
        );
    }
    Ok(())
}

/// An input resolved into the scene to render.
pub struct Prepared {
    pub scene: Scene,
    /// The supersampling when --aa is not given.
    pub default_aa: u32,
    /// A conformance case: GL's framebuffer as it is (no opaque background rule).
    pub is_case: bool,
    /// Where the materials come from, for the energy check.
    pub typed: Vec<TypedMaterial>,
}

/// Resolves an input into its scene; the loaders' warnings go to `warn`.
pub fn prepare(input: Input, args: &RenderArgs, warn: &mut dyn FnMut(&str)) -> Result<Prepared> {
    let mut typed: Vec<TypedMaterial> = Vec::new();
    let is_case = matches!(input, Input::Case(_));
    let (scene, default_aa) = match input {
        Input::Builtin => {
            let (w, h) = args.size.unwrap_or((1280, 720));
            let mut scene = polyshade::builtin::builtin_scene(w, h);
            apply_overrides(&mut scene, args, false)?;
            (scene, DEFAULT_AA)
        }
        Input::Case(path) => {
            let (case, mesh) = load_case_file(&path).map_err(|e| anyhow!("{e}"))?;
            (case_scene(&case, mesh, args)?, 1)
        }
        Input::SceneFile(path) => {
            let (mut scene, from_file) = scene_file_scene(&path, args)?;
            typed = from_file;
            apply_overrides(&mut scene, args, false)?;
            (scene, DEFAULT_AA)
        }
        Input::Mesh(path) => (mesh_scene_with(&path, args, warn)?, DEFAULT_AA),
        Input::Shape(g, spec) => (shape_scene(&g, &spec, args)?, DEFAULT_AA),
    };
    Ok(Prepared {
        scene,
        default_aa,
        is_case,
        typed,
    })
}

/// A rendered and encoded image.
pub struct Finished {
    pub bytes: Vec<u8>,
    pub stats: Stats,
    pub aa: u32,
    pub width: u32,
    pub height: u32,
}

/// Renders a prepared scene with `render` (the scene and the supersampling factor)
/// and encodes it in `format`; warnings go to `warn`.
pub fn finish(
    prepared: Prepared,
    args: &RenderArgs,
    format: Format,
    render: &mut dyn FnMut(&Scene, u32) -> Result<Rendered, RenderError>,
    warn: &mut dyn FnMut(&str),
) -> Result<Finished> {
    let Prepared {
        mut scene,
        default_aa,
        is_case,
        typed,
    } = prepared;
    for w in energy_warnings(&checked_materials(args, &scene, typed)) {
        warn(&w);
    }
    let asked = args.aa.unwrap_or(default_aa);
    let aa = fit_aa(scene.width, scene.height, asked);
    if aa < asked && args.aa.is_some() {
        return Err(usage!(
            "{}x{} at --aa {asked} would be {}x{} samples, past the limits ({MAX_IMAGE_SIDE} a side, {MAX_PIXELS} in all): the most that fits is --aa {aa}",
            scene.width,
            scene.height,
            scene.width as u64 * asked as u64,
            scene.height as u64 * asked as u64,
        ));
    }
    if aa < asked {
        warn(&format!(
            "{}x{} at --aa {asked} would be {}x{} samples, past the limits ({MAX_IMAGE_SIDE} a side, {MAX_PIXELS} in all): rendering at --aa {aa}",
            scene.width,
            scene.height,
            scene.width as u64 * asked as u64,
            scene.height as u64 * asked as u64,
        ));
    }
    // an opaque background gives an opaque image unless the materials' alpha is
    // asked for (a case is GL's framebuffer as it is)
    let opaque = scene.clear_color.w >= 1.0 && !args.keep_alpha && !is_case;
    if opaque {
        for o in &mut scene.objects {
            o.material.diffuse.w = 1.0;
            o.back_material.diffuse.w = 1.0;
        }
    }
    let mut rendered = render(&scene, aa).with_context(|| {
        format!(
            "cannot render {}x{} at --aa {aa} ({}x{} samples)",
            scene.width,
            scene.height,
            scene.width as u64 * aa as u64,
            scene.height as u64 * aa as u64
        )
    })?;
    if opaque {
        for p in rendered.image.data.chunks_exact_mut(4) {
            p[3] = 255;
        }
    }
    if rendered.stats.dropped_nonfinite > 0 {
        warn(&nonfinite_message(&scene, rendered.stats.dropped_nonfinite));
    }
    let under = (scene
        .clear_color
        .truncate()
        .clamp(glam::Vec3::ZERO, glam::Vec3::ONE)
        * 255.0)
        .round()
        .as_uvec3();
    let bytes = format
        .encode(
            &rendered.image,
            [under.x as u8, under.y as u8, under.z as u8],
        )
        .map_err(|e| anyhow!("{e}"))?;
    Ok(Finished {
        bytes,
        stats: rendered.stats,
        aa,
        width: scene.width,
        height: scene.height,
    })
}

/// [`render_supersampled`] in a kept [`Renderer`] (its buffers and thread pool
/// reused from input to input): the same pixels.
pub fn render_kept(
    renderer: &mut Renderer,
    scene: &Scene,
    aa: u32,
    options: &RenderOptions,
) -> Result<Rendered, RenderError> {
    let aa = aa.max(1);
    polyshade::render::check_size(scene.width as u64, scene.height as u64)?;
    let stats = if aa == 1 {
        renderer.render(scene, options)?
    } else {
        let (w, h) = (
            scene.width as u64 * aa as u64,
            scene.height as u64 * aa as u64,
        );
        polyshade::render::check_size(w, h)?;
        let mut big = scene.clone();
        big.width = w as u32;
        big.height = h as u32;
        renderer.render(&big, options)?
    };
    let image = renderer
        .take_image()
        .unwrap_or_else(|| polyshade::Image::filled(0, 0, [0; 4]));
    let image = if aa == 1 {
        image
    } else {
        polyshade::render::downsample(&image, aa)
    };
    Ok(Rendered { image, stats })
}

/// The scene an input and the command line resolve to, before the image size limits
/// and the background's opacity are applied (shared with `polyshade view`, whose
/// first frame is this scene).
pub struct Resolved {
    pub scene: Scene,
    /// The supersampling factor when `--aa` is not given.
    pub default_aa: u32,
}

/// Resolves the input and options into a scene, warning about materials that
/// reflect more light than they receive.
pub fn resolve(args: &RenderArgs) -> Result<Resolved> {
    let input = input_kind(args.input.as_deref())?;
    let Prepared {
        scene,
        default_aa,
        typed,
        ..
    } = prepare(input, args, &mut |w| warn(w))?;
    for w in energy_warnings(&checked_materials(args, &scene, typed)) {
        warn(&w);
    }
    Ok(Resolved { scene, default_aa })
}

/// The materials the energy check reads: the command line's colors replace every
/// object's, and `--reflectivity` every object's mirror weight.
fn checked_materials(
    args: &RenderArgs,
    scene: &Scene,
    mut typed: Vec<TypedMaterial>,
) -> Vec<TypedMaterial> {
    if command_line_colors(args) {
        typed = scene
            .objects
            .iter()
            .map(|o| TypedMaterial {
                label: "the material of --ambient/--diffuse/--specular-color".into(),
                material: o.material,
                local_weight: 1.0 - o.optics.map_or(0.0, |op| op.reflectivity),
                ward: o.optics.is_some_and(|op| op.anisotropy.is_some()),
            })
            .collect();
    } else if let Some(r) = args.reflectivity {
        for t in &mut typed {
            t.local_weight = 1.0 - r;
        }
    }
    typed
}

/// True when the command line sets material colors.
fn command_line_colors(args: &RenderArgs) -> bool {
    args.ambient.is_some() || args.diffuse.is_some() || args.specular_color.is_some()
}

/// The largest supersampling factor up to `aa` whose sample grid fits the renderer's
/// limits.
pub fn fit_aa(width: u32, height: u32, aa: u32) -> u32 {
    let fits = |a: u32| {
        let (w, h) = (width as u64 * a as u64, height as u64 * a as u64);
        w <= MAX_IMAGE_SIDE as u64 && h <= MAX_IMAGE_SIDE as u64 && w * h <= MAX_PIXELS
    };
    (1..=aa.max(1)).rev().find(|&a| fits(a)).unwrap_or(1)
}

/// What the dropped triangles were: non-finite in the input, or finite numbers so
/// large that the transform to the screen overflows f32.
fn nonfinite_message(scene: &Scene, dropped: u64) -> String {
    let mut input_nonfinite = false;
    let mut largest = 0.0f32;
    for o in &scene.objects {
        for v in o.mesh.positions.iter().chain(o.mesh.normals.iter()) {
            for c in v.to_array() {
                if c.is_finite() {
                    largest = largest.max(c.abs());
                } else {
                    input_nonfinite = true;
                }
            }
        }
    }
    if input_nonfinite {
        format!("{dropped} triangles with NaN or infinite coordinates or normals were dropped")
    } else {
        format!(
            "{dropped} triangles were dropped: their positions overflow to infinity once transformed to the screen (the coordinates reach {largest:e}, f32 ends at 3.4e38)"
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_samples_are_lowered_to_fit_the_limits() {
        assert_eq!(fit_aa(16384, 16384, 2), 1);
        assert_eq!(fit_aa(8192, 8192, 2), 2);
        assert_eq!(fit_aa(8192, 8192, 4), 2);
        assert_eq!(fit_aa(1280, 720, 8), 8);
        assert_eq!(fit_aa(16384, 1, 3), 1);
    }
}

//! `polyshade render`: resolve the input into a scene, render it, write the image.

use super::args::RenderArgs;
use super::inputs::{case_scene, input_kind, mesh_scene, scene_file_scene, Input};
use super::overrides::apply_overrides;
use super::{options, warn};
use anyhow::{anyhow, bail, Context, Result};
use polyshade::case::load_case_file;
use polyshade::render::render_supersampled;
use std::io::IsTerminal;
use std::time::Instant;

pub fn render_command(args: RenderArgs) -> Result<()> {
    if args.list_materials {
        for name in polyshade::materials::preset_names() {
            println!("{name}");
        }
        return Ok(());
    }
    let started = Instant::now();
    if let Some(path) = args.input.as_deref() {
        if path.is_dir() {
            bail!("{}: is a directory, not an input file", path.display());
        }
    }
    // 2 x 2 supersampling by default: smooth edges at a quarter of 3 x 3's memory
    // (a 1280x720 render of a 70k-triangle mesh stays under 50 MiB)
    const DEFAULT_AA: u32 = 2;
    let (scene, default_aa) = match input_kind(args.input.as_deref()) {
        Input::Builtin => {
            let (w, h) = args.size.unwrap_or((1280, 720));
            let mut scene = polyshade::builtin::builtin_scene(w, h);
            apply_overrides(&mut scene, &args, false)?;
            (scene, DEFAULT_AA)
        }
        Input::Case => {
            let path = args.input.as_deref().unwrap();
            let (case, mesh) = load_case_file(path).map_err(|e| anyhow!("{e}"))?;
            (case_scene(&case, mesh, &args)?, 1)
        }
        Input::SceneFile => {
            let path = args.input.as_deref().unwrap();
            let mut scene = scene_file_scene(path, &args)?;
            apply_overrides(&mut scene, &args, false)?;
            (scene, DEFAULT_AA)
        }
        Input::Mesh => {
            let path = args.input.as_deref().unwrap();
            (mesh_scene(path, &args)?, DEFAULT_AA)
        }
    };
    let aa = args.aa.unwrap_or(default_aa);
    for (i, o) in scene.objects.iter().enumerate() {
        let excess = o.material.energy_excess();
        if !excess.is_empty() {
            let channels: Vec<String> = excess
                .iter()
                .map(|(c, s)| format!("{} {s:.3}", ["red", "green", "blue"][*c]))
                .collect();
            warn(&format!(
                "object {i}: ambient + diffuse + specular exceed 1 ({}): the surface reflects more light than it receives",
                channels.join(", ")
            ));
        }
    }
    let rendered = render_supersampled(&scene, aa, &options(args.threads)).with_context(|| {
        format!(
            "cannot render {}x{} at --aa {aa} ({}x{} samples)",
            scene.width,
            scene.height,
            scene.width as u64 * aa as u64,
            scene.height as u64 * aa as u64
        )
    })?;
    if rendered.stats.dropped_nonfinite > 0 {
        warn(&format!(
            "{} triangles with NaN or infinite coordinates or normals were dropped",
            rendered.stats.dropped_nonfinite
        ));
    }
    let png = rendered.image.to_png()?;
    super::output::write_atomic(&args.output, &png)
        .with_context(|| format!("cannot write {}", args.output.display()))?;
    if std::io::stderr().is_terminal() {
        eprintln!(
            "polyshade: {}x{} ({} triangles, aa {aa}) in {:.0} ms -> {}",
            scene.width,
            scene.height,
            rendered.stats.triangles,
            started.elapsed().as_secs_f64() * 1e3,
            args.output.display()
        );
    }
    Ok(())
}

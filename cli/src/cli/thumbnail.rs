//! `polyshade thumbnail INPUT OUTPUT SIZE`: what a freedesktop thumbnailer runs
//! (`Exec=polyshade thumbnail %i %o %s` in polyshade.thumbnailer).
//!
//! The conventions: a PNG of at most SIZE a side (here exactly SIZE x SIZE, square
//! as file managers lay thumbnails out), written to OUTPUT whatever its extension
//! (file managers pass temporary names), the background transparent, exit status 0
//! only when the thumbnail was written. The mesh is framed on its bounding sphere
//! from the orbit camera's default view (35 degrees round, 25 up) and lit by the
//! default key and fill lights, two-sided, as `polyshade render` does a mesh.

use super::args::{RenderArgs, DEFAULT_MAX_TRIANGLES};
use super::inputs::{framed, prepare_mesh, Input};
use super::output::{write_atomic, Format};
use super::render::{finish, prepare, Prepared};
use super::usage;
use anyhow::{anyhow, Context, Result};
use clap::Parser;
use polyshade::scene::Scene;
use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::sync::Arc;

#[derive(clap::Args, Debug)]
pub struct ThumbnailArgs {
    /// The mesh (.obj, .ply, .stl, .gltf, .glb; anything `polyshade render` reads).
    pub input: PathBuf,
    /// The PNG to write (whatever its extension).
    pub output: PathBuf,
    /// The thumbnail's side in pixels, 1..4096 (file managers ask 128, 256, 512 or
    /// 1024).
    #[arg(value_parser = clap::value_parser!(u32).range(1..=4096))]
    pub size: u32,
    /// Refuse a mesh file with more triangles than this, before reading it whole
    /// (0: no limit).
    #[arg(long, value_name = "N", default_value_t = DEFAULT_MAX_TRIANGLES)]
    pub max_triangles: u64,
}

/// The render arguments of a thumbnail: `render INPUT --size SxS` with every other
/// option at its default (parsed by clap, so the defaults are exactly render's).
fn render_args(t: &ThumbnailArgs) -> Result<RenderArgs> {
    let argv: Vec<OsString> = vec![
        "polyshade".into(),
        "render".into(),
        t.input.clone().into_os_string(),
        "-o".into(),
        t.output.clone().into_os_string(),
        "--size".into(),
        format!("{0}x{0}", t.size).into(),
        "--max-triangles".into(),
        t.max_triangles.to_string().into(),
    ];
    match super::args::Cli::try_parse_from(argv)
        .map_err(|e| usage!("{e}"))?
        .command
    {
        super::args::Command::Render(a) => Ok(a.render),
        _ => Err(usage!("internal: not a render command")),
    }
}

pub fn run(t: ThumbnailArgs) -> Result<()> {
    let args = render_args(&t)?;
    let input = super::inputs::input_kind(Some(&t.input))?;
    let prepared = match input {
        Input::Mesh(path) => Prepared {
            scene: mesh_scene(&path, &args, t.size)?,
            default_aa: 2,
            is_case: false,
            typed: Vec::new(),
        },
        other => prepare(other, &args, &mut |w| super::warn(w))?,
    };
    let options = super::options(None);
    let done = finish(
        prepared,
        &args,
        Format::Png,
        &mut |scene, aa| polyshade::render::render_supersampled(scene, aa, &options),
        &mut |w| super::warn(w),
    )?;
    write_atomic(&t.output, &done.bytes)
        .with_context(|| format!("cannot write {}", t.output.display()))?;
    Ok(())
}

/// A mesh file framed as `render` frames it, except that a mesh with more
/// triangles than the thumbnail has pixels keeps no computed normals: the renderer
/// then smooths every edge (its own uniform vertex normals), which at less than a
/// pixel a triangle looks the same as the creased normals and costs a third of the
/// time of a 1M-triangle STL.
fn mesh_scene(path: &Path, args: &RenderArgs, size: u32) -> Result<Scene> {
    let limits = polyshade::io::LoadOptions {
        max_triangles: (args.max_triangles > 0).then_some(args.max_triangles),
    };
    let model = polyshade::io::load_model_with(path, &limits).map_err(|e| anyhow!("{e}"))?;
    for w in &model.warnings {
        super::warn(w);
    }
    let dense = model.triangle_count() as u64 > size as u64 * size as u64;
    let parts = model
        .parts
        .into_iter()
        .map(|p| {
            let mesh = if dense {
                p.mesh
            } else {
                prepare_mesh(p.mesh, &p.facet_normals, args)
            };
            (Arc::new(mesh), p.material)
        })
        .collect();
    framed(parts, args)
}

//! Inputs of `render`: what kind of file the input is, and the scene each kind
//! resolves to (a bare mesh framed automatically, a scene file, a conformance case).

use super::args::{NormalsArg, RenderArgs};
use super::checks::{scene_file_materials, TypedMaterial};
use super::overrides::{apply_overrides, shading_of};
use super::shapes::parse_shape;
use super::{usage, warn};
use anyhow::{anyhow, bail, Context, Result};
use glam::Vec3;
use polyshade::autoframe::{self, Orbit};
use polyshade::case::Case;
use polyshade::generate::Generator;
use polyshade::mesh::NormalWeighting;
use polyshade::scene::{Scene, Shading};
use polyshade::{Material, Mesh};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// What the input is: the built-in scene, a case, a scene file, a mesh file or a
/// generated shape.
pub enum Input {
    Builtin,
    Case(PathBuf),
    SceneFile(PathBuf),
    Mesh(PathBuf),
    Shape(Generator, String),
}

/// Classifies the input: a path that exists is a file, by its extension (so a file
/// named like a shape wins); otherwise a shape spec (`uv_sphere:32x16`) is a shape;
/// anything else is a file by its extension (whose loader reports it missing).
pub fn input_kind(path: Option<&Path>) -> Result<Input> {
    let Some(p) = path else {
        return Ok(Input::Builtin);
    };
    if p.is_dir() {
        bail!("{}: is a directory, not an input file", p.display());
    }
    if !p.exists() {
        if let Some(spec) = p.to_str() {
            if let Some(g) = parse_shape(spec).map_err(|e| usage!("{e}"))? {
                return Ok(Input::Shape(g, spec.to_string()));
            }
            // no file, no extension, no directory: a shape name mistyped
            if p.extension().is_none() && p.components().count() == 1 {
                return Err(usage!("{}", super::shapes::not_a_shape(spec)));
            }
        }
    }
    Ok(
        match p
            .extension()
            .and_then(|e| e.to_str())
            .map(|e| e.to_ascii_lowercase())
            .as_deref()
        {
            Some("json") => Input::Case(p.to_path_buf()),
            Some("toml") => Input::SceneFile(p.to_path_buf()),
            _ => Input::Mesh(p.to_path_buf()),
        },
    )
}

/// A conformance case renders exactly as the case says; options that would change
/// the GL state are refused (a usage error) rather than silently ignored.
pub fn case_scene(case: &Case, mesh: Mesh, args: &RenderArgs) -> Result<Scene> {
    let given = [
        ("--size", args.size.is_some()),
        ("--shading", args.shading.is_some()),
        ("--specular", args.specular.is_some()),
        ("--eye", args.eye.is_some()),
        ("--center", args.center.is_some()),
        ("--up", args.up.is_some()),
        ("--azimuth", args.azimuth.is_some()),
        ("--elevation", args.elevation.is_some()),
        ("--distance", args.distance.is_some()),
        ("--fov", args.fov.is_some()),
        ("--light", !args.lights.is_empty()),
        ("--material", args.material.is_some()),
        ("--ambient", args.ambient.is_some()),
        ("--diffuse", args.diffuse.is_some()),
        ("--specular-color", args.specular_color.is_some()),
        ("--emission", args.emission.is_some()),
        ("--shininess", args.shininess.is_some()),
        ("--two-sided", args.two_sided),
        ("--one-sided", args.one_sided),
        ("--local-viewer", args.local_viewer),
        ("--cull", args.cull.is_some()),
        ("--background", args.background.is_some()),
        ("--keep-alpha", args.keep_alpha),
        ("--normals", args.normals != NormalsArg::File),
        (
            "--crease",
            args.crease != polyshade::mesh::DEFAULT_CREASE_DEG,
        ),
        ("--no-vertex-colors", args.no_vertex_colors),
        ("--environment", args.environment.is_some()),
        ("--reflectivity", args.reflectivity.is_some()),
        ("--ior", args.ior.is_some()),
        ("--anisotropy", args.anisotropy.is_some()),
        ("--tangent", args.tangent.is_some()),
    ];
    let named: Vec<&str> = given.iter().filter(|g| g.1).map(|g| g.0).collect();
    if !named.is_empty() {
        return Err(usage!(
            "a conformance case fixes the whole GL state: only -o, --aa and --threads apply to it, not {}",
            named.join(", ")
        ));
    }
    Ok(case.scene(Arc::new(mesh)))
}

fn weighting(n: NormalsArg) -> Option<NormalWeighting> {
    match n {
        NormalsArg::Uniform => Some(NormalWeighting::Uniform),
        NormalsArg::Area => Some(NormalWeighting::Area),
        NormalsArg::Angle => Some(NormalWeighting::Angle),
        NormalsArg::File => None,
    }
}

/// Computes the normals a mesh needs, with the crease angle (`facets` are the file's
/// face normals for the crease test, see `Mesh::compute_creased_normals`).
pub fn prepare_mesh(mut mesh: Mesh, facets: &[Vec3], args: &RenderArgs) -> Mesh {
    match weighting(args.normals) {
        Some(w) => mesh.compute_creased_normals(w, args.crease, facets),
        None if !mesh.has_normals() => {
            mesh.compute_creased_normals(NormalWeighting::Uniform, args.crease, facets)
        }
        None => {}
    }
    mesh
}

pub fn load_parts(path: &Path, args: &RenderArgs) -> Result<Vec<(Arc<Mesh>, Option<Material>)>> {
    load_parts_with(path, args, &mut |w| warn(w))
}

/// [`load_parts`] with the warnings handed to `warn`, under --max-triangles.
pub fn load_parts_with(
    path: &Path,
    args: &RenderArgs,
    warn: &mut dyn FnMut(&str),
) -> Result<Vec<(Arc<Mesh>, Option<Material>)>> {
    let limits = polyshade::io::LoadOptions {
        max_triangles: (args.max_triangles > 0).then_some(args.max_triangles),
    };
    let model = polyshade::io::load_model_with(path, &limits).map_err(|e| anyhow!("{e}"))?;
    for w in &model.warnings {
        warn(w);
    }
    if model.triangle_count() == 0 {
        warn(&format!(
            "{}: the mesh has no faces; the image shows only the background",
            path.display()
        ));
    }
    Ok(model
        .parts
        .into_iter()
        .map(|p| {
            let mesh = prepare_mesh(p.mesh, &p.facet_normals, args);
            (Arc::new(mesh), p.material)
        })
        .collect())
}

/// A bare mesh file: framed automatically, lit two-sided unless `--one-sided`.
pub fn mesh_scene(path: &Path, args: &RenderArgs) -> Result<Scene> {
    framed(load_parts(path, args)?, args)
}

/// [`mesh_scene`] with the loader's warnings handed to `warn`.
pub fn mesh_scene_with(
    path: &Path,
    args: &RenderArgs,
    warn: &mut dyn FnMut(&str),
) -> Result<Scene> {
    framed(load_parts_with(path, args, warn)?, args)
}

/// A generated shape, framed as a bare mesh.
pub fn shape_scene(g: &Generator, spec: &str, args: &RenderArgs) -> Result<Scene> {
    let mesh = polyshade::generate::generate(g).map_err(|e| usage!("{spec}: {e}"))?;
    framed(vec![(Arc::new(prepare_mesh(mesh, &[], args)), None)], args)
}

pub fn framed(parts: Vec<(Arc<Mesh>, Option<Material>)>, args: &RenderArgs) -> Result<Scene> {
    let (w, h) = args.size.unwrap_or((1024, 768));
    let orbit = Orbit {
        azimuth_deg: args.azimuth.unwrap_or(35.0),
        elevation_deg: args.elevation.unwrap_or(25.0),
        distance: args.distance,
    };
    let shading = args.shading.map(shading_of).unwrap_or(Shading::Phong);
    let mut scene = autoframe::framed_scene(parts, w, h, shading, &orbit, args.fov.unwrap_or(35.0));
    // open surfaces, inward-wound meshes and billboards: both sides lit
    scene.light_model.two_side = !args.one_sided;
    // vertex colors drive the material unless --no-vertex-colors
    for object in &mut scene.objects {
        object.color_material = !args.no_vertex_colors;
    }
    apply_overrides(&mut scene, args, true)?;
    Ok(scene)
}

/// A scene file and where its materials come from (for the energy check).
pub fn scene_file_scene(path: &Path, args: &RenderArgs) -> Result<(Scene, Vec<TypedMaterial>)> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    let file = path.display().to_string();
    let mut desc = polyshade::scene_file::parse(&text, &file).map_err(|e| anyhow!("{e}"))?;
    if let Some((w, h)) = args.size {
        desc.set_size(w, h);
    }
    let scene = desc.resolve(|source, index| -> Result<_> {
        let at = desc.source_context(index);
        match source {
            polyshade::scene_file::MeshSource::File(_) => {
                let p = source.path_from(path).unwrap_or_default();
                load_parts(&p, args).with_context(|| at.clone())
            }
            polyshade::scene_file::MeshSource::Generate(spec) => {
                let g = polyshade::generate::Generator::from_json(spec, "generate")
                    .map_err(|e| anyhow!("{at}: {e}"))?;
                let mesh = polyshade::generate::generate(&g).map_err(|e| anyhow!("{at}: {e}"))?;
                Ok(vec![(Arc::new(prepare_mesh(mesh, &[], args)), None)])
            }
        }
    })?;
    let mut scene = scene;
    if scene.lights.is_empty() && args.lights.is_empty() {
        warn(&format!(
            "{file}: the scene has no lights, so only ambient light and emission show (add [[lights]] or --light)"
        ));
    }
    let typed = scene_file_materials(&desc, &text, &file);
    if let Some(env) = &desc.environment {
        if let Some(p) = env.image_path(path) {
            let image = load_environment_png(&p).with_context(|| desc.environment_context())?;
            scene.environment = Some(env.with_image(image));
        }
    }
    Ok((scene, typed))
}

/// An environment PNG (the library's decoder, `polyshade::io::envmap`).
pub fn load_environment_png(path: &Path) -> Result<polyshade::Image> {
    Ok(polyshade::io::envmap::load_png(path)?)
}

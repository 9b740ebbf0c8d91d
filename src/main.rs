//! The `polyshade` command: a thin layer over the library. It parses arguments, reads
//! inputs through the loaders, resolves everything into a `Scene`, renders it and
//! writes the PNG atomically. Exit status: 0 on success, 1 when the work failed, 2 for
//! bad usage.

mod cli;

use anyhow::{anyhow, bail, Context, Result};
use clap::Parser;
use cli::args::{
    BenchArgs, BrdfCommand, Cli, Command, CompareArgs, CullArg, NormalsArg, RenderArgs, ShadingArg,
    SpecularArg, TangentArg,
};
use glam::DVec3;
use polyshade::autoframe::{self, Orbit};
use polyshade::case::{load_case_file, Case};
use polyshade::mesh::NormalWeighting;
use polyshade::render::{render_supersampled, RenderOptions};
use polyshade::scene::{Cull, Projection, Scene, Shading};
use polyshade::{Material, Mesh, Specular};
use std::io::IsTerminal;
use std::path::Path;
use std::process::ExitCode;
use std::sync::Arc;
use std::time::Instant;

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            // --help and --version are not errors
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return ExitCode::from(code);
        }
    };
    match run(cli) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("polyshade: error: {e:#}");
            ExitCode::from(1)
        }
    }
}

fn run(cli: Cli) -> Result<ExitCode> {
    match cli.command {
        Command::Render(args) => render_command(*args).map(|()| ExitCode::SUCCESS),
        Command::Bench(args) => bench_command(args).map(|()| ExitCode::SUCCESS),
        Command::Compare(args) => compare_command(args),
        Command::Figure(args) => cli::figure::run(*args),
        Command::Brdf {
            command: BrdfCommand::Check { samples, seed },
        } => {
            let rows = polyshade::brdf_check::check_table(samples.max(100), seed);
            print!("{}", polyshade::brdf_check::format_table(&rows));
            Ok(ExitCode::SUCCESS)
        }
    }
}

fn warn(message: &str) {
    eprintln!("polyshade: warning: {message}");
}

fn options(threads: Option<u32>) -> RenderOptions {
    RenderOptions {
        threads: threads.map(|t| t as usize),
        scalar_only: false,
        max_lanes: None,
    }
}

/// What kind of input a path is, by its extension.
enum Input {
    Builtin,
    Case,
    SceneFile,
    Mesh,
}

fn input_kind(path: Option<&Path>) -> Input {
    match path {
        None => Input::Builtin,
        Some(p) => match p
            .extension()
            .and_then(|e| e.to_str())
            .map(|e| e.to_ascii_lowercase())
            .as_deref()
        {
            Some("json") => Input::Case,
            Some("toml") => Input::SceneFile,
            _ => Input::Mesh,
        },
    }
}

fn shading_of(s: ShadingArg) -> Shading {
    match s {
        ShadingArg::Flat => Shading::Flat,
        ShadingArg::FlatGl => Shading::FlatProvoking,
        ShadingArg::Gouraud => Shading::Gouraud,
        ShadingArg::Phong => Shading::Phong,
    }
}

fn render_command(args: RenderArgs) -> Result<()> {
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
    cli::output::write_atomic(&args.output, &png)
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

/// A conformance case renders exactly as the case says; options that would change
/// the GL state are refused rather than silently ignored.
fn case_scene(case: &Case, mesh: Mesh, args: &RenderArgs) -> Result<Scene> {
    let changes_state = args.size.is_some()
        || args.shading.is_some()
        || args.specular.is_some()
        || args.eye.is_some()
        || !args.lights.is_empty()
        || args.material.is_some()
        || args.two_sided
        || args.local_viewer
        || args.cull.is_some()
        || args.background.is_some()
        || args.environment.is_some()
        || args.reflectivity.is_some()
        || args.ior.is_some()
        || args.anisotropy.is_some()
        || args.tangent.is_some();
    if changes_state {
        bail!(
            "a conformance case fixes the whole GL state: only -o, --aa and --threads apply to it"
        );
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

fn prepare_mesh(mut mesh: Mesh, normals: NormalsArg) -> Mesh {
    match weighting(normals) {
        Some(w) => mesh.compute_normals(w),
        None if !mesh.has_normals() => mesh.compute_normals(NormalWeighting::Uniform),
        None => {}
    }
    mesh
}

fn load_parts(path: &Path, normals: NormalsArg) -> Result<Vec<(Arc<Mesh>, Option<Material>)>> {
    let model = polyshade::io::load_model(path).map_err(|e| anyhow!("{e}"))?;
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
        .map(|p| (Arc::new(prepare_mesh(p.mesh, normals)), p.material))
        .collect())
}

fn mesh_scene(path: &Path, args: &RenderArgs) -> Result<Scene> {
    let parts = load_parts(path, args.normals)?;
    let (w, h) = args.size.unwrap_or((1024, 768));
    let orbit = Orbit {
        azimuth_deg: args.azimuth.unwrap_or(35.0),
        elevation_deg: args.elevation.unwrap_or(25.0),
        distance: args.distance,
    };
    let shading = args.shading.map(shading_of).unwrap_or(Shading::Phong);
    let mut scene = autoframe::framed_scene(parts, w, h, shading, &orbit, args.fov.unwrap_or(35.0));
    apply_overrides(&mut scene, args, true)?;
    Ok(scene)
}

fn scene_file_scene(path: &Path, args: &RenderArgs) -> Result<Scene> {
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
                load_parts(&p, args.normals).with_context(|| at.clone())
            }
            polyshade::scene_file::MeshSource::Generate(spec) => {
                let g = polyshade::generate::Generator::from_json(spec, "generate")
                    .map_err(|e| anyhow!("{at}: {e}"))?;
                let mesh = polyshade::generate::generate(&g).map_err(|e| anyhow!("{at}: {e}"))?;
                Ok(vec![(Arc::new(prepare_mesh(mesh, args.normals)), None)])
            }
        }
    })?;
    let mut scene = scene;
    if let Some(env) = &desc.environment {
        if let Some(p) = env.image_path(path) {
            let image = load_environment_png(&p).with_context(|| desc.environment_context())?;
            scene.environment = Some(env.with_image(image));
        }
    }
    Ok(scene)
}

/// An environment PNG of any 8- or 16-bit color type, as RGBA8.
fn load_environment_png(path: &Path) -> Result<polyshade::Image> {
    let bytes = std::fs::read(path).with_context(|| format!("cannot read {}", path.display()))?;
    let mut decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    decoder.set_transformations(png::Transformations::EXPAND | png::Transformations::STRIP_16);
    let mut reader = decoder
        .read_info()
        .map_err(|e| anyhow!("{}: not a readable PNG: {e}", path.display()))?;
    let mut buf = vec![0; reader.output_buffer_size()];
    let frame = reader
        .next_frame(&mut buf)
        .map_err(|e| anyhow!("{}: not a readable PNG: {e}", path.display()))?;
    let px = (frame.width * frame.height) as usize;
    let rgba: Vec<u8> = match frame.color_type {
        png::ColorType::Rgba => buf[..px * 4].to_vec(),
        png::ColorType::Rgb => buf[..px * 3]
            .chunks_exact(3)
            .flat_map(|c| [c[0], c[1], c[2], 255])
            .collect(),
        png::ColorType::GrayscaleAlpha => buf[..px * 2]
            .chunks_exact(2)
            .flat_map(|c| [c[0], c[0], c[0], c[1]])
            .collect(),
        png::ColorType::Grayscale => buf[..px].iter().flat_map(|&g| [g, g, g, 255]).collect(),
        png::ColorType::Indexed => bail!("{}: unexpanded palette PNG", path.display()),
    };
    Ok(polyshade::Image {
        width: frame.width,
        height: frame.height,
        data: rgba,
    })
}

/// `--environment`, `--reflectivity`, `--ior`, `--anisotropy`, `--tangent`: the
/// optics beyond OpenGL, for every object.
fn apply_optics(scene: &mut Scene, args: &RenderArgs) -> Result<()> {
    use polyshade::environment::{EnvMap, Environment};
    use polyshade::scene::{Anisotropy, TangentSource};
    if let Some(e) = &args.environment {
        let map = match e.as_str() {
            "gradient" => EnvMap::default_gradient(),
            "checker" => EnvMap::default_checker(),
            path => EnvMap::Equirect(Arc::new(
                load_environment_png(Path::new(path)).context("--environment")?,
            )),
        };
        scene.environment = Some(Environment {
            map,
            background: true,
        });
    }
    if args.reflectivity.is_none() && args.ior.is_none() && args.anisotropy.is_none() {
        if args.tangent.is_some() {
            bail!("--tangent applies to --anisotropy");
        }
        return Ok(());
    }
    for o in &mut scene.objects {
        let mut optics = o.optics.unwrap_or_default();
        if let Some(n) = args.ior {
            // a refractive object shows the environment unless told otherwise
            if args.reflectivity.is_none() && optics.ior.is_none() {
                optics.reflectivity = 1.0;
            }
            optics.ior = Some(n);
        }
        if let Some(w) = args.reflectivity {
            optics.reflectivity = w;
        }
        if let Some((alpha_t, alpha_b)) = args.anisotropy {
            let has_uv = o.mesh.texcoords.len() == o.mesh.positions.len();
            let tangent = match args.tangent {
                Some(TangentArg::Texcoords) => TangentSource::FromTexcoords,
                Some(TangentArg::Radial) => TangentSource::Radial,
                Some(TangentArg::Direction(d)) => TangentSource::Direction(d.as_dvec3()),
                None if has_uv => TangentSource::FromTexcoords,
                None => TangentSource::Radial,
            };
            optics.anisotropy = Some(Anisotropy {
                alpha_t,
                alpha_b,
                tangent,
            });
        } else if args.tangent.is_some() {
            bail!("--tangent applies to --anisotropy");
        }
        o.optics = Some(optics);
    }
    Ok(())
}

/// Applies the command line's camera, light, material and state options to a scene.
/// `bare` is true for a bare mesh, whose camera was framed automatically (so orbit
/// options re-frame it).
fn apply_overrides(scene: &mut Scene, args: &RenderArgs, bare: bool) -> Result<()> {
    if let Some((w, h)) = args.size {
        scene.width = w;
        scene.height = h;
    }
    if let Some(s) = args.shading {
        for o in &mut scene.objects {
            o.shading = shading_of(s);
        }
    }
    if let Some(s) = args.specular {
        scene.specular = match s {
            SpecularArg::Blinn => Specular::BlinnPhong,
            SpecularArg::Phong => Specular::Phong,
        };
    }
    if !bare && (args.azimuth.is_some() || args.elevation.is_some() || args.distance.is_some()) {
        let (center, radius) =
            autoframe::bounding_sphere(&scene.objects).unwrap_or((DVec3::ZERO, 1.0));
        let fov = args.fov.unwrap_or(35.0);
        let orbit = Orbit {
            azimuth_deg: args.azimuth.unwrap_or(35.0),
            elevation_deg: args.elevation.unwrap_or(25.0),
            distance: args.distance,
        };
        scene.camera = autoframe::orbit_camera(
            center,
            radius,
            &orbit,
            fov,
            scene.width as f64 / scene.height as f64,
        );
    }
    if args.eye.is_some() || args.center.is_some() || args.up.is_some() {
        if let Some(e) = args.eye {
            scene.camera.eye = e.as_dvec3();
        }
        if let Some(c) = args.center {
            scene.camera.center = c.as_dvec3();
        }
        if let Some(u) = args.up {
            scene.camera.up = u.as_dvec3();
        }
        let f = scene.camera.center - scene.camera.eye;
        if f.length() == 0.0 {
            bail!("--eye and --center must differ");
        }
        if f.normalize()
            .cross(scene.camera.up.normalize_or_zero())
            .length()
            < 1e-9
        {
            bail!("--up must not be parallel to the view direction");
        }
        // keep the whole scene between near and far
        if let (Some((c, r)), Projection::Perspective { fovy_deg, .. }) = (
            autoframe::bounding_sphere(&scene.objects),
            scene.camera.projection,
        ) {
            let d = (c - scene.camera.eye).length();
            scene.camera.projection = Projection::Perspective {
                fovy_deg,
                near: (d - r * 1.5).max(d.max(r) * 1e-3),
                far: d + r * 1.5,
            };
        }
    }
    if let Some(fov) = args.fov {
        if !(fov > 0.0 && fov < 180.0) {
            bail!("--fov must be in (0, 180), got {fov}");
        }
        if let Projection::Perspective { near, far, .. } = scene.camera.projection {
            scene.camera.projection = Projection::Perspective {
                fovy_deg: fov,
                near,
                far,
            };
        }
    }
    if !args.lights.is_empty() {
        scene.lights = args.lights.clone();
    }
    let named = match &args.material {
        Some(name) => Some(polyshade::materials::preset(name).ok_or_else(|| {
            anyhow!(
                "unknown material '{name}' (known: {})",
                polyshade::materials::preset_names().join(", ")
            )
        })?),
        None => None,
    };
    let any_field = args.ambient.is_some()
        || args.diffuse.is_some()
        || args.specular_color.is_some()
        || args.emission.is_some()
        || args.shininess.is_some();
    if named.is_some() || any_field {
        for o in &mut scene.objects {
            let mut m = named.unwrap_or(o.material);
            if let Some(c) = args.ambient {
                m.ambient = c;
            }
            if let Some(c) = args.diffuse {
                m.diffuse = c;
            }
            if let Some(c) = args.specular_color {
                m.specular = c;
            }
            if let Some(c) = args.emission {
                m.emission = c;
            }
            if let Some(s) = args.shininess {
                m.shininess = s;
            }
            o.material = m;
            o.back_material = m;
        }
    }
    if let Some(bg) = args.background {
        scene.clear_color = bg;
    }
    if args.two_sided {
        scene.light_model.two_side = true;
    }
    if args.local_viewer {
        scene.light_model.local_viewer = true;
    }
    if let Some(c) = args.cull {
        for o in &mut scene.objects {
            o.cull = match c {
                CullArg::None => Cull::None,
                CullArg::Back => Cull::Back,
                CullArg::Front => Cull::Front,
            };
        }
    }
    apply_optics(scene, args)
}

fn bench_command(args: BenchArgs) -> Result<()> {
    let (case, mesh) = load_case_file(&args.case).map_err(|e| anyhow!("{e}"))?;
    let triangles = mesh.triangle_count();
    let scene = case.scene(Arc::new(mesh));
    let opts = RenderOptions {
        scalar_only: args.scalar,
        max_lanes: args.lanes.map(|n| n as usize),
        ..options(args.threads)
    };
    let mut times = Vec::with_capacity(args.frames as usize);
    let mut stages = Vec::with_capacity(args.frames as usize);
    let mut pixels = 0;
    // one renderer for all frames, as a GL context keeps its buffers
    let mut renderer = polyshade::render::Renderer::new();
    for i in 0..args.frames + 2 {
        let t = Instant::now();
        let stats = renderer.render(&scene, &opts)?;
        let ms = t.elapsed().as_secs_f64() * 1e3;
        pixels = stats.pixels_shaded;
        if i >= 2 {
            times.push(ms);
            stages.push(renderer.stage_times());
        }
    }
    let n = times.len();
    let median = |mut v: Vec<f64>| {
        v.sort_by(|a, b| a.total_cmp(b));
        if n % 2 == 1 {
            v[n / 2]
        } else {
            (v[n / 2 - 1] + v[n / 2]) / 2.0
        }
    };
    let stage_ms = |f: fn(&polyshade::render::StageTimes) -> std::time::Duration| {
        median(stages.iter().map(|s| f(s).as_secs_f64() * 1e3).collect())
    };
    let min = times.iter().copied().fold(f64::INFINITY, f64::min);
    let median_ms = median(times);
    println!("case: {}", case.name);
    println!("frames: {}", n);
    println!("median_ms: {median_ms:.2}");
    println!("min_ms: {min:.2}");
    println!("triangles: {triangles}");
    println!("pixels_shaded: {pixels}");
    println!("threads: {}", opts.effective_threads());
    // the median of each stage on its own (they need not sum to median_ms)
    println!("clear_ms: {:.2}", stage_ms(|s| s.clear));
    println!("vertex_ms: {:.2}", stage_ms(|s| s.vertex));
    println!("primitive_ms: {:.2}", stage_ms(|s| s.primitive));
    println!("raster_ms: {:.2}", stage_ms(|s| s.raster));
    Ok(())
}

fn compare_command(args: CompareArgs) -> Result<ExitCode> {
    use polyshade::compare::{compare, Bars};
    let read = |p: &Path| -> Result<polyshade::Image> {
        let bytes = std::fs::read(p).with_context(|| format!("cannot read {}", p.display()))?;
        polyshade::Image::from_png(&bytes).map_err(|e| anyhow!("{}: {e}", p.display()))
    };
    let (expected, got) = match (read(&args.expected), read(&args.rendered)) {
        (Ok(a), Ok(b)) => (a, b),
        (Err(e), _) | (_, Err(e)) => {
            eprintln!("polyshade: error: {e:#}");
            return Ok(ExitCode::from(2));
        }
    };
    let cmp = match compare(&expected, &got) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("polyshade: error: {e}");
            return Ok(ExitCode::from(2));
        }
    };
    let m = cmp.metrics;
    println!(
        "coverage_mismatch: {} ({:.6})",
        m.coverage_mismatch, m.coverage_mismatch_fraction
    );
    println!("interior: {}", m.interior);
    println!("max_diff: {}", m.max_diff);
    println!("p999_diff: {}", m.p999_diff);
    println!("mean_diff: {:.6}", m.mean_diff);
    println!("within1: {:.6}", m.within1);
    if let Some(d) = &args.diff {
        let png = cmp.diff_image(&expected, args.amplify).to_png()?;
        cli::output::write_atomic(d, &png)
            .with_context(|| format!("cannot write {}", d.display()))?;
    }
    let bars = Bars {
        max_diff: args.max_diff,
        min_within1: args.min_within1,
        max_coverage: args.max_coverage,
    };
    let pass = m.passes(&bars);
    println!("result: {}", if pass { "pass" } else { "FAIL" });
    Ok(ExitCode::from(if pass { 0 } else { 1 }))
}

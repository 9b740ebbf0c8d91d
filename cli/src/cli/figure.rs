//! `polyshade figure KIND [INPUT] -o OUT.png`: the lecture's figures. The input and
//! the render options resolve into a scene exactly as `polyshade render` resolves
//! them (so each panel is the image `render` gives for that state); with no input,
//! the figure's own scene (`polyshade::figure::defaults`). The library makes the
//! figure; this file writes the sheet and, with `--panels DIR`, each panel as
//! `DIR/NAME.png`.

use super::args::{parse_shininess, RenderArgs};
use anyhow::{anyhow, bail, Context, Result};
use clap::{Args, ValueEnum};
use polyshade::autoframe::Orbit;
use polyshade::figure::{self, sheet, Figure, Renders};
use polyshade::generate::Generator;
use polyshade::scene::Scene;
use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

/// The figures there are.
#[derive(Copy, Clone, Debug, PartialEq, Eq, ValueEnum)]
pub enum FigureKind {
    /// Ambient, diffuse, specular and their sum, the GL equation term by term.
    Terms,
    /// Flat, GL_FLAT, Gouraud and Phong shading of one mesh (`--diff`: heat maps
    /// against Phong).
    Shading,
    /// Phong against Blinn-Phong for several exponents (`--exponents`), and
    /// Blinn-Phong at 4 alpha.
    Specular,
    /// Flat, Gouraud and Phong at five levels of tessellation.
    Tessellation,
    /// A render with its triangle edges drawn over it.
    Wireframe,
    /// Face normals, vertex normals, and vertices split at a crease angle.
    Normals,
    /// An animation of a light (or the camera, `--orbit`) circling a coarse sphere,
    /// Gouraud beside Phong: a GIF (`-o NAME.gif`) or an animated PNG (`-o NAME.png`).
    Highlight,
    /// Plot: a Snell diagram and the Fresnel reflectances, both directions through
    /// the interface (`--ior-from N1 --ior N2`).
    Refraction,
    /// Plot: polar BRDF lobes in the plane of incidence (`--incidence`,
    /// `--exponents`, `--roughness`) over a row of lit spheres.
    Lobes,
    /// Plot: Mach bands, a Gouraud-shaded strip of flat and ramp bands and, along a
    /// scanline, its intensity, slope and perceived brightness (`--facets`,
    /// `--kernel-width`, `--light`).
    Mach,
}

#[derive(Args, Debug)]
pub struct FigureArgs {
    /// Which figure.
    #[arg(value_enum)]
    pub kind: FigureKind,
    #[command(flatten)]
    pub render: RenderArgs,
    /// Also write each panel as DIR/NAME.png, named after its label.
    #[arg(long, value_name = "DIR")]
    pub panels: Option<PathBuf>,
    /// shading: add a row of heat maps of each mode's difference from Phong.
    #[arg(long)]
    pub diff: bool,
    /// specular: the exponents of the columns, comma-separated, each in [0, 128]
    /// (default 1,5,20,100).
    #[arg(long, value_delimiter = ',', value_parser = parse_shininess)]
    pub exponents: Vec<f32>,
    /// highlight: frames of the animation (default 48).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1000))]
    pub frames: Option<u32>,
    /// highlight: frames per second (default 12).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=50))]
    pub fps: Option<u32>,
    /// highlight: what circles the view direction, the key light or the camera
    /// (default light).
    #[arg(long, value_enum, value_name = "WHAT")]
    pub orbit: Option<OrbitArg>,
    /// Print the figure's measurements on standard output.
    #[arg(long)]
    pub report: bool,
    /// Plots: also write the data behind the plot to FILE as CSV.
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
    /// refraction: the refractive index of the medium the light starts in
    /// (default 1, air; `--ior` is the other medium's, default 1.5).
    #[arg(long, value_name = "N1", value_parser = super::args::parse_ior)]
    pub ior_from: Option<f32>,
    /// lobes: the light's angle from the normal in degrees, in [0, 89] (default 45).
    #[arg(long, value_name = "DEG", allow_hyphen_values = true)]
    pub incidence: Option<f64>,
    /// lobes: Ward's roughness along the tangent and the bitangent, each in (0, 1]
    /// (default 0.15,0.5).
    #[arg(long, value_name = "AX,AY", value_parser = super::args::parse_anisotropy)]
    pub roughness: Option<(f32, f32)>,
    /// mach: the number of bands of the strip, 2 to 40 (default 7).
    #[arg(long, value_name = "N")]
    pub facets: Option<u32>,
    /// mach: the lateral-inhibition kernel's surround width (sigma) in pixels, in
    /// [2, 100] (default 16; the centre is a quarter of it).
    #[arg(long, value_name = "PX")]
    pub kernel_width: Option<f64>,
}

/// What circles in the highlight animation.
#[derive(Copy, Clone, Debug, PartialEq, Eq, ValueEnum)]
pub enum OrbitArg {
    /// The key light circles; the camera stays.
    Light,
    /// The camera circles the object; the lights stay.
    Camera,
}

impl FigureKind {
    /// Whether the kind is a plot (`super::plot`) rather than a sheet of renders.
    pub fn is_plot(self) -> bool {
        matches!(
            self,
            FigureKind::Refraction | FigureKind::Lobes | FigureKind::Mach
        )
    }

    pub fn name(self) -> &'static str {
        match self {
            FigureKind::Terms => "terms",
            FigureKind::Shading => "shading",
            FigureKind::Specular => "specular",
            FigureKind::Tessellation => "tessellation",
            FigureKind::Wireframe => "wireframe",
            FigureKind::Normals => "normals",
            FigureKind::Highlight => "highlight",
            FigureKind::Refraction => "refraction",
            FigureKind::Lobes => "lobes",
            FigureKind::Mach => "mach",
        }
    }

    /// The panel size when `--size` is not given.
    fn panel_size(self) -> (u32, u32) {
        match self {
            FigureKind::Terms | FigureKind::Shading | FigureKind::Normals => (320, 320),
            FigureKind::Wireframe => (480, 360),
            FigureKind::Specular => (256, 256),
            FigureKind::Tessellation
            | FigureKind::Highlight
            | FigureKind::Refraction
            | FigureKind::Lobes
            | FigureKind::Mach => (240, 240),
        }
    }

    /// The mesh of the default scene: a uv sphere, smooth where the figure is
    /// about the lighting, coarse where it is about the mesh; a torus for the
    /// wireframe (edges hidden behind itself); a cube for the normals (sharp edges).
    fn default_mesh(self) -> Generator {
        let sphere = |slices, stacks| Generator::UvSphere {
            slices,
            stacks,
            faceted: false,
        };
        match self {
            FigureKind::Terms | FigureKind::Specular => sphere(64, 32),
            FigureKind::Shading => sphere(12, 6),
            FigureKind::Tessellation
            | FigureKind::Refraction
            | FigureKind::Lobes
            | FigureKind::Mach => sphere(6, 3),
            FigureKind::Wireframe => Generator::Torus {
                major_radius: 1.0,
                minor_radius: 0.4,
                major_segments: 32,
                minor_segments: 14,
                faceted: false,
            },
            FigureKind::Normals => Generator::Cube { divisions: 1 },
            FigureKind::Highlight => {
                sphere(figure::highlight::SPHERE.0, figure::highlight::SPHERE.1)
            }
        }
    }
}

/// A usage error: the message and exit status 2.
fn usage(message: &str) -> ExitCode {
    eprintln!("polyshade: error: {message}");
    ExitCode::from(2)
}

pub fn run(args: FigureArgs) -> Result<ExitCode> {
    let kind = args.kind;
    if kind.is_plot() {
        return super::plot::run(kind, &args);
    }
    if args.diff && kind != FigureKind::Shading {
        return Ok(usage("--diff applies to the shading figure"));
    }
    if !args.exponents.is_empty() && kind != FigureKind::Specular {
        return Ok(usage("--exponents applies to the specular figure"));
    }
    if (args.frames.is_some() || args.fps.is_some() || args.orbit.is_some())
        && kind != FigureKind::Highlight
    {
        return Ok(usage(
            "--frames, --fps and --orbit apply to the highlight animation",
        ));
    }
    let Some(output) = args.render.output.clone() else {
        return Ok(usage("-o/--output is required: the figure's image"));
    };
    let extension = |name: &str| {
        output
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case(name))
    };
    let (is_gif, is_png) = (extension("gif"), extension("png"));
    if kind == FigureKind::Highlight && !is_gif && !is_png {
        return Ok(usage(
            "the highlight figure is an animation: give -o NAME.gif or -o NAME.png (APNG)",
        ));
    }
    if kind != FigureKind::Highlight && is_gif {
        return Ok(usage(
            "only the highlight figure is an animation (GIF); the others write PNG",
        ));
    }
    if args.render.list_materials {
        return Ok(usage("--list-materials applies to render"));
    }
    let started = Instant::now();
    let mut r = args.render;
    let (scene, default_aa) = base_scene(kind, &mut r)?;
    let renders = Renders {
        aa: r.aa.unwrap_or(default_aa),
        options: super::options(r.threads),
    };
    let default_input = r.input.is_none();
    if kind == FigureKind::Highlight {
        let motion = match args.orbit {
            Some(OrbitArg::Camera) => figure::highlight::Motion::Camera,
            Some(OrbitArg::Light) | None => figure::highlight::Motion::Light,
        };
        return highlight(
            &args.panels,
            args.frames,
            args.fps,
            motion,
            args.report,
            &scene,
            &renders,
            &output,
            started,
        );
    }
    let (made, report) = make(
        kind,
        &scene,
        &renders,
        &args.exponents,
        args.diff,
        r.crease,
        default_input,
    )?;
    let sheet_png = sheet::compose(&made, &sheet::Style::default()).to_png()?;
    let mut panels = Vec::new();
    if args.panels.is_some() {
        for p in made.panels() {
            panels.push((format!("{}.png", p.name), p.image.to_png()?));
        }
    }
    if let Some(dir) = &args.panels {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
        for (name, png) in &panels {
            let path = dir.join(name);
            super::output::write_atomic(&path, png)
                .with_context(|| format!("cannot write {}", path.display()))?;
        }
    }
    super::output::write_atomic(&output, &sheet_png)
        .with_context(|| format!("cannot write {}", output.display()))?;
    if args.report {
        super::print_out(&report)?;
    }
    if std::io::stderr().is_terminal() {
        eprintln!(
            "polyshade: figure {} ({} panels, aa {}) in {:.0} ms -> {}",
            kind.name(),
            made.panels().count(),
            renders.aa,
            started.elapsed().as_secs_f64() * 1e3,
            output.display()
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// The highlight animation: frames in parallel with a progress bar on a terminal,
/// one GIF or (for `-o NAME.png`) one animated PNG.
#[allow(clippy::too_many_arguments)]
fn highlight(
    panels_dir: &Option<PathBuf>,
    frames: Option<u32>,
    fps: Option<u32>,
    motion: figure::highlight::Motion,
    report: bool,
    scene: &Scene,
    renders: &Renders,
    output: &std::path::Path,
    started: Instant,
) -> Result<ExitCode> {
    use figure::highlight;
    let frames = frames.unwrap_or(highlight::FRAMES);
    let bar = if std::io::stderr().is_terminal() {
        indicatif::ProgressBar::new(frames as u64)
    } else {
        indicatif::ProgressBar::hidden()
    };
    let tick = || bar.inc(1);
    let animation =
        highlight::animate(scene, renders, frames, motion, &tick).map_err(|e| anyhow!("{e}"))?;
    bar.finish_and_clear();
    let fps = fps.unwrap_or(highlight::FPS);
    let is_png = output
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("png"));
    let format = if is_png {
        highlight::Format::Apng
    } else {
        highlight::Format::Gif
    };
    let bytes =
        highlight::encode(&animation.frames, fps, format, renders).map_err(|e| anyhow!("{e}"))?;
    if let Some(dir) = panels_dir {
        let pngs = animation
            .panels
            .iter()
            .map(|p| Ok((format!("{}.png", p.name), p.image.to_png()?)))
            .collect::<Result<Vec<_>>>()?;
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
        for (name, png) in &pngs {
            let path = dir.join(name);
            super::output::write_atomic(&path, png)
                .with_context(|| format!("cannot write {}", path.display()))?;
        }
    }
    super::output::write_atomic(output, &bytes)
        .with_context(|| format!("cannot write {}", output.display()))?;
    if report {
        super::print_out(&highlight::format_report(&animation.path))?;
    }
    if std::io::stderr().is_terminal() {
        eprintln!(
            "polyshade: figure highlight ({frames} frames, aa {}) in {:.0} ms -> {}",
            renders.aa,
            started.elapsed().as_secs_f64() * 1e3,
            output.display()
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// The figure and its report's text.
fn make(
    kind: FigureKind,
    scene: &Scene,
    renders: &Renders,
    exponents: &[f32],
    diff: bool,
    crease: f32,
    default_input: bool,
) -> Result<(Figure, String)> {
    let err = |e: figure::FigureError| anyhow!("{e}");
    Ok(match kind {
        FigureKind::Terms => (
            figure::terms::figure(scene, renders).map_err(err)?,
            String::new(),
        ),
        FigureKind::Shading => {
            let f = figure::shading::figure(scene, renders, diff).map_err(err)?;
            let report = figure::shading::format_report(&f);
            (f, report)
        }
        FigureKind::Specular => {
            let exponents = if exponents.is_empty() {
                &figure::specular::EXPONENTS[..]
            } else {
                exponents
            };
            (
                figure::specular::figure(scene, renders, exponents).map_err(err)?,
                String::new(),
            )
        }
        FigureKind::Refraction | FigureKind::Lobes | FigureKind::Mach => {
            unreachable!("plots are drawn by cli::plot")
        }
        FigureKind::Tessellation => {
            let levels = if default_input {
                figure::tessellation::sphere_levels().map_err(err)?
            } else {
                figure::tessellation::subdivided_levels(scene, 2)
            };
            let (f, report) = figure::tessellation::figure(scene, renders, &levels).map_err(err)?;
            (f, figure::tessellation::format_report(&report))
        }
        FigureKind::Wireframe => (
            figure::wireframe::figure(scene, renders).map_err(err)?,
            String::new(),
        ),
        FigureKind::Highlight => bail!("the highlight figure is an animation"),
        FigureKind::Normals => (
            figure::normals::figure(scene, renders, crease).map_err(err)?,
            String::new(),
        ),
    })
}

/// The scene every panel varies, and the default supersampling, as `render`
/// resolves INPUT and the options (cases, scene files and meshes), or the figure's
/// own sphere when there is no input.
fn base_scene(kind: FigureKind, r: &mut RenderArgs) -> Result<(Scene, u32)> {
    use super::inputs::{self, Input};
    const DEFAULT_AA: u32 = 2;
    let input = inputs::input_kind(r.input.as_deref())?;
    if !matches!(input, Input::Case(_)) && r.size.is_none() {
        r.size = Some(kind.panel_size());
    }
    Ok(match input {
        Input::Builtin => {
            let (w, h) = r.size.unwrap_or(kind.panel_size());
            let mesh =
                polyshade::generate::generate(&kind.default_mesh()).map_err(|e| anyhow!("{e}"))?;
            let orbit = Orbit {
                azimuth_deg: r.azimuth.unwrap_or(35.0),
                elevation_deg: r.elevation.unwrap_or(25.0),
                distance: r.distance,
            };
            let mut scene = figure::defaults::scene_of(mesh, w, h, &orbit, r.fov.unwrap_or(35.0));
            if let Some(s) = r.shading {
                for o in &mut scene.objects {
                    o.shading = super::overrides::shading_of(s);
                }
            }
            super::overrides::apply_overrides(&mut scene, r, true)?;
            (scene, DEFAULT_AA)
        }
        Input::Case(path) => {
            let (case, mesh) =
                polyshade::case::load_case_file(&path).map_err(|e| anyhow!("{e}"))?;
            (inputs::case_scene(&case, mesh, r)?, 1)
        }
        Input::SceneFile(path) => {
            let (mut scene, _) = inputs::scene_file_scene(&path, r)?;
            super::overrides::apply_overrides(&mut scene, r, false)?;
            (scene, DEFAULT_AA)
        }
        Input::Mesh(path) => (inputs::mesh_scene(&path, r)?, DEFAULT_AA),
        Input::Shape(g, spec) => (inputs::shape_scene(&g, &spec, r)?, DEFAULT_AA),
    })
}

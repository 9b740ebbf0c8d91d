//! Command-line arguments (clap derive) and the small value parsers they use.

use clap::{Args, Parser, Subcommand, ValueEnum};
use glam::{Vec3, Vec4};
use polyshade::gl_state;
use std::path::PathBuf;

#[derive(Parser, Debug)]
#[command(
    name = "polyshade",
    version,
    about = "Render polygon meshes under the classic local illumination model, as OpenGL's fixed-function pipeline lights them, on the CPU.",
    after_help = "Examples:\n  polyshade render -o scene.png                 the built-in scene\n  polyshade render bunny.obj -o bunny.png --shading phong\n  polyshade render case.json -o out.png         a conformance case, exactly as GL\n  polyshade bench case.json --frames 20"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Render a mesh, a generated shape, a scene file (.toml), a conformance case
    /// (.json) or, with no input, the built-in scene, to an image.
    ///
    /// Exit status 0 on success, 1 when the work failed, 2 for a usage error.
    Render(Box<RenderCommand>),
    /// Time the rendering of a conformance case (mesh loaded once, frames rendered
    /// into memory).
    Bench(BenchArgs),
    /// Compare a rendered PNG with an expected one using the conformance metrics.
    Compare(CompareArgs),
    /// The lecture's figures: labelled sheets of renders (terms, shading,
    /// specular, tessellation).
    Figure(Box<super::figure::FigureArgs>),
    /// A desktop thumbnail (freedesktop thumbnailer conventions): a square PNG of
    /// SIZE pixels, transparent background, the mesh framed and lit; the command
    /// that polyshade.thumbnailer runs.
    Thumbnail(super::thumbnail::ThumbnailArgs),
    /// Explore the illumination model live in a window: INPUT and the options are
    /// those of `render` (the first frame is the image `render` gives), then keys
    /// change the shading, the terms, the material and the lights (`?` lists them).
    ///
    /// Exit status 0 when the window is closed (or q/Esc), 1 when the work failed,
    /// 2 for a usage error.
    View(Box<super::view::ViewArgs>),
    /// Numerical checks of the BRDF models.
    Brdf {
        #[command(subcommand)]
        command: BrdfCommand,
    },
}

#[derive(Subcommand, Debug)]
pub enum BrdfCommand {
    /// Print reciprocity, positivity, albedo, isotropy and superposition per model.
    Check {
        /// Monte Carlo samples per estimate.
        #[arg(long, default_value_t = 20000)]
        samples: usize,
        /// Seed of the random numbers.
        #[arg(long, default_value_t = 1)]
        seed: u64,
    },
}

#[derive(Copy, Clone, Debug, PartialEq, Eq, ValueEnum)]
pub enum ShadingArg {
    /// One color per polygon from its face normal.
    Flat,
    /// GL_FLAT: the color lit at the provoking (last) vertex.
    FlatGl,
    /// Lighting at the vertices, colors interpolated.
    Gouraud,
    /// Normals interpolated, lighting per pixel.
    Phong,
}

#[derive(Copy, Clone, Debug, PartialEq, Eq, ValueEnum)]
pub enum SpecularArg {
    /// Blinn-Phong (n.h)^s, as OpenGL.
    Blinn,
    /// Phong (r.v)^s, the lecture's form.
    Phong,
}

#[derive(Copy, Clone, Debug, PartialEq, Eq, ValueEnum)]
pub enum CullArg {
    None,
    Back,
    Front,
}

#[derive(Copy, Clone, Debug, PartialEq, Eq, ValueEnum)]
pub enum NormalsArg {
    /// Normalized sum of the unit face normals (the lecture's formula).
    Uniform,
    /// Faces weighted by area.
    Area,
    /// Faces weighted by the corner angle.
    Angle,
    /// Keep the file's normals when it has them (default), else uniform.
    File,
}

/// `polyshade render`: the render options that every command taking an input
/// shares, and the options only a batch of inputs has.
#[derive(Args, Debug)]
pub struct RenderCommand {
    #[command(flatten)]
    pub render: RenderArgs,
    #[command(flatten)]
    pub batch: BatchArgs,
}

/// The options of `render` with many inputs (not of `figure`, `view` or
/// `thumbnail`, whose own flags would clash with them: `figure --report` prints).
#[derive(Args, Debug, Default)]
pub struct BatchArgs {
    /// Inputs rendered at once in a batch [default: one per core, the fastest for
    /// small meshes on a 2-core machine]; the cores are split between them.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=256), value_name = "N")]
    pub jobs: Option<u32>,
    /// Render only the K-th of N shards of the inputs (K in 0..N), chosen by a hash
    /// of each input's path (FNV-1a of the path as given, or relative to the
    /// directory argument it was found in): the same inputs whatever their order.
    #[arg(long, value_parser = parse_shard, value_name = "K/N")]
    pub shard: Option<(u64, u64)>,
    /// Write one JSON line per input here (path, output, status, message, ms,
    /// triangles), as each finishes.
    #[arg(long, value_name = "FILE")]
    pub report: Option<PathBuf>,
    /// Skip an input whose output exists and is newer than it (a rerun resumes).
    #[arg(long)]
    pub skip_existing: bool,
}

#[derive(Args, Debug)]
pub struct RenderArgs {
    /// A mesh (.obj, .ply, .stl, .gltf, .glb), a scene (.toml), a case (.json), a
    /// generated shape (uv_sphere[:SxT], icosphere[:N], torus[:MxN][:R,r], cube[:N],
    /// open_box[:N], plane_grid[:N], each with `:faceted` where it has facets; see
    /// --list-shapes; a file of that name wins); none renders the built-in scene.
    pub input: Option<PathBuf>,
    /// More inputs: with several inputs, a directory (its mesh files, recursively) or
    /// `-` (paths on standard input, one a line), `-o` is a template naming each
    /// output (see --help of -o and docs/batch.md).
    #[arg(value_name = "INPUT")]
    pub more_inputs: Vec<PathBuf>,
    /// The image to write, in the format its extension names: .png, .jpg/.jpeg,
    /// .bmp, .tga, .ppm/.pnm (other extensions are refused; a device or FIFO
    /// without one gets PNG); `-` writes a PNG to standard output. Regular files
    /// are replaced atomically, symlinks followed, devices and FIFOs written
    /// through. Required unless a listing flag is given.
    /// With several inputs (or a directory, or `-`) a template: {stem} {name} {ext}
    /// {dir} {index} are each input's file stem, file name, extension, directory
    /// (relative to the directory argument it was found in) and position in the
    /// input list, e.g. `-o thumbs/{dir}/{stem}.png`.
    #[arg(short, long, value_name = "OUT")]
    pub output: Option<PathBuf>,
    /// Image size, WxH, each side 1..16384 [default: 1024x768 for meshes and
    /// shapes, 1280x720 for the built-in scene; the file's for scenes and cases,
    /// where only scenes accept it].
    #[arg(long, value_parser = parse_size, value_name = "WxH")]
    pub size: Option<(u32, u32)>,
    /// Shading mode [default: phong for meshes and shapes; each object's own in
    /// scene files and the built-in scene, where this overrides every object's].
    #[arg(long, value_enum)]
    pub shading: Option<ShadingArg>,
    /// Specular lobe [default: blinn, or the scene file's].
    #[arg(long, value_enum)]
    pub specular: Option<SpecularArg>,
    /// Camera position, x,y,z (with --center and --up) [default: framed on the
    /// bounding sphere for meshes, the file's camera for scenes].
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
    pub eye: Option<Vec3>,
    /// Point the camera looks at, x,y,z [default: the bounding sphere's center, or
    /// the file's].
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
    pub center: Option<Vec3>,
    /// Camera up direction, x,y,z [default: 0,1,0, or the file's].
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
    pub up: Option<Vec3>,
    /// Orbit camera: degrees about +y from +z (default 35).
    #[arg(long, allow_hyphen_values = true)]
    pub azimuth: Option<f64>,
    /// Orbit camera: degrees above the horizon (default 25).
    #[arg(long, allow_hyphen_values = true)]
    pub elevation: Option<f64>,
    /// Orbit camera: distance from the center, > 0 (default: fit the bounding
    /// sphere).
    #[arg(long, value_parser = parse_distance)]
    pub distance: Option<f64>,
    /// Vertical field of view in degrees, in (0, 180) [default: 35 for meshes, or
    /// the scene's].
    #[arg(long, value_parser = parse_fov, value_name = "DEG")]
    pub fov: Option<f64>,
    /// A light, repeatable, replacing the default lights: dir:X,Y,Z | point:X,Y,Z |
    /// spot:X,Y,Z:DX,DY,DZ:CUTOFF, then optionally :R,G,B (diffuse and specular
    /// color) and :key=value fields: att=C,L,Q, exp=E (spot exponent), ambient=R,G,B,
    /// specular=R,G,B, space=world|eye|sphere. X,Y,Z are world coordinates; in eye
    /// space they follow the camera (dir:0,0,1:space=eye is a headlight); in sphere
    /// space, or written @X,Y,Z, they are in bounding radii from the bounding
    /// sphere's center (attenuation distances too), so one light fits every mesh
    /// [default: a warm key and a cool fill light for meshes and shapes, the file's
    /// lights for scenes].
    #[arg(long = "light", value_parser = super::lights::parse_light, allow_hyphen_values = true, value_name = "KIND:...")]
    pub lights: Vec<super::lights::LightSpec>,
    /// A named material preset, any case (see --list-materials) [default: a neutral
    /// gray for meshes, the file's materials where it has them].
    #[arg(long, value_name = "NAME")]
    pub material: Option<String>,
    /// Material ambient reflectance, R,G,B.
    #[arg(long, value_parser = parse_color)]
    pub ambient: Option<Vec4>,
    /// Material diffuse reflectance, R,G,B[,A].
    #[arg(long, value_parser = parse_color)]
    pub diffuse: Option<Vec4>,
    /// Material specular reflectance, R,G,B.
    #[arg(long = "specular-color", value_parser = parse_color)]
    pub specular_color: Option<Vec4>,
    /// Material emission, R,G,B.
    #[arg(long, value_parser = parse_color)]
    pub emission: Option<Vec4>,
    /// Material shininess, 0..128.
    #[arg(long, value_parser = parse_shininess)]
    pub shininess: Option<f32>,
    /// Background color R,G,B[,A] [default: transparent black]. With an opaque
    /// background the image is opaque.
    #[arg(long, value_parser = parse_color, value_name = "R,G,B[,A]")]
    pub background: Option<Vec4>,
    /// Keep the materials' alpha (diffuse alpha) in the image even on an opaque
    /// background.
    #[arg(long)]
    pub keep_alpha: bool,
    /// Light back faces with the negated normal (GL_LIGHT_MODEL_TWO_SIDE); the
    /// default for meshes and shapes, off for scene files and the built-in scene
    /// unless given.
    #[arg(long, conflicts_with = "one_sided")]
    pub two_sided: bool,
    /// Light only front faces for a mesh or shape (back faces get the front's
    /// lighting, usually dark, as GL's default).
    #[arg(long)]
    pub one_sided: bool,
    /// Use the true view direction for specular (GL_LIGHT_MODEL_LOCAL_VIEWER).
    #[arg(long)]
    pub local_viewer: bool,
    /// Face culling [default: none for meshes, the file's otherwise].
    #[arg(long, value_enum)]
    pub cull: Option<CullArg>,
    /// How to compute vertex normals [default: the file's normals where it has
    /// them, else uniform].
    #[arg(long, value_enum, default_value_t = NormalsArg::File)]
    pub normals: NormalsArg,
    /// Crease angle in degrees for computed normals: faces meeting at a sharper edge
    /// get their own normals there (0 to 180; 180 smooths everything).
    #[arg(long, value_name = "DEG", value_parser = parse_crease,
          default_value_t = polyshade::mesh::DEFAULT_CREASE_DEG)]
    pub crease: f32,
    /// Ignore a mesh's vertex colors (by default they replace the material's ambient
    /// and diffuse, as glColorMaterial(GL_FRONT_AND_BACK, GL_AMBIENT_AND_DIFFUSE)).
    #[arg(long)]
    pub no_vertex_colors: bool,
    /// Anti-aliasing: supersampling factor per axis, 1..8 [default: 2 for meshes,
    /// shapes, scenes and the built-in scene, 1 for conformance cases]. Where the
    /// samples would pass the size limits (16384 a side, 2^28 in all) the default is
    /// lowered with a warning and a given value is refused.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=8))]
    pub aa: Option<u32>,
    /// Worker threads (default: one per core).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=256))]
    pub threads: Option<u32>,
    /// Refuse a mesh file with more triangles than this, before reading it whole
    /// where its header or a streamed count shows it (0: no limit).
    #[arg(long, value_name = "N", default_value_t = DEFAULT_MAX_TRIANGLES)]
    pub max_triangles: u64,
    /// Print the material presets and exit (no -o needed).
    #[arg(long)]
    pub list_materials: bool,
    /// Print the generated shapes and their syntax and exit (no -o needed).
    #[arg(long)]
    pub list_shapes: bool,
    /// What reflections and refractions see, also drawn as the background:
    /// `gradient`, `checker` (scaled to the bounding sphere), or an equirectangular
    /// PNG (beyond OpenGL) [default: none, or the file's].
    #[arg(long, value_name = "gradient|checker|PATH.png")]
    pub environment: Option<String>,
    /// Mirror-reflection weight in [0, 1] of every object: color = (1 - W) local + W
    /// environment (beyond OpenGL; per pixel under phong) [default: 0, or the
    /// file's].
    #[arg(long, value_name = "W", value_parser = parse_unit)]
    pub reflectivity: Option<f32>,
    /// Refractive index of every object: Fresnel-weighted reflection and refraction
    /// of the environment (reflectivity defaults to 1 with it). `figure refraction`
    /// also takes N1,N2: the medium the light starts in, then the other.
    #[arg(long, value_name = "N|N1,N2", value_parser = parse_ior_arg)]
    pub ior: Option<IorArg>,
    /// Anisotropic (Ward) highlights with roughness AT along the tangent and AB
    /// across it, each in (0, 1].
    #[arg(long, value_name = "AT,AB", value_parser = parse_anisotropy)]
    pub anisotropy: Option<(f32, f32)>,
    /// The tangent of --anisotropy: `texcoords`, `radial` (circles about the object's
    /// y axis) or a direction X,Y,Z; default texcoords when the mesh has texture
    /// coordinates, else radial.
    #[arg(long, value_name = "texcoords|radial|X,Y,Z", value_parser = parse_tangent, allow_hyphen_values = true)]
    pub tangent: Option<TangentArg>,
}

/// `--tangent`.
#[derive(Copy, Clone, Debug, PartialEq)]
pub enum TangentArg {
    Texcoords,
    Radial,
    Direction(Vec3),
}

pub fn parse_unit(s: &str) -> Result<f32, String> {
    let v: f32 = s.parse().map_err(|_| format!("'{s}' is not a number"))?;
    if !(0.0..=1.0).contains(&v) {
        return Err(format!("must be in [0, 1], got {s}"));
    }
    Ok(v)
}

/// `--ior N` or `--ior N1,N2`.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct IorArg {
    /// The medium the light starts in, when N1,N2 gave it.
    pub from: Option<f32>,
    /// The index (N, or N2).
    pub index: f32,
}

pub fn parse_ior_arg(s: &str) -> Result<IorArg, String> {
    match s.split_once(',') {
        Some((a, b)) => Ok(IorArg {
            from: Some(parse_ior(a)?),
            index: parse_ior(b)?,
        }),
        None => Ok(IorArg {
            from: None,
            index: parse_ior(s)?,
        }),
    }
}

pub fn parse_ior(s: &str) -> Result<f32, String> {
    let v: f32 = s.parse().map_err(|_| format!("'{s}' is not a number"))?;
    if !(v > 0.0 && v <= 10.0) {
        return Err(format!("the refractive index must be in (0, 10], got {s}"));
    }
    Ok(v)
}

pub fn parse_anisotropy(s: &str) -> Result<(f32, f32), String> {
    let v = numbers(s, &[2])?;
    if v.iter().any(|&a| !(a > 0.0 && a <= 1.0)) {
        return Err(format!("'{s}': each roughness must be in (0, 1]"));
    }
    Ok((v[0], v[1]))
}

pub fn parse_tangent(s: &str) -> Result<TangentArg, String> {
    match s {
        "texcoords" => Ok(TangentArg::Texcoords),
        "radial" => Ok(TangentArg::Radial),
        _ => {
            let d = parse_vec3(s)
                .map_err(|_| format!("'{s}': expected texcoords, radial or a direction X,Y,Z"))?;
            if d == Vec3::ZERO {
                return Err(format!("'{s}': the tangent direction must not be zero"));
            }
            Ok(TangentArg::Direction(d))
        }
    }
}

#[derive(Args, Debug)]
pub struct BenchArgs {
    /// A conformance case (.json).
    pub case: PathBuf,
    /// Frames to time (after 2 warm-up frames).
    #[arg(long, default_value_t = 10, value_parser = clap::value_parser!(u32).range(1..=100000))]
    pub frames: u32,
    /// Worker threads (default: one per core).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=256))]
    pub threads: Option<u32>,
    /// Time the scalar reference code instead of the SIMD paths.
    #[arg(long)]
    pub scalar: bool,
    /// The most f32 lanes a vector register of the SIMD paths may have (8: AVX2
    /// even where AVX-512 is there; default: the widest this CPU has). The pixels
    /// are the same.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=64))]
    pub lanes: Option<u32>,
}

/// Exit status: 0 when the images pass the bars, 1 when they do not, 2 when an
/// image cannot be read or the two differ in size.
#[derive(Args, Debug)]
pub struct CompareArgs {
    /// The reference image (8-bit RGBA PNG).
    pub expected: PathBuf,
    /// The image to check against it (8-bit RGBA PNG, same size).
    pub rendered: PathBuf,
    /// Bar: the largest channel difference, in levels, over pixels both cover.
    #[arg(long, default_value_t = 3, value_name = "LEVELS")]
    pub max_diff: u32,
    /// Bar: the least fraction of covered pixels within one level.
    #[arg(long, default_value_t = 0.995, value_name = "FRACTION")]
    pub min_within1: f64,
    /// Bar: the largest fraction of pixels covered in one image but not the other.
    #[arg(long, default_value_t = 0.002, value_name = "FRACTION")]
    pub max_coverage: f64,
    /// Write a difference image (PNG) here.
    #[arg(long, value_name = "PATH.png")]
    pub diff: Option<PathBuf>,
    /// The difference image's gain: each level of difference shows as this many.
    #[arg(long, default_value_t = 32, value_name = "GAIN")]
    pub amplify: u32,
}

pub use polyshade::io::DEFAULT_MAX_TRIANGLES;

/// `K/N` with N >= 1 and K < N.
pub fn parse_shard(s: &str) -> Result<(u64, u64), String> {
    let bad = || format!("'{s}': expected K/N with 0 <= K < N, e.g. 0/4");
    let (k, n) = s.split_once('/').ok_or_else(bad)?;
    let k: u64 = k.trim().parse().map_err(|_| bad())?;
    let n: u64 = n.trim().parse().map_err(|_| bad())?;
    if n == 0 || k >= n {
        return Err(bad());
    }
    Ok((k, n))
}

pub fn numbers(s: &str, n: &[usize]) -> Result<Vec<f32>, String> {
    let v: Result<Vec<f32>, _> = s.split(',').map(|x| x.trim().parse::<f32>()).collect();
    let v = v.map_err(|_| format!("'{s}' is not a list of numbers"))?;
    if !n.contains(&v.len()) {
        return Err(format!(
            "'{s}': expected {} comma-separated numbers",
            n.iter()
                .map(|n| n.to_string())
                .collect::<Vec<_>>()
                .join(" or ")
        ));
    }
    if v.iter().any(|x| !x.is_finite()) {
        return Err(format!("'{s}': numbers must be finite"));
    }
    Ok(v)
}

pub fn parse_vec3(s: &str) -> Result<Vec3, String> {
    let v = numbers(s, &[3])?;
    Ok(Vec3::new(v[0], v[1], v[2]))
}

// The GL ranges are the library's (`polyshade::gl_state`), as for scene files and
// conformance cases.

pub fn parse_color(s: &str) -> Result<Vec4, String> {
    let v = numbers(s, &[3, 4])?;
    let v: Vec<f64> = v.into_iter().map(f64::from).collect();
    gl_state::color(&v).map_err(|e| format!("'{s}': {e}"))
}

pub fn parse_shininess(s: &str) -> Result<f32, String> {
    let v: f64 = s.parse().map_err(|_| format!("'{s}' is not a number"))?;
    gl_state::shininess(v).map_err(|e| format!("the shininess {e}"))
}

pub fn parse_fov(s: &str) -> Result<f64, String> {
    let v: f64 = s.parse().map_err(|_| format!("'{s}' is not a number"))?;
    gl_state::fovy(v).map_err(|e| format!("the field of view {e}"))
}

pub fn parse_crease(s: &str) -> Result<f32, String> {
    let v: f32 = s.parse().map_err(|_| format!("'{s}' is not a number"))?;
    if !(0.0..=180.0).contains(&v) {
        return Err(format!(
            "the crease angle must be in [0, 180] degrees, got {s}"
        ));
    }
    Ok(v)
}

pub fn parse_distance(s: &str) -> Result<f64, String> {
    let v: f64 = s.parse().map_err(|_| format!("'{s}' is not a number"))?;
    if !(v > 0.0 && v.is_finite()) {
        return Err(format!("the distance must be positive and finite, got {s}"));
    }
    Ok(v)
}

pub fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("'{s}': expected WxH, e.g. 800x600"))?;
    let w: u32 = w
        .trim()
        .parse()
        .map_err(|_| format!("'{s}': expected WxH, e.g. 800x600"))?;
    let h: u32 = h
        .trim()
        .parse()
        .map_err(|_| format!("'{s}': expected WxH, e.g. 800x600"))?;
    let max = polyshade::scene::MAX_IMAGE_SIDE;
    if w == 0 || h == 0 || w > max || h > max {
        return Err(format!("'{s}': each side must be in 1..={max}"));
    }
    Ok((w, h))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn value_parsers() {
        assert_eq!(parse_size("800x600"), Ok((800, 600)));
        assert!(parse_size("0x600").is_err());
        assert!(parse_size("99999x2").is_err());
        assert_eq!(parse_vec3("1,-2,3.5"), Ok(Vec3::new(1.0, -2.0, 3.5)));
        assert!(parse_vec3("1,2").is_err());
        assert!(parse_color("1,2,0").is_err());
        assert_eq!(parse_color("0.5,0.5,0.5").unwrap().w, 1.0);
        assert!(parse_shininess("129").is_err());
        assert!(parse_fov("180").is_err());
        assert!(parse_fov("0").is_err());
        assert_eq!(parse_fov("35"), Ok(35.0));
        assert!(parse_distance("0").is_err());
        assert!(parse_distance("inf").is_err());
        assert_eq!(parse_distance("2.5"), Ok(2.5));
        assert_eq!(parse_unit("0.3"), Ok(0.3));
        assert!(parse_unit("1.5").is_err());
        assert!(parse_ior("0").is_err());
        assert_eq!(parse_anisotropy("0.1,0.5"), Ok((0.1, 0.5)));
        assert!(parse_anisotropy("0,0.5").is_err());
        assert_eq!(parse_tangent("radial"), Ok(TangentArg::Radial));
        assert_eq!(
            parse_tangent("0,-1,0"),
            Ok(TangentArg::Direction(Vec3::new(0.0, -1.0, 0.0)))
        );
        assert!(parse_tangent("0,0,0").is_err());
        assert!(parse_tangent("sideways").is_err());
        assert_eq!(parse_shard("3/4"), Ok((3, 4)));
        assert!(parse_shard("4/4").is_err());
        assert!(parse_shard("0/0").is_err());
        assert!(parse_shard("1").is_err());
    }
}

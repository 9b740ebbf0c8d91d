//! A state (a scene file's text, written by `polyshade/_scene.py`, and the in-memory
//! meshes of its objects) resolved into a `Scene` as `polyshade render` resolves a
//! scene file or a bare mesh, rendered as `polyshade render` renders it.
//!
//! Duplicated from the command line (cli/src/cli/), each small, for want of a
//! library function: the bare mesh's light model and two-sided lighting
//! (`inputs::framed`), the opaque-background rule and `fit_aa` (`render.rs`), the
//! loader call with normals (`inputs::load_parts`/`prepare_mesh`, see `mesh.rs`), the
//! figures' default meshes and panel sizes (`figure.rs`). The byte-equality tests
//! (`python/tests/test_same_bytes.py`) catch any drift.

use crate::errors;
use crate::mesh::{load_parts, prepare, Parts, PyMesh};
use glam::{DVec3, Vec4};
use numpy::{PyArray1, PyArray3, PyArrayMethods, PyReadonlyArray3, PyUntypedArrayMethods};
use polyshade::autoframe::{self, Orbit};
use polyshade::figure::{self as fig, Renders};
use polyshade::generate::Generator;
use polyshade::render::{render_supersampled, RenderOptions, MAX_PIXELS};
use polyshade::scene::{Projection, Scene, TangentSource, Transform, MAX_IMAGE_SIDE};
use polyshade::scene_file::{self, EnvironmentDesc, MeshSource, SceneDesc};
use polyshade::{Light, Material};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyList};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// An error while the GIL is released, turned into its Python exception after.
#[derive(Debug)]
pub enum Fail {
    Scene(String),
    Mesh(String),
    File(String),
    Render(String),
}

impl Fail {
    pub fn into_py(self) -> PyErr {
        match self {
            Fail::Scene(m) => errors::scene(&m),
            Fail::Mesh(m) => errors::mesh(&m),
            Fail::File(m) => errors::file(&m),
            Fail::Render(m) => errors::render(&m),
        }
    }

    fn prefixed(self, at: &str) -> Fail {
        match self {
            Fail::Scene(m) => Fail::Scene(format!("{at}: {m}")),
            Fail::Mesh(m) => Fail::Mesh(format!("{at}: {m}")),
            Fail::File(m) => Fail::File(format!("{at}: {m}")),
            Fail::Render(m) => Fail::Render(format!("{at}: {m}")),
        }
    }
}

/// What a bare mesh gets that a scene file does not: the command line's framing from
/// an orbit (when the state has no camera), its default lights (when the state gives
/// none) and its light model (when the state gives none).
#[derive(Clone, Copy, Debug)]
pub struct Bare {
    /// Frame the camera from `orbit` (the state's camera is a placeholder, written so
    /// that `SceneDesc::resolve` does not frame the bounding sphere a first time).
    pub frame: bool,
    pub orbit: Orbit,
    pub fovy_deg: f64,
    pub default_lights: bool,
    pub default_light_model: bool,
}

/// How the state was written: by the package (`synthetic`: messages name the field,
/// not a line of text the user never saw) or read from a scene file.
struct Source<'a> {
    text: &'a str,
    file_name: &'a str,
    /// The scene file's path, against whose directory relative mesh paths resolve.
    scene_path: PathBuf,
    synthetic: bool,
    /// The caller's size, replacing the file's (`--size`, `SceneDesc::set_size`).
    size: Option<(u32, u32)>,
}

fn scene_error(e: &scene_file::SceneFileError, synthetic: bool) -> Fail {
    if synthetic {
        match e.path() {
            Some(p) => Fail::Scene(format!("{p}: {}", e.message())),
            None => Fail::Scene(e.message().to_string()),
        }
    } else {
        Fail::Scene(e.to_string())
    }
}

/// The scene of a state, with the warnings `polyshade render` would print.
fn resolve(
    src: &Source<'_>,
    meshes: &[Option<Parts>],
    bare: Option<Bare>,
) -> Result<(Scene, Vec<String>), Fail> {
    let mut desc =
        scene_file::parse(src.text, src.file_name).map_err(|e| scene_error(&e, src.synthetic))?;
    if let Some((w, h)) = src.size {
        if !desc.set_size(w, h) {
            return Err(Fail::Scene(format!(
                "size: each side must be in 1..={MAX_IMAGE_SIDE}, got {w}x{h}"
            )));
        }
    }
    let mut warnings = Vec::new();
    let context = |desc: &SceneDesc, index: usize| {
        let full = desc.source_context(index);
        if src.synthetic {
            // `file:line:col: objects[i].mesh` -> `objects[i].mesh`
            full.rsplit(": ").next().unwrap_or(&full).to_string()
        } else {
            full
        }
    };
    // a bare mesh's parts without a material of their own get the clay of
    // `autoframe::default_material` (a scene file's get OpenGL's default)
    let default_part = |parts: Parts| -> Parts {
        if bare.is_some() {
            parts
                .into_iter()
                .map(|(m, mat)| (m, Some(mat.unwrap_or_else(autoframe::default_material))))
                .collect()
        } else {
            parts
        }
    };
    let mut scene = desc.resolve(|source, index| -> Result<Parts, Fail> {
        let at = context(&desc, index);
        if let Some(Some(parts)) = meshes.get(index) {
            return Ok(default_part(parts.clone()));
        }
        match source {
            MeshSource::File(_) => {
                let p = source.path_from(&src.scene_path).unwrap_or_default();
                // a bare mesh's errors are the loader's own, as `polyshade render
                // MESH` prints them; a scene's name the object
                let (parts, w) = load_parts(&p).map_err(|e| match bare {
                    Some(_) => e,
                    None => e.prefixed(&at),
                })?;
                warnings.extend(w);
                Ok(default_part(parts))
            }
            MeshSource::Generate(spec) => {
                let g = Generator::from_json(spec, "generate")
                    .map_err(|e| Fail::Scene(format!("{at}: {e}")))?;
                let mesh = polyshade::generate::generate(&g)
                    .map_err(|e| Fail::Scene(format!("{at}: {e}")))?;
                Ok(default_part(vec![(Arc::new(prepare(mesh, &[])), None)]))
            }
        }
    })?;
    if let Some(b) = bare {
        if b.frame {
            let (center, radius) =
                autoframe::bounding_sphere(&scene.objects).unwrap_or((DVec3::ZERO, 1.0));
            scene.camera = autoframe::orbit_camera(
                center,
                radius,
                &b.orbit,
                b.fovy_deg,
                scene.width as f64 / scene.height.max(1) as f64,
            );
        }
        if b.default_lights {
            scene.lights = autoframe::default_lights(&scene.camera);
        }
        if b.default_light_model {
            // autoframe::framed_scene's ambient, and cli::inputs::framed's two-sided
            // lighting (open surfaces, inward-wound meshes: both sides lit)
            scene.light_model.ambient = Vec4::new(0.25, 0.25, 0.28, 1.0);
            scene.light_model.two_side = true;
        }
    }
    if scene.lights.is_empty() && bare.is_none() {
        let who = if src.synthetic {
            "the scene".to_string()
        } else {
            src.file_name.to_string()
        };
        warnings.push(format!(
            "{who}: the scene has no lights, so only ambient light and emission show (add lights)"
        ));
    }
    if let Some(EnvironmentDesc::Image { .. }) = &desc.environment {
        return Err(Fail::Scene(
            "environment.image: image environments are not supported from Python yet (use \"gradient\" or \"checker\")".into(),
        ));
    }
    Ok((scene, warnings))
}

/// The largest supersampling factor up to `aa` whose sample grid fits the renderer's
/// limits (`cli::render::fit_aa`).
fn fit_aa(width: u32, height: u32, aa: u32) -> u32 {
    let fits = |a: u32| {
        let (w, h) = (width as u64 * a as u64, height as u64 * a as u64);
        w <= MAX_IMAGE_SIDE as u64 && h <= MAX_IMAGE_SIDE as u64 && w * h <= MAX_PIXELS
    };
    (1..=aa.max(1)).rev().find(|&a| fits(a)).unwrap_or(1)
}

/// A rendered frame and what rendering it found.
pub struct Frame {
    pub image: polyshade::Image,
    pub stats: polyshade::render::Stats,
    pub aa: u32,
}

/// Renders as `polyshade render` does: `aa` (default 2) lowered to fit the limits
/// when not asked for, an opaque background giving an opaque image unless
/// `keep_alpha`.
fn render_scene(
    mut scene: Scene,
    aa: Option<u32>,
    keep_alpha: bool,
    options: &RenderOptions,
    warnings: &mut Vec<String>,
) -> Result<Frame, Fail> {
    polyshade::render::check_size(scene.width as u64, scene.height as u64)
        .map_err(|e| Fail::Render(e.to_string()))?;
    let asked = aa.unwrap_or(2);
    if asked == 0 {
        return Err(Fail::Render("aa: must be at least 1, got 0".into()));
    }
    let fit = fit_aa(scene.width, scene.height, asked);
    let too_many = |verb: &str| {
        format!(
            "{}x{} at aa={asked} would be {}x{} samples, past the limits ({MAX_IMAGE_SIDE} a side, {MAX_PIXELS} in all): {verb} aa={fit}",
            scene.width,
            scene.height,
            scene.width as u64 * asked as u64,
            scene.height as u64 * asked as u64,
        )
    };
    if fit < asked {
        if aa.is_some() {
            return Err(Fail::Render(too_many("the most that fits is")));
        }
        warnings.push(too_many("rendering at"));
    }
    let opaque = scene.clear_color.w >= 1.0 && !keep_alpha;
    if opaque {
        for o in &mut scene.objects {
            o.material.diffuse.w = 1.0;
            o.back_material.diffuse.w = 1.0;
        }
    }
    let mut rendered = render_supersampled(&scene, fit, options).map_err(|e| {
        Fail::Render(format!(
            "cannot render {}x{} at aa={fit}: {e}",
            scene.width, scene.height
        ))
    })?;
    if opaque {
        for p in rendered.image.data.chunks_exact_mut(4) {
            p[3] = 255;
        }
    }
    if rendered.stats.dropped_nonfinite > 0 {
        warnings.push(nonfinite_message(&scene, rendered.stats.dropped_nonfinite));
    }
    Ok(Frame {
        image: rendered.image,
        stats: rendered.stats,
        aa: fit,
    })
}

/// What the dropped triangles were (`cli::render::nonfinite_message`, the same
/// words): non-finite in the input, or finite numbers that overflow f32 on screen.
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

/// The parts of each object's in-memory mesh (`None`: the state names a file or a
/// generator).
fn parts_of(meshes: &[Option<Py<PyMesh>>], py: Python<'_>) -> Vec<Option<Parts>> {
    meshes
        .iter()
        .map(|m| m.as_ref().map(|m| m.bind(py).get().parts.clone()))
        .collect()
}

/// An image as a `(h, w, 4)` uint8 numpy array that owns the Rust buffer (no copy).
pub fn to_numpy(py: Python<'_>, image: polyshade::Image) -> PyResult<Bound<'_, PyArray3<u8>>> {
    let (w, h) = (image.width as usize, image.height as usize);
    PyArray1::from_vec(py, image.data).reshape([h, w, 4])
}

fn stats_dict<'py>(py: Python<'py>, f: &Frame) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("triangles", f.stats.triangles)?;
    d.set_item("dropped_nonfinite", f.stats.dropped_nonfinite)?;
    d.set_item("culled", f.stats.culled)?;
    d.set_item("pixels_shaded", f.stats.pixels_shaded)?;
    d.set_item("aa", f.aa)?;
    Ok(d)
}

type Orbit5 = (bool, f64, f64, Option<f64>, f64, bool, bool);

/// A render as Python gets it: the pixels, the counts, the warnings.
type Rendered<'py> = (Bound<'py, PyArray3<u8>>, Bound<'py, PyDict>, Vec<String>);

/// A figure as Python gets it: the sheet and each panel's (name, label, pixels).
type Sheet<'py> = (
    Bound<'py, PyArray3<u8>>,
    Vec<(String, String, Bound<'py, PyArray3<u8>>)>,
);

fn bare_of(b: Option<Orbit5>) -> Option<Bare> {
    b.map(
        |(frame, az, el, distance, fovy_deg, default_lights, default_light_model)| Bare {
            frame,
            orbit: Orbit {
                azimuth_deg: az,
                elevation_deg: el,
                distance,
            },
            fovy_deg,
            default_lights,
            default_light_model,
        },
    )
}

fn options(threads: Option<usize>) -> RenderOptions {
    RenderOptions {
        threads,
        ..RenderOptions::default()
    }
}

/// Renders a state: `text` is a scene file's text, `meshes[i]` the in-memory mesh of
/// object `i` (or None), `bare` the bare-mesh defaults `(frame, azimuth, elevation,
/// distance, fovy, default_lights, default_light_model)` or None for a scene.
/// Returns the `(h, w, 4)` pixels, the render's counts and the warnings.
#[pyfunction]
#[pyo3(signature = (text, file_name, scene_path, meshes, bare=None, size=None, aa=None, keep_alpha=false, threads=None, synthetic=true))]
#[allow(clippy::too_many_arguments)]
pub fn render_state<'py>(
    py: Python<'py>,
    text: &str,
    file_name: &str,
    scene_path: PathBuf,
    meshes: Vec<Option<Py<PyMesh>>>,
    bare: Option<Orbit5>,
    size: Option<(u32, u32)>,
    aa: Option<u32>,
    keep_alpha: bool,
    threads: Option<usize>,
    synthetic: bool,
) -> PyResult<Rendered<'py>> {
    crate::guard(|| {
        let parts = parts_of(&meshes, py);
        let src = Source {
            text,
            file_name,
            scene_path,
            synthetic,
            size,
        };
        let bare = bare_of(bare);
        let result = py.detach(|| {
            std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                let (scene, mut warnings) = resolve(&src, &parts, bare)?;
                let frame = render_scene(scene, aa, keep_alpha, &options(threads), &mut warnings)?;
                Ok::<_, Fail>((frame, warnings))
            }))
        });
        let (frame, warnings) = match result {
            Ok(r) => r.map_err(Fail::into_py)?,
            Err(_) => {
                return Err(errors::internal(
                    "internal error (please report it): a panic while rendering",
                ))
            }
        };
        let stats = stats_dict(py, &frame)?;
        Ok((to_numpy(py, frame.image)?, stats, warnings))
    })
}

/// Seconds of each of `frames` renders of a state in Rust alone, as `(resolve,
/// render)` pairs: resolving the state (parsing, framing, lights) and
/// `render_supersampled` (for the overhead benchmark, `python/bench/overhead.py`).
#[pyfunction]
#[pyo3(signature = (text, meshes, bare=None, aa=None, frames=10, threads=None))]
pub fn time_render(
    py: Python<'_>,
    text: &str,
    meshes: Vec<Option<Py<PyMesh>>>,
    bare: Option<Orbit5>,
    aa: Option<u32>,
    frames: usize,
    threads: Option<usize>,
) -> PyResult<Vec<(f64, f64)>> {
    crate::guard(|| {
        let parts = parts_of(&meshes, py);
        let src = Source {
            text,
            file_name: "<state>",
            scene_path: PathBuf::from("scene.toml"),
            synthetic: true,
            size: None,
        };
        let bare = bare_of(bare);
        py.detach(|| {
            let mut times = Vec::with_capacity(frames);
            for _ in 0..frames {
                let t = std::time::Instant::now();
                let (scene, _) = resolve(&src, &parts, bare)?;
                let resolved = t.elapsed().as_secs_f64();
                let t = std::time::Instant::now();
                render_scene(scene, aa, false, &options(threads), &mut Vec::new())?;
                times.push((resolved, t.elapsed().as_secs_f64()));
            }
            Ok(times)
        })
        .map_err(Fail::into_py)
    })
}

/// Renders a conformance case (`.json`) exactly as the case says, as `polyshade
/// render case.json` does (aa 1 unless asked; GL's framebuffer as it is, alpha
/// included).
#[pyfunction]
#[pyo3(signature = (path, aa=None, threads=None))]
pub fn render_case<'py>(
    py: Python<'py>,
    path: PathBuf,
    aa: Option<u32>,
    threads: Option<usize>,
) -> PyResult<Rendered<'py>> {
    crate::guard(|| {
        let result = py.detach(|| -> Result<(Frame, Vec<String>), Fail> {
            if path.is_dir() {
                return Err(Fail::File(format!(
                    "{}: is a directory, not an input file",
                    path.display()
                )));
            }
            let (case, mesh) =
                polyshade::case::load_case_file(&path).map_err(|e| Fail::Scene(e.to_string()))?;
            let scene = case.scene(Arc::new(mesh));
            let mut warnings = Vec::new();
            // keep_alpha: a case's image is the framebuffer, alpha and all
            let frame = render_scene(
                scene,
                Some(aa.unwrap_or(1)),
                true,
                &options(threads),
                &mut warnings,
            )?;
            Ok((frame, warnings))
        });
        let (frame, warnings) = result.map_err(Fail::into_py)?;
        let stats = stats_dict(py, &frame)?;
        Ok((to_numpy(py, frame.image)?, stats, warnings))
    })
}

/// Checks a state's text without rendering it (`Scene.validate`).
#[pyfunction]
pub fn check_scene_text(text: &str) -> PyResult<()> {
    crate::guard(|| {
        scene_file::parse(text, "<state>")
            .map(|_| ())
            .map_err(|e| scene_error(&e, true).into_py())
    })
}

fn rgba(c: Vec4) -> (f32, f32, f32, f32) {
    (c.x, c.y, c.z, c.w)
}

fn v3(v: DVec3) -> (f64, f64, f64) {
    (v.x, v.y, v.z)
}

/// A material as a dict of glMaterial's names.
fn material_dict<'py>(py: Python<'py>, m: &Material) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("ambient", rgba(m.ambient))?;
    d.set_item("diffuse", rgba(m.diffuse))?;
    d.set_item("specular", rgba(m.specular))?;
    d.set_item("emission", rgba(m.emission))?;
    d.set_item("shininess", m.shininess)?;
    Ok(d)
}

fn light_dict<'py>(py: Python<'py>, l: &Light) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let p = l.position;
    let default = Light::default();
    if l.is_directional() {
        d.set_item("type", "directional")?;
        d.set_item("direction", (p.x, p.y, p.z))?;
    } else {
        let spot = l.is_spot()
            || l.spot_direction != default.spot_direction
            || l.spot_exponent != default.spot_exponent;
        d.set_item("type", if spot { "spot" } else { "point" })?;
        d.set_item("position", (p.x / p.w, p.y / p.w, p.z / p.w))?;
        d.set_item("attenuation", l.attenuation)?;
        if spot {
            let s = l.spot_direction;
            d.set_item("spot_direction", (s.x, s.y, s.z))?;
            d.set_item("spot_exponent", l.spot_exponent)?;
            d.set_item("spot_cutoff", l.spot_cutoff)?;
        }
    }
    d.set_item("ambient", rgba(l.ambient))?;
    d.set_item("diffuse", rgba(l.diffuse))?;
    d.set_item("specular", rgba(l.specular))?;
    Ok(d)
}

/// A parsed scene file as plain dicts, every value explicit (`load_scene` builds the
/// classes from it); mesh paths resolved against the file's directory.
fn desc_dict<'py>(py: Python<'py>, desc: &SceneDesc, path: &Path) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("size", desc.size)?;
    d.set_item("background", rgba(desc.background))?;
    if let Some(c) = &desc.camera {
        let cam = PyDict::new(py);
        cam.set_item("eye", v3(c.eye))?;
        cam.set_item("center", v3(c.center))?;
        cam.set_item("up", v3(c.up))?;
        match c.projection {
            Projection::Perspective {
                fovy_deg,
                near,
                far,
            } => {
                cam.set_item("fovy", fovy_deg)?;
                cam.set_item("near", near)?;
                cam.set_item("far", far)?;
            }
            Projection::Ortho {
                left,
                right,
                bottom,
                top,
                near,
                far,
            } => {
                cam.set_item("ortho", (left, right, bottom, top))?;
                cam.set_item("near", near)?;
                cam.set_item("far", far)?;
            }
        }
        d.set_item("camera", cam)?;
    } else {
        d.set_item("camera", py.None())?;
    }
    let lm = PyDict::new(py);
    lm.set_item("ambient", rgba(desc.light_model.ambient))?;
    lm.set_item("local_viewer", desc.light_model.local_viewer)?;
    lm.set_item("two_side", desc.light_model.two_side)?;
    lm.set_item("separate_specular", desc.light_model.separate_specular)?;
    lm.set_item(
        "specular",
        match desc.specular {
            polyshade::Specular::BlinnPhong => "blinn",
            polyshade::Specular::Phong => "phong",
        },
    )?;
    d.set_item("light_model", lm)?;
    let mats = PyDict::new(py);
    for (name, m) in &desc.materials {
        mats.set_item(name, material_dict(py, m)?)?;
    }
    d.set_item("materials", mats)?;
    let lights = PyList::empty(py);
    for l in &desc.lights {
        lights.append(light_dict(py, l)?)?;
    }
    d.set_item("lights", lights)?;
    let objects = PyList::empty(py);
    for o in &desc.objects {
        let od = PyDict::new(py);
        match &o.source {
            MeshSource::File(_) => {
                od.set_item("mesh", o.source.path_from(path).unwrap_or_default())?;
            }
            MeshSource::Generate(spec) => {
                let json = py.import("json")?;
                od.set_item("generate", json.call_method1("loads", (spec.to_string(),))?)?;
            }
        }
        match &o.material {
            Some(m) => od.set_item("material", material_dict(py, m)?)?,
            None => od.set_item("material", py.None())?,
        }
        match &o.back_material {
            Some(m) => od.set_item("back_material", material_dict(py, m)?)?,
            None => od.set_item("back_material", py.None())?,
        }
        od.set_item(
            "shading",
            match o.shading {
                polyshade::Shading::Flat => "flat",
                polyshade::Shading::FlatProvoking => "flat_gl",
                polyshade::Shading::Gouraud => "gouraud",
                polyshade::Shading::Phong => "phong",
            },
        )?;
        od.set_item(
            "cull",
            match o.cull {
                polyshade::Cull::None => "none",
                polyshade::Cull::Back => "back",
                polyshade::Cull::Front => "front",
            },
        )?;
        od.set_item("normalize", o.normalize)?;
        od.set_item("color_material", o.color_material)?;
        let transforms = PyList::empty(py);
        for t in &o.transforms {
            let td = PyDict::new(py);
            match *t {
                Transform::Translate(v) => td.set_item("translate", v3(v))?,
                Transform::Scale(v) => td.set_item("scale", v3(v))?,
                Transform::Rotate { angle_deg, axis } => {
                    td.set_item("rotate", (angle_deg, axis.x, axis.y, axis.z))?
                }
            }
            transforms.append(td)?;
        }
        od.set_item("transform", transforms)?;
        if let Some(op) = &o.optics {
            od.set_item("reflectivity", op.reflectivity)?;
            if let Some(ior) = op.ior {
                od.set_item("ior", ior)?;
                od.set_item(
                    "fresnel",
                    match op.fresnel {
                        polyshade::scene::FresnelMode::Exact => "exact",
                        polyshade::scene::FresnelMode::Schlick => "schlick",
                    },
                )?;
                od.set_item("tint", (op.tint.x, op.tint.y, op.tint.z))?;
            }
            if let Some(a) = &op.anisotropy {
                let ad = PyDict::new(py);
                ad.set_item("alpha_t", a.alpha_t)?;
                ad.set_item("alpha_b", a.alpha_b)?;
                match a.tangent {
                    TangentSource::FromTexcoords => ad.set_item("tangent", "texcoords")?,
                    TangentSource::Radial => ad.set_item("tangent", "radial")?,
                    TangentSource::Direction(v) => ad.set_item("tangent", v3(v))?,
                }
                od.set_item("anisotropy", ad)?;
            }
        }
        objects.append(od)?;
    }
    d.set_item("objects", objects)?;
    match &desc.environment {
        None => d.set_item("environment", py.None())?,
        Some(EnvironmentDesc::Image {
            path: p,
            background,
            ..
        }) => {
            let e = PyDict::new(py);
            e.set_item("type", "image")?;
            e.set_item(
                "image",
                MeshSource::File(p.clone())
                    .path_from(path)
                    .unwrap_or_default(),
            )?;
            e.set_item("background", *background)?;
            d.set_item("environment", e)?;
        }
        Some(EnvironmentDesc::Procedural(env)) => {
            use polyshade::environment::EnvMap;
            let e = PyDict::new(py);
            e.set_item("background", env.background)?;
            let c3 = |v: glam::Vec3| (v.x, v.y, v.z);
            match &env.map {
                EnvMap::Gradient {
                    sky_zenith,
                    sky_horizon,
                    ground,
                } => {
                    e.set_item("type", "gradient")?;
                    e.set_item("sky_zenith", c3(*sky_zenith))?;
                    e.set_item("sky_horizon", c3(*sky_horizon))?;
                    e.set_item("ground", c3(*ground))?;
                }
                EnvMap::Checker {
                    sky_zenith,
                    sky_horizon,
                    ground,
                    square,
                } => {
                    e.set_item("type", "checker")?;
                    e.set_item("sky_zenith", c3(*sky_zenith))?;
                    e.set_item("sky_horizon", c3(*sky_horizon))?;
                    e.set_item("ground", c3(ground[0]))?;
                    e.set_item("ground_alt", c3(ground[1]))?;
                    e.set_item("square", *square)?;
                }
                EnvMap::Equirect(_) => e.set_item("type", "image")?,
            }
            d.set_item("environment", e)?;
        }
    }
    Ok(d)
}

/// Reads and validates a scene file (`load_scene`): its contents as plain dicts.
/// Errors are the command line's (`file:line:column: field: message`).
#[pyfunction]
pub fn read_scene_file<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyDict>> {
    crate::guard(|| {
        if path.is_dir() {
            return Err(errors::file(&format!(
                "{}: is a directory, not a scene file",
                path.display()
            )));
        }
        let text = std::fs::read_to_string(&path)
            .map_err(|e| errors::file(&format!("cannot read {}: {e}", path.display())))?;
        let desc = scene_file::parse(&text, &path.display().to_string())
            .map_err(|e| scene_error(&e, false).into_py())?;
        desc_dict(py, &desc, &path)
    })
}

/// The figure kinds made of renders, and the mesh and panel size of each one's own
/// scene (as `polyshade figure KIND` without an input: cli/src/cli/figure.rs).
fn figure_defaults(kind: &str) -> Option<(Generator, (u32, u32))> {
    let sphere = |slices, stacks| Generator::UvSphere {
        slices,
        stacks,
        faceted: false,
    };
    Some(match kind {
        "terms" => (sphere(64, 32), (320, 320)),
        "specular" => (sphere(64, 32), (256, 256)),
        "shading" => (sphere(12, 6), (320, 320)),
        "tessellation" => (sphere(6, 3), (240, 240)),
        "wireframe" => (
            Generator::Torus {
                major_radius: 1.0,
                minor_radius: 0.4,
                major_segments: 32,
                minor_segments: 14,
                faceted: false,
            },
            (480, 360),
        ),
        "normals" => (Generator::Cube { divisions: 1 }, (320, 320)),
        _ => return None,
    })
}

/// A figure sheet and its panels, as `polyshade figure KIND` makes them. `text` and
/// `meshes` are a bare-mesh state (`bare`), or `text` is None for the figure's own
/// scene (a sphere, a torus or a cube) at `size` with `shading`/`specular`.
#[pyfunction]
#[pyo3(signature = (kind, text, meshes, bare=None, size=None, shading=None, specular=None, aa=None, exponents=None, diff=false, crease=None, threads=None))]
#[allow(clippy::too_many_arguments)]
pub fn make_figure<'py>(
    py: Python<'py>,
    kind: &str,
    text: Option<&str>,
    meshes: Vec<Option<Py<PyMesh>>>,
    bare: Option<Orbit5>,
    size: Option<(u32, u32)>,
    shading: Option<&str>,
    specular: Option<&str>,
    aa: Option<u32>,
    exponents: Option<Vec<f32>>,
    diff: bool,
    crease: Option<f32>,
    threads: Option<usize>,
) -> PyResult<Sheet<'py>> {
    crate::guard(|| {
        let Some((generator, panel_size)) = figure_defaults(kind) else {
            return Err(errors::scene(&format!(
                "unknown figure kind {kind:?} (expected one of: terms, shading, specular, tessellation, wireframe, normals)"
            )));
        };
        let parts = parts_of(&meshes, py);
        let bare = bare_of(bare);
        let shading = match shading {
            None => None,
            Some("flat") => Some(polyshade::Shading::Flat),
            Some("flat_gl") => Some(polyshade::Shading::FlatProvoking),
            Some("gouraud") => Some(polyshade::Shading::Gouraud),
            Some("phong") => Some(polyshade::Shading::Phong),
            Some(s) => {
                return Err(errors::scene(&format!(
                "shading: unknown shading {s:?} (expected one of: flat, flat_gl, gouraud, phong)"
            )))
            }
        };
        let specular = match specular {
            None => None,
            Some("blinn") => Some(polyshade::Specular::BlinnPhong),
            Some("phong") => Some(polyshade::Specular::Phong),
            Some(s) => {
                return Err(errors::scene(&format!(
                    "specular: unknown specular model {s:?} (expected blinn or phong)"
                )))
            }
        };
        let exponents = exponents.unwrap_or_else(|| fig::specular::EXPONENTS.to_vec());
        let kind = kind.to_string();
        let result = py.detach(|| -> Result<fig::Figure, Fail> {
            let default_input = text.is_none();
            let scene = match text {
                Some(text) => {
                    let src = Source {
                        text,
                        file_name: "<state>",
                        scene_path: PathBuf::from("scene.toml"),
                        synthetic: true,
                        size: Some(size.unwrap_or(panel_size)),
                    };
                    resolve(&src, &parts, bare)?.0
                }
                None => {
                    let (w, h) = size.unwrap_or(panel_size);
                    let mesh = polyshade::generate::generate(&generator)
                        .map_err(|e| Fail::Scene(e.to_string()))?;
                    let mut scene = fig::defaults::scene_of(mesh, w, h, &Orbit::default(), 35.0);
                    for o in &mut scene.objects {
                        if let Some(s) = shading {
                            o.shading = s;
                        }
                    }
                    if let Some(s) = specular {
                        scene.specular = s;
                    }
                    scene
                }
            };
            let renders = Renders {
                aa: aa.unwrap_or(2).max(1),
                options: options(threads),
            };
            let err = |e: fig::FigureError| Fail::Render(e.to_string());
            Ok(match kind.as_str() {
                "terms" => fig::terms::figure(&scene, &renders).map_err(err)?,
                "shading" => fig::shading::figure(&scene, &renders, diff).map_err(err)?,
                "specular" => fig::specular::figure(&scene, &renders, &exponents).map_err(err)?,
                "tessellation" => {
                    let levels = if default_input {
                        fig::tessellation::sphere_levels().map_err(err)?
                    } else {
                        fig::tessellation::subdivided_levels(&scene, 2)
                    };
                    fig::tessellation::figure(&scene, &renders, &levels)
                        .map_err(err)?
                        .0
                }
                "wireframe" => fig::wireframe::figure(&scene, &renders).map_err(err)?,
                _ => fig::normals::figure(
                    &scene,
                    &renders,
                    crease.unwrap_or(polyshade::mesh::DEFAULT_CREASE_DEG),
                )
                .map_err(err)?,
            })
        });
        let made = result.map_err(Fail::into_py)?;
        let sheet = py.detach(|| fig::sheet::compose(&made, &fig::sheet::Style::default()));
        let mut panels = Vec::new();
        for p in made.panels() {
            panels.push((
                p.name.clone(),
                p.label.clone(),
                to_numpy(py, p.image.clone())?,
            ));
        }
        Ok((to_numpy(py, sheet)?, panels))
    })
}

/// PNG bytes of an `(h, w, 4)` uint8 array (`Image._repr_png_`, `Image.save`): the
/// encoder `polyshade render -o x.png` uses, so the files are the same bytes.
#[pyfunction]
pub fn encode_png<'py>(
    py: Python<'py>,
    pixels: PyReadonlyArray3<'py, u8>,
) -> PyResult<Bound<'py, PyBytes>> {
    crate::guard(|| {
        let shape = pixels.shape();
        if shape[2] != 4 {
            return Err(errors::scene(&format!(
                "expected an (h, w, 4) RGBA array, got shape {shape:?}"
            )));
        }
        let data = match pixels.as_slice() {
            Ok(s) => s.to_vec(),
            Err(_) => pixels.as_array().iter().copied().collect(),
        };
        let image = polyshade::Image {
            width: shape[1] as u32,
            height: shape[0] as u32,
            data,
        };
        let png = py
            .detach(|| image.to_png())
            .map_err(|e| errors::render(&e.to_string()))?;
        Ok(PyBytes::new(py, &png))
    })
}

/// A material preset by name as a dict, or None.
#[pyfunction]
pub fn preset<'py>(py: Python<'py>, name: &str) -> PyResult<Option<Bound<'py, PyDict>>> {
    polyshade::materials::preset(name)
        .map(|m| material_dict(py, &m))
        .transpose()
}

/// The material preset names.
#[pyfunction]
pub fn preset_names() -> Vec<&'static str> {
    polyshade::materials::preset_names().to_vec()
}

/// The material of a bare mesh (`polyshade render mesh.obj`): a light clay.
#[pyfunction]
pub fn bare_mesh_material<'py>(py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
    material_dict(py, &autoframe::default_material())
}

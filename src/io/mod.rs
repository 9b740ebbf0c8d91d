//! Mesh file loaders: OBJ (with MTL), PLY, STL and glTF 2.0; and [`envmap`], the PNG
//! images of environment maps.
//!
//! [`load_model`] picks the loader from the file extension; each format module also
//! has a byte-level `parse` entry point (for tests, fuzzing and in-memory data).
//!
//! Every loader follows the same rules:
//!
//! - every [`Mesh`] handed out has passed [`Mesh::validate`];
//! - normals the file lacks stay empty (the renderer computes them), a loader never
//!   invents them; texture coordinates and vertex colors likewise (colors are
//!   RGBA in [0, 1], one per vertex: [`Mesh::colors`]);
//! - NaN and infinite coordinates are kept as they are (the renderer drops the
//!   triangles that use them);
//! - malformed input is a [`LoadError`] naming the file and the place (a line for the
//!   text formats, an element, item, accessor or byte offset for the binary ones),
//!   never a panic; counts and lengths read from a file are checked against the size
//!   of the file before anything is allocated for them;
//! - things that are not errors but are dropped or approximated (an MTL file that
//!   cannot be read, texture maps, points and lines, ...) are listed in
//!   [`Model::warnings`].

use std::path::Path;

use crate::lighting::Material;
use crate::mesh::Mesh;

pub mod envmap;
pub mod gltf;
pub mod limit;
pub mod obj;
pub mod ply;
pub mod stl;

/// What a mesh file holds: one or more parts, and what the loader had to drop.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Model {
    /// The meshes of the file, in file order.
    pub parts: Vec<Part>,
    /// Things the loader ignored or approximated, one sentence each.
    pub warnings: Vec<String>,
}

impl Model {
    /// Total number of triangles over all parts.
    pub fn triangle_count(&self) -> usize {
        self.parts.iter().map(|p| p.mesh.triangle_count()).sum()
    }

    /// Total number of vertices over all parts.
    pub fn vertex_count(&self) -> usize {
        self.parts.iter().map(|p| p.mesh.positions.len()).sum()
    }
}

/// One mesh of a model with its material.
#[derive(Clone, Debug, PartialEq)]
pub struct Part {
    /// The group, object, solid or glTF mesh name (or the file's stem when it has none).
    pub name: String,
    /// The triangles.
    pub mesh: Mesh,
    /// The material the file gives the part, if any (else the renderer's default).
    pub material: Option<Material>,
    /// Face normals the file states, one per triangle of `mesh` (STL facets), or
    /// empty. They are not shading normals: they only help decide which edges are
    /// creases when vertex normals are computed
    /// ([`Mesh::compute_creased_normals`](crate::mesh::Mesh::compute_creased_normals)).
    pub facet_normals: Vec<glam::Vec3>,
}

/// Why a mesh file could not be loaded. The `Display` form always starts with the file
/// name, followed by the line (text formats) or the element, accessor or offset.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum LoadError {
    /// The file (or a file it refers to: MTL, glTF `.bin`) could not be read.
    #[error("{file}: {source}")]
    Io {
        /// The file that could not be read.
        file: String,
        /// The operating system's reason.
        source: std::io::Error,
    },
    /// The extension is not one of the supported formats.
    #[error(
        "{file}: unknown mesh format {extension:?} (expected .obj, .ply, .stl, .gltf or .glb)"
    )]
    UnknownFormat {
        /// The file.
        file: String,
        /// Its extension, empty when it has none.
        extension: String,
    },
    /// A text file has something wrong on a line.
    #[error("{file}:{line}: {message}")]
    Syntax {
        /// The file.
        file: String,
        /// The 1-based line number.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// A file's structure is wrong (sizes, counts, references); the message says where.
    #[error("{file}: {message}")]
    Invalid {
        /// The file.
        file: String,
        /// What is wrong and where.
        message: String,
    },
    /// The file holds more triangles than [`LoadOptions::max_triangles`] allows
    /// (found before it was read whole where its header says so, see [`limit`]).
    #[error("{file}: too large to load: {message}")]
    TooLarge {
        /// The file.
        file: String,
        /// How many triangles it has or declares, and the limit.
        message: String,
    },
}

impl LoadError {
    /// The file the error is about.
    pub fn file(&self) -> &str {
        match self {
            LoadError::Io { file, .. }
            | LoadError::UnknownFormat { file, .. }
            | LoadError::Syntax { file, .. }
            | LoadError::Invalid { file, .. }
            | LoadError::TooLarge { file, .. } => file,
        }
    }

    /// The line number, for errors in text files.
    pub fn line(&self) -> Option<usize> {
        match self {
            LoadError::Syntax { line, .. } => Some(*line),
            _ => None,
        }
    }

    pub(crate) fn syntax(file: &str, line: usize, message: impl Into<String>) -> LoadError {
        LoadError::Syntax {
            file: file.to_owned(),
            line,
            message: message.into(),
        }
    }

    pub(crate) fn invalid(file: &str, message: impl Into<String>) -> LoadError {
        LoadError::Invalid {
            file: file.to_owned(),
            message: message.into(),
        }
    }

    pub(crate) fn io(file: impl Into<String>, source: std::io::Error) -> LoadError {
        LoadError::Io {
            file: file.into(),
            source,
        }
    }
}

/// Loads a mesh file, choosing the format from the extension (case-insensitive):
/// `.obj` (and the MTL files it names, looked up next to it), `.ply`, `.stl`, `.gltf`
/// (with external buffers next to it) and `.glb`.
pub fn load_model(path: &Path) -> Result<Model, LoadError> {
    let mut model = load_by_extension(path)?;
    warn_if_nothing_to_draw(&mut model, &path.display().to_string());
    Ok(model)
}

pub use limit::{LoadOptions, DEFAULT_MAX_TRIANGLES};

/// [`load_model`] under limits: a file with more triangles than
/// `options.max_triangles` is a [`LoadError::TooLarge`], refused before it is read
/// whole wherever its header or a streamed count shows it ([`limit`]).
pub fn load_model_with(path: &Path, options: &LoadOptions) -> Result<Model, LoadError> {
    if let Some(max) = options.max_triangles {
        limit::check(path, max)?;
    }
    let model = load_model(path)?;
    if let Some(max) = options.max_triangles {
        limit::check_loaded(
            &path.display().to_string(),
            model.triangle_count() as u64,
            max,
        )?;
    }
    Ok(model)
}

/// Loads a mesh file held in memory (a browser's file picker, an upload), choosing
/// the format from the extension of `file`, the name errors give it, as
/// [`load_model`] does; the same loaders, the same errors. Nothing is read from the
/// file system: the MTL files an OBJ names are missing (a warning) and a glTF's
/// external buffers are an error (a `.glb` or data URIs carry their own).
pub fn load_model_from_bytes(bytes: &[u8], file: &str) -> Result<Model, LoadError> {
    let extension = Path::new(file)
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    if !matches!(extension.as_str(), "obj" | "ply" | "stl" | "gltf" | "glb") {
        let file = file.to_owned();
        return Err(LoadError::UnknownFormat { file, extension });
    }
    if bytes.is_empty() {
        return Err(LoadError::invalid(file, "the file is empty (0 bytes)"));
    }
    let mut model = match extension.as_str() {
        "obj" => {
            let mut no_files = |_: &str| -> std::io::Result<Vec<u8>> {
                Err(std::io::Error::new(
                    std::io::ErrorKind::NotFound,
                    "not given (a mesh loaded from memory has no folder)",
                ))
            };
            obj::parse(bytes, file, &mut no_files)?
        }
        "ply" => ply::parse(bytes, file)?,
        "stl" => stl::parse(bytes, file)?,
        "glb" if !bytes.starts_with(b"glTF") => {
            return Err(LoadError::invalid(
                file,
                "not a GLB file (it does not start with the magic 'glTF')",
            ))
        }
        _ => gltf::parse(bytes, file, None)?,
    };
    warn_if_nothing_to_draw(&mut model, file);
    Ok(model)
}

/// Adds a warning when the model has faces but every one of them is degenerate
/// (zero area, or a NaN or infinite corner): the picture will be empty.
pub(crate) fn warn_if_nothing_to_draw(model: &mut Model, file: &str) {
    let faces = model.triangle_count();
    let drawable = |m: &Mesh| {
        m.triangles.iter().any(|t| {
            let p = t.map(|i| {
                m.positions
                    .get(i as usize)
                    .copied()
                    .unwrap_or(glam::Vec3::NAN)
            });
            crate::mesh::face_normal(p[0], p[1], p[2]).is_some()
        })
    };
    if faces > 0 && !model.parts.iter().any(|p| drawable(&p.mesh)) {
        model.warnings.push(format!(
            "{file}: all {faces} {} degenerate (zero area or not finite): no faces to draw",
            plural(faces as u64, "face is", "faces are")
        ));
    }
}

fn load_by_extension(path: &Path) -> Result<Model, LoadError> {
    let file = path.display().to_string();
    let extension = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    match extension.as_str() {
        "obj" => obj::load(path),
        "ply" => ply::parse(&read_mesh_file(path)?, &file),
        "stl" => stl::parse(&read_mesh_file(path)?, &file),
        "gltf" => {
            let dir = path.parent().unwrap_or(Path::new(""));
            gltf::parse(&read_mesh_file(path)?, &file, Some(dir))
        }
        "glb" => {
            let bytes = read_mesh_file(path)?;
            if !bytes.starts_with(b"glTF") {
                return Err(LoadError::invalid(
                    &file,
                    "not a GLB file (it does not start with the magic 'glTF')",
                ));
            }
            let dir = path.parent().unwrap_or(Path::new(""));
            gltf::parse(&bytes, &file, Some(dir))
        }
        _ => Err(LoadError::UnknownFormat { file, extension }),
    }
}

/// Reads a mesh file named on the command line or in a scene: an empty file is an
/// error (a zero-byte download or a failed export), not a mesh with no faces.
pub(crate) fn read_mesh_file(path: &Path) -> Result<Vec<u8>, LoadError> {
    let bytes = read_file(path)?;
    if bytes.is_empty() {
        return Err(LoadError::invalid(
            &path.display().to_string(),
            "the file is empty (0 bytes)",
        ));
    }
    Ok(bytes)
}

/// Reads a whole file, with the file name in the error.
pub(crate) fn read_file(path: &Path) -> Result<Vec<u8>, LoadError> {
    std::fs::read(path).map_err(|e| LoadError::io(path.display().to_string(), e))
}

/// Text of a text-format file: UTF-8 (a byte-order mark is dropped), or UTF-16 of
/// either byte order, recognized by its byte-order mark or, without one, by NUL bytes
/// in every other position of the first line (what Windows tools write for "Unicode"),
/// decoded with a warning naming the encoding. Invalid sequences become U+FFFD.
pub(crate) fn decode_text<'a>(
    bytes: &'a [u8],
    file: &str,
    warnings: &mut Vec<String>,
) -> std::borrow::Cow<'a, str> {
    let utf16 = |body: &[u8], big: bool| -> String {
        let units: Vec<u16> = body
            .chunks_exact(2)
            .map(|b| {
                if big {
                    u16::from_be_bytes([b[0], b[1]])
                } else {
                    u16::from_le_bytes([b[0], b[1]])
                }
            })
            .collect();
        String::from_utf16_lossy(&units)
    };
    let head = &bytes[..bytes.len().min(64) & !1];
    let nul_at = |k: usize| {
        head.len() >= 4
            && head
                .chunks_exact(2)
                .all(|c| (c[k] == 0) != (c[1 - k] == 0) && c[k] == 0)
    };
    let big = if bytes.starts_with(&[0xFE, 0xFF]) {
        Some((true, 2))
    } else if bytes.starts_with(&[0xFF, 0xFE]) {
        Some((false, 2))
    } else if nul_at(0) {
        Some((true, 0))
    } else if nul_at(1) {
        Some((false, 0))
    } else {
        None
    };
    match big {
        Some((big, skip)) => {
            warnings.push(format!(
                "{file}: the file is UTF-16 ({}) text, not UTF-8; decoded",
                if big { "big-endian" } else { "little-endian" }
            ));
            std::borrow::Cow::Owned(utf16(bytes.get(skip..).unwrap_or_default(), big))
        }
        None => String::from_utf8_lossy(bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes)),
    }
}

/// The name a part gets when the file gives it none: the stem of the file name.
pub(crate) fn default_part_name(file: &str) -> String {
    Path::new(file)
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| file.to_owned())
}

/// Checks a finished mesh; a failure is a loader bug, reported rather than handed out.
pub(crate) fn checked_part(
    file: &str,
    name: String,
    mesh: Mesh,
    material: Option<Material>,
) -> Result<Part, LoadError> {
    mesh.validate().map_err(|e| {
        LoadError::invalid(
            file,
            format!("part '{name}' is inconsistent (loader bug): {e}"),
        )
    })?;
    Ok(Part {
        name,
        mesh,
        material,
        facet_normals: Vec::new(),
    })
}

/// Appends the fan triangulation of a convex polygon: (0, i, i + 1).
pub(crate) fn push_fan(triangles: &mut Vec<[u32; 3]>, polygon: &[u32]) {
    if let Some((&first, rest)) = polygon.split_first() {
        for pair in rest.windows(2) {
            if let [b, c] = *pair {
                triangles.push([first, b, c]);
            }
        }
    }
}

/// Appends the triangulation of a polygon face (corner indices into `positions`,
/// counter-clockwise seen from the front).
///
/// Triangles as they are; convex polygons (and ones that cannot be projected: NaN or
/// infinite corners, no area) as a fan (0, i, i + 1); concave ones by ear clipping
/// (`earcutr`, the Rust port of mapbox's earcut) in the plane the polygon faces most
/// (the dominant axis of its Newell normal), each triangle wound like the polygon.
/// A polygon that ear clipping cannot cover (self-intersecting beyond repair) falls
/// back to the fan.
pub(crate) fn push_polygon(
    triangles: &mut Vec<[u32; 3]>,
    polygon: &[u32],
    positions: &[glam::Vec3],
) {
    if polygon.len() > 3 && is_concave(polygon, positions) {
        if let Some(ears) = ear_clip(polygon, positions) {
            triangles.extend(ears);
            return;
        }
    }
    push_fan(triangles, polygon);
}

/// The polygon's corners projected onto the plane it faces most, counter-clockwise
/// when seen from its front, in f64; `None` when a corner is missing or not finite or
/// the polygon has no area.
fn project(polygon: &[u32], positions: &[glam::Vec3]) -> Option<Vec<[f64; 2]>> {
    let p: Vec<glam::DVec3> = polygon
        .iter()
        .map(|&i| positions.get(i as usize).map(|p| p.as_dvec3()))
        .collect::<Option<_>>()?;
    if p.iter().any(|q| !q.is_finite()) {
        return None;
    }
    // Newell's normal (Sutherland, Sproull & Schumacker 1974): twice the vector area
    let mut normal = glam::DVec3::ZERO;
    for (k, a) in p.iter().enumerate() {
        let b = p[(k + 1) % p.len()];
        normal += glam::DVec3::new(
            (a.y - b.y) * (a.z + b.z),
            (a.z - b.z) * (a.x + b.x),
            (a.x - b.x) * (a.y + b.y),
        );
    }
    let axis = normal.abs().max_position();
    if !(normal[axis] != 0.0 && normal.is_finite()) {
        return None;
    }
    // drop the dominant axis; keep (u, v) right-handed about the normal so that the
    // front-facing winding is counter-clockwise in 2D
    let (u, v) = match axis {
        0 => (1, 2),
        1 => (2, 0),
        _ => (0, 1),
    };
    let flip = normal[axis] < 0.0;
    Some(
        p.iter()
            .map(|q| if flip { [q[v], q[u]] } else { [q[u], q[v]] })
            .collect(),
    )
}

/// True when the projected polygon turns clockwise somewhere, or winds around more
/// than once (a pentagram turns one way at every corner).
fn is_concave(polygon: &[u32], positions: &[glam::Vec3]) -> bool {
    let Some(q) = project(polygon, positions) else {
        return false;
    };
    let n = q.len();
    let mut turning = 0.0;
    for k in 0..n {
        let (a, b, c) = (q[k], q[(k + 1) % n], q[(k + 2) % n]);
        let (e1, e2) = ([b[0] - a[0], b[1] - a[1]], [c[0] - b[0], c[1] - b[1]]);
        let cross = e1[0] * e2[1] - e1[1] * e2[0];
        if cross < 0.0 {
            return true;
        }
        turning += cross.atan2(e1[0] * e2[0] + e1[1] * e2[1]);
    }
    turning > 3.0 * std::f64::consts::PI
}

/// Twice the signed area of a 2D triangle (positive counter-clockwise).
fn cross2(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
}

/// Ear clipping of a polygon, or `None` when it cannot be projected or the ears do
/// not cover exactly its area (earcut drops collinear corners, so the count of
/// triangles may be below n - 2; a self-intersecting polygon covers a different area).
fn ear_clip(polygon: &[u32], positions: &[glam::Vec3]) -> Option<Vec<[u32; 3]>> {
    let q = project(polygon, positions)?;
    let flat: Vec<f64> = q.iter().flatten().copied().collect();
    let ears = earcutr::earcut(&flat, &[], 2).ok()?;
    let area: f64 = (1..q.len().saturating_sub(1))
        .map(|k| cross2(q[0], q[k], q[k + 1]))
        .sum();
    let mut covered = 0.0;
    let mut out = Vec::with_capacity(ears.len() / 3);
    for t in ears.chunks_exact(3) {
        let (a, b, c) = (t[0], t[1], t[2]);
        let twice = cross2(*q.get(a)?, *q.get(b)?, *q.get(c)?);
        covered += twice.abs();
        let (b, c) = if twice < 0.0 { (c, b) } else { (b, c) };
        out.push([polygon[a], polygon[b], polygon[c]]);
    }
    ((covered - area).abs() <= 1e-7 * area.abs()).then_some(out)
}

/// English plural for messages: `plural(1, "vertex", "vertices")`.
pub(crate) fn plural<'a>(n: u64, one: &'a str, many: &'a str) -> &'a str {
    if n == 1 {
        one
    } else {
        many
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A file under the system temp directory with a name no other test uses.
    pub(crate) fn temp_path(name: &str) -> std::path::PathBuf {
        use std::sync::atomic::{AtomicU32, Ordering};
        static N: AtomicU32 = AtomicU32::new(0);
        let n = N.fetch_add(1, Ordering::Relaxed);
        let dir = std::env::temp_dir().join(format!(
            "polyshade-io-{}-{}-{n}",
            std::process::id(),
            name.replace('.', "_")
        ));
        // Ignoring a failure here is fine: the write below reports it.
        let _ = std::fs::create_dir_all(&dir);
        dir.join(name)
    }

    /// The page's loader is the command line's: each malformed mesh file of
    /// tests/bad-input gives the same error from memory as from its path (but those
    /// whose error is about a file beside them, which memory does not have).
    #[test]
    fn bytes_load_as_the_file_does() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/bad-input");
        let mut compared = 0;
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            let ext = path.extension().map(|e| e.to_string_lossy().to_lowercase());
            if !matches!(ext.as_deref(), Some("obj" | "ply" | "stl" | "gltf" | "glb"))
                || path.is_dir()
            {
                continue;
            }
            let bytes = std::fs::read(&path).unwrap();
            let name = path.display().to_string();
            let from_file = load_model(&path).map(|m| m.warnings);
            let from_bytes = load_model_from_bytes(&bytes, &name).map(|m| m.warnings);
            // (a glTF's external buffer or an OBJ's material library: memory has no
            // folder to find them in)
            let beside = match &from_bytes {
                Err(e) => e.to_string().contains("no directory was given"),
                Ok(w) => w
                    .iter()
                    .any(|w| w.contains("a mesh loaded from memory has no folder")),
            };
            if beside {
                continue;
            }
            match (&from_file, &from_bytes) {
                (Err(a), Err(b)) => assert_eq!(a.to_string(), b.to_string()),
                (Ok(a), Ok(b)) => assert_eq!(a, b, "{name}"),
                _ => panic!("{name}: {from_file:?} from the file, {from_bytes:?} from bytes"),
            }
            compared += 1;
        }
        assert!(compared >= 20, "only {compared} files compared");
        let e = load_model_from_bytes(b"v 0 0 0", "mesh.xyz").unwrap_err();
        assert!(matches!(e, LoadError::UnknownFormat { .. }), "{e}");
        let e = load_model_from_bytes(b"", "a.obj").unwrap_err();
        assert_eq!(e.to_string(), "a.obj: the file is empty (0 bytes)");
    }

    #[test]
    fn unknown_extension_is_an_error_naming_the_file() {
        let e = load_model(Path::new("mesh.xyz")).unwrap_err();
        assert!(matches!(e, LoadError::UnknownFormat { .. }));
        assert!(
            e.to_string().starts_with("mesh.xyz: unknown mesh format"),
            "{e}"
        );
    }

    #[test]
    fn missing_file_reports_the_os_reason() {
        let path = temp_path("does-not-exist.STL");
        let e = load_model(&path).unwrap_err();
        let msg = e.to_string();
        assert!(matches!(e, LoadError::Io { .. }));
        assert!(msg.contains("does-not-exist.STL"), "{msg}");
        assert!(msg.contains("os error"), "{msg}");
    }

    #[test]
    fn extension_dispatch_is_case_insensitive() {
        let path = temp_path("tri.StL");
        std::fs::write(
            &path,
            "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n\
             vertex 0 1 0\nendloop\nendfacet\nendsolid t\n",
        )
        .unwrap();
        let m = load_model(&path).unwrap();
        assert_eq!(m.triangle_count(), 1);
    }

    #[test]
    fn an_empty_mesh_file_is_an_error_in_every_format() {
        for name in ["e.obj", "e.ply", "e.stl", "e.gltf", "e.glb"] {
            let path = temp_path(name);
            std::fs::write(&path, b"").unwrap();
            let msg = load_model(&path).unwrap_err().to_string();
            assert!(
                msg.contains(name) && msg.contains("the file is empty"),
                "{msg}"
            );
        }
    }

    #[test]
    fn a_glb_without_the_magic_is_named_as_such() {
        let path = temp_path("m.glb");
        std::fs::write(&path, b"{\"asset\": {\"version\": \"2.0\"}}").unwrap();
        let msg = load_model(&path).unwrap_err().to_string();
        assert!(msg.contains("not a GLB file"), "{msg}");
    }

    /// A concave 60-gon in the plane z = 0.5 (tilted copies below): a C-shaped ring,
    /// the outer arc counter-clockwise and the inner one back, 30 corners each.
    fn c_ring() -> Vec<glam::Vec3> {
        let arc = |r: f32, k: usize| {
            let a = 0.4 + k as f32 / 29.0 * (std::f32::consts::TAU - 0.8);
            glam::Vec3::new(r * a.cos(), r * a.sin(), 0.5)
        };
        (0..30)
            .map(|k| arc(2.0, k))
            .chain((0..30).rev().map(|k| arc(1.0, k)))
            .collect()
    }

    fn shoelace(p: &[[f64; 2]]) -> f64 {
        (0..p.len())
            .map(|k| {
                let (a, b) = (p[k], p[(k + 1) % p.len()]);
                a[0] * b[1] - a[1] * b[0]
            })
            .sum::<f64>()
            / 2.0
    }

    fn inside(p: &[[f64; 2]], x: [f64; 2]) -> bool {
        let mut c = false;
        for k in 0..p.len() {
            let (a, b) = (p[k], p[(k + 1) % p.len()]);
            if (a[1] > x[1]) != (b[1] > x[1])
                && x[0] < (b[0] - a[0]) * (x[1] - a[1]) / (b[1] - a[1]) + a[0]
            {
                c = !c;
            }
        }
        c
    }

    #[test]
    fn a_concave_ring_is_not_filled_across_its_concavity() {
        let rotations = [
            glam::Mat3::IDENTITY,
            glam::Mat3::from_rotation_x(1.2),
            glam::Mat3::from_rotation_y(-2.0) * glam::Mat3::from_rotation_x(0.3),
            glam::Mat3::from_rotation_x(std::f32::consts::PI), // seen from below
        ];
        for r in rotations {
            let positions: Vec<glam::Vec3> = c_ring().into_iter().map(|p| r * p).collect();
            let polygon: Vec<u32> = (0..60).collect();
            let mut t = Vec::new();
            push_polygon(&mut t, &polygon, &positions);
            let q = project(&polygon, &positions).unwrap();
            let area = shoelace(&q);
            assert!(area > 0.0, "projected counter-clockwise");
            let mut covered = 0.0;
            for tri in &t {
                let [a, b, c] = tri.map(|i| q[i as usize]);
                let twice = cross2(a, b, c);
                assert!(twice > 0.0, "wound like the polygon: {tri:?}");
                covered += twice / 2.0;
                let centroid = [(a[0] + b[0] + c[0]) / 3.0, (a[1] + b[1] + c[1]) / 3.0];
                assert!(inside(&q, centroid), "{tri:?} lies outside the ring");
                // the winding in 3D agrees with the polygon's Newell normal
                let n = (positions[tri[1] as usize] - positions[tri[0] as usize])
                    .cross(positions[tri[2] as usize] - positions[tri[0] as usize]);
                assert!(n.dot(r * glam::Vec3::Z) > 0.0);
            }
            assert!((covered - area).abs() < 1e-6 * area, "{covered} vs {area}");
            // the fan would cover the gap of the C (and more than the area)
            let mut fan = Vec::new();
            push_fan(&mut fan, &polygon);
            let fan_abs: f64 = fan
                .iter()
                .map(|tri| {
                    cross2(q[tri[0] as usize], q[tri[1] as usize], q[tri[2] as usize]).abs() / 2.0
                })
                .sum();
            assert!(fan_abs > area * 1.1);
        }
    }

    #[test]
    fn convex_polygons_keep_the_fan_order() {
        let square = [
            glam::Vec3::ZERO,
            glam::Vec3::X,
            glam::Vec3::new(1.0, 1.0, 0.0),
            glam::Vec3::Y,
        ];
        let mut t = Vec::new();
        push_polygon(&mut t, &[0, 1, 2, 3], &square);
        assert_eq!(t, vec![[0, 1, 2], [0, 2, 3]]);
        // a concave quad (an arrow head) is split at its reflex corner
        let arrow = [
            glam::Vec3::ZERO,
            glam::Vec3::new(2.0, 1.0, 0.0),
            glam::Vec3::new(0.0, 2.0, 0.0),
            glam::Vec3::new(0.5, 1.0, 0.0),
        ];
        let mut t = Vec::new();
        push_polygon(&mut t, &[0, 1, 2, 3], &arrow);
        assert_eq!(t.len(), 2);
        assert!(t.iter().all(|tri| tri.contains(&3)), "{t:?}");
        // a pentagram turns the same way at every corner but is not convex
        let star: Vec<glam::Vec3> = (0..5)
            .map(|k| {
                let a = k as f32 * 2.0 * std::f32::consts::TAU / 5.0;
                glam::Vec3::new(a.cos(), a.sin(), 0.0)
            })
            .collect();
        assert!(is_concave(&[0, 1, 2, 3, 4], &star));
        // unprojectable polygons fall back to the fan
        let mut t = Vec::new();
        push_polygon(&mut t, &[0, 1, 2, 3], &[glam::Vec3::NAN; 4]);
        assert_eq!(t, vec![[0, 1, 2], [0, 2, 3]]);
    }

    #[test]
    fn random_polygons_triangulate_without_panicking() {
        let mut rng = crate::test_rng::XorShift64(19);
        for n in 4..40 {
            for _ in 0..20 {
                let positions: Vec<glam::Vec3> = (0..n)
                    .map(|_| {
                        glam::Vec3::new(
                            rng.unit() * 4.0 - 2.0,
                            rng.unit() * 4.0 - 2.0,
                            rng.unit() * 0.01,
                        )
                    })
                    .collect();
                let polygon: Vec<u32> = (0..n as u32).collect();
                let mut t = Vec::new();
                push_polygon(&mut t, &polygon, &positions);
                assert!(!t.is_empty() && t.iter().flatten().all(|&i| i < n as u32));
            }
        }
    }

    #[test]
    fn a_mesh_of_degenerate_faces_warns_no_faces_to_draw() {
        let path = temp_path("flat.obj");
        // a zero-area triangle, one with a repeated corner, one with a NaN corner
        std::fs::write(
            &path,
            "v 0 0 0\nv 1 0 0\nv 2 0 0\nv nan 0 0\nf 1 2 3\nf 1 1 2\nf 4 1 2\n",
        )
        .unwrap();
        let m = load_model(&path).unwrap();
        assert_eq!(m.triangle_count(), 3);
        let w = m.warnings.last().expect("a warning");
        assert!(
            w.ends_with(
                "flat.obj: all 3 faces are degenerate (zero area or not finite): no faces to draw"
            ),
            "{w}"
        );
        // one good face is enough
        std::fs::write(
            &path,
            "v 0 0 0\nv 1 0 0\nv 2 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 4\n",
        )
        .unwrap();
        assert!(load_model(&path).unwrap().warnings.is_empty());
    }

    #[test]
    fn fans() {
        let mut t = Vec::new();
        push_fan(&mut t, &[4, 5, 6, 7]);
        assert_eq!(t, vec![[4, 5, 6], [4, 6, 7]]);
        push_fan(&mut t, &[1, 2]);
        assert_eq!(t.len(), 2);
    }
}

#[cfg(test)]
pub(crate) use tests::temp_path;

/// Throwaway checks against the real meshes in `/work/shared/meshes` (not part of the
/// test suite: they read files outside the repository). Run with
/// `cargo test --lib io::shared_meshes -- --ignored --nocapture`.
#[cfg(test)]
mod shared_meshes {
    use super::*;

    /// What the crease-angle normals cost beside the plain ones (printed, never
    /// compared: no timing decides a test).
    #[test]
    #[ignore = "reads /work/shared/meshes, outside the repository"]
    fn crease_normals_cost() {
        use crate::mesh::{NormalWeighting, DEFAULT_CREASE_DEG};
        for name in [
            "stanford-bunny.obj",
            "igea.ply",
            "teapot.obj",
            "fandisk.obj",
        ] {
            let m = load_model(&Path::new("/work/shared/meshes").join(name)).unwrap();
            let mesh = &m.parts[0].mesh;
            let t = std::time::Instant::now();
            let mut plain = mesh.clone();
            plain.compute_normals(NormalWeighting::Uniform);
            let dt_plain = t.elapsed();
            let t = std::time::Instant::now();
            let mut creased = mesh.clone();
            creased.compute_creased_normals(NormalWeighting::Uniform, DEFAULT_CREASE_DEG, &[]);
            let dt = t.elapsed();
            println!(
                "{name:20} {:7} triangles: plain {:6.1} ms, creased {:6.1} ms; {} -> {} vertices",
                mesh.triangles.len(),
                dt_plain.as_secs_f64() * 1e3,
                dt.as_secs_f64() * 1e3,
                mesh.positions.len(),
                creased.positions.len()
            );
        }
    }

    #[test]
    #[ignore = "reads /work/shared/meshes, outside the repository"]
    fn load_every_shared_mesh() {
        let dir = Path::new("/work/shared/meshes");
        let mut names: Vec<_> = std::fs::read_dir(dir)
            .unwrap()
            .filter_map(|e| e.ok())
            .map(|e| e.path())
            .filter(|p| p.extension().is_some_and(|e| e != "md"))
            .collect();
        names.sort();
        for path in names {
            let t = std::time::Instant::now();
            let m = load_model(&path).unwrap_or_else(|e| panic!("{e}"));
            let dt = t.elapsed();
            println!(
                "{:24} {:3} parts {:7} vertices {:7} triangles  normals {:5} uv {:5} materials {}  {:7.1} ms",
                path.file_name().unwrap().to_string_lossy(),
                m.parts.len(),
                m.vertex_count(),
                m.triangle_count(),
                m.parts.iter().all(|p| p.mesh.has_normals()),
                m.parts.iter().all(|p| !p.mesh.texcoords.is_empty()),
                m.parts.iter().filter(|p| p.material.is_some()).count(),
                dt.as_secs_f64() * 1e3
            );
            for w in &m.warnings {
                println!("    warning: {w}");
            }
            // Winding consistency: a directed edge used twice means two neighbours
            // disagree about which side is the front.
            for p in &m.parts {
                let mut seen = std::collections::HashSet::new();
                let (mut edges, mut clashes) = (0usize, 0usize);
                for t in &p.mesh.triangles {
                    for (a, b) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
                        edges += 1;
                        if !seen.insert((a, b)) {
                            clashes += 1;
                        }
                    }
                }
                let b = p.mesh.bounds();
                println!(
                    "    part '{}': {clashes} of {edges} directed edges repeated; bounds {b:?}",
                    p.name
                );
                if let Some(mat) = &p.material {
                    println!("    material {mat:?}");
                }
            }
        }
    }
}

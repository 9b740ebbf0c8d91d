//! Mesh file loaders: OBJ (with MTL), PLY, STL and glTF 2.0.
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

pub mod gltf;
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
}

impl LoadError {
    /// The file the error is about.
    pub fn file(&self) -> &str {
        match self {
            LoadError::Io { file, .. }
            | LoadError::UnknownFormat { file, .. }
            | LoadError::Syntax { file, .. }
            | LoadError::Invalid { file, .. } => file,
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

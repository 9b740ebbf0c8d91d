//! `polyshade.Mesh`: one or more triangle meshes (the parts of a file, each with the
//! material the file gives it), ready to render: normals computed as the command line
//! computes them for a mesh that has none.

use crate::errors;
use glam::{Vec3, Vec4};
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use polyshade::mesh::{NormalWeighting, DEFAULT_CREASE_DEG};
use polyshade::{Material, Mesh};
use pyo3::prelude::*;
use std::path::Path;
use std::sync::Arc;

/// A point as Python gets it.
type Xyz = (f32, f32, f32);

/// One part of a mesh and the material its file gives it, as the scene resolver
/// takes them.
pub type Parts = Vec<(Arc<Mesh>, Option<Material>)>;

/// A triangle mesh for `polyshade.render`: from numpy arrays
/// (`Mesh(vertices, faces, normals=None, colors=None)`), from a file
/// (`Mesh.load(path)`, any format `polyshade render` reads) or generated
/// (`Mesh.generate("uv_sphere", slices=32, stacks=16)`). A mesh without normals
/// gets the command line's: uniform-weighted vertex normals, split at creases sharper
/// than 60 degrees (which may add vertices).
#[pyclass(name = "Mesh", module = "polyshade", frozen)]
pub struct PyMesh {
    pub parts: Parts,
    path: Option<String>,
    warnings: Vec<String>,
}

/// The normals `polyshade render` gives a mesh (`--normals file`, the default, with
/// `--crease 60`): the file's when it has them, else creased uniform normals.
/// (Duplicates `cli::inputs::prepare_mesh` for its default options, three lines.)
pub fn prepare(mut mesh: Mesh, facets: &[Vec3]) -> Mesh {
    if !mesh.has_normals() {
        mesh.compute_creased_normals(NormalWeighting::Uniform, DEFAULT_CREASE_DEG, facets);
    }
    mesh
}

/// Loads a mesh file into parts, as `polyshade render` does (`load_parts`), with the
/// loader's warnings. Errors carry the command line's message.
pub fn load_parts(path: &Path) -> Result<(Parts, Vec<String>), crate::state::Fail> {
    use crate::state::Fail;
    if path.is_dir() {
        return Err(Fail::File(format!(
            "{}: is a directory, not an input file",
            path.display()
        )));
    }
    // the command line's default limit: a giant file is refused before it is read
    let limits = polyshade::io::LoadOptions {
        max_triangles: Some(polyshade::io::DEFAULT_MAX_TRIANGLES),
    };
    let model = polyshade::io::load_model_with(path, &limits).map_err(|e| match e {
        polyshade::io::LoadError::Io { .. } => Fail::File(e.to_string()),
        _ => Fail::Mesh(e.to_string()),
    })?;
    let mut warnings = model.warnings.clone();
    if model.triangle_count() == 0 {
        warnings.push(format!(
            "{}: the mesh has no faces; the image shows only the background",
            path.display()
        ));
    }
    let parts = model
        .parts
        .into_iter()
        .map(|p| (Arc::new(prepare(p.mesh, &p.facet_normals)), p.material))
        .collect();
    Ok((parts, warnings))
}

/// `numpy.ascontiguousarray(value, dtype)`.
fn contiguous<'py>(value: &Bound<'py, PyAny>, dtype: &str) -> PyResult<Bound<'py, PyAny>> {
    let np = value.py().import("numpy")?;
    np.call_method1("ascontiguousarray", (value, dtype))
}

/// An `(n, k)` float32 array of a name, with `k` one of `widths`.
fn float_rows<'py>(
    value: &Bound<'py, PyAny>,
    name: &str,
    widths: &[usize],
) -> PyResult<PyReadonlyArray2<'py, f32>> {
    let arr = contiguous(value, "float32")
        .map_err(|e| errors::mesh(&format!("{name}: not an array of numbers ({e})")))?;
    let shape: Vec<usize> = arr.getattr("shape")?.extract()?;
    if shape.len() != 2 || !widths.contains(&shape[1]) {
        let want = widths
            .iter()
            .map(|w| format!("(n, {w})"))
            .collect::<Vec<_>>()
            .join(" or ");
        return Err(errors::mesh(&format!(
            "{name}: expected an array of shape {want}, got shape {shape:?}"
        )));
    }
    let arr = arr.cast_into::<PyArray2<f32>>()?;
    Ok(arr.readonly())
}

fn vec3s(a: &PyReadonlyArray2<'_, f32>) -> PyResult<Vec<Vec3>> {
    let s = a.as_slice()?;
    Ok(s.chunks_exact(3).map(Vec3::from_slice).collect())
}

impl PyMesh {
    /// A mesh of parts (loaded, generated or given).
    pub fn of(parts: Parts, path: Option<String>, warnings: Vec<String>) -> PyMesh {
        PyMesh {
            parts,
            path,
            warnings,
        }
    }

    fn concat<T: Copy>(&self, of: impl Fn(&Mesh) -> &[T]) -> Vec<T> {
        self.parts
            .iter()
            .flat_map(|(m, _)| of(m).to_vec())
            .collect()
    }
}

#[pymethods]
impl PyMesh {
    #[new]
    #[pyo3(signature = (vertices, faces, normals=None, colors=None))]
    fn new(
        py: Python<'_>,
        vertices: &Bound<'_, PyAny>,
        faces: &Bound<'_, PyAny>,
        normals: Option<&Bound<'_, PyAny>>,
        colors: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<PyMesh> {
        crate::guard(|| {
            let v = float_rows(vertices, "vertices", &[3])?;
            let positions = vec3s(&v)?;
            let n = positions.len();
            let triangles = faces_of(faces, n)?;
            let normals = match normals {
                None => Vec::new(),
                Some(a) => {
                    let a = float_rows(a, "normals", &[3])?;
                    if a.shape()[0] != n {
                        return Err(errors::mesh(&format!(
                            "normals: {} rows for {n} vertices",
                            a.shape()[0]
                        )));
                    }
                    vec3s(&a)?
                }
            };
            let colors = match colors {
                None => Vec::new(),
                Some(a) => colors_of(a, n)?,
            };
            let mesh = Mesh {
                positions,
                normals,
                texcoords: Vec::new(),
                colors,
                triangles,
            };
            mesh.validate().map_err(|e| errors::mesh(&e))?;
            let mesh = py.detach(|| prepare(mesh, &[]));
            Ok(PyMesh::of(vec![(Arc::new(mesh), None)], None, Vec::new()))
        })
    }

    /// Loads a mesh file (OBJ with its MTL, PLY, STL, glTF, GLB), as
    /// `polyshade render FILE` reads it.
    #[staticmethod]
    fn load(py: Python<'_>, path: std::path::PathBuf) -> PyResult<PyMesh> {
        crate::guard(|| {
            let display = path.display().to_string();
            let (parts, warnings) = py.detach(|| load_parts(&path)).map_err(|e| e.into_py())?;
            Ok(PyMesh::of(parts, Some(display), warnings))
        })
    }

    /// A generated shape, as a scene file's `generate` table names it:
    /// `Mesh.generate("uv_sphere", slices=32, stacks=16)`, `Mesh.generate("torus",
    /// major_radius=1, minor_radius=0.4, major_segments=32, minor_segments=14)`,
    /// `"cube"`, `"open_box"`, `"plane_grid"`, `"icosphere"` (docs/scene-format.md).
    #[staticmethod]
    #[pyo3(signature = (name, **params))]
    fn generate(
        py: Python<'_>,
        name: &str,
        params: Option<&Bound<'_, pyo3::types::PyDict>>,
    ) -> PyResult<PyMesh> {
        crate::guard(|| {
            let params = match params {
                Some(p) => py
                    .import("json")?
                    .call_method1("dumps", (p,))?
                    .extract::<String>()?,
                None => "{}".to_string(),
            };
            let params: serde_json::Value = serde_json::from_str(&params)
                .map_err(|e| errors::mesh(&format!("generate: {e}")))?;
            let value = serde_json::json!({ name: params });
            let g = polyshade::generate::Generator::from_json(&value, "generate")
                .map_err(|e| errors::mesh(&e.to_string()))?;
            let mesh = py
                .detach(|| polyshade::generate::generate(&g))
                .map_err(|e| errors::mesh(&e.to_string()))?;
            let mesh = py.detach(|| prepare(mesh, &[]));
            Ok(PyMesh::of(vec![(Arc::new(mesh), None)], None, Vec::new()))
        })
    }

    /// Vertex positions of all parts, `(n, 3)` float32 (a copy).
    #[getter]
    fn vertices<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let flat: Vec<f32> = self
            .concat(|m| &m.positions)
            .iter()
            .flat_map(|p| p.to_array())
            .collect();
        let n = flat.len() / 3;
        PyArray1::from_vec(py, flat).reshape([n, 3])
    }

    /// Vertex normals of all parts, `(n, 3)` float32 (a copy).
    #[getter]
    fn normals<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let flat: Vec<f32> = self
            .concat(|m| &m.normals)
            .iter()
            .flat_map(|p| p.to_array())
            .collect();
        let n = flat.len() / 3;
        PyArray1::from_vec(py, flat).reshape([n, 3])
    }

    /// Vertex colors `(n, 4)` float32 in [0, 1], or None when the mesh has none.
    #[getter]
    fn colors<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyArray2<f32>>>> {
        if !self.parts.iter().all(|(m, _)| m.has_colors()) {
            return Ok(None);
        }
        let flat: Vec<f32> = self
            .concat(|m| &m.colors)
            .iter()
            .flat_map(|p| p.to_array())
            .collect();
        let n = flat.len() / 4;
        Ok(Some(PyArray1::from_vec(py, flat).reshape([n, 4])?))
    }

    /// Triangles of all parts as vertex indices, `(m, 3)` uint32 (a copy).
    #[getter]
    fn faces<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<u32>>> {
        let mut flat = Vec::new();
        let mut base = 0u32;
        for (m, _) in &self.parts {
            flat.extend(m.triangles.iter().flatten().map(|&i| i.wrapping_add(base)));
            base = base.wrapping_add(m.positions.len() as u32);
        }
        let n = flat.len() / 3;
        PyArray1::from_vec(py, flat).reshape([n, 3])
    }

    /// Number of triangles.
    #[getter]
    fn triangle_count(&self) -> usize {
        self.parts.iter().map(|(m, _)| m.triangle_count()).sum()
    }

    /// Number of vertices.
    #[getter]
    fn vertex_count(&self) -> usize {
        self.parts.iter().map(|(m, _)| m.positions.len()).sum()
    }

    /// Number of parts (a file's groups or glTF meshes; 1 for arrays).
    #[getter]
    fn part_count(&self) -> usize {
        self.parts.len()
    }

    /// The file the mesh was loaded from, or None.
    #[getter]
    fn path(&self) -> Option<String> {
        self.path.clone()
    }

    /// What the loader ignored or approximated, one sentence each.
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.warnings.clone()
    }

    /// `(low, high)` corners of the bounding box of the vertices faces use, or None.
    #[getter]
    fn bounds(&self) -> Option<(Xyz, Xyz)> {
        let mut lo = Vec3::splat(f32::INFINITY);
        let mut hi = Vec3::splat(f32::NEG_INFINITY);
        for (m, _) in &self.parts {
            if let Some((a, b)) = m.bounds() {
                lo = lo.min(a);
                hi = hi.max(b);
            }
        }
        lo.is_finite().then_some((lo.into(), hi.into()))
    }

    fn __repr__(&self) -> String {
        format!(
            "polyshade.Mesh({} vertices, {} triangles{}{})",
            self.vertex_count(),
            self.triangle_count(),
            if self.parts.len() > 1 {
                format!(", {} parts", self.parts.len())
            } else {
                String::new()
            },
            self.path
                .as_ref()
                .map(|p| format!(", from {p:?}"))
                .unwrap_or_default()
        )
    }
}

/// `faces` as triangles: an `(m, 3)` integer array whose every index is in `0..n`.
fn faces_of(faces: &Bound<'_, PyAny>, n: usize) -> PyResult<Vec<[u32; 3]>> {
    let np = faces.py().import("numpy")?;
    let arr = np.call_method1("asarray", (faces,))?;
    let kind: String = arr.getattr("dtype")?.getattr("kind")?.extract()?;
    let shape: Vec<usize> = arr.getattr("shape")?.extract()?;
    if shape.len() != 2 || shape[1] != 3 {
        return Err(errors::mesh(&format!(
            "faces: expected an integer array of shape (m, 3) (triangles), got shape {shape:?}"
        )));
    }
    if !matches!(kind.as_str(), "i" | "u") && shape[0] > 0 {
        return Err(errors::mesh(&format!(
            "faces: expected integer vertex indices, got dtype {}",
            arr.getattr("dtype")?.str()?
        )));
    }
    let arr = contiguous(&arr, "int64")?.cast_into::<PyArray2<i64>>()?;
    let ro = arr.readonly();
    let s = ro.as_slice()?;
    let mut out = Vec::with_capacity(s.len() / 3);
    for (t, tri) in s.chunks_exact(3).enumerate() {
        let mut ix = [0u32; 3];
        for (c, &i) in tri.iter().enumerate() {
            if i < 0 || i as u64 >= n as u64 {
                return Err(errors::mesh(&format!(
                    "faces[{t}, {c}]: vertex index {i} is out of range (the mesh has {n} vertices)"
                )));
            }
            ix[c] = i as u32;
        }
        out.push(ix);
    }
    Ok(out)
}

/// Vertex colors: `(n, 3)` or `(n, 4)`, floats in [0, 1] or uint8 (divided by 255).
fn colors_of(value: &Bound<'_, PyAny>, n: usize) -> PyResult<Vec<Vec4>> {
    let np = value.py().import("numpy")?;
    let arr = np.call_method1("asarray", (value,))?;
    let is_u8 = arr.getattr("dtype")?.str()? == "uint8";
    let a = float_rows(&arr, "colors", &[3, 4])?;
    let (rows, width) = (a.shape()[0], a.shape()[1]);
    if rows != n {
        return Err(errors::mesh(&format!(
            "colors: {rows} rows for {n} vertices"
        )));
    }
    let scale = if is_u8 { 1.0 / 255.0 } else { 1.0 };
    let s = a.as_slice()?;
    let mut out = Vec::with_capacity(n);
    for (i, c) in s.chunks_exact(width).enumerate() {
        let rgba = Vec4::new(
            c[0] * scale,
            c[1] * scale,
            c[2] * scale,
            if width == 4 { c[3] * scale } else { 1.0 },
        );
        if !rgba.is_finite() || rgba.min_element() < 0.0 || rgba.max_element() > 1.0 {
            return Err(errors::mesh(&format!(
                "colors[{i}]: each channel must be in [0, 1], got {:?}",
                rgba.to_array()
            )));
        }
        out.push(rgba);
    }
    Ok(out)
}

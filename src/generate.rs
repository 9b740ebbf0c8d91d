//! Procedural meshes: the generators of the conformance suite (its README, section
//! "Procedural meshes"; `tools/genmesh.py` is the reference implementation).
//!
//! Every generator computes in f64 with the README's formulas, in the same order of
//! operations as the reference, and rounds to f32 once, at the end (in [`expand`]).
//! The result is therefore bit-identical to reading the suite's OBJ files, which
//! carry 9 significant digits (enough to round-trip f32).
//!
//! A generator first produces an *indexed* mesh: f64 positions, f64 normals and
//! triangles whose corners are (position index, normal index) pairs. [`expand`] turns
//! that into a [`Mesh`] the way the reference's `expand_mesh` does: a vertex is a
//! distinct (position, normal) pair, numbered in order of first appearance over the
//! triangle corners in order; the triangles keep their order.
//!
//! Sizes are limited to [`MAX_TRIANGLES`] triangles, checked with
//! [`Generator::triangle_count`] before anything is allocated, so that an absurd
//! request (`{"uv_sphere": {"slices": 4000000000, "stacks": 4000000000}}`) is an error
//! rather than an out-of-memory abort.

use crate::mesh::Mesh;
use glam::DVec3;
use std::collections::HashMap;
use std::f64::consts::PI;
use thiserror::Error;

/// The most triangles a generator may produce: 2^24 (16,777,216).
///
/// A generated mesh of that size takes about 1 GiB at its peak (the f64 indexed form,
/// the expansion table and the f32 result), which is as much as a test machine should
/// spend on one mesh; the suite's largest (benchmark) meshes have about 10^6.
pub const MAX_TRIANGLES: u64 = 1 << 24;

/// A procedural mesh and its parameters, as the case format names them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Generator {
    /// Unit sphere, axis +y, `slices` around (>= 3) and `stacks` pole to pole (>= 2).
    UvSphere {
        slices: u32,
        stacks: u32,
        faceted: bool,
    },
    /// Torus around +y, `0 < minor_radius < major_radius`, segments >= 3.
    Torus {
        major_radius: f64,
        minor_radius: f64,
        major_segments: u32,
        minor_segments: u32,
        faceted: bool,
    },
    /// The cube [-1, 1]^3, each face an n x n grid (n >= 1), one normal per face.
    Cube { divisions: u32 },
    /// The cube without its +y face.
    OpenBox { divisions: u32 },
    /// The square [-1, 1]^2 in the plane y = 0 as an n x n grid, normal +y.
    PlaneGrid { n: u32 },
    /// An icosahedron subdivided `subdivisions` times, projected on the unit sphere.
    Icosphere { subdivisions: u32, faceted: bool },
}

/// Why a generator specification was rejected. The Display form starts with the path
/// of the offending field, e.g. `case.mesh.generate.uv_sphere.slices: ...`.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum GenerateError {
    /// The JSON is not a valid generator specification (shape, names, types).
    #[error("{field}: {message}")]
    Spec { field: String, message: String },
    /// A parameter is outside its allowed range.
    #[error("{field}: {message}")]
    Range { field: String, message: String },
    /// The mesh would have more than [`MAX_TRIANGLES`] triangles.
    #[error("{field}: {triangles} triangles, more than the limit of {limit}", limit = MAX_TRIANGLES)]
    TooLarge { field: String, triangles: u64 },
    /// A faceted mesh has a triangle without a face normal (zero or non-finite area).
    #[error("{field}: triangle {triangle} is degenerate, it has no face normal")]
    Degenerate { field: String, triangle: usize },
}

impl GenerateError {
    /// The path of the field the error is about.
    pub fn field(&self) -> &str {
        match self {
            GenerateError::Spec { field, .. }
            | GenerateError::Range { field, .. }
            | GenerateError::TooLarge { field, .. }
            | GenerateError::Degenerate { field, .. } => field,
        }
    }

    fn prefixed(mut self, prefix: &str) -> Self {
        let field = match &mut self {
            GenerateError::Spec { field, .. }
            | GenerateError::Range { field, .. }
            | GenerateError::TooLarge { field, .. }
            | GenerateError::Degenerate { field, .. } => field,
        };
        if !prefix.is_empty() {
            *field = format!("{prefix}.{field}");
        }
        self
    }
}

fn spec_error(field: impl Into<String>, message: impl Into<String>) -> GenerateError {
    GenerateError::Spec {
        field: field.into(),
        message: message.into(),
    }
}

fn range_error(field: impl Into<String>, message: impl Into<String>) -> GenerateError {
    GenerateError::Range {
        field: field.into(),
        message: message.into(),
    }
}

/// The generator names of the case format, in the README's order.
pub const GENERATOR_NAMES: [&str; 6] = [
    "uv_sphere",
    "torus",
    "cube",
    "open_box",
    "plane_grid",
    "icosphere",
];

/// The parameters of one generator: (name, kind, required).
fn schema(name: &str) -> &'static [(&'static str, Kind, bool)] {
    match name {
        "uv_sphere" => &[
            ("slices", Kind::Int, true),
            ("stacks", Kind::Int, true),
            ("faceted", Kind::Bool, false),
        ],
        "torus" => &[
            ("major_radius", Kind::Float, true),
            ("minor_radius", Kind::Float, true),
            ("major_segments", Kind::Int, true),
            ("minor_segments", Kind::Int, true),
            ("faceted", Kind::Bool, false),
        ],
        "cube" | "open_box" => &[("divisions", Kind::Int, false)],
        "plane_grid" => &[("n", Kind::Int, true)],
        "icosphere" => &[
            ("subdivisions", Kind::Int, true),
            ("faceted", Kind::Bool, false),
        ],
        _ => &[],
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    Int,
    Float,
    Bool,
}

/// Strictly typed access to a validated parameter object.
struct Params<'a> {
    map: &'a serde_json::Map<String, serde_json::Value>,
    prefix: String,
}

impl Params<'_> {
    fn field(&self, key: &str) -> String {
        format!("{}.{}", self.prefix, key)
    }

    /// A JSON integer that fits u32 (negative ones are range errors).
    fn int(&self, key: &str, default: Option<u32>) -> Result<u32, GenerateError> {
        let Some(v) = self.map.get(key) else {
            return default.ok_or_else(|| spec_error(self.field(key), "missing parameter"));
        };
        let field = self.field(key);
        let serde_json::Value::Number(num) = v else {
            return Err(spec_error(field, format!("expected an integer, got {v}")));
        };
        if let Some(u) = num.as_u64() {
            u32::try_from(u)
                .map_err(|_| range_error(field, format!("{u} is too large (at most {})", u32::MAX)))
        } else if let Some(i) = num.as_i64() {
            Err(range_error(field, format!("{i} is negative")))
        } else {
            Err(spec_error(field, format!("expected an integer, got {v}")))
        }
    }

    fn float(&self, key: &str) -> Result<f64, GenerateError> {
        let field = self.field(key);
        match self.map.get(key) {
            None => Err(spec_error(field, "missing parameter")),
            Some(serde_json::Value::Number(num)) => num
                .as_f64()
                .filter(|x| x.is_finite())
                .ok_or_else(|| range_error(field, format!("{num} is not a finite number"))),
            Some(v) => Err(spec_error(field, format!("expected a number, got {v}"))),
        }
    }

    fn boolean(&self, key: &str) -> Result<bool, GenerateError> {
        match self.map.get(key) {
            None => Ok(false),
            Some(serde_json::Value::Bool(b)) => Ok(*b),
            Some(v) => Err(spec_error(
                self.field(key),
                format!("expected true or false, got {v}"),
            )),
        }
    }
}

impl Generator {
    /// Parses a case's `{"generate": SPEC}` value, e.g.
    /// `{"uv_sphere": {"slices": 1024, "stacks": 512}}`, strictly: exactly one known
    /// generator name; no unknown or missing (required) parameters; integers must be
    /// JSON integers, booleans JSON booleans, floats JSON numbers. The parameters are
    /// then range-checked and the size limit applied ([`Generator::validate`]).
    /// Errors name the field under `path`, e.g. `case.mesh.generate.uv_sphere.slices`.
    pub fn from_json(spec: &serde_json::Value, path: &str) -> Result<Generator, GenerateError> {
        let names = GENERATOR_NAMES.join(", ");
        let obj = match spec {
            serde_json::Value::Object(obj) if obj.len() == 1 => obj,
            _ => {
                return Err(spec_error(
                    path,
                    format!("must be an object with exactly one generator name, one of {names}"),
                ))
            }
        };
        let (name, params) = obj.iter().next().expect("one entry");
        if !GENERATOR_NAMES.contains(&name.as_str()) {
            return Err(spec_error(
                path,
                format!("unknown generator {name:?}; known: {names}"),
            ));
        }
        let prefix = join(path, name);
        let serde_json::Value::Object(map) = params else {
            return Err(spec_error(prefix, "must be an object of parameters"));
        };
        let schema = schema(name);
        for key in map.keys() {
            if !schema.iter().any(|(k, _, _)| k == key) {
                let known: Vec<_> = schema.iter().map(|(k, _, _)| *k).collect();
                return Err(spec_error(
                    join(&prefix, key),
                    format!("unknown parameter; known: {}", known.join(", ")),
                ));
            }
        }
        // Report a missing required parameter or a type error in schema order, before
        // any range check, so that the first problem named is the first field.
        let p = Params { map, prefix };
        for (key, kind, required) in schema {
            match kind {
                Kind::Int => p.int(key, (!required).then_some(1)).map(|_| ()),
                Kind::Float => p.float(key).map(|_| ()),
                Kind::Bool => p.boolean(key).map(|_| ()),
            }?;
        }
        let g = match name.as_str() {
            "uv_sphere" => Generator::UvSphere {
                slices: p.int("slices", None)?,
                stacks: p.int("stacks", None)?,
                faceted: p.boolean("faceted")?,
            },
            "torus" => Generator::Torus {
                major_radius: p.float("major_radius")?,
                minor_radius: p.float("minor_radius")?,
                major_segments: p.int("major_segments", None)?,
                minor_segments: p.int("minor_segments", None)?,
                faceted: p.boolean("faceted")?,
            },
            "cube" => Generator::Cube {
                divisions: p.int("divisions", Some(1))?,
            },
            "open_box" => Generator::OpenBox {
                divisions: p.int("divisions", Some(1))?,
            },
            "plane_grid" => Generator::PlaneGrid {
                n: p.int("n", None)?,
            },
            "icosphere" => Generator::Icosphere {
                subdivisions: p.int("subdivisions", None)?,
                faceted: p.boolean("faceted")?,
            },
            _ => unreachable!("checked against GENERATOR_NAMES"),
        };
        g.validate().map_err(|e| e.prefixed(path))?;
        Ok(g)
    }

    /// The case format's name of the generator (`uv_sphere`, ...).
    pub fn name(&self) -> &'static str {
        match self {
            Generator::UvSphere { .. } => "uv_sphere",
            Generator::Torus { .. } => "torus",
            Generator::Cube { .. } => "cube",
            Generator::OpenBox { .. } => "open_box",
            Generator::PlaneGrid { .. } => "plane_grid",
            Generator::Icosphere { .. } => "icosphere",
        }
    }

    /// The number of triangles the generator makes (saturating at `u64::MAX`):
    /// uv sphere 2S(T-1), torus 2UV, cube 12n^2, open box 10n^2, grid 2n^2,
    /// icosphere 20 * 4^k. Computed without generating anything.
    pub fn triangle_count(&self) -> u64 {
        let sq = |n: u32| (n as u64) * (n as u64);
        match *self {
            Generator::UvSphere { slices, stacks, .. } => {
                (slices as u64 * (stacks as u64).saturating_sub(1)).saturating_mul(2)
            }
            Generator::Torus {
                major_segments,
                minor_segments,
                ..
            } => (major_segments as u64 * minor_segments as u64).saturating_mul(2),
            Generator::Cube { divisions } => sq(divisions).saturating_mul(12),
            Generator::OpenBox { divisions } => sq(divisions).saturating_mul(10),
            Generator::PlaneGrid { n } => sq(n).saturating_mul(2),
            Generator::Icosphere { subdivisions, .. } => 4u64
                .checked_pow(subdivisions)
                .and_then(|p| p.checked_mul(20))
                .unwrap_or(u64::MAX),
        }
    }

    /// Checks the parameter ranges (slices >= 3, stacks >= 2, segments >= 3,
    /// 0 < minor_radius < major_radius and both finite, divisions and n >= 1) and the
    /// size limit [`MAX_TRIANGLES`]. Fields are named relative to the generator, e.g.
    /// `uv_sphere.slices`.
    pub fn validate(&self) -> Result<(), GenerateError> {
        let name = self.name();
        let at_least = |key: &str, value: u32, min: u32| {
            if value < min {
                Err(range_error(
                    join(name, key),
                    format!("must be at least {min}, got {value}"),
                ))
            } else {
                Ok(())
            }
        };
        match *self {
            Generator::UvSphere { slices, stacks, .. } => {
                at_least("slices", slices, 3)?;
                at_least("stacks", stacks, 2)?;
            }
            Generator::Torus {
                major_radius,
                minor_radius,
                major_segments,
                minor_segments,
                ..
            } => {
                if !major_radius.is_finite() {
                    return Err(range_error(
                        join(name, "major_radius"),
                        format!("must be finite, got {major_radius}"),
                    ));
                }
                if !(minor_radius > 0.0 && minor_radius < major_radius) {
                    return Err(range_error(
                        join(name, "minor_radius"),
                        format!(
                            "must satisfy 0 < minor_radius < major_radius, got {minor_radius} \
                             with major_radius {major_radius}"
                        ),
                    ));
                }
                at_least("major_segments", major_segments, 3)?;
                at_least("minor_segments", minor_segments, 3)?;
            }
            Generator::Cube { divisions } | Generator::OpenBox { divisions } => {
                at_least("divisions", divisions, 1)?;
            }
            Generator::PlaneGrid { n } => at_least("n", n, 1)?,
            Generator::Icosphere { .. } => {}
        }
        let triangles = self.triangle_count();
        if triangles > MAX_TRIANGLES {
            return Err(GenerateError::TooLarge {
                field: name.to_string(),
                triangles,
            });
        }
        Ok(())
    }
}

fn join(prefix: &str, key: &str) -> String {
    if prefix.is_empty() {
        key.to_string()
    } else {
        format!("{prefix}.{key}")
    }
}

/// A mesh before expansion: f64 positions and normals, and triangles whose corners
/// are (position index, normal index) pairs (what genmesh.py calls a mesh).
struct Indexed {
    positions: Vec<DVec3>,
    normals: Vec<DVec3>,
    faces: Vec<[(u32, u32); 3]>,
}

impl Indexed {
    /// Corners whose normal index is the position index (a smooth mesh whose normal
    /// array parallels its positions).
    fn smooth(positions: Vec<DVec3>, normals: Vec<DVec3>, tris: &[[u32; 3]]) -> Indexed {
        Indexed {
            positions,
            normals,
            faces: tris.iter().map(|t| t.map(|i| (i, i))).collect(),
        }
    }
}

/// Generates the mesh, after [`Generator::validate`].
pub fn generate(g: &Generator) -> Result<Mesh, GenerateError> {
    g.validate()?;
    let m = match *g {
        Generator::UvSphere {
            slices,
            stacks,
            faceted,
        } => {
            let (positions, tris) = uv_sphere(slices, stacks);
            finish(positions, tris, faceted, g.name())?
        }
        Generator::Torus {
            major_radius,
            minor_radius,
            major_segments,
            minor_segments,
            faceted,
        } => {
            let (positions, normals, tris) =
                torus(major_radius, minor_radius, major_segments, minor_segments);
            if faceted {
                facet(positions, &tris, g.name())?
            } else {
                Indexed::smooth(positions, normals, &tris)
            }
        }
        Generator::Cube { divisions } => make_box(divisions, false),
        Generator::OpenBox { divisions } => make_box(divisions, true),
        Generator::PlaneGrid { n } => plane_grid(n),
        Generator::Icosphere {
            subdivisions,
            faceted,
        } => {
            let (positions, tris) = icosphere(subdivisions);
            finish(positions, tris, faceted, g.name())?
        }
    };
    Ok(expand(&m.positions, &m.normals, &m.faces))
}

/// A unit-sphere mesh whose smooth normal is its position, or its faceted form.
fn finish(
    positions: Vec<DVec3>,
    tris: Vec<[u32; 3]>,
    faceted: bool,
    name: &str,
) -> Result<Indexed, GenerateError> {
    if faceted {
        facet(positions, &tris, name)
    } else {
        let normals = positions.clone();
        Ok(Indexed::smooth(positions, normals, &tris))
    }
}

/// One normal per triangle, `normalize(cross(p1 - p0, p2 - p0))` in f64 (the division
/// by the length done per component, as the reference does), at its three corners.
fn facet(positions: Vec<DVec3>, tris: &[[u32; 3]], name: &str) -> Result<Indexed, GenerateError> {
    let mut normals = Vec::with_capacity(tris.len());
    let mut faces = Vec::with_capacity(tris.len());
    for (f, t) in tris.iter().enumerate() {
        let [p0, p1, p2] = t.map(|i| positions[i as usize]);
        let n = cross(p1 - p0, p2 - p0);
        let len = dot(n, n).sqrt();
        if !(len > 0.0 && len.is_finite()) {
            return Err(GenerateError::Degenerate {
                field: name.to_string(),
                triangle: f,
            });
        }
        normals.push(n / len);
        let f = f as u32;
        faces.push([(t[0], f), (t[1], f), (t[2], f)]);
    }
    Ok(Indexed {
        positions,
        normals,
        faces,
    })
}

/// numpy's cross product, component by component.
fn cross(a: DVec3, b: DVec3) -> DVec3 {
    DVec3::new(
        a.y * b.z - a.z * b.y,
        a.z * b.x - a.x * b.z,
        a.x * b.y - a.y * b.x,
    )
}

/// `x*x + y*y + z*z` summed left to right.
fn dot(a: DVec3, b: DVec3) -> f64 {
    a.x * b.x + a.y * b.y + a.z * b.z
}

fn uv_sphere(slices: u32, stacks: u32) -> (Vec<DVec3>, Vec<[u32; 3]>) {
    let (s, t) = (slices, stacks);
    let mut positions = Vec::with_capacity(2 + ((t - 1) * s) as usize);
    positions.push(DVec3::new(0.0, 1.0, 0.0));
    for i in 1..t {
        let phi = (PI * i as f64) / t as f64;
        let (sp, cp) = (phi.sin(), phi.cos());
        for j in 0..s {
            let theta = (2.0 * PI * j as f64) / s as f64;
            let (st, ct) = (theta.sin(), theta.cos());
            positions.push(DVec3::new(sp * st, cp, sp * ct));
        }
    }
    positions.push(DVec3::new(0.0, -1.0, 0.0));
    let south = 1 + (t - 1) * s;
    let r = |i: u32, j: u32| 1 + (i - 1) * s + (j % s);
    let mut tris = Vec::with_capacity(2 * (s * (t - 1)) as usize);
    for j in 0..s {
        tris.push([0, r(1, j), r(1, j + 1)]);
    }
    for i in 1..t - 1 {
        for j in 0..s {
            let (a, b, c, d) = (r(i, j), r(i + 1, j), r(i + 1, j + 1), r(i, j + 1));
            tris.push([a, b, c]);
            tris.push([a, c, d]);
        }
    }
    for j in 0..s {
        tris.push([r(t - 1, j), south, r(t - 1, j + 1)]);
    }
    (positions, tris)
}

fn torus(
    major_radius: f64,
    minor_radius: f64,
    major_segments: u32,
    minor_segments: u32,
) -> (Vec<DVec3>, Vec<DVec3>, Vec<[u32; 3]>) {
    let (big_r, r) = (major_radius, minor_radius);
    let (nu, nv) = (major_segments, minor_segments);
    let count = (nu * nv) as usize;
    let mut positions = Vec::with_capacity(count);
    let mut normals = Vec::with_capacity(count);
    for i in 0..nu {
        let u = (2.0 * PI * i as f64) / nu as f64;
        let (su, cu) = (u.sin(), u.cos());
        for j in 0..nv {
            let v = (2.0 * PI * j as f64) / nv as f64;
            let (sv, cv) = (v.sin(), v.cos());
            let rad = big_r + r * cv;
            positions.push(DVec3::new(rad * cu, r * sv, rad * su));
            normals.push(DVec3::new(cv * cu, sv, cv * su));
        }
    }
    let idx = |i: u32, j: u32| (i % nu) * nv + (j % nv);
    let mut tris = Vec::with_capacity(2 * count);
    for i in 0..nu {
        for j in 0..nv {
            let (a, b, c, d) = (idx(i, j), idx(i, j + 1), idx(i + 1, j + 1), idx(i + 1, j));
            tris.push([a, b, c]);
            tris.push([a, c, d]);
        }
    }
    (positions, normals, tris)
}

/// The cube's faces: outward normal and corners (a, b, c, d), counter-clockwise seen
/// from outside, in the order +X, -X, +Y, -Y, +Z, -Z.
const CUBE_FACES: [([f64; 3], [[f64; 3]; 4]); 6] = [
    (
        [1.0, 0.0, 0.0],
        [
            [1.0, -1.0, 1.0],
            [1.0, -1.0, -1.0],
            [1.0, 1.0, -1.0],
            [1.0, 1.0, 1.0],
        ],
    ),
    (
        [-1.0, 0.0, 0.0],
        [
            [-1.0, -1.0, -1.0],
            [-1.0, -1.0, 1.0],
            [-1.0, 1.0, 1.0],
            [-1.0, 1.0, -1.0],
        ],
    ),
    (
        [0.0, 1.0, 0.0],
        [
            [-1.0, 1.0, 1.0],
            [1.0, 1.0, 1.0],
            [1.0, 1.0, -1.0],
            [-1.0, 1.0, -1.0],
        ],
    ),
    (
        [0.0, -1.0, 0.0],
        [
            [-1.0, -1.0, -1.0],
            [1.0, -1.0, -1.0],
            [1.0, -1.0, 1.0],
            [-1.0, -1.0, 1.0],
        ],
    ),
    (
        [0.0, 0.0, 1.0],
        [
            [-1.0, -1.0, 1.0],
            [1.0, -1.0, 1.0],
            [1.0, 1.0, 1.0],
            [-1.0, 1.0, 1.0],
        ],
    ),
    (
        [0.0, 0.0, -1.0],
        [
            [1.0, -1.0, -1.0],
            [-1.0, -1.0, -1.0],
            [-1.0, 1.0, -1.0],
            [1.0, 1.0, -1.0],
        ],
    ),
];

fn make_box(divisions: u32, skip_top: bool) -> Indexed {
    let n = divisions;
    let faces_used = if skip_top { 5 } else { 6 };
    let side = (n + 1) as usize;
    let mut positions = Vec::with_capacity(faces_used * side * side);
    let mut normals = Vec::with_capacity(faces_used);
    let mut faces = Vec::with_capacity(faces_used * 2 * (n as usize) * (n as usize));
    // s[k] = k / n, as the reference's `arange(n + 1) / n`
    let frac: Vec<f64> = (0..=n).map(|k| k as f64 / n as f64).collect();
    for (fi, (normal, corners)) in CUBE_FACES.iter().enumerate() {
        if skip_top && fi == 2 {
            continue;
        }
        let [a, b, _c, d] = corners.map(DVec3::from_array);
        let base = positions.len() as u32;
        let ni = normals.len() as u32;
        normals.push(DVec3::from_array(*normal));
        // P(s, t) = a + (b - a)(s/n) + (d - a)(t/n), index base + t(n + 1) + s
        for t in 0..=n as usize {
            for s in 0..=n as usize {
                positions.push(a + (b - a) * frac[s] + (d - a) * frac[t]);
            }
        }
        for t in 0..n {
            for s in 0..n {
                let p00 = base + t * (n + 1) + s;
                let (p10, p11, p01) = (p00 + 1, p00 + n + 2, p00 + n + 1);
                faces.push([(p00, ni), (p10, ni), (p11, ni)]);
                faces.push([(p00, ni), (p11, ni), (p01, ni)]);
            }
        }
    }
    Indexed {
        positions,
        normals,
        faces,
    }
}

fn plane_grid(n: u32) -> Indexed {
    let coord: Vec<f64> = (0..=n)
        .map(|k| -1.0 + (2.0 * k as f64) / n as f64)
        .collect();
    let mut positions = Vec::with_capacity(coord.len() * coord.len());
    for z in &coord {
        for x in &coord {
            positions.push(DVec3::new(*x, 0.0, *z));
        }
    }
    let mut faces = Vec::with_capacity(2 * (n as usize) * (n as usize));
    for r in 0..n {
        for c in 0..n {
            let a = r * (n + 1) + c;
            let (b, c2, d) = (a + n + 1, a + n + 2, a + 1);
            faces.push([(a, 0), (b, 0), (c2, 0)]);
            faces.push([(a, 0), (c2, 0), (d, 0)]);
        }
    }
    Indexed {
        positions,
        normals: vec![DVec3::Y],
        faces,
    }
}

const ICO_FACES: [[u32; 3]; 20] = [
    [0, 11, 5],
    [0, 5, 1],
    [0, 1, 7],
    [0, 7, 10],
    [0, 10, 11],
    [1, 5, 9],
    [5, 11, 4],
    [11, 10, 2],
    [10, 7, 6],
    [7, 1, 8],
    [3, 9, 4],
    [3, 4, 2],
    [3, 2, 6],
    [3, 6, 8],
    [3, 8, 9],
    [4, 9, 5],
    [2, 4, 11],
    [6, 2, 10],
    [8, 6, 7],
    [9, 8, 1],
];

/// `p / |p|`, the length `sqrt(x*x + y*y + z*z)` and the division per component.
fn onto_sphere(p: DVec3) -> DVec3 {
    p / dot(p, p).sqrt()
}

fn icosphere(subdivisions: u32) -> (Vec<DVec3>, Vec<[u32; 3]>) {
    let t = (1.0 + 5f64.sqrt()) / 2.0;
    let base = [
        (-1.0, t, 0.0),
        (1.0, t, 0.0),
        (-1.0, -t, 0.0),
        (1.0, -t, 0.0),
        (0.0, -1.0, t),
        (0.0, 1.0, t),
        (0.0, -1.0, -t),
        (0.0, 1.0, -t),
        (t, 0.0, -1.0),
        (t, 0.0, 1.0),
        (-t, 0.0, -1.0),
        (-t, 0.0, 1.0),
    ];
    let final_faces = 20usize << (2 * subdivisions);
    // V = F/2 + 2 for a closed triangulated sphere
    let mut verts: Vec<DVec3> = Vec::with_capacity(final_faces / 2 + 2);
    verts.extend(base.map(|(x, y, z)| onto_sphere(DVec3::new(x, y, z))));
    let mut faces = ICO_FACES.to_vec();
    for _ in 0..subdivisions {
        let mut cache: HashMap<(u32, u32), u32> = HashMap::with_capacity(faces.len() * 3 / 2);
        let mut mid = |a: u32, b: u32, verts: &mut Vec<DVec3>| -> u32 {
            let key = if a < b { (a, b) } else { (b, a) };
            *cache.entry(key).or_insert_with(|| {
                let s = verts[a as usize] + verts[b as usize];
                verts.push(onto_sphere(s));
                (verts.len() - 1) as u32
            })
        };
        let mut next = Vec::with_capacity(faces.len() * 4);
        for &[a, b, c] in &faces {
            let ab = mid(a, b, &mut verts);
            let bc = mid(b, c, &mut verts);
            let ca = mid(c, a, &mut verts);
            next.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        faces = next;
    }
    (verts, faces)
}

/// Expands an indexed mesh (f64 positions and normals, triangle corners as
/// (position index, normal index) pairs) into a [`Mesh`], as the reference's
/// `expand_mesh` does: a vertex is a distinct (position index, normal index) pair,
/// numbered in order of first appearance over the corners in order (triangle 0's
/// corners 0, 1, 2, then triangle 1's, ...); triangles keep their order; positions and
/// normals are rounded to f32 here. The result has no texture coordinates.
///
/// Used by the generators and by the case-OBJ reader (`f a//na` files).
///
/// # Panics
///
/// If a corner's index is out of range of `positions` or `normals`, or the mesh has
/// more than `u32::MAX` distinct corners: callers check indices first.
pub fn expand(positions: &[DVec3], normals: &[DVec3], faces: &[[(u32, u32); 3]]) -> Mesh {
    const NONE: u32 = u32::MAX;
    // The first (normal index, vertex) seen for each position; further normals of the
    // same position (faceted meshes, cube edges) go to a map.
    let mut first: Vec<(u32, u32)> = vec![(NONE, NONE); positions.len()];
    let mut more: HashMap<(u32, u32), u32> = HashMap::new();
    let mut mesh = Mesh {
        triangles: Vec::with_capacity(faces.len()),
        ..Mesh::default()
    };
    let mut vertex = |p: u32, n: u32, mesh: &mut Mesh| -> u32 {
        let slot = &mut first[p as usize];
        if slot.0 == n {
            return slot.1;
        }
        let fresh = slot.0 == NONE;
        if !fresh {
            if let Some(&v) = more.get(&(p, n)) {
                return v;
            }
        }
        let v = u32::try_from(mesh.positions.len())
            .ok()
            .filter(|&v| v != NONE)
            .expect("more than u32::MAX - 1 vertices");
        mesh.positions.push(positions[p as usize].as_vec3());
        mesh.normals.push(normals[n as usize].as_vec3());
        if fresh {
            *slot = (n, v);
        } else {
            more.insert((p, n), v);
        }
        v
    };
    for face in faces {
        let tri = face.map(|(p, n)| vertex(p, n, &mut mesh));
        mesh.triangles.push(tri);
    }
    mesh
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;
    use serde_json::json;
    use std::path::{Path, PathBuf};

    fn meshes_dir() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/conformance/meshes")
    }

    /// A strict reader for the suite's OBJ subset: `v x y z`, `vn x y z`,
    /// `f a//na b//nb c//nc` (1-based), `#` comments and blank lines.
    fn read_obj(text: &str) -> Mesh {
        let mut positions = Vec::new();
        let mut normals = Vec::new();
        let mut faces = Vec::new();
        let vec3 = |rest: &[&str], line: usize| -> DVec3 {
            assert_eq!(rest.len(), 3, "line {line}: three numbers expected");
            let c: Vec<f64> = rest
                .iter()
                .map(|s| s.parse::<f32>().expect("a number") as f64)
                .collect();
            DVec3::new(c[0], c[1], c[2])
        };
        for (k, line) in text.lines().enumerate() {
            let line_no = k + 1;
            let words: Vec<&str> = line.split_whitespace().collect();
            match words.first() {
                None => {}
                Some(w) if w.starts_with('#') => {}
                // (the color_material cases' meshes: `v x y z r g b`)
                Some(&"v") if words.len() == 7 => positions.push(vec3(&words[1..4], line_no)),
                Some(&"v") => positions.push(vec3(&words[1..], line_no)),
                Some(&"vn") => normals.push(vec3(&words[1..], line_no)),
                Some(&"f") => {
                    assert_eq!(words.len(), 4, "line {line_no}: triangles only");
                    let corner = |w: &str| -> (u32, u32) {
                        let (a, b) = w.split_once("//").expect("a//b");
                        let a: u32 = a.parse().expect("index");
                        let b: u32 = b.parse().expect("index");
                        assert!(a >= 1 && a as usize <= positions.len(), "line {line_no}");
                        assert!(b >= 1 && b as usize <= normals.len(), "line {line_no}");
                        (a - 1, b - 1)
                    };
                    faces.push([corner(words[1]), corner(words[2]), corner(words[3])]);
                }
                Some(w) => panic!("line {line_no}: unexpected {w:?}"),
            }
        }
        expand(&positions, &normals, &faces)
    }

    fn obj_files() -> Vec<PathBuf> {
        let mut files: Vec<_> = std::fs::read_dir(meshes_dir())
            .expect("meshes directory")
            .map(|e| e.expect("entry").path())
            .filter(|p| p.extension().is_some_and(|e| e == "obj"))
            .collect();
        files.sort();
        files
    }

    fn spec_of(text: &str) -> serde_json::Value {
        let first = text.lines().next().expect("a first line");
        let spec = first
            .strip_prefix("# genmesh.py ")
            .expect("first line names the generator");
        serde_json::from_str(spec).expect("JSON spec")
    }

    fn bits(v: &[Vec3]) -> Vec<[u32; 3]> {
        v.iter().map(|p| p.to_array().map(f32::to_bits)).collect()
    }

    #[test]
    fn generated_meshes_are_bit_identical_to_the_suite_objs() {
        // the procedural ones (the fold and crossing meshes of
        // scripts/make-fold-cases.py are not a generator's)
        let files: Vec<_> = obj_files()
            .into_iter()
            .map(|p| (std::fs::read_to_string(&p).unwrap(), p))
            .filter(|(text, _)| text.starts_with("# genmesh.py "))
            .collect();
        assert!(files.len() >= 10, "{} procedural OBJs", files.len());
        for (text, path) in files {
            let g = Generator::from_json(&spec_of(&text), "obj").unwrap();
            let want = read_obj(&text);
            let got = generate(&g).unwrap();
            let name = path.display();
            assert_eq!(got.triangles, want.triangles, "{name}: triangles");
            assert_eq!(got.positions.len(), want.positions.len(), "{name}");
            let (gp, wp) = (bits(&got.positions), bits(&want.positions));
            if let Some(i) = (0..gp.len()).find(|&i| gp[i] != wp[i]) {
                panic!(
                    "{name}: position {i}: {} vs {}",
                    got.positions[i], want.positions[i]
                );
            }
            let (gn, wn) = (bits(&got.normals), bits(&want.normals));
            if let Some(i) = (0..gn.len()).find(|&i| gn[i] != wn[i]) {
                panic!(
                    "{name}: normal {i}: {} vs {}",
                    got.normals[i], want.normals[i]
                );
            }
            assert!(got.texcoords.is_empty());
            assert_eq!(got.triangle_count() as u64, g.triangle_count(), "{name}");
            got.validate().unwrap();
        }
    }

    fn all_kinds() -> Vec<Generator> {
        vec![
            Generator::UvSphere {
                slices: 7,
                stacks: 5,
                faceted: false,
            },
            Generator::UvSphere {
                slices: 3,
                stacks: 2,
                faceted: true,
            },
            Generator::Torus {
                major_radius: 2.0,
                minor_radius: 0.5,
                major_segments: 9,
                minor_segments: 5,
                faceted: false,
            },
            Generator::Torus {
                major_radius: 1.0,
                minor_radius: 0.3,
                major_segments: 3,
                minor_segments: 4,
                faceted: true,
            },
            Generator::Cube { divisions: 1 },
            Generator::Cube { divisions: 3 },
            Generator::OpenBox { divisions: 2 },
            Generator::PlaneGrid { n: 1 },
            Generator::PlaneGrid { n: 5 },
            Generator::Icosphere {
                subdivisions: 0,
                faceted: false,
            },
            Generator::Icosphere {
                subdivisions: 2,
                faceted: true,
            },
        ]
    }

    #[test]
    fn triangle_counts_follow_the_formulas() {
        let cases = [
            (
                Generator::UvSphere {
                    slices: 7,
                    stacks: 5,
                    faceted: false,
                },
                2 * 7 * 4,
            ),
            (
                Generator::Torus {
                    major_radius: 2.0,
                    minor_radius: 0.5,
                    major_segments: 9,
                    minor_segments: 5,
                    faceted: true,
                },
                2 * 9 * 5,
            ),
            (Generator::Cube { divisions: 3 }, 12 * 9),
            (Generator::OpenBox { divisions: 3 }, 10 * 9),
            (Generator::PlaneGrid { n: 4 }, 2 * 16),
            (
                Generator::Icosphere {
                    subdivisions: 3,
                    faceted: false,
                },
                20 * 64,
            ),
        ];
        for (g, n) in cases {
            assert_eq!(g.triangle_count(), n, "{g:?}");
            assert_eq!(generate(&g).unwrap().triangle_count() as u64, n, "{g:?}");
        }
        for g in all_kinds() {
            assert_eq!(
                generate(&g).unwrap().triangle_count() as u64,
                g.triangle_count(),
                "{g:?}"
            );
        }
    }

    #[test]
    fn vertex_counts_share_what_should_be_shared() {
        // smooth sphere: every position is one vertex
        let m = generate(&Generator::UvSphere {
            slices: 8,
            stacks: 4,
            faceted: false,
        })
        .unwrap();
        assert_eq!(m.positions.len(), 2 + 3 * 8);
        // faceted: three vertices per triangle
        let m = generate(&Generator::Icosphere {
            subdivisions: 1,
            faceted: true,
        })
        .unwrap();
        assert_eq!(m.positions.len(), 3 * 80);
        // cube: (n + 1)^2 per face, edges not shared between faces
        let m = generate(&Generator::Cube { divisions: 2 }).unwrap();
        assert_eq!(m.positions.len(), 6 * 9);
        // icosphere: V = F/2 + 2
        let m = generate(&Generator::Icosphere {
            subdivisions: 2,
            faceted: false,
        })
        .unwrap();
        assert_eq!(m.positions.len(), 320 / 2 + 2);
    }

    fn signed_volume(m: &Mesh) -> f64 {
        m.triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| m.positions[i as usize].as_dvec3());
                a.dot(b.cross(c)) / 6.0
            })
            .sum()
    }

    #[test]
    fn closed_meshes_wind_outward() {
        let sphere = generate(&Generator::UvSphere {
            slices: 64,
            stacks: 32,
            faceted: false,
        })
        .unwrap();
        let v = signed_volume(&sphere);
        assert!((v - 4.0 / 3.0 * PI).abs() < 0.02, "{v}");
        let cube = generate(&Generator::Cube { divisions: 3 }).unwrap();
        assert!((signed_volume(&cube) - 8.0).abs() < 1e-9);
        let torus = generate(&Generator::Torus {
            major_radius: 1.0,
            minor_radius: 0.25,
            major_segments: 64,
            minor_segments: 32,
            faceted: false,
        })
        .unwrap();
        // 2 pi^2 R r^2
        let v = signed_volume(&torus);
        assert!((v - 2.0 * PI * PI * 0.0625).abs() < 0.01, "{v}");
        let ico = generate(&Generator::Icosphere {
            subdivisions: 4,
            faceted: true,
        })
        .unwrap();
        let v = signed_volume(&ico);
        assert!((v - 4.0 / 3.0 * PI).abs() < 0.02, "{v}");
    }

    #[test]
    fn every_face_winds_with_its_vertex_normals() {
        for g in all_kinds() {
            let m = generate(&g).unwrap();
            for (ti, t) in m.triangles.iter().enumerate() {
                let [a, b, c] = t.map(|i| m.positions[i as usize].as_dvec3());
                let face = (b - a).cross(c - a);
                assert!(face.length() > 0.0, "{g:?} triangle {ti} degenerate");
                for &i in t {
                    let n = m.normals[i as usize].as_dvec3();
                    assert!(face.dot(n) > 0.0, "{g:?} triangle {ti}");
                    assert!((n.length() - 1.0).abs() < 1e-6, "{g:?}");
                }
            }
        }
    }

    #[test]
    fn grid_and_box_geometry() {
        let grid = generate(&Generator::PlaneGrid { n: 4 }).unwrap();
        let (lo, hi) = grid.bounds().unwrap();
        assert_eq!(
            (lo, hi),
            (Vec3::new(-1.0, 0.0, -1.0), Vec3::new(1.0, 0.0, 1.0))
        );
        assert!(grid.normals.iter().all(|n| *n == Vec3::Y));
        let open = generate(&Generator::OpenBox { divisions: 2 }).unwrap();
        assert!(open.normals.iter().all(|n| *n != Vec3::Y));
        assert_eq!(open.positions.len(), 5 * 9);
        let cube = generate(&Generator::Cube { divisions: 1 }).unwrap();
        assert_eq!(
            cube.bounds().unwrap(),
            (Vec3::splat(-1.0), Vec3::splat(1.0))
        );
    }

    #[test]
    fn expand_numbers_vertices_by_first_appearance() {
        let p = [DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z];
        let n = [DVec3::Z, DVec3::X];
        // corners: (2,0) (0,0) (1,0) | (0,0) (3,1) (2,0) | (0,1) (3,1) (2,0)
        let faces = [
            [(2, 0), (0, 0), (1, 0)],
            [(0, 0), (3, 1), (2, 0)],
            [(0, 1), (3, 1), (2, 0)],
        ];
        let m = expand(&p, &n, &faces);
        assert_eq!(m.triangles, vec![[0, 1, 2], [1, 3, 0], [4, 3, 0]]);
        assert_eq!(
            m.positions,
            vec![Vec3::Y, Vec3::ZERO, Vec3::X, Vec3::Z, Vec3::ZERO]
        );
        assert_eq!(m.normals, vec![Vec3::Z, Vec3::Z, Vec3::Z, Vec3::X, Vec3::X]);
        assert!(m.texcoords.is_empty());
        // rounding to f32 happens once, to nearest
        let third = DVec3::splat(1.0 / 3.0);
        let m = expand(&[third], &[third], &[[(0, 0), (0, 0), (0, 0)]]);
        assert_eq!(m.positions[0], Vec3::splat((1.0f64 / 3.0) as f32));
        assert_eq!(m.triangles, vec![[0, 0, 0]]);
    }

    #[test]
    fn from_json_parses_every_generator() {
        let cases = [
            (
                json!({"uv_sphere": {"slices": 1024, "stacks": 512}}),
                Generator::UvSphere {
                    slices: 1024,
                    stacks: 512,
                    faceted: false,
                },
            ),
            (
                json!({"torus": {"major_radius": 1, "minor_radius": 0.4,
                                 "major_segments": 48, "minor_segments": 24, "faceted": true}}),
                Generator::Torus {
                    major_radius: 1.0,
                    minor_radius: 0.4,
                    major_segments: 48,
                    minor_segments: 24,
                    faceted: true,
                },
            ),
            (json!({"cube": {}}), Generator::Cube { divisions: 1 }),
            (
                json!({"open_box": {"divisions": 4}}),
                Generator::OpenBox { divisions: 4 },
            ),
            (
                json!({"plane_grid": {"n": 8}}),
                Generator::PlaneGrid { n: 8 },
            ),
            (
                json!({"icosphere": {"subdivisions": 0}}),
                Generator::Icosphere {
                    subdivisions: 0,
                    faceted: false,
                },
            ),
        ];
        for (spec, want) in cases {
            assert_eq!(Generator::from_json(&spec, "g").unwrap(), want, "{spec}");
        }
    }

    fn err(spec: serde_json::Value) -> GenerateError {
        Generator::from_json(&spec, "case.mesh.generate").unwrap_err()
    }

    #[test]
    fn from_json_errors_name_the_field() {
        let cases = [
            (json!([]), "case.mesh.generate"),
            (json!({}), "case.mesh.generate"),
            (
                json!({"cube": {}, "plane_grid": {"n": 1}}),
                "case.mesh.generate",
            ),
            (json!({"sphere": {"slices": 3}}), "case.mesh.generate"),
            (json!({"cube": 1}), "case.mesh.generate.cube"),
            (
                json!({"uv_sphere": {"slices": 32}}),
                "case.mesh.generate.uv_sphere.stacks",
            ),
            (
                json!({"uv_sphere": {"slices": 32, "stacks": 16, "radius": 2}}),
                "case.mesh.generate.uv_sphere.radius",
            ),
            (
                json!({"uv_sphere": {"slices": 32.0, "stacks": 16}}),
                "case.mesh.generate.uv_sphere.slices",
            ),
            (
                json!({"uv_sphere": {"slices": "32", "stacks": 16}}),
                "case.mesh.generate.uv_sphere.slices",
            ),
            (
                json!({"uv_sphere": {"slices": true, "stacks": 16}}),
                "case.mesh.generate.uv_sphere.slices",
            ),
            (
                json!({"uv_sphere": {"slices": 32, "stacks": 16, "faceted": 1}}),
                "case.mesh.generate.uv_sphere.faceted",
            ),
            (
                json!({"torus": {"major_radius": "1", "minor_radius": 0.4,
                                 "major_segments": 48, "minor_segments": 24}}),
                "case.mesh.generate.torus.major_radius",
            ),
            (
                json!({"plane_grid": {"n": null}}),
                "case.mesh.generate.plane_grid.n",
            ),
            (
                json!({"icosphere": {"subdivisions": 1.5}}),
                "case.mesh.generate.icosphere.subdivisions",
            ),
        ];
        for (spec, field) in cases {
            let e = err(spec.clone());
            assert!(matches!(e, GenerateError::Spec { .. }), "{spec}: {e}");
            assert_eq!(e.field(), field, "{spec}: {e}");
            assert!(e.to_string().starts_with(&format!("{field}: ")), "{e}");
        }
    }

    #[test]
    fn out_of_range_parameters_are_errors() {
        let cases = [
            (
                json!({"uv_sphere": {"slices": 2, "stacks": 16}}),
                "case.mesh.generate.uv_sphere.slices",
            ),
            (
                json!({"uv_sphere": {"slices": 3, "stacks": 1}}),
                "case.mesh.generate.uv_sphere.stacks",
            ),
            (
                json!({"uv_sphere": {"slices": -3, "stacks": 4}}),
                "case.mesh.generate.uv_sphere.slices",
            ),
            (
                json!({"uv_sphere": {"slices": 5_000_000_000u64, "stacks": 4}}),
                "case.mesh.generate.uv_sphere.slices",
            ),
            (
                json!({"torus": {"major_radius": 1, "minor_radius": 1,
                                 "major_segments": 48, "minor_segments": 24}}),
                "case.mesh.generate.torus.minor_radius",
            ),
            (
                json!({"torus": {"major_radius": 1, "minor_radius": 0,
                                 "major_segments": 48, "minor_segments": 24}}),
                "case.mesh.generate.torus.minor_radius",
            ),
            (
                json!({"torus": {"major_radius": 1, "minor_radius": 0.5,
                                 "major_segments": 2, "minor_segments": 24}}),
                "case.mesh.generate.torus.major_segments",
            ),
            (
                json!({"torus": {"major_radius": 1, "minor_radius": 0.5,
                                 "major_segments": 3, "minor_segments": 2}}),
                "case.mesh.generate.torus.minor_segments",
            ),
            (
                json!({"cube": {"divisions": 0}}),
                "case.mesh.generate.cube.divisions",
            ),
            (
                json!({"open_box": {"divisions": 0}}),
                "case.mesh.generate.open_box.divisions",
            ),
            (
                json!({"plane_grid": {"n": 0}}),
                "case.mesh.generate.plane_grid.n",
            ),
        ];
        for (spec, field) in cases {
            let e = err(spec.clone());
            assert!(matches!(e, GenerateError::Range { .. }), "{spec}: {e}");
            assert_eq!(e.field(), field, "{spec}: {e}");
        }
        // generate() checks too, naming the field relative to the generator
        let e = generate(&Generator::UvSphere {
            slices: 2,
            stacks: 2,
            faceted: false,
        })
        .unwrap_err();
        assert_eq!(e.field(), "uv_sphere.slices");
        let e = generate(&Generator::Torus {
            major_radius: f64::INFINITY,
            minor_radius: 0.5,
            major_segments: 3,
            minor_segments: 3,
            faceted: false,
        })
        .unwrap_err();
        assert_eq!(e.field(), "torus.major_radius");
        let e = generate(&Generator::Torus {
            major_radius: 1.0,
            minor_radius: f64::NAN,
            major_segments: 3,
            minor_segments: 3,
            faceted: false,
        })
        .unwrap_err();
        assert_eq!(e.field(), "torus.minor_radius");
    }

    #[test]
    fn huge_requests_are_refused_before_allocating() {
        let e = err(json!({"uv_sphere": {"slices": 4_000_000_000u64, "stacks": 4_000_000_000u64}}));
        assert!(matches!(e, GenerateError::TooLarge { .. }), "{e}");
        assert_eq!(e.field(), "case.mesh.generate.uv_sphere");
        assert!(e.to_string().contains("limit"), "{e}");
        let e = err(json!({"icosphere": {"subdivisions": 4_000_000_000u64}}));
        assert!(matches!(e, GenerateError::TooLarge { .. }), "{e}");
        let e = generate(&Generator::Torus {
            major_radius: 1.0,
            minor_radius: 0.5,
            major_segments: u32::MAX,
            minor_segments: u32::MAX,
            faceted: true,
        })
        .unwrap_err();
        assert!(matches!(e, GenerateError::TooLarge { .. }), "{e}");
        assert_eq!(
            Generator::Cube {
                divisions: u32::MAX
            }
            .triangle_count(),
            u64::MAX
        );
        assert_eq!(
            Generator::Icosphere {
                subdivisions: 40,
                faceted: false
            }
            .triangle_count(),
            u64::MAX
        );
        // just inside the limit is accepted (not generated here)
        let g = Generator::PlaneGrid { n: 1 << 11 };
        assert_eq!(g.triangle_count(), MAX_TRIANGLES / 2);
        assert!(g.validate().is_ok());
        assert!(Generator::PlaneGrid { n: (1 << 11) * 2 }
            .validate()
            .is_err());
    }

    #[test]
    fn degenerate_faceted_triangles_are_errors() {
        // a torus so thin that its cross products underflow
        let e = generate(&Generator::Torus {
            major_radius: 1e-200,
            minor_radius: 1e-201,
            major_segments: 3,
            minor_segments: 3,
            faceted: true,
        })
        .unwrap_err();
        assert!(matches!(e, GenerateError::Degenerate { .. }), "{e}");
        assert_eq!(e.field(), "torus");
    }
}

//! Wavefront OBJ meshes and their MTL materials.
//!
//! # Why hand-written
//!
//! The project depends on `tobj`, but it does not fit the loader rules: it reports no
//! line numbers (so `bunny.obj:1234: ...` is impossible), it accepts some malformed
//! files silently, and its MTL reader panics on a short color line such as `Kd 1 1`
//! (`parse_float3` unwraps a `try_into` of fewer than three values). A validating
//! pre-pass in front of it would have to tokenize and resolve every `v`/`vt`/`vn`/`f`
//! line exactly as a parser does, so we would maintain two parsers that must agree;
//! parsing the handful of statements that matter directly is smaller. The reader also
//! expands the separate position/texcoord/normal indices into unique vertex
//! combinations, which [`Mesh`] needs anyway.
//!
//! # What is read
//!
//! - `v x y z [w | r g b [a]]` (only x, y, z are kept), `vt u [v [w]]`, `vn x y z`;
//! - `f` with `v`, `v/vt`, `v//vn` or `v/vt/vn` corners, positive (1-based) or
//!   negative (relative) indices referring to elements defined earlier in the file;
//!   convex polygons are triangulated as fans, concave ones by ear clipping;
//! - `g` and `o` name the part the following faces belong to, `usemtl` its material;
//!   faces with the same name and material form one [`Part`](super::Part) wherever they are;
//! - `mtllib` names MTL files (whitespace-separated; names with spaces are not
//!   supported), read through the caller's loader; one that cannot be read is a warning,
//!   one that cannot be parsed an error naming the MTL (as `mtllib` spells it) and line;
//! - `s`, `l`, `p` and the free-form geometry statements are ignored (points and lines
//!   with a warning); a trailing `\` continues a statement on the next line.
//!
//! A part whose faces give normals (or texture coordinates) on some corners but not on
//! others gets none at all, with a warning: a [`Mesh`] carries them for every vertex or
//! for none, and the loader does not invent them.
//!
//! # Vertex colors
//!
//! The common extension `v x y z r g b` (six numbers; seven, `v x y z r g b a`,
//! with an alpha) gives a position a color, which every vertex made from it
//! carries ([`Mesh::colors`]). Colors are in [0, 1]; a file where any component
//! exceeds 1 is taken to use 0..255 and all its colors are divided by 255, with a
//! warning. A part whose positions have colors only in part gets none, with a
//! warning, as for normals. (`v x y z w`, four or five numbers, has no color; w
//! is ignored.)
//!
//! # Strict mode
//!
//! [`parse_strict`] reads the subset the conformance cases use and nothing else:
//! `v x y z` (or `v x y z r g b` on every `v` of the file, each color in [0, 1]),
//! `vn x y z`, `f a//na b//nb c//nc` (triangles, positive 1-based indices, a normal on
//! every corner), comments and blank lines; every number finite. Anything a lenient
//! read would warn about, skip or repair is an error naming the line, so a case's mesh
//! is exactly what the file says. The vertices are the same as a lenient read's (one
//! per distinct position/normal pair, in the order the faces first use them).
//!
//! # Materials
//!
//! MTL `Ka`, `Kd`, `Ks`, `Ke` (one or three numbers), `Ns`, `d` (or `Tr` = 1 - d) and
//! `illum` map onto [`Material`]: ambient = Ka, diffuse = Kd with alpha d, specular =
//! Ks, emission = Ke, all other alphas 1. Entries the MTL omits take OpenGL's default
//! material values. `Ns` runs to 1000 in MTL but GL_SHININESS to 128: it is clamped to
//! [0, 128] (a very sharp highlight stays as sharp as GL allows). `illum 0` is "color
//! only": the diffuse color becomes the emission and ambient, diffuse and specular are
//! black (diffuse keeps the alpha d); `illum 1` has no specular (black); 2 and the
//! higher (ray-tracing) models are the full model. Texture maps and spectral/CIE XYZ
//! colors are ignored with a warning.

use std::collections::HashMap;
use std::path::Path;

use glam::{Vec2, Vec3, Vec4};

use super::{
    checked_part, decode_text, default_part_name, push_polygon, read_mesh_file, LoadError, Model,
};
use crate::lighting::Material;
use crate::mesh::Mesh;

/// A material and its MTL name.
pub type NamedMaterial = (String, Material);

/// Reads an MTL file named in an OBJ file's `mtllib`; given the name as written there.
pub type MtlLoader<'a> = dyn FnMut(&str) -> std::io::Result<Vec<u8>> + 'a;

/// Loads an OBJ file and the MTL files it names (relative to the OBJ's directory).
pub fn load(path: &Path) -> Result<Model, LoadError> {
    let file = path.display().to_string();
    let bytes = read_mesh_file(path)?;
    let dir = path.parent().unwrap_or(Path::new("")).to_path_buf();
    let mut loader = |name: &str| std::fs::read(dir.join(name));
    parse(&bytes, &file, &mut loader)
}

/// Parses OBJ text; `file` names it in errors, `mtl_loader` supplies the MTL files.
pub fn parse(bytes: &[u8], file: &str, mtl_loader: &mut MtlLoader<'_>) -> Result<Model, LoadError> {
    parse_with(bytes, file, mtl_loader, false)
}

/// Parses OBJ text of the strict subset (see the module documentation) into its one
/// mesh; `file` names it in errors.
pub fn parse_strict(bytes: &[u8], file: &str) -> Result<Mesh, LoadError> {
    let mut no_mtl = |_: &str| -> std::io::Result<Vec<u8>> {
        Err(std::io::Error::from(std::io::ErrorKind::Unsupported))
    };
    let model = parse_with(bytes, file, &mut no_mtl, true)?;
    if let Some(w) = model.warnings.first() {
        return Err(LoadError::invalid(file, format!("strict OBJ: {w}")));
    }
    let mut parts = model.parts.into_iter();
    match (parts.next(), parts.next()) {
        (Some(part), None) => Ok(part.mesh),
        (None, _) => Err(LoadError::invalid(file, "no faces")),
        (Some(_), Some(_)) => Err(LoadError::invalid(
            file,
            "internal: a strict OBJ has one part",
        )),
    }
}

fn parse_with(
    bytes: &[u8],
    file: &str,
    mtl_loader: &mut MtlLoader<'_>,
    strict: bool,
) -> Result<Model, LoadError> {
    let mut warnings = Vec::new();
    let text = decode_text(bytes, file, &mut warnings);
    let mut p = Parser {
        strict,
        file,
        positions: Vec::new(),
        texcoords: Vec::new(),
        normals: Vec::new(),
        colors: Vec::new(),
        parts: Vec::new(),
        part_index: HashMap::new(),
        group: None,
        material: None,
        materials: HashMap::new(),
        mtl_seen: false,
        warnings,
        warned: Vec::new(),
        corners: Vec::new(),
        first_use: Vec::new(),
    };
    let mut pending = String::new();
    let mut pending_line = 0;
    for (i, raw) in text.split('\n').enumerate() {
        let line_no = i + 1;
        let line = raw.strip_suffix('\r').unwrap_or(raw);
        if strict && line.ends_with('\\') {
            return Err(LoadError::syntax(
                file,
                line_no,
                "strict OBJ: no line continuations ('\\')",
            ));
        }
        if let Some(start) = line.strip_suffix('\\') {
            if pending.is_empty() {
                pending_line = line_no;
            }
            pending.push_str(start);
            pending.push(' ');
            continue;
        }
        if pending.is_empty() {
            p.statement(line, line_no, mtl_loader)?;
        } else {
            pending.push_str(line);
            let joined = std::mem::take(&mut pending);
            p.statement(&joined, pending_line, mtl_loader)?;
        }
    }
    if !pending.is_empty() {
        let joined = std::mem::take(&mut pending);
        p.statement(&joined, pending_line, mtl_loader)?;
    }
    p.finish()
}

/// Parses MTL text into named materials (in file order) and warnings.
pub fn parse_mtl(bytes: &[u8], file: &str) -> Result<(Vec<NamedMaterial>, Vec<String>), LoadError> {
    let mut warnings = Vec::new();
    let text = decode_text(bytes, file, &mut warnings);
    let mut out: Vec<(String, RawMtl)> = Vec::new();
    let mut warned_maps = false;
    let mut warned_orphan = false;
    for (i, raw) in text.split('\n').enumerate() {
        let line_no = i + 1;
        let err = |m: String| LoadError::syntax(file, line_no, m);
        let mut words = tokens(raw);
        let Some(key) = words.next() else { continue };
        if key == "newmtl" {
            let name = words.collect::<Vec<_>>().join(" ");
            if name.is_empty() {
                // some exporters write it for an unnamed material: tinyobjloader and
                // Blender read it, so it is kept, under the empty name
                warnings.push(format!(
                    "{file}:{line_no}: 'newmtl' without a name; the material is kept under \
                     the empty name, which a bare 'usemtl' selects"
                ));
            }
            out.push((name, RawMtl::default()));
            continue;
        }
        let Some((_, cur)) = out.last_mut() else {
            if !warned_orphan {
                warnings.push(format!(
                    "{file}:{line_no}: '{key}' before any 'newmtl' is ignored"
                ));
                warned_orphan = true;
            }
            continue;
        };
        match key {
            "Ka" | "Kd" | "Ks" | "Ke" => {
                let rest: Vec<&str> = words.collect();
                if matches!(rest.first(), Some(&"spectral") | Some(&"xyz")) {
                    warnings.push(format!(
                        "{file}:{line_no}: {key} {} colors are not supported; ignored",
                        rest.first().copied().unwrap_or_default()
                    ));
                    continue;
                }
                let c = match rest.as_slice() {
                    [r] => {
                        let r = number(r, key).map_err(err)?;
                        Vec3::splat(r)
                    }
                    [r, g, b] => Vec3::new(
                        number(r, key).map_err(err)?,
                        number(g, key).map_err(err)?,
                        number(b, key).map_err(err)?,
                    ),
                    _ => {
                        return Err(err(format!(
                            "'{key}' needs 1 or 3 numbers, found {}",
                            rest.len()
                        )))
                    }
                };
                let slot = match key {
                    "Ka" => &mut cur.ka,
                    "Kd" => &mut cur.kd,
                    "Ks" => &mut cur.ks,
                    _ => &mut cur.ke,
                };
                *slot = Some(c);
            }
            "Ns" | "d" | "Tr" => {
                let v = single(&mut words, key).map_err(err)?;
                match key {
                    "Ns" => cur.ns = Some(v),
                    "d" => cur.d = Some(v),
                    _ => cur.tr = Some(v),
                }
            }
            "illum" => {
                let w = words
                    .next()
                    .ok_or_else(|| err("'illum' needs a number".into()))?;
                let v: i64 = w.parse().map_err(|_| {
                    err(format!(
                        "expected an illumination model number, found '{w}'"
                    ))
                })?;
                if !(0..=10).contains(&v) {
                    warnings.push(format!(
                        "{file}:{line_no}: unknown illumination model {v}, treated as 2"
                    ));
                }
                cur.illum = Some(v);
            }
            k if !warned_maps
                && (k.starts_with("map_")
                    || matches!(k, "bump" | "disp" | "decal" | "refl" | "norm")) =>
            {
                warnings.push(format!("{file}: texture maps are ignored"));
                warned_maps = true;
            }
            _ => {}
        }
    }
    let materials = out
        .into_iter()
        .map(|(name, raw)| (name, raw.to_material()))
        .collect();
    Ok((materials, warnings))
}

/// MTL statements of one material as written.
#[derive(Default)]
struct RawMtl {
    ka: Option<Vec3>,
    kd: Option<Vec3>,
    ks: Option<Vec3>,
    ke: Option<Vec3>,
    ns: Option<f32>,
    d: Option<f32>,
    tr: Option<f32>,
    illum: Option<i64>,
}

impl RawMtl {
    fn to_material(&self) -> Material {
        let gl = Material::default();
        let alpha = self
            .d
            .or(self.tr.map(|t| 1.0 - t))
            .map(|a| if a.is_nan() { 1.0 } else { a.clamp(0.0, 1.0) })
            .unwrap_or(1.0);
        let ambient = self.ka.map(|c| c.extend(1.0)).unwrap_or(gl.ambient);
        let diffuse = self
            .kd
            .map(|c| c.extend(alpha))
            .unwrap_or(gl.diffuse.truncate().extend(alpha));
        let specular = self.ks.map(|c| c.extend(1.0)).unwrap_or(gl.specular);
        let emission = self.ke.map(|c| c.extend(1.0)).unwrap_or(gl.emission);
        let shininess = clamp_shininess(self.ns.unwrap_or(gl.shininess));
        let black = Vec4::new(0.0, 0.0, 0.0, 1.0);
        match self.illum {
            Some(0) => Material {
                ambient: black,
                diffuse: Vec4::new(0.0, 0.0, 0.0, alpha),
                specular: black,
                emission: diffuse.truncate().extend(1.0),
                shininess,
            },
            Some(1) => Material {
                ambient,
                diffuse,
                specular: black,
                emission,
                shininess,
            },
            _ => Material {
                ambient,
                diffuse,
                specular,
                emission,
                shininess,
            },
        }
    }
}

/// MTL `Ns` (0..1000) to GL_SHININESS (0..128); NaN becomes 0.
pub fn clamp_shininess(ns: f32) -> f32 {
    if ns.is_nan() {
        0.0
    } else {
        ns.clamp(0.0, 128.0)
    }
}

/// The whitespace-separated words of a line up to a `#` comment.
fn tokens(line: &str) -> impl Iterator<Item = &str> {
    line.split_ascii_whitespace()
        .take_while(|w| !w.starts_with('#'))
}

fn number(word: &str, what: &str) -> Result<f32, String> {
    word.parse::<f32>()
        .map_err(|_| format!("expected a number in '{what}', found '{word}'"))
}

fn single<'a>(words: &mut impl Iterator<Item = &'a str>, key: &str) -> Result<f32, String> {
    let w = words
        .next()
        .ok_or_else(|| format!("'{key}' needs a number"))?;
    number(w, key)
}

/// Sentinel for "this corner has no texcoord / normal".
const NONE: u32 = u32::MAX;

struct PartBuilder {
    name: String,
    material: Option<String>,
    mesh: Mesh,
    /// (position, texcoord, normal) source indices to the mesh vertex.
    vertices: HashMap<(u32, u32, u32), u32>,
    with_uv: usize,
    without_uv: usize,
    with_normal: usize,
    without_normal: usize,
    with_color: usize,
    without_color: usize,
}

/// A position without a color in [`Parser::colors`].
const NO_COLOR: Vec4 = Vec4::splat(-1.0);

struct Parser<'f> {
    file: &'f str,
    /// [`parse_strict`]'s subset: what a lenient read warns about is an error.
    strict: bool,
    positions: Vec<Vec3>,
    texcoords: Vec<Vec2>,
    normals: Vec<Vec3>,
    /// The positions' colors as written (`v x y z r g b [a]`), [`NO_COLOR`] for
    /// one without; empty until the first color, shorter than `positions` after
    /// the last.
    colors: Vec<Vec4>,
    parts: Vec<PartBuilder>,
    part_index: HashMap<(Option<String>, Option<String>), usize>,
    group: Option<String>,
    material: Option<String>,
    materials: HashMap<String, Material>,
    mtl_seen: bool,
    warnings: Vec<String>,
    /// Statements already warned about (once each).
    warned: Vec<String>,
    /// Scratch: the mesh vertices of the face being read.
    corners: Vec<u32>,
    /// For each source position, the first corner that used it: (part, texcoord,
    /// normal, mesh vertex), or `NONE` as the part before any. Most files use each
    /// position with one texcoord and normal, so most corners are found here
    /// without hashing; the others go to the part's map. One entry per position
    /// read, so it is bounded by the file.
    first_use: Vec<[u32; 4]>,
}

impl Parser<'_> {
    fn warn_once(&mut self, key: &str, message: String) {
        if !self.warned.iter().any(|k| k == key) {
            self.warned.push(key.to_owned());
            self.warnings.push(message);
        }
    }

    fn statement(
        &mut self,
        line: &str,
        line_no: usize,
        mtl_loader: &mut MtlLoader<'_>,
    ) -> Result<(), LoadError> {
        let file = self.file;
        let err = |m: String| LoadError::syntax(file, line_no, m);
        let mut words = tokens(line);
        let Some(key) = words.next() else {
            return Ok(());
        };
        if self.strict && !matches!(key, "v" | "vn" | "f") {
            return Err(err(format!(
                "strict OBJ: unsupported statement '{key}' (only v, vn, f and comments)"
            )));
        }
        match key {
            "v" => {
                let mut xyz = [0.0f32; 7];
                let mut n = 0;
                for w in words {
                    let v = number(w, "v").map_err(err)?;
                    if let Some(slot) = xyz.get_mut(n) {
                        *slot = v;
                    }
                    n += 1;
                }
                if !(3..=7).contains(&n) {
                    return Err(err(format!("'v' needs 3 to 7 numbers, found {n}")));
                }
                if self.strict {
                    self.strict_vertex(&xyz, n).map_err(err)?;
                }
                if n >= 6 {
                    // x y z r g b [a]
                    let alpha = if n == 7 { xyz[6] } else { 1.0 };
                    let rgba = Vec4::new(xyz[3], xyz[4], xyz[5], alpha);
                    if !rgba.is_finite() || rgba.min_element() < 0.0 {
                        return Err(err(format!(
                            "vertex color ({} {} {}) must be finite and not negative",
                            xyz[3], xyz[4], xyz[5]
                        )));
                    }
                    self.colors.resize(self.positions.len(), NO_COLOR);
                    self.colors.push(rgba);
                }
                self.positions.push(Vec3::new(xyz[0], xyz[1], xyz[2]));
            }
            "vt" => {
                let mut uv = [0.0f32; 2];
                let mut n = 0;
                for w in words {
                    let v = number(w, "vt").map_err(err)?;
                    if let Some(slot) = uv.get_mut(n) {
                        *slot = v;
                    }
                    n += 1;
                }
                if !(1..=3).contains(&n) {
                    return Err(err(format!("'vt' needs 1 to 3 numbers, found {n}")));
                }
                self.texcoords.push(Vec2::from_array(uv));
            }
            "vn" => {
                let mut xyz = [0.0f32; 3];
                let mut n = 0;
                for w in words {
                    let v = number(w, "vn").map_err(err)?;
                    if let Some(slot) = xyz.get_mut(n) {
                        *slot = v;
                    }
                    n += 1;
                }
                if n != 3 {
                    return Err(err(format!("'vn' needs 3 numbers, found {n}")));
                }
                if self.strict && !xyz.iter().all(|x| x.is_finite()) {
                    return Err(err("strict OBJ: numbers must be finite".into()));
                }
                self.normals.push(Vec3::from_array(xyz));
            }
            "f" if self.strict => self.strict_face(line, line_no)?,
            "f" | "fo" => self.face(words, line_no)?,
            "g" | "o" => {
                let name = words.collect::<Vec<_>>().join(" ");
                self.group = (!name.is_empty()).then_some(name);
            }
            "usemtl" => {
                let name = words.collect::<Vec<_>>().join(" ");
                // a bare `usemtl` selects the material of a nameless `newmtl`, if any
                self.material = Some(name);
            }
            "mtllib" => {
                for name in words {
                    self.mtl_seen = true;
                    match mtl_loader(name) {
                        Ok(bytes) => {
                            let (list, warnings) = parse_mtl(&bytes, name)?;
                            self.warnings.extend(warnings);
                            self.materials.extend(list);
                        }
                        Err(e) => self.warnings.push(format!(
                            "{file}:{line_no}: material library '{name}' could not be read ({e}); \
                             its materials are left to the renderer's default"
                        )),
                    }
                }
            }
            "l" | "p" => self.warn_once(
                "lp",
                format!("{file}:{line_no}: points and lines ('{key}') are ignored"),
            ),
            "s" | "vp" | "cstype" | "deg" | "bmat" | "step" | "curv" | "curv2" | "surf"
            | "parm" | "trim" | "hole" | "scrv" | "sp" | "end" | "con" | "mg" | "bevel"
            | "c_interp" | "d_interp" | "lod" | "shadow_obj" | "trace_obj" | "ctech" | "stech"
            | "maplib" | "usemap" | "call" | "csh" => {}
            other => {
                let key = other.to_owned();
                self.warn_once(
                    &key,
                    format!("{file}:{line_no}: unknown statement '{key}' ignored"),
                );
            }
        }
        Ok(())
    }

    /// The strict subset's checks of a `v` with its `n` numbers `xyz`.
    fn strict_vertex(&self, xyz: &[f32; 7], n: usize) -> Result<(), String> {
        if n != 3 && n != 6 {
            return Err("strict OBJ: 'v' needs exactly 3 numbers, or 6 (x y z r g b)".into());
        }
        if !xyz[..n].iter().all(|x| x.is_finite()) {
            return Err("strict OBJ: numbers must be finite".into());
        }
        // `colors` is empty until the first color and then as long as `positions`
        if !self.positions.is_empty() && (n == 6) == self.colors.is_empty() {
            return Err("strict OBJ: either every 'v' has a color (x y z r g b) or none".into());
        }
        if n == 6 && !xyz[3..6].iter().all(|c| (0.0..=1.0).contains(c)) {
            return Err("strict OBJ: vertex colors must be in [0, 1]".into());
        }
        Ok(())
    }

    /// A strict face: exactly three `v//vn` corners with positive indices.
    fn strict_face(&mut self, line: &str, line_no: usize) -> Result<(), LoadError> {
        let file = self.file;
        let err = |m: String| LoadError::syntax(file, line_no, format!("strict OBJ: {m}"));
        let corners: Vec<&str> = tokens(line).skip(1).collect();
        if corners.len() != 3 {
            return Err(err(
                "only triangles are supported: 'f a//na b//nb c//nc'".into()
            ));
        }
        for c in &corners {
            let positive = |s: &str| s.parse::<u32>().is_ok_and(|i| i >= 1);
            match c.split_once("//") {
                Some((v, n)) if positive(v) && positive(n) => {}
                Some(_) => {
                    return Err(err(format!(
                        "face corner '{c}': indices must be positive integers (1-based)"
                    )))
                }
                None => return Err(err(format!("face corner '{c}' is not of the form v//vn"))),
            }
        }
        self.face(corners.into_iter(), line_no)
    }

    fn face<'w>(
        &mut self,
        words: impl Iterator<Item = &'w str>,
        line_no: usize,
    ) -> Result<(), LoadError> {
        let file = self.file;
        let err = |m: String| LoadError::syntax(file, line_no, m);
        let key = (self.group.clone(), self.material.clone());
        let part_no = match self.part_index.get(&key) {
            Some(&i) => i,
            None => {
                let i = self.parts.len();
                self.parts.push(PartBuilder {
                    name: key.0.clone().unwrap_or_else(|| default_part_name(file)),
                    material: key.1.clone(),
                    mesh: Mesh::default(),
                    vertices: HashMap::new(),
                    with_uv: 0,
                    without_uv: 0,
                    with_normal: 0,
                    without_normal: 0,
                    with_color: 0,
                    without_color: 0,
                });
                self.part_index.insert(key, i);
                i
            }
        };
        let (np, nt, nn) = (
            self.positions.len(),
            self.texcoords.len(),
            self.normals.len(),
        );
        let mut corners = std::mem::take(&mut self.corners);
        corners.clear();
        let part = self
            .parts
            .get_mut(part_no)
            .ok_or_else(|| err("internal: missing part".into()))?;
        for word in words {
            let mut fields = word.split('/');
            let v = fields.next().unwrap_or_default();
            let t = fields.next().unwrap_or_default();
            let n = fields.next().unwrap_or_default();
            if fields.next().is_some() {
                return Err(err(format!(
                    "face corner '{word}' has more than 3 '/'-separated indices"
                )));
            }
            let vi = resolve(v, np, "vertex", "vertices").map_err(err)?;
            let ti = if t.is_empty() {
                NONE
            } else {
                resolve(t, nt, "texture coordinate", "texture coordinates").map_err(err)?
            };
            let ni = if n.is_empty() {
                NONE
            } else {
                resolve(n, nn, "normal", "normals").map_err(err)?
            };
            let next = part.mesh.positions.len() as u32;
            if self.first_use.len() < np {
                self.first_use.resize(np, [NONE; 4]);
            }
            let slot = &mut self.first_use[vi as usize];
            let id = if slot[0] == NONE {
                *slot = [part_no as u32, ti, ni, next];
                next
            } else if slot[..3] == [part_no as u32, ti, ni] {
                slot[3]
            } else {
                *part.vertices.entry((vi, ti, ni)).or_insert(next)
            };
            if id == next {
                let pos = self
                    .positions
                    .get(vi as usize)
                    .copied()
                    .unwrap_or(Vec3::NAN);
                part.mesh.positions.push(pos);
                match self.texcoords.get(ti as usize) {
                    Some(&uv) => {
                        part.mesh.texcoords.push(uv);
                        part.with_uv += 1;
                    }
                    None => {
                        part.mesh.texcoords.push(Vec2::ZERO);
                        part.without_uv += 1;
                    }
                }
                match self.normals.get(ni as usize) {
                    Some(&nv) => {
                        part.mesh.normals.push(nv);
                        part.with_normal += 1;
                    }
                    None => {
                        part.mesh.normals.push(Vec3::ZERO);
                        part.without_normal += 1;
                    }
                }
                match self.colors.get(vi as usize).filter(|c| **c != NO_COLOR) {
                    Some(&c) => {
                        part.mesh.colors.push(c);
                        part.with_color += 1;
                    }
                    None => part.without_color += 1,
                }
            }
            corners.push(id);
        }
        if corners.len() < 3 {
            return Err(err(format!(
                "a face needs at least 3 vertices, found {}",
                corners.len()
            )));
        }
        push_polygon(&mut part.mesh.triangles, &corners, &part.mesh.positions);
        self.corners = corners;
        Ok(())
    }

    fn finish(mut self) -> Result<Model, LoadError> {
        let file = self.file;
        let mut parts = Vec::with_capacity(self.parts.len());
        let mut unknown: Vec<String> = Vec::new();
        // colors written as 0..255 (any component above 1): every color of the file
        // scaled by 1/255
        let max_color = self
            .colors
            .iter()
            .fold(0.0f32, |m, c| m.max(c.max_element()));
        let color_scale = if max_color > 1.0 {
            self.warnings.push(format!(
                "{file}: vertex colors go up to {max_color}: read as 0..255 and divided by 255"
            ));
            255.0
        } else {
            1.0
        };
        for mut b in std::mem::take(&mut self.parts) {
            if b.with_color == 0 || b.without_color > 0 {
                if b.with_color > 0 {
                    self.warnings.push(format!(
                        "{file}: part '{}' has vertex colors on only some of its positions; \
                         all of them are dropped",
                        b.name
                    ));
                }
                b.mesh.colors = Vec::new();
            } else if color_scale != 1.0 {
                for c in &mut b.mesh.colors {
                    // (an alpha not above 1 is the default 1 of `v x y z r g b`)
                    let alpha = if c.w > 1.0 { c.w / color_scale } else { c.w };
                    *c = (c.truncate() / color_scale).extend(alpha).min(Vec4::ONE);
                }
            }
            if b.with_uv == 0 || b.without_uv > 0 {
                if b.with_uv > 0 {
                    self.warnings.push(format!(
                        "{file}: part '{}' has texture coordinates on only some face corners; \
                         all of them are dropped",
                        b.name
                    ));
                }
                b.mesh.texcoords = Vec::new();
            }
            if b.with_normal == 0 || b.without_normal > 0 {
                if b.with_normal > 0 {
                    self.warnings.push(format!(
                        "{file}: part '{}' has normals on only some face corners; all of them \
                         are dropped (the renderer computes them)",
                        b.name
                    ));
                }
                b.mesh.normals = Vec::new();
            }
            let material = match &b.material {
                None => None,
                Some(m) => match self.materials.get(m) {
                    Some(mat) => Some(*mat),
                    None if m.is_empty() => None,
                    None => {
                        if !unknown.contains(m) {
                            unknown.push(m.clone());
                        }
                        None
                    }
                },
            };
            parts.push(checked_part(file, b.name, b.mesh, material)?);
        }
        for m in unknown {
            let why = if self.mtl_seen {
                "no material library defines it"
            } else {
                "the file names no material library"
            };
            self.warnings.push(format!(
                "{file}: material '{m}' is used but {why}; the renderer's default is used"
            ));
        }
        Ok(Model {
            parts,
            warnings: self.warnings,
        })
    }
}

/// Turns an OBJ index (1-based, or negative relative to the `count` elements defined so
/// far) into a 0-based one.
fn resolve(word: &str, count: usize, what: &str, whats: &str) -> Result<u32, String> {
    let i: i64 = word
        .parse()
        .map_err(|_| format!("expected a {what} index, found '{word}'"))?;
    let count = count as i64;
    let index =
        if i > 0 {
            if i > count {
                return Err(format!(
                "face index {i} refers to {what} {i}, but only {count} {} defined before this line",
                if count == 1 { what.to_owned() + " is" } else { whats.to_owned() + " are" }
            ));
            }
            i - 1
        } else if i < 0 {
            if -i > count {
                return Err(format!(
                    "face index {i} reaches before the first {what} ({count} defined so far)"
                ));
            }
            count + i
        } else {
            return Err("face index 0 is not valid (OBJ indices start at 1)".to_owned());
        };
    u32::try_from(index).map_err(|_| format!("face index {i} is too large"))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn no_mtl() -> impl FnMut(&str) -> std::io::Result<Vec<u8>> {
        |_: &str| Err(std::io::Error::from(std::io::ErrorKind::NotFound))
    }

    fn obj(text: &str) -> Result<Model, LoadError> {
        parse(text.as_bytes(), "test.obj", &mut no_mtl())
    }

    fn single_part(m: &Model) -> &Mesh {
        assert_eq!(
            m.parts.len(),
            1,
            "{:?}",
            m.parts.iter().map(|p| &p.name).collect::<Vec<_>>()
        );
        &m.parts[0].mesh
    }

    const QUAD: &str = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n";

    #[test]
    fn positions_only_quad_is_a_fan_without_normals() {
        let m = obj(&format!("{QUAD}f 1 2 3 4\n")).unwrap();
        let mesh = single_part(&m);
        assert_eq!(mesh.positions.len(), 4);
        assert_eq!(mesh.triangles, vec![[0, 1, 2], [0, 2, 3]]);
        assert!(mesh.normals.is_empty());
        assert!(mesh.texcoords.is_empty());
        assert_eq!(m.parts[0].name, "test");
        assert!(m.parts[0].material.is_none());
    }

    #[test]
    fn texcoords_and_normals_in_all_combinations() {
        let head = format!("{QUAD}vt 0 0\nvt 1 0\nvt 1 1\nvn 0 0 1\nvn 0 0 -1\n");
        // v/vt
        let m = obj(&format!("{head}f 1/1 2/2 3/3\n")).unwrap();
        let mesh = single_part(&m);
        assert_eq!(
            mesh.texcoords,
            vec![Vec2::new(0.0, 0.0), Vec2::new(1.0, 0.0), Vec2::ONE]
        );
        assert!(mesh.normals.is_empty());
        // v//vn
        let m = obj(&format!("{head}f 1//1 2//1 3//1\n")).unwrap();
        let mesh = single_part(&m);
        assert!(mesh.texcoords.is_empty());
        assert_eq!(mesh.normals, vec![Vec3::Z; 3]);
        // v/vt/vn, and the same position with two normals becomes two vertices
        let m = obj(&format!("{head}f 1/1/1 2/2/1 3/3/1\nf 1/1/2 3/3/2 2/2/2\n")).unwrap();
        let mesh = single_part(&m);
        assert_eq!(mesh.positions.len(), 6);
        assert_eq!(mesh.normals.len(), 6);
        assert_eq!(mesh.texcoords.len(), 6);
        assert_eq!(mesh.triangles, vec![[0, 1, 2], [3, 4, 5]]);
        assert_eq!(mesh.normals[3], -Vec3::Z);
        // shared corners are shared vertices
        let m = obj(&format!("{head}f 1/1/1 2/2/1 3/3/1\nf 1/1/1 3/3/1 4/1/1\n")).unwrap();
        assert_eq!(single_part(&m).positions.len(), 4);
    }

    #[test]
    fn mixed_normals_are_dropped_with_a_warning() {
        let m = obj(&format!("{QUAD}vn 0 0 1\nf 1//1 2//1 3//1\nf 1 3 4\n")).unwrap();
        let mesh = single_part(&m);
        assert!(mesh.normals.is_empty());
        assert_eq!(mesh.triangle_count(), 2);
        assert!(
            m.warnings
                .iter()
                .any(|w| w.contains("normals on only some")),
            "{:?}",
            m.warnings
        );
    }

    #[test]
    fn negative_indices_are_relative() {
        let m = obj(
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf -3//-1 -2//-1 -1//-1\nv 5 5 5\nf -4 -3 -1\n",
        )
        .unwrap();
        let mesh = single_part(&m);
        // the second face has no normal: the part drops normals
        assert_eq!(mesh.triangle_count(), 2);
        let t = mesh.triangles[1];
        assert_eq!(mesh.positions[t[0] as usize], Vec3::ZERO);
        assert_eq!(mesh.positions[t[2] as usize], Vec3::splat(5.0));
    }

    #[test]
    fn zero_index_is_an_error_with_the_line() {
        let e = obj(&format!("# header\n{QUAD}f 0 1 2\n")).unwrap_err();
        assert_eq!(
            e.to_string(),
            "test.obj:6: face index 0 is not valid (OBJ indices start at 1)"
        );
        assert_eq!(e.line(), Some(6));
    }

    #[test]
    fn out_of_range_indices_are_errors() {
        let e = obj(&format!("{QUAD}f 1 2 5\n")).unwrap_err();
        assert_eq!(e.line(), Some(5));
        assert!(e.to_string().contains("only 4 vertices are defined"), "{e}");
        let e = obj(&format!("{QUAD}f 1 2 -5\n")).unwrap_err();
        assert!(e.to_string().contains("before the first vertex"), "{e}");
        let e = obj(&format!("{QUAD}vt 0 0\nf 1/2 2/1 3/1\n")).unwrap_err();
        assert!(e.to_string().contains("texture coordinate 2"), "{e}");
        let e = obj(&format!("{QUAD}f 1//1 2//1 3//1\n")).unwrap_err();
        assert!(e.to_string().contains("normal 1"), "{e}");
        let e = obj(&format!("{QUAD}f 1 2 99999999999999999999\n")).unwrap_err();
        assert!(e.to_string().contains("expected a vertex index"), "{e}");
    }

    #[test]
    fn bad_number_is_an_error_with_the_right_line() {
        let e = obj("v 0 0 0\nv 1 0 0\n\n# c\nv 0 1.0.0 0\nf 1 2 3\n").unwrap_err();
        assert_eq!(
            e.to_string(),
            "test.obj:5: expected a number in 'v', found '1.0.0'"
        );
        let e = obj("v 0 0\n").unwrap_err();
        assert!(e.to_string().starts_with("test.obj:1: 'v' needs 3"), "{e}");
        let e = obj(&format!("{QUAD}f 1 2\n")).unwrap_err();
        assert!(e.to_string().contains("at least 3 vertices"), "{e}");
        let e = obj(&format!("{QUAD}f 1 x 3\n")).unwrap_err();
        assert!(e.to_string().contains("found 'x'"), "{e}");
        // line numbers count CRLF lines and continuations correctly
        let e = obj("v 0 0 0\r\nv 1 \\\n 0 0\r\nv a 0 0\r\n").unwrap_err();
        assert_eq!(e.line(), Some(4), "{e}");
    }

    #[test]
    fn nan_and_inf_coordinates_are_kept() {
        let m = obj("v nan 0 0\nv inf 0 0\nv 0 -inf 0\nf 1 2 3\n").unwrap();
        let mesh = single_part(&m);
        assert!(mesh.positions[0].x.is_nan());
        assert_eq!(mesh.positions[1].x, f32::INFINITY);
    }

    const MTL: &str = "# materials\n\
        newmtl red\nKa 0.1 0 0\nKd 0.8 0 0\nKs 0.5 0.5 0.5\nKe 0 0 0.25\nNs 500\nd 0.5\nillum 2\n\
        newmtl flat\nKd 0 1 0\nillum 0\n\
        newmtl matte\nKd 0.5\nKs 1 1 1\nNs 10\nTr 0.25\nillum 1\nmap_Kd tex.png\n";

    #[test]
    fn corners_share_a_vertex_only_with_the_same_indices_in_the_same_part() {
        // position 1 with normal 1 (twice), with normal 2, and in a second group
        let text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nvn 0 0 -1\n\
                    f 1//1 2//1 3//1\nf 3//1 2//1 1//1\nf 1//2 2//2 3//2\ng b\nf 1//1 2//1 3//1\n";
        let mut no_mtl = |_: &str| Ok(Vec::new());
        let m = parse(text.as_bytes(), "t.obj", &mut no_mtl).unwrap();
        assert_eq!(m.parts.len(), 2);
        let a = &m.parts[0].mesh;
        assert_eq!(a.positions.len(), 6, "three with +z, three with -z");
        assert_eq!(a.triangles, vec![[0, 1, 2], [2, 1, 0], [3, 4, 5]]);
        assert_eq!(a.normals[0], Vec3::Z);
        assert_eq!(a.normals[3], -Vec3::Z);
        let b = &m.parts[1].mesh;
        assert_eq!(b.positions.len(), 3, "a part has vertices of its own");
        assert_eq!(b.triangles, vec![[0, 1, 2]]);
    }

    #[test]
    fn groups_and_materials_from_an_mtl() {
        let text = format!(
            "mtllib scene.mtl\n{QUAD}g a\nusemtl red\nf 1 2 3\ng b\nusemtl flat\nf 1 3 4\n\
             usemtl matte\nf 4 3 2\ng a\nusemtl red\nf 2 3 4\nusemtl missing\nf 1 2 4\n"
        );
        let mut asked = Vec::new();
        let mut loader = |name: &str| {
            asked.push(name.to_owned());
            Ok(MTL.as_bytes().to_vec())
        };
        let m = parse(text.as_bytes(), "scene.obj", &mut loader).unwrap();
        assert_eq!(asked, vec!["scene.mtl"]);
        let names: Vec<_> = m.parts.iter().map(|p| p.name.as_str()).collect();
        assert_eq!(names, vec!["a", "b", "b", "a"]);
        assert_eq!(
            m.parts[0].mesh.triangle_count(),
            2,
            "faces of 'a'/red are merged"
        );

        let red = m.parts[0].material.unwrap();
        assert_eq!(red.ambient, Vec4::new(0.1, 0.0, 0.0, 1.0));
        assert_eq!(red.diffuse, Vec4::new(0.8, 0.0, 0.0, 0.5));
        assert_eq!(red.specular, Vec4::new(0.5, 0.5, 0.5, 1.0));
        assert_eq!(red.emission, Vec4::new(0.0, 0.0, 0.25, 1.0));
        assert_eq!(red.shininess, 128.0, "Ns 500 is clamped");

        let flat = m.parts[1].material.unwrap();
        assert_eq!(flat.emission, Vec4::new(0.0, 1.0, 0.0, 1.0));
        assert_eq!(flat.diffuse, Vec4::new(0.0, 0.0, 0.0, 1.0));
        assert_eq!(flat.ambient.truncate(), Vec3::ZERO);
        assert_eq!(flat.specular.truncate(), Vec3::ZERO);

        let matte = m.parts[2].material.unwrap();
        assert_eq!(matte.diffuse, Vec4::new(0.5, 0.5, 0.5, 0.75));
        assert_eq!(
            matte.specular.truncate(),
            Vec3::ZERO,
            "illum 1 has no specular"
        );
        assert_eq!(matte.shininess, 10.0);
        assert_eq!(
            matte.ambient,
            Material::default().ambient,
            "missing Ka is GL's default"
        );

        assert!(m.parts[3].material.is_none());
        assert!(
            m.warnings.iter().any(|w| w.contains("'missing'")),
            "{:?}",
            m.warnings
        );
        assert!(
            m.warnings.iter().any(|w| w.contains("texture maps")),
            "{:?}",
            m.warnings
        );
    }

    #[test]
    fn missing_mtl_is_a_warning() {
        let m = obj(&format!("mtllib gone.mtl\n{QUAD}usemtl red\nf 1 2 3\n")).unwrap();
        assert_eq!(m.triangle_count(), 1);
        assert!(m.parts[0].material.is_none());
        assert!(
            m.warnings.iter().any(|w| w.contains("gone.mtl")),
            "{:?}",
            m.warnings
        );
    }

    #[test]
    fn bad_mtl_is_an_error_naming_the_mtl_line() {
        let mut loader = |_: &str| Ok(b"newmtl a\nKd 1 1\n".to_vec());
        let e = parse(b"mtllib a.mtl\n", "x.obj", &mut loader).unwrap_err();
        assert_eq!(e.to_string(), "a.mtl:2: 'Kd' needs 1 or 3 numbers, found 2");
        let (_, _) = parse_mtl(b"Kd 1 1 1\nnewmtl b\nNs 1e9\n", "b.mtl").unwrap();
        let e = parse_mtl(b"newmtl b\nNs shiny\n", "b.mtl").unwrap_err();
        assert_eq!(e.line(), Some(2));
    }

    #[test]
    fn utf16_files_are_decoded_with_a_warning() {
        let text = "# a triangle\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
        let mut no_mtl = |_: &str| Ok(Vec::new());
        let plain = parse(text.as_bytes(), "t.obj", &mut no_mtl).unwrap();
        let units: Vec<u16> = text.encode_utf16().collect();
        let le: Vec<u8> = units.iter().flat_map(|u| u.to_le_bytes()).collect();
        let be: Vec<u8> = units.iter().flat_map(|u| u.to_be_bytes()).collect();
        let cases = [
            ([&[0xFF, 0xFE][..], &le].concat(), "little-endian"),
            ([&[0xFE, 0xFF][..], &be].concat(), "big-endian"),
            (le.clone(), "little-endian"), // no byte-order mark
        ];
        for (bytes, order) in cases {
            let m = parse(&bytes, "t.obj", &mut no_mtl).unwrap();
            assert_eq!(m.parts, plain.parts, "{order}");
            assert_eq!(
                m.warnings,
                vec![format!(
                    "t.obj: the file is UTF-16 ({order}) text, not UTF-8; decoded"
                )]
            );
        }
        // a UTF-8 byte-order mark is dropped silently
        let bom = [&[0xEF, 0xBB, 0xBF][..], text.as_bytes()].concat();
        let m = parse(&bom, "t.obj", &mut no_mtl).unwrap();
        assert_eq!(m.parts, plain.parts);
        assert!(m.warnings.is_empty(), "{:?}", m.warnings);
    }

    #[test]
    fn a_nameless_newmtl_is_kept_with_a_warning() {
        let mut loader = |_: &str| Ok(b"newmtl\nKd 1 0 0\n".to_vec());
        let obj = "mtllib a.mtl\nusemtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
        let m = parse(obj.as_bytes(), "x.obj", &mut loader).unwrap();
        assert_eq!(
            m.warnings,
            vec![
                "a.mtl:1: 'newmtl' without a name; the material is kept under the empty name, \
                 which a bare 'usemtl' selects"
            ]
        );
        let mat = m.parts[0].material.expect("the nameless material");
        assert_eq!(mat.diffuse, Vec4::new(1.0, 0.0, 0.0, 1.0));
        // a bare usemtl with no such material is the default material, silently
        let mut none = |_: &str| Ok(Vec::new());
        let m = parse(
            b"usemtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
            "y.obj",
            &mut none,
        )
        .unwrap();
        assert!(
            m.parts[0].material.is_none() && m.warnings.is_empty(),
            "{:?}",
            m.warnings
        );
    }

    #[test]
    fn load_reads_the_mtl_next_to_the_obj() {
        let path = super::super::temp_path("cube.obj");
        let dir = path.parent().unwrap();
        std::fs::write(dir.join("cube.mtl"), MTL).unwrap();
        std::fs::write(
            &path,
            format!("mtllib cube.mtl\n{QUAD}usemtl matte\nf 1 2 3 4\n"),
        )
        .unwrap();
        let m = super::super::load_model(&path).unwrap();
        assert_eq!(m.triangle_count(), 2);
        assert!(m.parts[0].material.is_some(), "{:?}", m.warnings);
    }

    #[test]
    fn vertex_colors_follow_their_positions() {
        let m = obj("v 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 0 1 0 0 0 1 0.5\nf 1 2 3\n").unwrap();
        let mesh = single_part(&m);
        assert_eq!(
            mesh.colors,
            vec![
                Vec4::new(1.0, 0.0, 0.0, 1.0),
                Vec4::new(0.0, 1.0, 0.0, 1.0),
                Vec4::new(0.0, 0.0, 1.0, 0.5)
            ]
        );
        assert!(m.warnings.is_empty(), "{:?}", m.warnings);
        // a position used by two corners with different normals: both get its color
        let m = obj(
            "v 0 0 0 0.5 0.25 1\nv 1 0 0 0 0 0\nv 0 1 0 0 0 0\nvn 0 0 1\nvn 0 1 0\n\
                     f 1//1 2//1 3//1\nf 1//2 3//2 2//2\n",
        )
        .unwrap();
        let mesh = single_part(&m);
        assert_eq!(mesh.colors.len(), mesh.positions.len());
        for (p, c) in mesh.positions.iter().zip(&mesh.colors) {
            let expect = if *p == Vec3::ZERO { 0.5 } else { 0.0 };
            assert_eq!(c.x, expect);
        }
    }

    #[test]
    fn colors_in_0_to_255_are_scaled_with_a_warning() {
        let m = obj("v 0 0 0 255 0 0\nv 1 0 0 0 51 0\nv 0 1 0 0 0 0\nf 1 2 3\n").unwrap();
        let mesh = single_part(&m);
        assert_eq!(mesh.colors[0], Vec4::new(1.0, 0.0, 0.0, 1.0));
        assert_eq!(mesh.colors[1].y, 51.0 / 255.0);
        assert!(m.warnings[0].contains("0..255"), "{:?}", m.warnings);
    }

    #[test]
    fn colors_on_some_positions_only_are_dropped_with_a_warning() {
        let m = obj("v 0 0 0 1 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
        assert!(single_part(&m).colors.is_empty());
        assert!(m.warnings[0].contains("vertex colors on only some"));
        // positions without colors are fine when no face of the part uses the colored one
        let m = obj("v 0 0 0 1 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 2 4 3\n").unwrap();
        assert!(single_part(&m).colors.is_empty() && m.warnings.is_empty());
        let e = obj("v 0 0 0 -1 0 0\n").unwrap_err().to_string();
        assert!(
            e.contains("test.obj:1") && e.contains("not negative"),
            "{e}"
        );
    }

    #[test]
    fn garbage_never_panics() {
        let inputs: [&[u8]; 8] = [
            b"f\n",
            b"f 1/2/3/4 1 1\n",
            b"v 1 2 3\nf 1/ 1/ 1/\n",
            b"vt\nvn 1\n",
            b"\xff\xfe\x00v 1 2 3\n",
            b"v 1 2 3 4 5 6 7 8\n",
            b"f -0 1 1\n",
            b"\\",
        ];
        for input in inputs {
            let _ = parse(input, "g.obj", &mut no_mtl());
        }
    }
}

//! Stanford PLY meshes: `ascii`, `binary_little_endian` and `binary_big_endian`.
//!
//! # Why hand-written
//!
//! No maintained crate covers what the loader needs: `ply-rs` (the usual choice) has
//! not been maintained for years, knows nothing of `tristrips`, reads a whole element
//! into generic property maps (slow and memory-hungry for 100k+ vertices), and trusts
//! the counts in the header, so a lying header makes it allocate or fail late without
//! saying where. The format is small: a text header and rows of fixed-type scalars and
//! lists, so a strict reader is a few hundred lines.
//!
//! # What is read
//!
//! - `vertex`: `x`, `y`, `z` (required), `nx`, `ny`, `nz` (all three, else no normals),
//!   texture coordinates as `u`/`v`, `s`/`t`, `texture_u`/`texture_v` or
//!   `texture_s`/`texture_t`, colors as `red`, `green`, `blue` (all three, else
//!   none) and optionally `alpha` (also `r`/`g`/`b`/`a` and `diffuse_red`, ...):
//!   an integer type is divided by its largest value (`uchar` by 255, `ushort`
//!   by 65535), a float type is taken as it is, clamped to [0, 1];
//!   other properties are skipped;
//! - `face`: a list named `vertex_indices` or `vertex_index` of any integer type;
//!   convex polygons are triangulated as fans, concave ones by ear clipping (when
//!   the vertex element comes first), faces with fewer than 3 indices are skipped
//!   with a warning;
//! - `tristrips`: a `vertex_indices` list where -1 restarts the strip; strips alternate
//!   winding (triangle k of a strip is (k, k+1, k+2) for even k, (k+1, k, k+2) for odd
//!   k) and their degenerate (stitching) triangles are dropped;
//! - every other element is read and skipped.
//!
//! Before reading the body, the minimum size of every element (its count times the
//! smallest row: fixed scalars plus empty lists; two characters per value in ASCII) is
//! checked against the bytes after the header, and every list length is checked
//! against the bytes left before it is read. Indices are checked against the vertex
//! count the header declares.

use glam::{Vec2, Vec3, Vec4};

use super::{checked_part, default_part_name, plural, push_polygon, LoadError, Model};
use crate::mesh::Mesh;

/// Parses a PLY file held in memory; `file` names it in errors.
pub fn parse(bytes: &[u8], file: &str) -> Result<Model, LoadError> {
    let mut header = parse_header(bytes, file)?;
    let body = bytes.get(header.body_start..).unwrap_or_default();
    check_sizes(&header, body.len(), file)?;
    let mut warnings = std::mem::take(&mut header.warnings);
    let mut source = match header.format {
        Format::Ascii => Source::Ascii(Ascii {
            data: body,
            pos: 0,
            line: header.body_line,
        }),
        Format::BinaryLe => Source::Binary(Binary {
            data: body,
            pos: 0,
            big_endian: false,
        }),
        Format::BinaryBe => Source::Binary(Binary {
            data: body,
            pos: 0,
            big_endian: true,
        }),
    };
    let vertex_count = header
        .elements
        .iter()
        .find(|e| e.name == "vertex")
        .map(|e| e.count)
        .unwrap_or(0);
    let mut mesh = Mesh::default();
    let mut has_normals = false;
    let mut has_uv = false;
    let mut has_colors = false;
    // what each color slot (red, green, blue, alpha) is divided by
    let mut color_scale = [1.0f64; 4];
    let mut short_faces = 0u64;
    for element in &header.elements {
        let role = |p: &Property| -> Role {
            match (element.name.as_str(), p.name.as_str(), &p.kind) {
                ("vertex", name, Kind::Scalar(_)) => match name {
                    "x" => Role::Slot(0),
                    "y" => Role::Slot(1),
                    "z" => Role::Slot(2),
                    "nx" => Role::Slot(3),
                    "ny" => Role::Slot(4),
                    "nz" => Role::Slot(5),
                    "u" | "s" | "texture_u" | "texture_s" => Role::Slot(6),
                    "v" | "t" | "texture_v" | "texture_t" => Role::Slot(7),
                    "red" | "r" | "diffuse_red" => Role::Slot(8),
                    "green" | "g" | "diffuse_green" => Role::Slot(9),
                    "blue" | "b" | "diffuse_blue" => Role::Slot(10),
                    "alpha" | "a" | "diffuse_alpha" => Role::Slot(11),
                    _ => Role::Skip,
                },
                ("face", "vertex_indices" | "vertex_index", Kind::List { .. }) => Role::Face,
                ("tristrips", "vertex_indices", Kind::List { .. }) => Role::Strip,
                _ => Role::Skip,
            }
        };
        let roles: Vec<Role> = element.props.iter().map(role).collect();
        let has = |slot: usize| roles.contains(&Role::Slot(slot));
        let is_vertex = element.name == "vertex";
        if is_vertex {
            if !(has(0) && has(1) && has(2)) {
                return Err(LoadError::invalid(
                    file,
                    "element 'vertex' lacks one of the properties 'x', 'y', 'z'",
                ));
            }
            has_normals = has(3) && has(4) && has(5);
            has_uv = has(6) && has(7);
            has_colors = has(8) && has(9) && has(10);
            for (prop, role) in element.props.iter().zip(&roles) {
                if let (Role::Slot(k @ 8..=11), Kind::Scalar(t)) = (*role, prop.kind) {
                    color_scale[k - 8] = if t.is_integer() {
                        t.range().1 as f64
                    } else {
                        1.0
                    };
                }
            }
            // The size check above bounds `count` by the file size.
            let n = usize::try_from(element.count).unwrap_or(0);
            mesh.positions.reserve(n);
            if has_normals {
                mesh.normals.reserve(n);
            }
            if has_uv {
                mesh.texcoords.reserve(n);
            }
            if has_colors {
                mesh.colors.reserve(n);
            }
        } else if roles.iter().any(|r| matches!(r, Role::Face | Role::Strip)) {
            mesh.triangles
                .reserve(usize::try_from(element.count).unwrap_or(0));
        }
        if element.props.is_empty() {
            // Items without properties hold no bytes: nothing to read, however many
            // the header declares (a fuzzed header declared 8.9e17 and the loop hung).
            continue;
        }
        let mut list = Vec::new();
        for item in 0..element.count {
            // (alpha 1 unless the file gives one)
            let mut row = [0.0f64; 12];
            row[11] = color_scale[3];
            for (prop, role) in element.props.iter().zip(&roles) {
                let at = Place {
                    file,
                    element,
                    item,
                    prop,
                };
                match prop.kind {
                    Kind::Scalar(t) => {
                        let v = source.value(t).map_err(|e| at.error(e))?;
                        if let Role::Slot(s) = *role {
                            if let Some(slot) = row.get_mut(s) {
                                *slot = v;
                            }
                        }
                    }
                    Kind::List { count, item: t } => {
                        let n = source.value(count).map_err(|e| at.error(e))?;
                        if n < 0.0 || n.is_nan() {
                            return Err(at.message(format!("has a negative list length {n}")));
                        }
                        let n = n as u64;
                        let need = source.min_bytes(t, n);
                        if need > source.remaining() as u64 {
                            return Err(at.message(format!(
                                "has a list of {n} entries (at least {need} bytes) but only {} \
                                 bytes are left in the file",
                                source.remaining()
                            )));
                        }
                        if *role == Role::Skip {
                            for _ in 0..n {
                                source.value(t).map_err(|e| at.error(e))?;
                            }
                            continue;
                        }
                        list.clear();
                        for _ in 0..n {
                            let v = source.value(t).map_err(|e| at.error(e))?;
                            list.push(
                                index(v, vertex_count, *role == Role::Strip)
                                    .map_err(|m| at.message(m))?,
                            );
                        }
                        if *role == Role::Face {
                            if list.len() < 3 {
                                short_faces += 1;
                            } else {
                                push_polygon(&mut mesh.triangles, &list, &mesh.positions);
                            }
                        } else {
                            push_strips(&mut mesh.triangles, &list);
                        }
                    }
                }
            }
            if is_vertex {
                let f = |i: usize| row.get(i).copied().unwrap_or(0.0) as f32;
                mesh.positions.push(Vec3::new(f(0), f(1), f(2)));
                if has_normals {
                    mesh.normals.push(Vec3::new(f(3), f(4), f(5)));
                }
                if has_uv {
                    mesh.texcoords.push(Vec2::new(f(6), f(7)));
                }
                if has_colors {
                    let c = |k: usize| match row[8 + k] / color_scale[k] {
                        v if v.is_nan() => 0.0,
                        v => v.clamp(0.0, 1.0) as f32,
                    };
                    mesh.colors.push(Vec4::new(c(0), c(1), c(2), c(3)));
                }
            }
        }
    }
    if short_faces > 0 {
        warnings.push(format!(
            "{file}: {short_faces} {} with fewer than 3 vertices skipped",
            plural(short_faces, "face", "faces")
        ));
    }
    if source.trailing() {
        warnings.push(format!(
            "{file}: {} bytes after the last element ignored",
            source.remaining()
        ));
    }
    if header
        .elements
        .iter()
        .all(|e| e.name != "face" && e.name != "tristrips")
    {
        warnings.push(format!(
            "{file}: no 'face' or 'tristrips' element: no triangles"
        ));
    }
    let part = checked_part(file, default_part_name(file), mesh, None)?;
    Ok(Model {
        parts: vec![part],
        warnings,
    })
}

/// Appends the triangles of `-1`-separated strips (given as `u32::MAX`).
fn push_strips(triangles: &mut Vec<[u32; 3]>, list: &[u32]) {
    for strip in list.split(|&i| i == RESTART) {
        for (k, w) in strip.windows(3).enumerate() {
            if let [a, b, c] = *w {
                if a == b || b == c || a == c {
                    continue;
                }
                triangles.push(if k % 2 == 0 { [a, b, c] } else { [b, a, c] });
            }
        }
    }
}

const RESTART: u32 = u32::MAX;

/// Checks a vertex index read from a list.
fn index(v: f64, vertex_count: u64, strip: bool) -> Result<u32, String> {
    if strip && v == -1.0 {
        return Ok(RESTART);
    }
    if v < 0.0 || v.fract() != 0.0 || v >= vertex_count as f64 {
        return Err(format!(
            "refers to vertex {v}, but the file has {vertex_count} {}",
            plural(vertex_count, "vertex", "vertices")
        ));
    }
    // v < vertex_count <= the file size, so it fits.
    Ok(v as u32)
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Role {
    Slot(usize),
    Face,
    Strip,
    Skip,
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Format {
    Ascii,
    BinaryLe,
    BinaryBe,
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn from_name(name: &str) -> Option<Scalar> {
        Some(match name {
            "char" | "int8" => Scalar::I8,
            "uchar" | "uint8" => Scalar::U8,
            "short" | "int16" => Scalar::I16,
            "ushort" | "uint16" => Scalar::U16,
            "int" | "int32" => Scalar::I32,
            "uint" | "uint32" => Scalar::U32,
            "float" | "float32" => Scalar::F32,
            "double" | "float64" => Scalar::F64,
            _ => return None,
        })
    }

    fn size(self) -> u64 {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }

    fn is_integer(self) -> bool {
        !matches!(self, Scalar::F32 | Scalar::F64)
    }

    fn range(self) -> (i64, i64) {
        match self {
            Scalar::I8 => (i8::MIN.into(), i8::MAX.into()),
            Scalar::U8 => (0, u8::MAX.into()),
            Scalar::I16 => (i16::MIN.into(), i16::MAX.into()),
            Scalar::U16 => (0, u16::MAX.into()),
            Scalar::I32 => (i32::MIN.into(), i32::MAX.into()),
            Scalar::U32 => (0, u32::MAX.into()),
            Scalar::F32 | Scalar::F64 => (i64::MIN, i64::MAX),
        }
    }
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Kind {
    Scalar(Scalar),
    List { count: Scalar, item: Scalar },
}

#[derive(Debug)]
struct Property {
    name: String,
    kind: Kind,
}

#[derive(Debug)]
struct Element {
    name: String,
    count: u64,
    props: Vec<Property>,
}

#[derive(Debug)]
struct Header {
    /// What the header needed leniency for (upper case, CRLF line ends).
    warnings: Vec<String>,
    format: Format,
    elements: Vec<Element>,
    body_start: usize,
    /// The line number of the first body line (for ASCII errors).
    body_line: usize,
}

fn parse_header(bytes: &[u8], file: &str) -> Result<Header, LoadError> {
    let mut pos = 0usize;
    let mut line_no = 0usize;
    let mut format = None;
    let mut elements: Vec<Element> = Vec::new();
    let (mut upper, mut crlf) = (false, false);
    loop {
        line_no += 1;
        let rest = bytes.get(pos..).unwrap_or_default();
        let Some(len) = rest.iter().position(|&b| b == b'\n') else {
            return Err(LoadError::syntax(
                file,
                line_no,
                if line_no == 1 {
                    "not a PLY file (no header)"
                } else {
                    "the header has no 'end_header' line"
                },
            ));
        };
        let raw = rest.get(..len).unwrap_or_default();
        pos += len + 1;
        crlf |= raw.ends_with(b"\r");
        // keywords, types and names are read case-insensitively (some exporters write
        // the header in upper case; rply and Blender read it)
        let original = String::from_utf8_lossy(raw);
        let text = original.to_ascii_lowercase();
        let mut words = text.split_ascii_whitespace();
        if !matches!(words.clone().next(), Some("comment" | "obj_info")) {
            upper |= text != original;
        }
        let err = |m: String| LoadError::syntax(file, line_no, m);
        if line_no == 1 {
            if text.trim_end() != "ply" {
                return Err(err("not a PLY file (the first line is not 'ply')".into()));
            }
            continue;
        }
        let Some(key) = words.next() else { continue };
        match key {
            "format" => {
                let f = match words.next() {
                    Some("ascii") => Format::Ascii,
                    Some("binary_little_endian") => Format::BinaryLe,
                    Some("binary_big_endian") => Format::BinaryBe,
                    other => {
                        return Err(err(format!(
                            "unknown PLY format '{}'",
                            other.unwrap_or_default()
                        )))
                    }
                };
                if words.next() != Some("1.0") {
                    return Err(err("only PLY version 1.0 is supported".into()));
                }
                format = Some(f);
            }
            "comment" | "obj_info" => {}
            "element" => {
                let name = words
                    .next()
                    .ok_or_else(|| err("'element' needs a name and a count".into()))?;
                let count = words
                    .next()
                    .ok_or_else(|| err("'element' needs a name and a count".into()))?;
                let count: u64 = count.parse().map_err(|_| {
                    err(format!(
                        "element '{name}' has count '{count}', not a number"
                    ))
                })?;
                elements.push(Element {
                    name: name.to_owned(),
                    count,
                    props: Vec::new(),
                });
            }
            "property" => {
                let element = elements
                    .last_mut()
                    .ok_or_else(|| err("'property' before any 'element'".into()))?;
                let ty = words.next().unwrap_or_default();
                let scalar = |name: &str| {
                    Scalar::from_name(name)
                        .ok_or_else(|| err(format!("unknown property type '{name}'")))
                };
                let (kind, name) = if ty == "list" {
                    let count = scalar(words.next().unwrap_or_default())?;
                    let item = scalar(words.next().unwrap_or_default())?;
                    if !count.is_integer() {
                        return Err(err("a list's length type must be an integer type".into()));
                    }
                    (Kind::List { count, item }, words.next())
                } else {
                    (Kind::Scalar(scalar(ty)?), words.next())
                };
                let name = name.ok_or_else(|| err("'property' needs a name".into()))?;
                if let Kind::List { item, .. } = kind {
                    let is_index_list = matches!(
                        (element.name.as_str(), name),
                        ("face", "vertex_indices" | "vertex_index")
                            | ("tristrips", "vertex_indices")
                    );
                    if is_index_list && !item.is_integer() {
                        return Err(err(format!(
                            "list '{name}' of element '{}' must have an integer index type",
                            element.name
                        )));
                    }
                }
                element.props.push(Property {
                    name: name.to_owned(),
                    kind,
                });
            }
            "end_header" => {
                let format = format.ok_or_else(|| err("the header has no 'format' line".into()))?;
                let mut warnings = Vec::new();
                if upper {
                    warnings.push(format!(
                        "{file}: the PLY header is (partly) in upper case; read case-insensitively"
                    ));
                }
                if crlf {
                    let binary = if format == Format::Ascii {
                        ""
                    } else {
                        " (if the file went through a text-mode transfer, its binary data \
                         may be damaged too)"
                    };
                    warnings.push(format!(
                        "{file}: the PLY header has CRLF (Windows) line ends; read as LF{binary}"
                    ));
                }
                return Ok(Header {
                    warnings,
                    format,
                    elements,
                    body_start: pos,
                    body_line: line_no + 1,
                });
            }
            other => return Err(err(format!("unknown header line '{other}'"))),
        }
    }
}

/// Checks that the file is long enough for the rows the header declares, before any
/// allocation sized by them.
fn check_sizes(header: &Header, available: usize, file: &str) -> Result<(), LoadError> {
    let ascii = header.format == Format::Ascii;
    let mut before = 0u64;
    for e in &header.elements {
        let mut row = 0u64;
        let mut fixed = true;
        for p in &e.props {
            row += match p.kind {
                Kind::Scalar(t) if !ascii => t.size(),
                Kind::List { count, .. } if !ascii => {
                    fixed = false;
                    count.size()
                }
                Kind::List { .. } => {
                    fixed = false;
                    2
                }
                Kind::Scalar(_) => 2,
            };
        }
        fixed &= !ascii;
        let bytes = e.count.saturating_mul(row);
        // An ASCII file's last value needs no separator after it.
        let slack = u64::from(ascii);
        if before.saturating_add(bytes) > (available as u64).saturating_add(slack) {
            let what = match e.name.as_str() {
                "vertex" => plural(e.count, "vertex", "vertices"),
                "face" => plural(e.count, "face", "faces"),
                "tristrips" => plural(e.count, "strip", "strips"),
                _ => plural(e.count, "item", "items"),
            };
            let earlier = if before > 0 {
                format!(", {before} of which the elements before it need")
            } else {
                String::new()
            };
            return Err(LoadError::invalid(
                file,
                format!(
                    "element '{}' declares {} {what} ({}{bytes} bytes) but the file has \
                     {available} bytes after the header{earlier}",
                    e.name,
                    e.count,
                    if fixed { "" } else { "at least " },
                ),
            ));
        }
        before = before.saturating_add(bytes);
    }
    Ok(())
}

/// Where a value is, for error messages.
struct Place<'a> {
    file: &'a str,
    element: &'a Element,
    item: u64,
    prop: &'a Property,
}

impl Place<'_> {
    fn message(&self, m: String) -> LoadError {
        LoadError::invalid(
            self.file,
            format!(
                "element '{}' item {} (of {}), property '{}' {m}",
                self.element.name, self.item, self.element.count, self.prop.name
            ),
        )
    }

    fn error(&self, e: ReadError) -> LoadError {
        match e {
            ReadError::Eof => LoadError::invalid(
                self.file,
                format!(
                    "the file ends inside element '{}' (item {} of {}, property '{}')",
                    self.element.name, self.item, self.element.count, self.prop.name
                ),
            ),
            ReadError::Bad { line, word, why } => LoadError::syntax(
                self.file,
                line,
                format!(
                    "expected {why} for property '{}' of element '{}' item {}, found '{word}'",
                    self.prop.name, self.element.name, self.item
                ),
            ),
        }
    }
}

enum ReadError {
    Eof,
    Bad {
        line: usize,
        word: String,
        why: &'static str,
    },
}

enum Source<'a> {
    Ascii(Ascii<'a>),
    Binary(Binary<'a>),
}

impl Source<'_> {
    fn value(&mut self, t: Scalar) -> Result<f64, ReadError> {
        match self {
            Source::Ascii(a) => a.value(t),
            Source::Binary(b) => b.value(t),
        }
    }

    fn remaining(&self) -> usize {
        match self {
            Source::Ascii(a) => a.data.len().saturating_sub(a.pos),
            Source::Binary(b) => b.data.len().saturating_sub(b.pos),
        }
    }

    /// The fewest bytes `n` list entries of type `t` can take.
    fn min_bytes(&self, t: Scalar, n: u64) -> u64 {
        match self {
            // the last value of the file needs no separator
            Source::Ascii(_) => n.saturating_mul(2).saturating_sub(1),
            Source::Binary(_) => n.saturating_mul(t.size()),
        }
    }

    /// True when something other than whitespace follows the last element.
    fn trailing(&self) -> bool {
        match self {
            Source::Ascii(a) => a
                .data
                .get(a.pos..)
                .is_some_and(|r| r.iter().any(|b| !b.is_ascii_whitespace())),
            Source::Binary(b) => b.pos < b.data.len(),
        }
    }
}

struct Ascii<'a> {
    data: &'a [u8],
    pos: usize,
    line: usize,
}

impl Ascii<'_> {
    fn value(&mut self, t: Scalar) -> Result<f64, ReadError> {
        while let Some(&b) = self.data.get(self.pos) {
            if !b.is_ascii_whitespace() {
                break;
            }
            if b == b'\n' {
                self.line += 1;
            }
            self.pos += 1;
        }
        let start = self.pos;
        while let Some(&b) = self.data.get(self.pos) {
            if b.is_ascii_whitespace() {
                break;
            }
            self.pos += 1;
        }
        let raw = self.data.get(start..self.pos).unwrap_or_default();
        if raw.is_empty() {
            return Err(ReadError::Eof);
        }
        let word = std::str::from_utf8(raw).unwrap_or("");
        let bad = |why| ReadError::Bad {
            line: self.line,
            word: String::from_utf8_lossy(raw).into_owned(),
            why,
        };
        if t.is_integer() {
            let v: i64 = word.parse().map_err(|_| bad("an integer"))?;
            let (lo, hi) = t.range();
            if v < lo || v > hi {
                return Err(bad("an integer in the range of its type"));
            }
            Ok(v as f64)
        } else {
            word.parse::<f64>().map_err(|_| bad("a number"))
        }
    }
}

struct Binary<'a> {
    data: &'a [u8],
    pos: usize,
    big_endian: bool,
}

impl Binary<'_> {
    fn take<const N: usize>(&mut self) -> Result<[u8; N], ReadError> {
        let bytes = self
            .data
            .get(self.pos..self.pos.saturating_add(N))
            .and_then(|s| <[u8; N]>::try_from(s).ok())
            .ok_or(ReadError::Eof)?;
        self.pos += N;
        Ok(bytes)
    }

    fn value(&mut self, t: Scalar) -> Result<f64, ReadError> {
        macro_rules! num {
            ($ty:ty, $n:literal) => {{
                let b = self.take::<$n>()?;
                let v = if self.big_endian {
                    <$ty>::from_be_bytes(b)
                } else {
                    <$ty>::from_le_bytes(b)
                };
                f64::from(v)
            }};
        }
        Ok(match t {
            Scalar::I8 => num!(i8, 1),
            Scalar::U8 => num!(u8, 1),
            Scalar::I16 => num!(i16, 2),
            Scalar::U16 => num!(u16, 2),
            Scalar::I32 => num!(i32, 4),
            Scalar::U32 => num!(u32, 4),
            Scalar::F32 => num!(f32, 4),
            Scalar::F64 => num!(f64, 8),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TET_ASCII: &str = "ply\nformat ascii 1.0\ncomment a tetrahedron\n\
        element vertex 4\nproperty float x\nproperty float y\nproperty float z\n\
        property float nx\nproperty float ny\nproperty float nz\n\
        element face 2\nproperty list uchar int vertex_indices\nend_header\n\
        0 0 0 0 0 1\n1 0 0 0 0 1\n1 1 0 0 0 1\n0 1 1 0 0 1\n3 0 1 2\n4 0 1 2 3\n";

    #[test]
    fn ascii_with_normals_and_a_quad() {
        let m = parse(TET_ASCII.as_bytes(), "t.ply").unwrap();
        let mesh = &m.parts[0].mesh;
        assert_eq!(mesh.positions.len(), 4);
        assert_eq!(mesh.positions[3], Vec3::new(0.0, 1.0, 1.0));
        assert_eq!(mesh.normals, vec![Vec3::Z; 4]);
        assert!(mesh.texcoords.is_empty());
        assert_eq!(mesh.triangles, vec![[0, 1, 2], [0, 1, 2], [0, 2, 3]]);
        assert_eq!(m.parts[0].name, "t");
        assert!(m.warnings.is_empty(), "{:?}", m.warnings);
    }

    #[test]
    fn ascii_bad_number_names_the_line() {
        let text = TET_ASCII.replace("1 1 0 0 0 1", "1 x 0 0 0 1");
        let e = parse(text.as_bytes(), "t.ply").unwrap_err();
        assert_eq!(e.line(), Some(16), "{e}");
        assert!(
            e.to_string()
                .contains("property 'y' of element 'vertex' item 2"),
            "{e}"
        );
        let text = TET_ASCII.replace("3 0 1 2", "3 0 1 7");
        let e = parse(text.as_bytes(), "t.ply").unwrap_err();
        assert!(
            e.to_string()
                .contains("refers to vertex 7, but the file has 4 vertices"),
            "{e}"
        );
        let text = TET_ASCII.replace("3 0 1 2", "3 0 1 -2");
        assert!(parse(text.as_bytes(), "t.ply").is_err());
        let text = TET_ASCII.replace("3 0 1 2", "300 0 1 2");
        let e = parse(text.as_bytes(), "t.ply").unwrap_err();
        assert!(e.to_string().contains("integer in the range"), "{e}");
    }

    /// A binary PLY: 4 vertices (x y z float, u v float, a skipped uchar), faces with
    /// `ushort` indices in a `uint`-length list, and a trailing unknown element.
    fn binary(big: bool) -> Vec<u8> {
        let fmt = if big {
            "binary_big_endian"
        } else {
            "binary_little_endian"
        };
        let mut b = format!(
            "ply\r\nformat {fmt} 1.0\r\nelement vertex 4\r\nproperty float x\r\nproperty float y\r\n\
             property float z\r\nproperty float s\r\nproperty float t\r\nproperty uchar quality\r\n\
             element face 1\r\nproperty list uint ushort vertex_index\r\n\
             element edge 1\r\nproperty list uchar double w\r\nend_header\r\n"
        )
        .into_bytes();
        let f32b = |v: f32| {
            if big {
                v.to_be_bytes()
            } else {
                v.to_le_bytes()
            }
        };
        for (i, p) in [
            [0.0f32, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
        ]
        .iter()
        .enumerate()
        {
            for c in p {
                b.extend(f32b(*c));
            }
            b.extend(f32b(p[0]));
            b.extend(f32b(p[1]));
            b.push(i as u8);
        }
        b.extend(if big {
            4u32.to_be_bytes()
        } else {
            4u32.to_le_bytes()
        });
        for i in [0u16, 1, 2, 3] {
            b.extend(if big {
                i.to_be_bytes()
            } else {
                i.to_le_bytes()
            });
        }
        b.push(1);
        b.extend(if big {
            2.5f64.to_be_bytes()
        } else {
            2.5f64.to_le_bytes()
        });
        b
    }

    #[test]
    fn ascii_uchar_colors_are_divided_by_255() {
        let text = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n\
                    property float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n\
                    element face 1\nproperty list uchar int vertex_indices\nend_header\n\
                    0 0 0 255 0 0\n1 0 0 0 51 0\n0 1 0 0 0 255\n3 0 1 2\n";
        let m = parse(text.as_bytes(), "c.ply").unwrap();
        let mesh = &m.parts[0].mesh;
        assert_eq!(
            mesh.colors,
            vec![
                Vec4::new(1.0, 0.0, 0.0, 1.0),
                Vec4::new(0.0, 0.2, 0.0, 1.0),
                Vec4::new(0.0, 0.0, 1.0, 1.0)
            ]
        );
        // two of the three channels: no colors
        let partial = text
            .replace("property uchar blue\n", "")
            .replace(" 255\n3", "\n3");
        let partial = partial
            .replace("255 0 0\n", "255 0\n")
            .replace("0 51 0\n", "0 51\n");
        let m = parse(partial.as_bytes(), "c.ply").unwrap();
        assert!(m.parts[0].mesh.colors.is_empty());
    }

    #[test]
    fn binary_float_colors_with_alpha_are_taken_as_they_are() {
        let mut b = b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n\
                      property float y\nproperty float z\nproperty float red\nproperty float green\n\
                      property float blue\nproperty ushort alpha\nelement face 1\n\
                      property list uchar uint vertex_indices\nend_header\n"
            .to_vec();
        let rows = [
            [0.0f32, 0.0, 0.0, 0.25, 0.5, 0.75],
            [1.0, 0.0, 0.0, 1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0, 2.0, -1.0, 0.0],
        ];
        for (i, r) in rows.iter().enumerate() {
            for v in r {
                b.extend(v.to_le_bytes());
            }
            b.extend([0u16, 65535, 13107][i].to_le_bytes());
        }
        b.push(3);
        for i in 0u32..3 {
            b.extend(i.to_le_bytes());
        }
        let m = parse(&b, "c.ply").unwrap();
        let c = &m.parts[0].mesh.colors;
        assert_eq!(c[0], Vec4::new(0.25, 0.5, 0.75, 0.0));
        assert_eq!(c[1], Vec4::new(1.0, 0.0, 0.0, 1.0));
        // clamped to [0, 1]
        assert_eq!(c[2], Vec4::new(1.0, 0.0, 0.0, 0.2));
    }

    #[test]
    fn binary_little_and_big_endian_agree() {
        let le = parse(&binary(false), "le.ply").unwrap();
        let be = parse(&binary(true), "be.ply").unwrap();
        for m in [&le, &be] {
            let mesh = &m.parts[0].mesh;
            assert_eq!(mesh.positions[2], Vec3::new(1.0, 1.0, 0.0));
            assert_eq!(mesh.texcoords[2], Vec2::new(1.0, 1.0));
            assert!(mesh.normals.is_empty());
            assert_eq!(mesh.triangles, vec![[0, 1, 2], [0, 2, 3]]);
            assert_eq!(m.warnings.len(), 1, "{:?}", m.warnings);
            assert!(m.warnings[0].contains("CRLF (Windows) line ends; read as LF (if the file went through a text-mode transfer"), "{:?}", m.warnings);
        }
        assert_eq!(le.parts[0].mesh, be.parts[0].mesh);
    }

    #[test]
    fn an_upper_case_or_crlf_header_is_read_with_a_warning() {
        let plain = parse(TET_ASCII.as_bytes(), "t.ply").unwrap();
        let upper = TET_ASCII.to_uppercase();
        assert!(upper.starts_with("PLY\nFORMAT ASCII 1.0\n"));
        let m = parse(upper.as_bytes(), "t.ply").unwrap();
        assert_eq!(m.parts[0].mesh, plain.parts[0].mesh);
        assert_eq!(
            m.warnings,
            vec!["t.ply: the PLY header is (partly) in upper case; read case-insensitively"]
        );
        let crlf = TET_ASCII.replace('\n', "\r\n");
        let m = parse(crlf.as_bytes(), "t.ply").unwrap();
        assert_eq!(m.parts[0].mesh, plain.parts[0].mesh);
        assert_eq!(
            m.warnings,
            vec!["t.ply: the PLY header has CRLF (Windows) line ends; read as LF"]
        );
    }

    #[test]
    fn truncated_binary_is_an_error() {
        let b = binary(false);
        for cut in [1, 3, 9, 20] {
            let e = parse(b.get(..b.len() - cut).unwrap(), "cut.ply").unwrap_err();
            let msg = e.to_string();
            assert!(msg.starts_with("cut.ply: "), "{msg}");
            assert!(
                msg.contains("ends inside element") || msg.contains("bytes"),
                "{msg}"
            );
        }
        // cut inside the header
        let e = parse(b.get(..30).unwrap(), "cut.ply").unwrap_err();
        assert!(e.to_string().contains("end_header"), "{e}");
    }

    #[test]
    fn lying_vertex_count_is_caught_before_reading() {
        let b = binary(false);
        let text = String::from_utf8_lossy(&b).into_owned();
        let header_len = text.find("end_header\r\n").unwrap() + "end_header\r\n".len();
        let body = b.len() - header_len;
        let lying = [
            b"ply\nformat binary_little_endian 1.0\nelement vertex 1000000\n\
              property float x\nproperty float y\nproperty float z\nend_header\n"
                .as_slice(),
            &[0u8; 300],
        ]
        .concat();
        let e = parse(&lying, "x.ply").unwrap_err();
        assert_eq!(
            e.to_string(),
            "x.ply: element 'vertex' declares 1000000 vertices (12000000 bytes) but the file \
             has 300 bytes after the header"
        );
        let _ = body;
        // a face count far too big for the file
        let huge = String::from_utf8_lossy(&b).replace("element face 1", "element face 4000000000");
        let e = parse(huge.as_bytes(), "y.ply").unwrap_err();
        assert!(
            e.to_string()
                .contains("declares 4000000000 faces (at least"),
            "{e}"
        );
        // ascii too
        let text = TET_ASCII.replace("element vertex 4", "element vertex 18446744073709551615");
        let e = parse(text.as_bytes(), "z.ply").unwrap_err();
        assert!(
            e.to_string()
                .contains("declares 18446744073709551615 vertices"),
            "{e}"
        );
    }

    #[test]
    fn absurd_list_length_is_an_error() {
        let mut b = binary(false);
        let text = String::from_utf8_lossy(&b).into_owned();
        let face_at = text.find("end_header\r\n").unwrap() + 12 + 4 * 21;
        b.splice(face_at..face_at + 4, 0xFFFF_FFF0u32.to_le_bytes());
        let e = parse(&b, "l.ply").unwrap_err();
        assert!(e.to_string().contains("list of 4294967280 entries"), "{e}");
    }

    #[test]
    fn tristrips_with_restart_alternate_winding() {
        let mut b = b"ply\nformat binary_big_endian 1.0\nelement vertex 6\nproperty float x\n\
            property float y\nproperty float z\nelement tristrips 1\n\
            property list int int vertex_indices\nend_header\n"
            .to_vec();
        for i in 0..6 {
            for c in [i as f32, (i % 2) as f32, 0.0] {
                b.extend(c.to_be_bytes());
            }
        }
        let strip: [i32; 10] = [0, 1, 2, 3, -1, 2, 3, 4, 4, 5];
        b.extend((strip.len() as i32).to_be_bytes());
        for i in strip {
            b.extend(i.to_be_bytes());
        }
        let m = parse(&b, "s.ply").unwrap();
        // strip 1: (0 1 2), (2 1 3); strip 2: (2 3 4), degenerate (4 3 4) and (4 4 5) dropped
        assert_eq!(
            m.parts[0].mesh.triangles,
            vec![[0, 1, 2], [2, 1, 3], [2, 3, 4]]
        );
        // -1 is not valid in a face list
        let ascii = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n\
            property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n\
            0 0 0\n1 0 0\n0 1 0\n3 0 -1 2\n";
        let e = parse(ascii.as_bytes(), "f.ply").unwrap_err();
        assert!(e.to_string().contains("vertex -1"), "{e}");
    }

    #[test]
    fn header_errors() {
        for (text, want) in [
            ("plx\nformat ascii 1.0\nend_header\n", "not a PLY file"),
            ("ply\nformat ascii 2.0\nend_header\n", "version 1.0"),
            ("ply\nformat ascii 1.0\nproperty float x\nend_header\n", "before any 'element'"),
            ("ply\nformat ascii 1.0\nelement vertex x\nend_header\n", "not a number"),
            ("ply\nformat ascii 1.0\nelement v 1\nproperty quad x\nend_header\n", "unknown property type"),
            ("ply\nelement v 0\nend_header\n", "no 'format'"),
            (
                "ply\nformat ascii 1.0\nelement face 0\nproperty list float int vertex_indices\nend_header\n",
                "length type",
            ),
            (
                "ply\nformat ascii 1.0\nelement face 0\nproperty list uchar float vertex_indices\nend_header\n",
                "integer index type",
            ),
            ("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n1\n", "lacks"),
        ] {
            let e = parse(text.as_bytes(), "h.ply").unwrap_err();
            assert!(e.to_string().contains(want), "{want}: {e}");
        }
    }

    #[test]
    fn regression_fuzz_timeout_an_element_without_properties_is_not_iterated() {
        // found by the `ply` fuzz target: an element with no properties and a count of
        // 888288114002711189 passed the size check (0 bytes) and its item loop hung
        let bytes =
            include_bytes!("../../tests/fuzz-regressions/ply-zero-property-element-huge-count.ply");
        let _ = parse(bytes, "timeout.ply");
        let ok = b"ply\nformat ascii 1.0\nelement nothing 999999999999\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
        let m = parse(ok, "ok.ply").unwrap();
        assert_eq!(m.triangle_count(), 1);
    }

    #[test]
    fn nan_coordinates_are_kept_and_garbage_never_panics() {
        let text = TET_ASCII.replace("1 1 0 0 0 1", "nan inf 0 0 0 1");
        let m = parse(text.as_bytes(), "n.ply").unwrap();
        assert!(m.parts[0].mesh.positions[2].x.is_nan());
        let b = binary(false);
        for len in 0..b.len() {
            let _ = parse(b.get(..len).unwrap(), "g.ply");
        }
        let mut flipped = b.clone();
        for i in 0..flipped.len() {
            flipped[i] ^= 0xA5;
            let _ = parse(&flipped, "g.ply");
            flipped[i] ^= 0xA5;
        }
    }
}

//! STL triangle soups, ASCII and binary.
//!
//! # Why hand-written
//!
//! `stl_io` (the usual crate) decides ASCII against binary by the leading `solid`
//! alone, so binary files whose 80-byte header begins with "solid" (common: many
//! exporters write it there) fail to load; it also reads a binary file's triangle
//! count without comparing it with the file size and reports no line numbers. Both
//! variants are simple enough to read directly with those checks.
//!
//! # Which variant
//!
//! A file of exactly `84 + 50 n` bytes, where n is the count at byte 80, is binary
//! whatever its header says. Otherwise a file that starts with `solid` and has no NUL
//! byte is ASCII; anything else is binary, and a file shorter than its count implies
//! is an error (a longer one loads with a warning about the extra bytes).
//!
//! # Mesh
//!
//! STL repeats every corner in every triangle. Corners with bit-identical positions are
//! welded into one vertex (so the renderer can smooth across edges; -0 and +0 weld,
//! NaNs with the same bits weld). The facet normals are not shading normals: they are
//! per face, often zero or stale, and a [`Mesh`] carries per-vertex normals only when
//! the file has them, so the renderer computes its own; they are handed out as
//! [`Part::facet_normals`](super::Part::facet_normals) for the crease test, which uses
//! those that agree with the winding. The vertex order is taken as
//! counter-clockwise, as the format prescribes. Each ASCII `solid` is one part;
//! ASCII facets with more than three vertices are triangulated as fans when convex,
//! by ear clipping when concave.
//!
//! # Colors (binary STL)
//!
//! Two conventions put colors in binary STL; each facet's color goes to its three
//! vertices ([`Mesh::colors`]; corners weld only where position and color agree):
//!
//! - Materialise Magics: the header holds `COLOR=` and four bytes, the object's
//!   RGBA (0..255), optionally followed by `,MATERIAL=` and three RGBA colors
//!   (diffuse, specular, ambient), whose diffuse is then the object's color (the
//!   material is preferred over the color). A facet's 16-bit attribute with bit 15
//!   clear is its own color, red in bits 0-4, green 5-9, blue 10-14 (0..31); with
//!   bit 15 set it takes the object's color.
//! - VisCAM and SolidView (a header without `COLOR=`): an attribute with bit 15 set
//!   is the facet's color, blue in bits 0-4, green 5-9, red 10-14. When some facet
//!   has one, the facets without take light grey (0.8, OpenGL's default diffuse).
//!   A file where no facet has one has no colors.

use std::collections::HashMap;

use glam::{Vec3, Vec4};

use super::{checked_part, default_part_name, plural, push_polygon, LoadError, Model};
use crate::mesh::Mesh;

/// Parses an STL file held in memory; `file` names it in errors.
pub fn parse(bytes: &[u8], file: &str) -> Result<Model, LoadError> {
    let declared = bytes
        .get(80..84)
        .and_then(|b| <[u8; 4]>::try_from(b).ok())
        .map(u32::from_le_bytes);
    let exact_binary = declared.is_some_and(|n| 84 + 50 * u64::from(n) == bytes.len() as u64);
    let looks_ascii = bytes
        .iter()
        .position(|b| !b.is_ascii_whitespace())
        .and_then(|i| bytes.get(i..i + 5))
        .is_some_and(|w| w.eq_ignore_ascii_case(b"solid"))
        && !bytes.contains(&0);
    if !exact_binary && looks_ascii {
        parse_ascii(bytes, file)
    } else {
        parse_binary(bytes, file)
    }
}

/// Welds corners into indexed vertices.
#[derive(Default)]
struct Welder {
    mesh: Mesh,
    ids: HashMap<[u32; 3], u32>,
    /// The facet normal of every triangle.
    facets: Vec<Vec3>,
    /// Colored corners ([`Welder::colored_vertex`]): (position, color) bits.
    colored_ids: HashMap<([u32; 3], [u32; 4]), u32>,
}

impl Welder {
    fn vertex(&mut self, p: Vec3) -> u32 {
        let key = crate::mesh::weld_key(p);
        let next = self.mesh.positions.len() as u32;
        let id = *self.ids.entry(key).or_insert(next);
        if id == next {
            self.mesh.positions.push(p);
        }
        id
    }

    /// [`Welder::vertex`] with a color: corners weld where both agree.
    fn colored_vertex(&mut self, p: Vec3, color: Vec4) -> u32 {
        let key = crate::mesh::weld_key(p);
        let next = self.mesh.positions.len() as u32;
        let id = *self
            .colored_ids
            .entry((key, color.to_array().map(f32::to_bits)))
            .or_insert(next);
        if id == next {
            self.mesh.positions.push(p);
            self.mesh.colors.push(color);
        }
        id
    }
}

/// How a binary STL's facets are colored (see the module doc), from its header.
#[derive(Clone, Copy, Debug, PartialEq)]
enum FacetColors {
    /// Materialise: the object's color, for facets with bit 15 set.
    Materialise(Vec4),
    /// VisCAM / SolidView: bit 15 marks a facet's own color.
    VisCam,
}

impl FacetColors {
    fn from_header(header: &[u8]) -> FacetColors {
        let after = |key: &[u8]| {
            let at = header.windows(key.len()).position(|w| w == key)? + key.len();
            header.get(at..)
        };
        let rgba = |b: &[u8]| -> Option<Vec4> {
            let b = b.get(..4)?;
            Some(Vec4::new(b[0] as f32, b[1] as f32, b[2] as f32, b[3] as f32) / 255.0)
        };
        let Some(object) = after(b"COLOR=").and_then(rgba) else {
            return FacetColors::VisCam;
        };
        // ",MATERIAL=" then diffuse, specular, ambient: the diffuse is the color
        let diffuse = after(b"MATERIAL=").and_then(rgba);
        FacetColors::Materialise(diffuse.unwrap_or(object))
    }

    /// The color of a facet with this attribute word, `None` for no color.
    fn of(self, attribute: u16) -> Option<Vec4> {
        let five = |shift: u16| ((attribute >> shift) & 31) as f32 / 31.0;
        let own = attribute & 0x8000 == 0;
        match self {
            FacetColors::Materialise(object) if own => {
                Some(Vec4::new(five(0), five(5), five(10), object.w))
            }
            FacetColors::Materialise(object) => Some(object),
            FacetColors::VisCam if own => None,
            FacetColors::VisCam => Some(Vec4::new(five(10), five(5), five(0), 1.0)),
        }
    }
}

/// The light grey of a facet without a color in a colored file.
const NO_FACET_COLOR: Vec4 = Vec4::new(0.8, 0.8, 0.8, 1.0);

fn parse_binary(bytes: &[u8], file: &str) -> Result<Model, LoadError> {
    let len = bytes.len() as u64;
    let Some(count) = bytes
        .get(80..84)
        .and_then(|b| <[u8; 4]>::try_from(b).ok())
        .map(u32::from_le_bytes)
    else {
        return Err(LoadError::invalid(
            file,
            format!(
                "{len} bytes is too short for a binary STL (at least 84) and the file is not \
                 ASCII STL (it does not start with 'solid')"
            ),
        ));
    };
    let need = 84 + 50 * u64::from(count);
    if len < need {
        return Err(LoadError::invalid(
            file,
            format!(
                "binary STL declares {count} {} ({need} bytes) but the file has {len} bytes",
                plural(count.into(), "triangle", "triangles")
            ),
        ));
    }
    let mut warnings = Vec::new();
    if len > need {
        warnings.push(format!(
            "{file}: {} bytes after the {count} declared triangles ignored",
            len - need
        ));
    }
    let n = count as usize; // bounded by the file size just checked
    let mut w = Welder::default();
    w.mesh.triangles.reserve(n);
    w.mesh.positions.reserve(n / 2 + 3);
    let records = bytes.get(84..).unwrap_or_default().chunks_exact(50).take(n);
    let attribute = |record: &[u8]| u16::from_le_bytes([record[48], record[49]]);
    let facet_colors = FacetColors::from_header(bytes.get(..80).unwrap_or_default());
    let colored = records
        .clone()
        .any(|r| facet_colors.of(attribute(r)).is_some());
    for record in records {
        let f = |i: usize| {
            record
                .get(i..i + 4)
                .and_then(|b| <[u8; 4]>::try_from(b).ok())
                .map(f32::from_le_bytes)
                .unwrap_or(f32::NAN)
        };
        let corner = |k: usize| Vec3::new(f(12 + 12 * k), f(16 + 12 * k), f(20 + 12 * k));
        let t = if colored {
            let c = facet_colors.of(attribute(record)).unwrap_or(NO_FACET_COLOR);
            [0, 1, 2].map(|k| w.colored_vertex(corner(k), c))
        } else {
            [
                w.vertex(corner(0)),
                w.vertex(corner(1)),
                w.vertex(corner(2)),
            ]
        };
        w.mesh.triangles.push(t);
        w.facets.push(Vec3::new(f(0), f(4), f(8)));
    }
    let name = bytes
        .get(..80)
        .map(|h| {
            let h = h.split(|&b| b == 0).next().unwrap_or_default();
            String::from_utf8_lossy(h).trim().to_owned()
        })
        .filter(|s| !s.is_empty() && !s.eq_ignore_ascii_case("solid"))
        .unwrap_or_else(|| default_part_name(file));
    let mut part = checked_part(file, name, w.mesh, None)?;
    part.facet_normals = w.facets;
    Ok(Model {
        parts: vec![part],
        warnings,
    })
}

/// Words of the text with their line numbers.
struct Words<'a> {
    text: &'a str,
    pos: usize,
    line: usize,
}

impl<'a> Words<'a> {
    /// The next word and its line, or `None` at the end.
    fn next(&mut self) -> Option<(&'a str, usize)> {
        let rest = self.text.get(self.pos..)?;
        let mut start = None;
        for (i, c) in rest.char_indices() {
            if c.is_whitespace() {
                if let Some(s) = start {
                    self.pos += i;
                    return Some((rest.get(s..i)?, self.line));
                }
                if c == '\n' {
                    self.line += 1;
                }
            } else if start.is_none() {
                start = Some(i);
            }
        }
        self.pos = self.text.len();
        start.and_then(|s| rest.get(s..)).map(|w| (w, self.line))
    }

    /// The rest of the current line, trimmed (for names after `solid`).
    fn rest_of_line(&mut self) -> &'a str {
        let rest = self.text.get(self.pos..).unwrap_or_default();
        let end = rest.find('\n').unwrap_or(rest.len());
        self.pos += end;
        rest.get(..end).unwrap_or_default().trim()
    }
}

fn parse_ascii(bytes: &[u8], file: &str) -> Result<Model, LoadError> {
    let text = String::from_utf8_lossy(bytes);
    let mut words = Words {
        text: &text,
        pos: 0,
        line: 1,
    };
    let mut parts = Vec::new();
    let next = |words: &mut Words<'_>, what: &str| -> Result<(String, usize), LoadError> {
        match words.next() {
            Some((w, line)) => Ok((w.to_owned(), line)),
            None => Err(LoadError::syntax(
                file,
                words.line,
                format!("the file ends where {what} belongs"),
            )),
        }
    };
    let expect = |got: &(String, usize), want: &str| -> Result<(), LoadError> {
        if got.0.eq_ignore_ascii_case(want) {
            Ok(())
        } else {
            Err(LoadError::syntax(
                file,
                got.1,
                format!("expected '{want}', found '{}'", got.0),
            ))
        }
    };
    let number = |got: &(String, usize)| -> Result<f32, LoadError> {
        got.0.parse::<f32>().map_err(|_| {
            LoadError::syntax(file, got.1, format!("expected a number, found '{}'", got.0))
        })
    };
    let first = next(&mut words, "'solid'")?;
    expect(&first, "solid")?;
    let mut name = words.rest_of_line().to_owned();
    let mut w = Welder::default();
    let mut polygon = Vec::new();
    loop {
        let word = next(&mut words, "'facet' or 'endsolid'")?;
        if word.0.eq_ignore_ascii_case("facet") {
            expect(&next(&mut words, "'normal'")?, "normal")?;
            let mut facet = [0f32; 3];
            for c in &mut facet {
                *c = number(&next(&mut words, "a normal coordinate")?)?;
            }
            expect(&next(&mut words, "'outer'")?, "outer")?;
            expect(&next(&mut words, "'loop'")?, "loop")?;
            polygon.clear();
            let facet_line = word.1;
            loop {
                let v = next(&mut words, "'vertex' or 'endloop'")?;
                if v.0.eq_ignore_ascii_case("endloop") {
                    break;
                }
                expect(&v, "vertex")?;
                let x = number(&next(&mut words, "a coordinate")?)?;
                let y = number(&next(&mut words, "a coordinate")?)?;
                let z = number(&next(&mut words, "a coordinate")?)?;
                polygon.push(w.vertex(Vec3::new(x, y, z)));
            }
            expect(&next(&mut words, "'endfacet'")?, "endfacet")?;
            if polygon.len() < 3 {
                return Err(LoadError::syntax(
                    file,
                    facet_line,
                    format!("a facet needs at least 3 vertices, found {}", polygon.len()),
                ));
            }
            push_polygon(&mut w.mesh.triangles, &polygon, &w.mesh.positions);
            w.facets
                .resize(w.mesh.triangles.len(), Vec3::from_array(facet));
        } else if word.0.eq_ignore_ascii_case("endsolid") {
            words.rest_of_line();
            if name.is_empty() {
                name = default_part_name(file);
            }
            let done = std::mem::take(&mut w);
            let mut part = checked_part(file, std::mem::take(&mut name), done.mesh, None)?;
            part.facet_normals = done.facets;
            parts.push(part);
            match words.next() {
                None => break,
                Some((s, _)) if s.eq_ignore_ascii_case("solid") => {
                    name = words.rest_of_line().to_owned();
                }
                Some((s, line)) => {
                    return Err(LoadError::syntax(
                        file,
                        line,
                        format!("expected 'solid' or the end of the file, found '{s}'"),
                    ))
                }
            }
        } else {
            return Err(LoadError::syntax(
                file,
                word.1,
                format!("expected 'facet' or 'endsolid', found '{}'", word.0),
            ));
        }
    }
    Ok(Model {
        parts,
        warnings: Vec::new(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const TWO: &str = "solid square\n  facet normal 0 0 1\n    outer loop\n      vertex 0 0 0\n\
        vertex 1 0 0\n      vertex 1 1 0\n    endloop\n  endfacet\n\
        facet normal 0 0 1\n outer loop\n vertex 0 0 0\n vertex 1 1 0\n vertex -0 1 0\n endloop\n endfacet\n\
        endsolid square\n";

    #[test]
    fn ascii_welds_shared_corners() {
        let m = parse(TWO.as_bytes(), "sq.stl").unwrap();
        assert_eq!(m.parts.len(), 1);
        let p = &m.parts[0];
        assert_eq!(p.name, "square");
        assert_eq!(p.mesh.positions.len(), 4);
        assert_eq!(p.mesh.triangles, vec![[0, 1, 2], [0, 2, 3]]);
        assert!(p.mesh.normals.is_empty());
    }

    #[test]
    fn ascii_errors_have_lines() {
        let e = parse(
            TWO.replace("vertex 1 0 0", "vertex 1 zero 0").as_bytes(),
            "a.stl",
        )
        .unwrap_err();
        assert_eq!(e.to_string(), "a.stl:5: expected a number, found 'zero'");
        let cut = TWO.get(..TWO.find("endsolid").unwrap()).unwrap();
        let e = parse(cut.as_bytes(), "a.stl").unwrap_err();
        assert_eq!(
            e.to_string(),
            "a.stl:16: the file ends where 'facet' or 'endsolid' belongs"
        );
        let e = parse(TWO.get(..TWO.len() - 30).unwrap().as_bytes(), "a.stl").unwrap_err();
        assert!(e.to_string().starts_with("a.stl:14: "), "{e}");
        let e = parse(TWO.replace("endloop", "endlop").as_bytes(), "a.stl").unwrap_err();
        assert!(e.to_string().contains("found 'endlop'"), "{e}");
        let e = parse(
            b"solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nendloop\nendfacet\nendsolid\n",
            "b.stl",
        )
        .unwrap_err();
        assert!(
            e.to_string().contains("b.stl:2: a facet needs at least 3"),
            "{e}"
        );
    }

    #[test]
    fn ascii_several_solids_are_parts() {
        let text = format!("{TWO}{}", TWO.replace("square", "other"));
        let m = parse(text.as_bytes(), "two.stl").unwrap();
        let names: Vec<_> = m.parts.iter().map(|p| p.name.as_str()).collect();
        assert_eq!(names, vec!["square", "other"]);
    }

    fn binary(header: &[u8], tris: &[[[f32; 3]; 3]], declared: u32) -> Vec<u8> {
        let mut b = header.to_vec();
        b.resize(80, 0);
        b.extend(declared.to_le_bytes());
        for t in tris {
            b.extend([0u8; 12]);
            for c in t.iter().flatten() {
                b.extend(c.to_le_bytes());
            }
            b.extend([0u8; 2]);
        }
        b
    }

    const TRIS: [[[f32; 3]; 3]; 2] = [
        [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0]],
        [[0.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]],
    ];

    /// [`binary`] of [`TRIS`] with these attribute words.
    fn with_attributes(header: &[u8], attributes: [u16; 2]) -> Vec<u8> {
        let mut b = binary(header, &TRIS, 2);
        for (k, a) in attributes.iter().enumerate() {
            let at = 84 + 50 * k + 48;
            b[at..at + 2].copy_from_slice(&a.to_le_bytes());
        }
        b
    }

    #[test]
    fn viscam_facet_colors_go_to_their_vertices() {
        // facet 0: red 31, green 0, blue 0 (red in bits 10-14), valid; facet 1: none
        let m = parse(&with_attributes(b"part", [0x8000 | 31 << 10, 0]), "c.stl").unwrap();
        let mesh = &m.parts[0].mesh;
        // the shared corners split: 3 + 3 vertices
        assert_eq!(mesh.positions.len(), 6);
        assert_eq!(mesh.colors.len(), 6);
        for &i in &mesh.triangles[0] {
            assert_eq!(mesh.colors[i as usize], Vec4::new(1.0, 0.0, 0.0, 1.0));
        }
        for &i in &mesh.triangles[1] {
            assert_eq!(mesh.colors[i as usize], NO_FACET_COLOR);
        }
        // no valid color anywhere: no colors, corners welded as before
        let m = parse(&with_attributes(b"part", [31 << 10, 7]), "c.stl").unwrap();
        assert!(m.parts[0].mesh.colors.is_empty());
        assert_eq!(m.parts[0].mesh.positions.len(), 4);
    }

    #[test]
    fn materialise_object_and_facet_colors() {
        // COLOR= 255 0 0 255: the object's red; facet 0 its own blue (bits 10-14),
        // facet 1 the object's (bit 15)
        let mut header = b"COLOR=".to_vec();
        header.extend([255, 0, 0, 255]);
        let m = parse(&with_attributes(&header, [31 << 10, 0x8000]), "m.stl").unwrap();
        let mesh = &m.parts[0].mesh;
        let c = |t: usize| mesh.colors[mesh.triangles[t][0] as usize];
        assert_eq!(c(0), Vec4::new(0.0, 0.0, 1.0, 1.0));
        assert_eq!(c(1), Vec4::new(1.0, 0.0, 0.0, 1.0));
        // ,MATERIAL= diffuse (0 255 0), specular, ambient: the diffuse is preferred
        header.extend(b",MATERIAL=");
        header.extend([0, 255, 0, 255, 255, 255, 255, 255, 51, 51, 51, 255]);
        let m = parse(&with_attributes(&header, [0x8000, 0x8000]), "m.stl").unwrap();
        let mesh = &m.parts[0].mesh;
        assert!(mesh
            .colors
            .iter()
            .all(|&c| c == Vec4::new(0.0, 1.0, 0.0, 1.0)));
        assert_eq!(mesh.positions.len(), 4);
    }

    #[test]
    fn binary_loads() {
        let m = parse(&binary(b"exported", &TRIS, 2), "b.stl").unwrap();
        let p = &m.parts[0];
        assert_eq!(p.name, "exported");
        assert_eq!(p.mesh.positions.len(), 4);
        assert_eq!(p.mesh.triangles, vec![[0, 1, 2], [0, 2, 3]]);
        assert_eq!(p.mesh.positions[3], Vec3::new(0.0, 1.0, 0.0));
        assert!(m.warnings.is_empty());
    }

    #[test]
    fn facet_normals_are_handed_out_one_per_triangle() {
        let m = parse(TWO.as_bytes(), "sq.stl").unwrap();
        assert_eq!(m.parts[0].facet_normals, vec![Vec3::Z; 2]);
        // a five-corner facet gives its normal to each of its triangles
        let five = TWO.replacen(
            "vertex 1 1 0\n    endloop",
            "vertex 1 1 0\n vertex 0.5 2 0\n vertex -1 1 0\n    endloop",
            1,
        );
        let p = &parse(five.as_bytes(), "sq.stl").unwrap().parts[0];
        assert_eq!(p.mesh.triangles.len(), 4);
        assert_eq!(p.facet_normals, vec![Vec3::Z; 4]);
        let mut b = binary(b"x", &TRIS, 2);
        b[84..96].copy_from_slice(&[0.0f32, 0.0, -1.0].map(f32::to_le_bytes).concat());
        let p = &parse(&b, "b.stl").unwrap().parts[0];
        assert_eq!(p.facet_normals, vec![-Vec3::Z, Vec3::ZERO]);
    }

    #[test]
    fn binary_whose_header_says_solid_is_binary() {
        // the size matches 84 + 50 n: binary, whatever the header says
        let mut header = b"solid made by some exporter".to_vec();
        header.resize(80, b' ');
        let tris = [[[1.5f32, 2.5, 3.5], [4.5, 5.5, 6.5], [7.5, 8.5, 9.5]]];
        let m = parse(&binary(&header, &tris, 1), "s.stl").unwrap();
        assert_eq!(m.triangle_count(), 1);
        assert_eq!(m.parts[0].mesh.positions[2], Vec3::new(7.5, 8.5, 9.5));
        assert_eq!(m.parts[0].name, "solid made by some exporter");
        // with NUL bytes and a wrong size it is still recognised as binary
        let b = binary(b"solid x", &TRIS, 3);
        let e = parse(&b, "s.stl").unwrap_err();
        assert!(
            e.to_string().contains("binary STL declares 3 triangles"),
            "{e}"
        );
    }

    #[test]
    fn lying_count_is_an_error_before_allocation() {
        let mut b = binary(b"x", &TRIS, 5000);
        b.resize(1000, 0);
        let e = parse(&b, "x.stl").unwrap_err();
        assert_eq!(
            e.to_string(),
            "x.stl: binary STL declares 5000 triangles (250084 bytes) but the file has 1000 bytes"
        );
        let b = binary(b"x", &TRIS, u32::MAX);
        assert!(parse(&b, "x.stl").is_err());
        // extra bytes: a warning
        let mut b = binary(b"x", &TRIS, 1);
        b.truncate(84 + 50 + 7);
        let m = parse(&b, "x.stl").unwrap();
        assert_eq!(m.triangle_count(), 1);
        assert_eq!(m.warnings.len(), 1);
        let e = parse(b"not an stl", "t.stl").unwrap_err();
        assert!(e.to_string().contains("too short"), "{e}");
    }

    #[test]
    fn nan_is_kept_and_garbage_never_panics() {
        let tris = [[[f32::NAN, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]];
        let m = parse(&binary(b"", &tris, 1), "n.stl").unwrap();
        assert!(m.parts[0].mesh.positions[0].x.is_nan());
        for len in 0..TWO.len() {
            let _ = parse(TWO.get(..len).unwrap_or_default().as_bytes(), "g.stl");
        }
        let _ = parse("solid \u{e9}\u{e9}\nfacet".as_bytes(), "g.stl");
    }
}

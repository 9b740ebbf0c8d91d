//! Generated shapes as `render` inputs: a compact spec such as `uv_sphere:32x16`,
//! `torus:64x24:1,0.3:faceted` or `icosphere:3`, parsed into a library
//! [`Generator`]. An input that names an existing file is that file, never a shape.

use polyshade::generate::Generator;

/// The syntax of each shape, for `--list-shapes` and error messages.
pub const SHAPES: &[(&str, &str)] = &[
    (
        "uv_sphere[:SLICESxSTACKS][:faceted]",
        "unit sphere, default 64x32",
    ),
    (
        "icosphere[:SUBDIVISIONS][:faceted]",
        "subdivided icosahedron, default 3",
    ),
    (
        "torus[:MAJORxMINOR][:R,r][:faceted]",
        "torus around +y, default 64x32 segments, radii 1,0.35",
    ),
    ("cube[:N]", "the cube [-1, 1]^3, each face N x N, default 1"),
    ("open_box[:N]", "the cube without its top face, default 1"),
    (
        "plane_grid[:N]",
        "the square [-1, 1]^2 in y = 0, N x N, default 16",
    ),
];

/// The shape names.
pub const NAMES: [&str; 6] = [
    "uv_sphere",
    "icosphere",
    "torus",
    "cube",
    "open_box",
    "plane_grid",
];

/// `Ok(None)` when `spec` does not start with a shape name (so it is a file name);
/// an error when it does but its parameters are wrong.
pub fn parse_shape(spec: &str) -> Result<Option<Generator>, String> {
    let mut fields = spec.split(':');
    let name = fields.next().unwrap_or("").to_ascii_lowercase();
    if !NAMES.contains(&name.as_str()) {
        return Ok(None);
    }
    let syntax = || {
        let (s, _) = SHAPES
            .iter()
            .find(|(s, _)| s.starts_with(name.as_str()))
            .copied()
            .unwrap_or(("", ""));
        format!("'{spec}': expected {s}")
    };
    let mut faceted = false;
    let mut counts: Option<Vec<u32>> = None;
    let mut radii: Option<(f64, f64)> = None;
    for f in fields {
        if f == "faceted" {
            faceted = true;
        } else if f.contains(',') {
            let v: Vec<f64> = f
                .split(',')
                .map(|x| x.trim().parse::<f64>())
                .collect::<Result<_, _>>()
                .map_err(|_| syntax())?;
            if v.len() != 2 || radii.is_some() {
                return Err(syntax());
            }
            radii = Some((v[0], v[1]));
        } else {
            let v: Vec<u32> = f
                .split(['x', 'X'])
                .map(|x| x.trim().parse::<u32>())
                .collect::<Result<_, _>>()
                .map_err(|_| syntax())?;
            if counts.is_some() {
                return Err(syntax());
            }
            counts = Some(v);
        }
    }
    let one = |default: u32| -> Result<u32, String> {
        match counts.as_deref() {
            None => Ok(default),
            Some([n]) => Ok(*n),
            _ => Err(syntax()),
        }
    };
    let two = |a: u32, b: u32| -> Result<(u32, u32), String> {
        match counts.as_deref() {
            None => Ok((a, b)),
            Some([x, y]) => Ok((*x, *y)),
            _ => Err(syntax()),
        }
    };
    let facets_ok = matches!(name.as_str(), "uv_sphere" | "icosphere" | "torus");
    if (faceted && !facets_ok) || (radii.is_some() && name != "torus") {
        return Err(syntax());
    }
    let g = match name.as_str() {
        "uv_sphere" => {
            let (slices, stacks) = two(64, 32)?;
            Generator::UvSphere {
                slices,
                stacks,
                faceted,
            }
        }
        "icosphere" => Generator::Icosphere {
            subdivisions: one(3)?,
            faceted,
        },
        "torus" => {
            let (major_segments, minor_segments) = two(64, 32)?;
            let (major_radius, minor_radius) = radii.unwrap_or((1.0, 0.35));
            Generator::Torus {
                major_radius,
                minor_radius,
                major_segments,
                minor_segments,
                faceted,
            }
        }
        "cube" => Generator::Cube { divisions: one(1)? },
        "open_box" => Generator::OpenBox { divisions: one(1)? },
        _ => Generator::PlaneGrid { n: one(16)? },
    };
    Ok(Some(g))
}

/// The message for an input that is neither a file nor a shape, with the nearest
/// shape name.
pub fn not_a_shape(spec: &str) -> String {
    let name = spec.split(':').next().unwrap_or("").to_ascii_lowercase();
    let nearest = NAMES
        .iter()
        .map(|n| (strsim::levenshtein(&name, n), *n))
        .min()
        .filter(|(d, _)| *d <= 3);
    let hint = match nearest {
        Some((_, n)) => format!("did you mean '{n}'? "),
        None => String::new(),
    };
    format!(
        "{spec}: no such file, and not a shape: {hint}(shapes: {})",
        NAMES.join(", ")
    )
}

/// The `--list-shapes` text.
pub fn listing() -> String {
    SHAPES
        .iter()
        .map(|(s, what)| format!("{s:<40} {what}\n"))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn compact_specs() {
        assert_eq!(
            parse_shape("uv_sphere:32x16"),
            Ok(Some(Generator::UvSphere {
                slices: 32,
                stacks: 16,
                faceted: false
            }))
        );
        assert_eq!(
            parse_shape("icosphere:2:faceted"),
            Ok(Some(Generator::Icosphere {
                subdivisions: 2,
                faceted: true
            }))
        );
        assert_eq!(
            parse_shape("torus:48x16:2,0.5"),
            Ok(Some(Generator::Torus {
                major_radius: 2.0,
                minor_radius: 0.5,
                major_segments: 48,
                minor_segments: 16,
                faceted: false
            }))
        );
        assert_eq!(
            parse_shape("cube"),
            Ok(Some(Generator::Cube { divisions: 1 }))
        );
        assert_eq!(
            parse_shape("plane_grid:8"),
            Ok(Some(Generator::PlaneGrid { n: 8 }))
        );
        assert_eq!(parse_shape("bunny.obj"), Ok(None));
        assert_eq!(parse_shape("models/cube.stl"), Ok(None));
    }

    #[test]
    fn wrong_parameters_are_errors() {
        assert!(parse_shape("uv_sphere:32").is_err());
        assert!(parse_shape("cube:faceted").is_err());
        assert!(parse_shape("cube:2,3").is_err());
        assert!(parse_shape("icosphere:x").is_err());
        assert!(parse_shape("torus:1,2:3,4").is_err());
        assert!(not_a_shape("uvsphere:8x4").contains("did you mean 'uv_sphere'?"));
        assert!(!not_a_shape("zzzzzzzzzz").contains("did you mean"));
    }
}

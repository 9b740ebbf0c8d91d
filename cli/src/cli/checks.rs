//! Warnings about a scene that renders but probably not as meant: materials that
//! reflect more light than they receive.
//!
//! The rule (README, "Rendering"): a material gets the warning when its diffuse +
//! specular reflectance exceed 1 in a channel, counting only the part of the color
//! the local lighting makes (`(1 - reflectivity)`), and only when the user wrote its
//! colors: on the command line (`--ambient`, `--diffuse`, `--specular-color`), or in
//! a scene file (a material whose colors are not a preset's). Presets are the
//! published tables (several exceed 1 by design, chrome, gold), the defaults and the
//! materials of mesh files (converted from other models) are nobody's typing, and a
//! conformance case is GL state as given. The ambient reflectance is left out: it
//! reflects the scene's ambient light, a stand-in for light from everywhere else,
//! not the light source that diffuse + specular can over-reflect. An anisotropic
//! (Ward) highlight is energy-normalized by its own model and is not checked. Each
//! material is named once, with where it is written.

use polyshade::Material;
use std::collections::BTreeSet;

/// A material whose colors the user wrote, with where, and how much of the final
/// color the local lighting makes.
#[derive(Clone, Debug)]
pub struct TypedMaterial {
    /// e.g. `material 'floor' (scene.toml:24)` or `the command line's material`.
    pub label: String,
    pub material: Material,
    /// `1 - reflectivity`: the local lighting's share of the color.
    pub local_weight: f32,
    /// An anisotropic (Ward) highlight replaces the specular term.
    pub ward: bool,
}

/// True when the material's three colors are those of a preset (whatever its
/// shininess or emission).
pub fn is_preset_colors(m: &Material) -> bool {
    polyshade::materials::preset_names().iter().any(|name| {
        polyshade::materials::preset(name).is_some_and(|p| {
            p.ambient == m.ambient && p.diffuse == m.diffuse && p.specular == m.specular
        })
    })
}

/// The warnings for `typed`, once per label.
pub fn energy_warnings(typed: &[TypedMaterial]) -> Vec<String> {
    let mut seen = BTreeSet::new();
    let mut out = Vec::new();
    for t in typed {
        if t.ward || is_preset_colors(&t.material) || !seen.insert(t.label.clone()) {
            continue;
        }
        let m = &t.material;
        let sum = (m.diffuse.truncate() + m.specular.truncate()) * t.local_weight;
        let over: Vec<String> = (0..3)
            .filter(|&c| sum[c] > 1.0 + 1e-3)
            .map(|c| format!("{} {:.3}", ["red", "green", "blue"][c], sum[c]))
            .collect();
        if !over.is_empty() {
            out.push(format!(
                "{}: diffuse + specular exceed 1 ({}): under a full-strength light the surface reflects more light than it receives",
                t.label,
                over.join(", ")
            ));
        }
    }
    out
}

/// The materials a scene file writes, labelled with the file and line.
pub fn scene_file_materials(
    desc: &polyshade::scene_file::SceneDesc,
    text: &str,
    file: &str,
) -> Vec<TypedMaterial> {
    let mut out = Vec::new();
    for (i, o) in desc.objects.iter().enumerate() {
        let (local_weight, ward) = match &o.optics {
            Some(op) => (1.0 - op.reflectivity, op.anisotropy.is_some()),
            None => (1.0, false),
        };
        for (side, m) in [("material", o.material), ("back_material", o.back_material)] {
            let Some(m) = m else { continue };
            let named = desc
                .materials
                .iter()
                .find(|(_, v)| **v == m)
                .map(|(k, _)| k);
            let label = match named {
                Some(name) => match material_line(text, name) {
                    Some(line) => format!("material '{name}' ({file}:{line})"),
                    None => format!("material '{name}' ({file})"),
                },
                None => format!("{file}:{}: objects[{i}].{side}", o.source_at.line.max(1)),
            };
            out.push(TypedMaterial {
                label,
                material: m,
                local_weight,
                ward,
            });
        }
    }
    out
}

/// The line of `[materials.NAME]` or of `NAME = ` inside `[materials]`.
fn material_line(text: &str, name: &str) -> Option<usize> {
    let header = format!("[materials.{name}]");
    let quoted = format!("[materials.\"{name}\"]");
    let mut in_materials = false;
    for (i, line) in text.lines().enumerate() {
        let t = line.trim();
        if t == header || t == quoted {
            return Some(i + 1);
        }
        if t.starts_with('[') {
            in_materials = t == "[materials]";
        } else if in_materials {
            if let Some((k, _)) = t.split_once('=') {
                if k.trim().trim_matches('"') == name {
                    return Some(i + 1);
                }
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec4;

    fn typed(label: &str, m: Material) -> TypedMaterial {
        TypedMaterial {
            label: label.into(),
            material: m,
            local_weight: 1.0,
            ward: false,
        }
    }

    #[test]
    fn presets_never_warn_and_typed_colors_warn_once() {
        let gold = polyshade::materials::preset("gold").unwrap();
        let gold_shiny = Material {
            shininess: 100.0,
            ..gold
        };
        let hot = Material {
            diffuse: Vec4::new(0.9, 0.5, 0.5, 1.0),
            specular: Vec4::new(0.5, 0.5, 0.5, 1.0),
            ..Material::default()
        };
        let w = energy_warnings(&[
            typed("gold", gold),
            typed("gold shiny", gold_shiny),
            typed("material 'hot' (s.toml:3)", hot),
            typed("material 'hot' (s.toml:3)", hot),
        ]);
        assert_eq!(w.len(), 1, "{w:?}");
        assert!(
            w[0].starts_with("material 'hot' (s.toml:3): diffuse + specular exceed 1 (red 1.400)")
        );
        // a mirror's local share is small; a Ward highlight is not checked
        let mirror = TypedMaterial {
            local_weight: 0.1,
            ..typed("m", hot)
        };
        let ward = TypedMaterial {
            ward: true,
            ..typed("w", hot)
        };
        assert!(energy_warnings(&[mirror, ward]).is_empty());
        // ambient does not count: 0.2 + 0.7 + 0.3 is a fine floor
        let floor = Material {
            ambient: Vec4::new(0.2, 0.2, 0.2, 1.0),
            diffuse: Vec4::new(0.7, 0.7, 0.7, 1.0),
            specular: Vec4::new(0.3, 0.3, 0.3, 1.0),
            ..Material::default()
        };
        assert!(energy_warnings(&[typed("floor", floor)]).is_empty());
    }

    #[test]
    fn material_lines() {
        let text = "[camera]\n[materials.floor]\ndiffuse = [1, 1, 1]\n[materials]\nwall = { preset = \"jade\" }\n";
        assert_eq!(material_line(text, "floor"), Some(2));
        assert_eq!(material_line(text, "wall"), Some(5));
        assert_eq!(material_line(text, "none"), None);
    }
}

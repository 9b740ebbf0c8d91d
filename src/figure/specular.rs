//! `specular`: Phong's `(r·v)^α` against Blinn-Phong's `(n·h)^α` for a row of
//! exponents, and a row of Blinn-Phong at `4α`, the usual match: the angle between
//! n and h is about half the angle between r and v, and `cos^(4α)(θ/2) ≈ cos^α(θ)`
//! for small θ (both `1 − αθ²/2`).

use super::{describe, number, require_objects, Figure, FigureError, Renders, Row};
use crate::lighting::Specular;
use crate::scene::Scene;

/// The default columns.
pub const EXPONENTS: [f32; 4] = [1.0, 5.0, 20.0, 100.0];

/// `scene` with `model` and every object's shininess `s` (front and back).
pub fn with_specular(scene: &Scene, model: Specular, s: f32) -> Scene {
    let mut scene = scene.clone();
    scene.specular = model;
    for o in &mut scene.objects {
        o.material.shininess = s;
        o.back_material.shininess = s;
    }
    scene
}

/// Three rows (Phong α, Blinn-Phong α, Blinn-Phong 4α), a column per exponent.
/// An exponent is a finite number >= 0; 4α may pass GL's 128 (the renderer takes
/// any exponent).
pub fn figure(base: &Scene, renders: &Renders, exponents: &[f32]) -> Result<Figure, FigureError> {
    require_objects(base)?;
    if exponents.is_empty() || exponents.iter().any(|a| !(a.is_finite() && *a >= 0.0)) {
        return Err(FigureError::Invalid(
            "the exponents must be one or more finite numbers >= 0".into(),
        ));
    }
    let rows_spec = [
        ("Phong (r·v)^α", "phong", Specular::Phong, 1.0),
        (
            "Blinn-Phong (n·h)^α",
            "blinn-phong",
            Specular::BlinnPhong,
            1.0,
        ),
        (
            "Blinn-Phong (n·h)^4α",
            "blinn-phong",
            Specular::BlinnPhong,
            4.0,
        ),
    ];
    let mut rows = Vec::new();
    for (label, short, model, k) in rows_spec {
        let panels = exponents
            .iter()
            .map(|&a| {
                let s = a * k;
                let text = if k == 1.0 {
                    format!("α = {}", number(a))
                } else {
                    format!("4α = {}", number(s))
                };
                let mut p = renders.panel(&with_specular(base, model, s), Some(label), &text)?;
                p.name = format!("{short}-{}", super::slug(&text));
                Ok(p)
            })
            .collect::<Result<Vec<_>, FigureError>>()?;
        rows.push(Row {
            label: Some(label.to_string()),
            panels,
        });
    }
    let mut about = describe(base);
    // the shininess is per column here, not the base scene's
    if let Some(i) = about.find(", s = ") {
        let rest = about[i + 2..]
            .find(", ")
            .map(|j| i + 2 + j)
            .unwrap_or(about.len());
        about.replace_range(i..rest, "");
    }
    let about = about.replacen(super::specular_name(base.specular), "", 1);
    Ok(Figure {
        title: "Phong against Blinn-Phong specular highlights".into(),
        rows,
        caption: format!(
            "{}; Blinn-Phong at 4α has about Phong's highlight at α",
            about.trim_start_matches(", ")
        ),
        color_bar: None,
    })
}

#[cfg(test)]
mod tests {
    use super::super::test_scene::{renders, sphere};
    use super::*;

    #[test]
    fn rows_and_columns_follow_the_exponents() {
        let base = sphere(24, 12, 32);
        let f = figure(&base, &renders(1), &[2.0, 10.0]).unwrap();
        let names: Vec<&str> = f.panels().map(|p| p.name.as_str()).collect();
        assert_eq!(
            names,
            [
                "phong-a-2",
                "phong-a-10",
                "blinn-phong-a-2",
                "blinn-phong-a-10",
                "blinn-phong-4a-8",
                "blinn-phong-4a-40"
            ]
        );
        assert_eq!(f.rows[2].panels[1].label, "4α = 40");
        assert!(!f.caption.contains("s = "), "{}", f.caption);
        assert!(figure(&base, &renders(1), &[]).is_err());
        assert!(figure(&base, &renders(1), &[-1.0]).is_err());
    }
}

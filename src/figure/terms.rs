//! `terms`: what each term of the lighting equation adds. Four panels of the same
//! camera and lights: the GL 2.1 equation (section 2.14.1) with every term but one
//! set to zero in the material, and the whole of it:
//!
//! - ambient: emission + scene ambient · ka + Σ attenuation · spot · light ambient · ka,
//! - diffuse: Σ attenuation · spot · max(n·L, 0) · kd · light diffuse,
//! - specular: Σ attenuation · spot · (n·L > 0) · cos^s · ks · light specular,
//! - all: their sum, GL's color before clamping (the lecture's superposition).
//!
//! A term is zeroed in the material's RGB only: the diffuse alpha is the
//! fragment's alpha in every panel.

use super::{describe, require_objects, Figure, FigureError, Renders, Row};
use crate::lighting::Material;
use crate::scene::Scene;
use glam::{Vec3, Vec4};

/// One panel of the figure.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Term {
    Ambient,
    Diffuse,
    Specular,
    All,
}

impl Term {
    pub const EACH: [Term; 4] = [Term::Ambient, Term::Diffuse, Term::Specular, Term::All];

    pub fn label(self) -> &'static str {
        match self {
            Term::Ambient => "ambient",
            Term::Diffuse => "diffuse",
            Term::Specular => "specular",
            Term::All => "all",
        }
    }
}

/// `m` with every term but `term` zero (RGB; alphas kept).
pub fn term_material(m: &Material, term: Term) -> Material {
    let zero = |c: Vec4| Vec3::ZERO.extend(c.w);
    match term {
        Term::Ambient => Material {
            diffuse: zero(m.diffuse),
            specular: zero(m.specular),
            ..*m
        },
        Term::Diffuse => Material {
            ambient: zero(m.ambient),
            specular: zero(m.specular),
            emission: zero(m.emission),
            ..*m
        },
        Term::Specular => Material {
            ambient: zero(m.ambient),
            diffuse: zero(m.diffuse),
            emission: zero(m.emission),
            ..*m
        },
        Term::All => *m,
    }
}

/// `scene` with every object's materials (front and back) reduced to `term`.
pub fn term_scene(scene: &Scene, term: Term) -> Scene {
    let mut s = scene.clone();
    for o in &mut s.objects {
        o.material = term_material(&o.material, term);
        o.back_material = term_material(&o.back_material, term);
    }
    s
}

/// The four panels in one row.
pub fn figure(base: &Scene, renders: &Renders) -> Result<Figure, FigureError> {
    require_objects(base)?;
    let panels = Term::EACH
        .iter()
        .map(|&t| renders.panel(&term_scene(base, t), None, t.label()))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Figure {
        title: "The terms of the lighting equation: ambient + diffuse + specular = all".into(),
        rows: vec![Row {
            label: None,
            panels,
        }],
        caption: format!(
            "{}; each panel is GL's equation with the other terms zero (emission and global ambient in ambient)",
            describe(base)
        ),
        color_bar: None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lanes::V3;
    use crate::lighting::{Light, LightModel, Lighting, MaterialTerms, Specular};
    use crate::test_rng::XorShift64;
    use glam::Mat4;

    /// The lighting equation's sums before clamping at one point.
    fn unclamped(m: &Material, l: &Lighting, pos: Vec3, n: Vec3) -> (Vec3, Vec3) {
        let terms = MaterialTerms::new(m, l);
        let (v, sums) = terms.start(V3::<f32>::splat(pos));
        let s = terms.lights(V3::splat(pos), V3::splat(n), v, sums);
        (s.primary.to_vec3(), s.secondary.to_vec3())
    }

    #[test]
    fn ambient_plus_diffuse_plus_specular_is_all_before_clamping() {
        let mut r = XorShift64(20);
        fn c(r: &mut XorShift64, a: f32) -> Vec4 {
            Vec4::new(a * r.unit(), a * r.unit(), a * r.unit(), 1.0)
        }
        for case in 0..500 {
            // bright enough that the sum often exceeds 1: clamping would break it
            let m = Material {
                ambient: c(&mut r, 1.0),
                diffuse: c(&mut r, 1.5),
                specular: c(&mut r, 1.5),
                emission: c(&mut r, 0.5),
                shininess: 128.0 * r.unit(),
            };
            let key = Vec3::new(r.unit() - 0.5, r.unit(), r.unit());
            let point = Vec3::new(r.unit() * 4.0 - 2.0, 2.0, 3.0);
            let lights = vec![
                Light {
                    ambient: c(&mut r, 0.5),
                    ..Light::directional(key, c(&mut r, 1.0).truncate())
                },
                Light {
                    attenuation: [1.0, r.unit(), r.unit()],
                    ambient: c(&mut r, 0.3),
                    ..Light::point(point, c(&mut r, 1.0).truncate())
                },
                Light {
                    spot_direction: Vec3::new(0.0, -1.0, -0.2),
                    spot_cutoff: 60.0,
                    spot_exponent: 8.0 * r.unit(),
                    ..Light::point(Vec3::new(0.0, 3.0, 0.5), c(&mut r, 1.0).truncate())
                },
            ];
            let model = LightModel {
                ambient: c(&mut r, 1.0),
                local_viewer: case % 2 == 0,
                separate_specular: case % 3 == 0,
                ..LightModel::default()
            };
            let specular = if case % 4 < 2 {
                Specular::Phong
            } else {
                Specular::BlinnPhong
            };
            let l = Lighting::new(&model, &lights, &Mat4::IDENTITY, specular);
            let pos = Vec3::new(r.unit() - 0.5, r.unit() - 0.5, -2.0 - r.unit());
            let n = Vec3::new(r.unit() - 0.5, r.unit() - 0.5, r.unit()).normalize();
            let all = unclamped(&m, &l, pos, n);
            let (mut p, mut s) = (Vec3::ZERO, Vec3::ZERO);
            for t in [Term::Ambient, Term::Diffuse, Term::Specular] {
                let (tp, ts) = unclamped(&term_material(&m, t), &l, pos, n);
                p += tp;
                s += ts;
            }
            let tol = 1e-5 * (1.0 + all.0.max_element() + all.1.max_element());
            assert!(
                (p - all.0).abs().max_element() <= tol && (s - all.1).abs().max_element() <= tol,
                "case {case}: {p} + {s} vs {all:?}"
            );
        }
    }

    #[test]
    fn each_term_panel_shows_only_its_term() {
        let base = super::super::test_scene::sphere(16, 8, 48);
        let f = figure(&base, &super::super::test_scene::renders(1)).unwrap();
        let names: Vec<&str> = f.panels().map(|p| p.name.as_str()).collect();
        assert_eq!(names, ["ambient", "diffuse", "specular", "all"]);
        let img = |i: usize| &f.rows[0].panels[i].image;
        // the ambient term is one flat color: ka under a white global ambient
        let mut ambient: Vec<[u8; 4]> = img(0)
            .data
            .chunks(4)
            .filter(|p| p[3] == 255)
            .map(|p| [p[0], p[1], p[2], p[3]])
            .collect();
        ambient.dedup();
        assert_eq!(ambient.len(), 1, "{ambient:?}");
        // the specular term is grey (white lights on a grey ks) and mostly black
        let spec = img(2);
        assert!(spec.data.chunks(4).all(|p| p[0] == p[1] && p[1] == p[2]));
        // the sum of the panels is the whole, within rounding where nothing clamps
        let mut checked = 0;
        for i in (0..img(3).data.len()).step_by(4) {
            let all = &img(3).data[i..i + 3];
            if img(3).data[i + 3] == 255 && all.iter().all(|&c| c < 250) {
                for (c, &whole) in all.iter().enumerate() {
                    let sum: i32 = (0..3).map(|k| img(k).data[i + c] as i32).sum();
                    assert!((sum - whole as i32).abs() <= 2, "{sum} vs {whole}");
                }
                checked += 1;
            }
        }
        assert!(checked > 500, "{checked}");
    }
}

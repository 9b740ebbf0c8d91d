//! `tessellation`: "it gets better with more polygons". One row per shading mode,
//! one column per level of tessellation (uv spheres of 6x3 to 96x48, or a mesh and
//! its midpoint subdivisions), each labelled with its triangle count; the report
//! measures, per level, the mean |Gouraud − Phong| and the peak specular term that
//! Gouraud reaches against Phong's.

use super::heat::{difference, mean};
use super::shading::with_shading;
use super::terms::{term_scene, Term};
use super::{require_objects, shading_name, Figure, FigureError, Renders, Row};
use crate::mesh::Mesh;
use crate::scene::{Scene, Shading};
use glam::Vec3;
use std::collections::HashMap;
use std::sync::Arc;

/// The default levels: uv spheres of slices x stacks.
pub const SPHERES: [(u32, u32); 5] = [(6, 3), (12, 6), (24, 12), (48, 24), (96, 48)];

/// The rows.
pub const MODES: [Shading; 3] = [Shading::Flat, Shading::Gouraud, Shading::Phong];

/// One column: a mesh for each object of the base scene.
#[derive(Clone, Debug)]
pub struct Level {
    pub meshes: Vec<Arc<Mesh>>,
}

impl Level {
    fn triangles(&self) -> usize {
        self.meshes.iter().map(|m| m.triangle_count()).sum()
    }
}

/// The default levels, as uv spheres (for a scene of one sphere).
pub fn sphere_levels() -> Result<Vec<Level>, FigureError> {
    SPHERES
        .iter()
        .map(|&(slices, stacks)| {
            let mesh = super::defaults::uv_sphere(slices, stacks)
                .map_err(|e| FigureError::Invalid(e.to_string()))?;
            Ok(Level {
                meshes: vec![Arc::new(mesh)],
            })
        })
        .collect()
}

/// A scene's own meshes, then each subdivided `times` more times (four times the
/// triangles each).
pub fn subdivided_levels(scene: &Scene, times: usize) -> Vec<Level> {
    let mut levels = vec![Level {
        meshes: scene.objects.iter().map(|o| o.mesh.clone()).collect(),
    }];
    for _ in 0..times {
        let last = levels.last().map(|l| l.meshes.clone()).unwrap_or_default();
        levels.push(Level {
            meshes: last.iter().map(|m| Arc::new(subdivide(m))).collect(),
        });
    }
    levels
}

/// Splits each triangle into four at its edges' midpoints. A midpoint's normal is
/// the normalized sum of its edge's end normals, its texture coordinates their
/// mean; the surface stays where it was (only the shading samples get denser).
pub fn subdivide(mesh: &Mesh) -> Mesh {
    let has_normals = mesh.has_normals();
    let has_uv = mesh.texcoords.len() == mesh.positions.len() && !mesh.positions.is_empty();
    let mut out = Mesh {
        positions: mesh.positions.clone(),
        normals: if has_normals {
            mesh.normals.clone()
        } else {
            vec![]
        },
        texcoords: if has_uv {
            mesh.texcoords.clone()
        } else {
            vec![]
        },
        ..Mesh::default()
    };
    let mut midpoints: HashMap<(u32, u32), u32> = HashMap::new();
    let n = mesh.positions.len() as u32;
    let mut mid = |out: &mut Mesh, a: u32, b: u32| -> u32 {
        let key = (a.min(b), a.max(b));
        *midpoints.entry(key).or_insert_with(|| {
            let (i, j) = (a as usize, b as usize);
            out.positions
                .push((mesh.positions[i] + mesh.positions[j]) * 0.5);
            if has_normals {
                let s: Vec3 = mesh.normals[i] + mesh.normals[j];
                out.normals.push(s.normalize_or_zero());
            }
            if has_uv {
                out.texcoords
                    .push((mesh.texcoords[i] + mesh.texcoords[j]) * 0.5);
            }
            out.positions.len() as u32 - 1
        })
    };
    for &[a, b, c] in &mesh.triangles {
        if a >= n || b >= n || c >= n {
            continue; // (validation reports it on the original)
        }
        let (ab, bc, ca) = (
            mid(&mut out, a, b),
            mid(&mut out, b, c),
            mid(&mut out, c, a),
        );
        out.triangles
            .extend([[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]]);
    }
    out
}

/// What the report prints for one level.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LevelReport {
    pub triangles: usize,
    /// Mean over covered pixels of the largest channel's |Gouraud − Phong|, of 255.
    pub mean_gouraud_phong: f64,
    /// The brightest pixel of the specular term alone, in [0, 1].
    pub peak_specular_gouraud: f64,
    pub peak_specular_phong: f64,
}

/// `base` with each object's mesh replaced by the level's.
pub fn at_level(base: &Scene, level: &Level) -> Scene {
    let mut s = base.clone();
    for (o, m) in s.objects.iter_mut().zip(&level.meshes) {
        o.mesh = m.clone();
    }
    s
}

/// The brightest channel of any pixel, in [0, 1].
fn peak(image: &crate::Image) -> f64 {
    image
        .data
        .chunks_exact(4)
        .map(|p| p[0].max(p[1]).max(p[2]))
        .max()
        .unwrap_or(0) as f64
        / 255.0
}

/// The figure and its report.
pub fn figure(
    base: &Scene,
    renders: &Renders,
    levels: &[Level],
) -> Result<(Figure, Vec<LevelReport>), FigureError> {
    require_objects(base)?;
    let mut rows: Vec<Row> = MODES
        .iter()
        .map(|&m| Row {
            label: Some(shading_name(m).to_string()),
            panels: vec![],
        })
        .collect();
    let mut report = Vec::new();
    for level in levels {
        let scene = at_level(base, level);
        let label = format!("{} triangles", level.triangles());
        for (row, &mode) in rows.iter_mut().zip(&MODES) {
            let p = renders.panel(
                &with_shading(&scene, mode),
                Some(shading_name(mode)),
                &label,
            )?;
            row.panels.push(p);
        }
        let last = |r: &Row| {
            r.panels
                .last()
                .map(|p| p.image.clone())
                .unwrap_or_else(|| crate::Image::filled(0, 0, [0; 4]))
        };
        let (gouraud, phong) = (last(&rows[1]), last(&rows[2]));
        let d = difference(&gouraud, &phong).unwrap_or_default();
        let spec = term_scene(&scene, Term::Specular);
        let spec_peak = |mode| -> Result<f64, FigureError> {
            Ok(peak(&renders.render(&with_shading(&spec, mode), &label)?))
        };
        report.push(LevelReport {
            triangles: level.triangles(),
            mean_gouraud_phong: mean(&d),
            peak_specular_gouraud: spec_peak(Shading::Gouraud)?,
            peak_specular_phong: spec_peak(Shading::Phong)?,
        });
    }
    let mut about = super::describe(base);
    if let Some(i) = about.rfind(", ").filter(|_| about.ends_with(" triangles")) {
        about.truncate(i);
    }
    let figure = Figure {
        title: "More polygons: flat, Gouraud and Phong shading as the mesh gets finer".into(),
        rows,
        caption: format!(
            "{about}; columns: the mesh at each level of tessellation, with its triangle count"
        ),
        color_bar: None,
    };
    Ok((figure, report))
}

/// The report as text, a line per level.
pub fn format_report(report: &[LevelReport]) -> String {
    let mut s = String::from(
        "triangles  mean|gouraud-phong|  peak specular gouraud  peak specular phong\n",
    );
    for r in report {
        s += &format!(
            "{:>9}  {:>19.3}  {:>21.3}  {:>19.3}\n",
            r.triangles, r.mean_gouraud_phong, r.peak_specular_gouraud, r.peak_specular_phong
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::super::test_scene::{renders, sphere};
    use super::*;

    #[test]
    fn gouraud_gets_closer_to_phong_as_the_sphere_gets_finer() {
        let base = sphere(6, 3, 96);
        let (f, report) = figure(&base, &renders(2), &sphere_levels().unwrap()).unwrap();
        assert_eq!(f.rows.len(), 3);
        assert_eq!(f.rows[0].panels.len(), 5);
        for w in report.windows(2) {
            assert!(w[1].triangles > w[0].triangles);
            assert!(
                w[1].mean_gouraud_phong < w[0].mean_gouraud_phong,
                "{}",
                format_report(&report)
            );
        }
        // the coarse sphere's Gouraud misses most of the highlight; the fine one's
        // is within a few levels of Phong's
        let (coarse, fine) = (report[0], report[4]);
        assert!(
            coarse.peak_specular_gouraud < 0.5 * coarse.peak_specular_phong,
            "{}",
            format_report(&report)
        );
        assert!(
            (fine.peak_specular_phong - fine.peak_specular_gouraud).abs() <= 4.0 / 255.0,
            "{}",
            format_report(&report)
        );
    }

    #[test]
    fn subdivision_quadruples_the_triangles_and_keeps_unit_normals() {
        let m = super::super::defaults::uv_sphere(6, 3).unwrap();
        let s = subdivide(&m);
        assert_eq!(s.triangle_count(), 4 * m.triangle_count());
        assert!(s.validate().is_ok());
        assert!(s.normals.iter().all(|n| (n.length() - 1.0).abs() < 1e-5));
        let base = sphere(6, 3, 16);
        let levels = subdivided_levels(&base, 2);
        assert_eq!(levels[2].triangles(), 16 * levels[0].triangles());
    }
}

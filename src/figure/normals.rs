//! `normals`: a vertex normal is the normalized sum of the unit normals of the faces
//! around the vertex. Three panels of the mesh with its vertices welded (one vertex
//! per position): flat shading with each face's normal drawn at its centroid; Phong
//! shading with the vertex normals, where a sharp edge gets a normal that belongs to
//! no face; and the vertices split where faces meet at more than a crease angle,
//! each corner averaging only the faces within that angle of its own (what real
//! meshes need at their sharp edges).

use super::overlay::{draw_lines, Segment};
use super::{describe, number, require_objects, Figure, FigureError, Panel, Renders, Row};
use crate::mesh::{vertex_normals, weld_classes, Mesh, NormalWeighting};
use crate::scene::{Scene, Shading};
use glam::Vec3;
use std::sync::Arc;

const FACE_COLOR: [u8; 3] = [200, 30, 30];
const VERTEX_COLOR: [u8; 3] = [250, 200, 20];

/// One vertex per distinct position (as the crease normals weld them,
/// [`weld_classes`]: -0 and +0 are one), with uniform vertex normals.
pub fn welded(mesh: &Mesh) -> Mesh {
    let (remap, count) = weld_classes(&mesh.positions);
    let mut positions = Vec::with_capacity(count);
    for (p, &class) in mesh.positions.iter().zip(&remap) {
        if class as usize == positions.len() {
            positions.push(*p);
        }
    }
    let triangles: Vec<[u32; 3]> = mesh
        .triangles
        .iter()
        .filter(|t| t.iter().all(|&i| (i as usize) < remap.len()))
        .map(|t| t.map(|i| remap[i as usize]))
        .collect();
    let normals = vertex_normals(&positions, &triangles, NormalWeighting::Uniform);
    Mesh {
        positions,
        normals,
        triangles,
        ..Mesh::default()
    }
}

/// The unit normal of a triangle (zero for a degenerate one).
fn face_normal(m: &Mesh, t: &[u32; 3]) -> Vec3 {
    let [a, b, c] = t.map(|i| m.positions[i as usize]);
    (b - a).cross(c - a).normalize_or_zero()
}

/// `mesh` welded to one vertex per position, then split where faces meet at more
/// than `crease_deg`: each smooth group of a corner gets its own vertex and normal.
pub fn split_at_crease(mesh: &Mesh, crease_deg: f32) -> Mesh {
    // the renderer's own crease rule (`Mesh::compute_creased_normals`), from one
    // vertex per position
    let mut m = welded(mesh);
    m.compute_creased_normals(NormalWeighting::Uniform, crease_deg, &[]);
    m
}

/// `base` with each object's mesh replaced by `f` of it, under `shading`.
fn with_meshes(base: &Scene, shading: Shading, f: impl Fn(&Mesh) -> Mesh) -> Scene {
    let mut s = base.clone();
    for o in &mut s.objects {
        o.mesh = Arc::new(f(&o.mesh));
        o.shading = shading;
    }
    s
}

/// Lines of `length` (world units) along each face normal from the centroid, or
/// along each vertex normal from the vertex.
fn normal_lines(scene: &Scene, faces: bool, length: f32) -> Vec<Segment> {
    let mut out = Vec::new();
    for o in &scene.objects {
        let model = o.model.as_mat4();
        let normal_matrix = glam::Mat3::from_mat4(model).inverse().transpose();
        let world = |p: Vec3| model.transform_point3(p);
        let dir = |n: Vec3| (normal_matrix * n).normalize_or_zero();
        let m = &o.mesh;
        if faces {
            for t in &m.triangles {
                let c = t.iter().map(|&i| m.positions[i as usize]).sum::<Vec3>() / 3.0;
                let from = world(c);
                out.push(Segment {
                    from,
                    to: from + dir(face_normal(m, t)) * length,
                    color: FACE_COLOR,
                });
            }
        } else {
            for (p, n) in m.positions.iter().zip(&m.normals) {
                let from = world(*p);
                out.push(Segment {
                    from,
                    to: from + dir(*n) * length,
                    color: VERTEX_COLOR,
                });
            }
        }
    }
    out
}

/// The mean length of the triangle edges in world space (infinite with none).
fn mean_edge(scene: &Scene) -> f32 {
    let (mut sum, mut n) = (0.0f64, 0u64);
    for o in &scene.objects {
        let model = o.model.as_mat4();
        let p = |i: u32| model.transform_point3(o.mesh.positions[i as usize]);
        for t in &o.mesh.triangles {
            for (a, b) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
                sum += p(a).distance(p(b)) as f64;
                n += 1;
            }
        }
    }
    if n == 0 {
        f32::INFINITY
    } else {
        (sum / n as f64) as f32
    }
}

/// The three panels; the lines are a quarter of the scene's bounding radius
/// long, or the mean edge where that is shorter.
pub fn figure(base: &Scene, renders: &Renders, crease_deg: f32) -> Result<Figure, FigureError> {
    require_objects(base)?;
    if !(crease_deg.is_finite() && (0.0..=180.0).contains(&crease_deg)) {
        return Err(FigureError::Invalid(
            "the crease angle must be in [0, 180] degrees".into(),
        ));
    }
    let smooth = with_meshes(base, Shading::Phong, welded);
    let radius = crate::autoframe::bounding_sphere(&smooth.objects).map_or(1.0, |(_, r)| r) as f32;
    // a quarter of the radius, or the mean edge on a finer mesh (so lines do not
    // cover it)
    let length = (0.25 * radius).min(mean_edge(&smooth));
    let flat = with_meshes(base, Shading::Flat, welded);
    let split = with_meshes(base, Shading::Phong, |m| split_at_crease(m, crease_deg));
    let crease_label = format!("split at {}°", number(crease_deg));
    let mut panels = Vec::new();
    for (scene, faces, label, name) in [
        (
            &flat,
            true,
            "face normals".to_string(),
            "face-normals".to_string(),
        ),
        (
            &smooth,
            false,
            "vertex normals".to_string(),
            "vertex-normals".to_string(),
        ),
        (
            &split,
            false,
            crease_label,
            format!("split-{}", number(crease_deg)),
        ),
    ] {
        let mut image = renders.render(scene, &label)?;
        draw_lines(
            &mut image,
            scene,
            renders.aa,
            &normal_lines(scene, faces, length),
            1.6,
        );
        panels.push(Panel { label, name, image });
    }
    Ok(Figure {
        title: "Vertex normal = normalized sum of the adjacent face normals".into(),
        rows: vec![Row {
            label: None,
            panels,
        }],
        caption: format!(
            "{}; red: face normals, yellow: vertex normals; past the crease angle a vertex is split, one normal per side",
            describe(&smooth)
        ),
        color_bar: None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generate::{generate, Generator};

    #[test]
    fn a_cube_welds_to_eight_vertices_and_splits_back_to_three_normals_a_corner() {
        let cube = generate(&Generator::Cube { divisions: 1 }).unwrap();
        let w = welded(&cube);
        assert_eq!(w.positions.len(), 8);
        // a welded corner's normal is the normalized sum of its triangles' normals
        // (one or two on each of its three faces): it points along no face's normal
        for n in &w.normals {
            assert!((n.length() - 1.0).abs() < 1e-5);
            assert!(n.abs().min_element() > 0.3, "{n}");
        }
        let s = split_at_crease(&cube, crate::mesh::DEFAULT_CREASE_DEG);
        assert_eq!(s.positions.len(), 24);
        assert!(s.normals.iter().all(|n| n.abs().max_element() > 0.9999));
        // a fine sphere has no crease (its faces around a vertex are within 20°):
        // nothing splits
        let sphere = super::super::defaults::uv_sphere(48, 24).unwrap();
        assert_eq!(
            split_at_crease(&sphere, crate::mesh::DEFAULT_CREASE_DEG)
                .positions
                .len(),
            welded(&sphere).positions.len()
        );
    }
}

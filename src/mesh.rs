//! Triangle meshes: indexed vertices with a position and a normal each (and,
//! optionally, a texture coordinate and an RGBA color).
//!
//! A [`Mesh`] is what every loader and generator produces and what the renderer
//! consumes. A vertex is one (position, normal[, texcoord]) combination; formats that
//! index positions and normals separately (OBJ) are expanded to unique combinations
//! by their loader. Triangles are counter-clockwise seen from the front.

use glam::{Vec2, Vec3, Vec4};

/// How per-vertex normals are computed for a mesh that has none.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum NormalWeighting {
    /// The lecture's formula: the normalized sum of the unit normals of the faces
    /// around the vertex (each face counts once, whatever its size).
    #[default]
    Uniform,
    /// Faces weighted by their area (the sum of the unnormalized cross products).
    Area,
    /// Faces weighted by the angle of the corner at the vertex (Thürmer & Wüthrich 1998).
    Angle,
}

/// An indexed triangle mesh.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    /// Object-space vertex positions.
    pub positions: Vec<Vec3>,
    /// Object-space vertex normals, one per position, or empty when the source had none
    /// (see [`Mesh::compute_normals`]).
    pub normals: Vec<Vec3>,
    /// Texture coordinates, one per position, or empty.
    pub texcoords: Vec<Vec2>,
    /// Vertex colors, RGBA in [0, 1], one per position, or empty. With an object's
    /// `color_material` they replace the material's ambient and diffuse colors, as
    /// `glColorMaterial(GL_FRONT_AND_BACK, GL_AMBIENT_AND_DIFFUSE)` does.
    pub colors: Vec<Vec4>,
    /// Triangles as indices into the vertex arrays, counter-clockwise front faces.
    pub triangles: Vec<[u32; 3]>,
}

impl Mesh {
    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.triangles.len()
    }

    /// True when the mesh carries one normal per vertex.
    pub fn has_normals(&self) -> bool {
        !self.positions.is_empty() && self.normals.len() == self.positions.len()
    }

    /// True when the mesh carries one color per vertex.
    pub fn has_colors(&self) -> bool {
        !self.positions.is_empty() && self.colors.len() == self.positions.len()
    }

    /// Replaces the vertex normals by ones computed from the faces.
    ///
    /// With [`NormalWeighting::Uniform`] the normal of a vertex is
    /// `normalize(sum of normalize(cross(p1 - p0, p2 - p0)))` over the faces that use it.
    /// Degenerate faces (zero area, or non-finite) contribute nothing; a vertex with no
    /// usable face gets the zero vector, which the lighting treats as unlit by diffuse
    /// and specular terms.
    pub fn compute_normals(&mut self, weighting: NormalWeighting) {
        self.normals = vertex_normals(&self.positions, &self.triangles, weighting);
    }

    /// Splits every triangle into its own three vertices with the face normal at each
    /// corner (a faceted copy, as flat shading of a smooth mesh would look).
    pub fn faceted(&self) -> Mesh {
        let mut out = Mesh::default();
        let has_uv = self.texcoords.len() == self.positions.len();
        let has_colors = self.has_colors();
        for t in &self.triangles {
            let p = t.map(|i| self.positions[i as usize]);
            let n = face_normal(p[0], p[1], p[2]).unwrap_or(Vec3::ZERO);
            let base = out.positions.len() as u32;
            for k in 0..3 {
                out.positions.push(p[k]);
                out.normals.push(n);
                if has_uv {
                    out.texcoords.push(self.texcoords[t[k] as usize]);
                }
                if has_colors {
                    out.colors.push(self.colors[t[k] as usize]);
                }
            }
            out.triangles.push([base, base + 1, base + 2]);
        }
        out
    }

    /// Axis-aligned bounds of the finite positions used by triangles, or `None` when
    /// there is none.
    pub fn bounds(&self) -> Option<(Vec3, Vec3)> {
        let mut lo = Vec3::splat(f32::INFINITY);
        let mut hi = Vec3::splat(f32::NEG_INFINITY);
        let mut any = false;
        for t in &self.triangles {
            for &i in t {
                if let Some(p) = self.positions.get(i as usize) {
                    if p.is_finite() {
                        lo = lo.min(*p);
                        hi = hi.max(*p);
                        any = true;
                    }
                }
            }
        }
        any.then_some((lo, hi))
    }

    /// Checks that every index is in range and the attribute arrays have matching
    /// lengths. Loaders call this before handing a mesh out.
    pub fn validate(&self) -> Result<(), String> {
        let n = self.positions.len();
        if !self.normals.is_empty() && self.normals.len() != n {
            return Err(format!(
                "{} normals for {} positions",
                self.normals.len(),
                n
            ));
        }
        if !self.texcoords.is_empty() && self.texcoords.len() != n {
            return Err(format!(
                "{} texture coordinates for {} positions",
                self.texcoords.len(),
                n
            ));
        }
        if !self.colors.is_empty() && self.colors.len() != n {
            return Err(format!("{} colors for {} positions", self.colors.len(), n));
        }
        if let Some(i) = self.colors.iter().position(|c| !c.is_finite()) {
            return Err(format!("vertex {i}'s color is not finite"));
        }
        // the largest index first (a reduction the compiler vectorizes: this runs
        // every frame), then the first offender only when there is one
        // (in parallel on big meshes: in a pool, its threads; a 1M-triangle mesh's
        // indices are 12 MB, a millisecond or two on one thread)
        let max_of = |t: &[[u32; 3]]| t.iter().flatten().fold(0u32, |m, &i| m.max(i));
        let max = if self.triangles.len() >= 1 << 17 {
            use rayon::prelude::*;
            self.triangles
                .par_chunks(1 << 15)
                .map(max_of)
                .max()
                .unwrap_or(0)
        } else {
            max_of(&self.triangles)
        };
        if self.triangles.is_empty() || (max as usize) < n {
            return Ok(());
        }
        for (ti, t) in self.triangles.iter().enumerate() {
            for &i in t {
                if i as usize >= n {
                    return Err(format!(
                        "triangle {ti} refers to vertex {i}, but there are {n} vertices"
                    ));
                }
            }
        }
        Ok(())
    }
}

/// The unit normal of the counter-clockwise triangle (p0, p1, p2), or `None` when it
/// is degenerate or not finite.
pub fn face_normal(p0: Vec3, p1: Vec3, p2: Vec3) -> Option<Vec3> {
    let n = (p1 - p0).cross(p2 - p0);
    let len = n.length();
    (len > 0.0 && len.is_finite()).then(|| n / len)
}

/// Per-vertex tangents `dP/du` from the texture coordinates, for anisotropic
/// shading: for each triangle with edges `e1 = p1 - p0`, `e2 = p2 - p0` and texture
/// coordinate differences `(du1, dv1)`, `(du2, dv2)`,
///
/// ```text
/// T = (e1 dv2 - e2 dv1) / (du1 dv2 - du2 dv1)
/// ```
///
/// (Lengyel, "Computing Tangent Space Basis Vectors for an Arbitrary Mesh", 2001),
/// weighted by the triangle's area in position space and summed at its corners, then
/// normalized. Triangles whose texture coordinates are degenerate contribute nothing;
/// a vertex without any gets the zero vector (the shading then picks an arbitrary
/// tangent). `None` when the mesh has no texture coordinates.
pub fn texcoord_tangents(mesh: &Mesh) -> Option<Vec<Vec3>> {
    if mesh.positions.is_empty() || mesh.texcoords.len() != mesh.positions.len() {
        return None;
    }
    let mut sum = vec![glam::DVec3::ZERO; mesh.positions.len()];
    for t in &mesh.triangles {
        let i = t.map(|i| i as usize);
        let p = i.map(|i| mesh.positions[i].as_dvec3());
        let uv = i.map(|i| mesh.texcoords[i].as_dvec2());
        let (e1, e2) = (p[1] - p[0], p[2] - p[0]);
        let (d1, d2) = (uv[1] - uv[0], uv[2] - uv[0]);
        let det = d1.x * d2.y - d2.x * d1.y;
        if det == 0.0 || !det.is_finite() {
            continue;
        }
        let tangent = (e1 * d2.y - e2 * d1.y) / det;
        let area = e1.cross(e2).length();
        let contribution = tangent.normalize_or_zero() * area;
        if !contribution.is_finite() {
            continue;
        }
        for k in i {
            sum[k] += contribution;
        }
    }
    Some(
        sum.iter()
            .map(|s| s.normalize_or_zero().as_vec3())
            .collect(),
    )
}

/// Per-vertex normals from the faces (see [`Mesh::compute_normals`]).
///
/// The sums are accumulated in f64 so that the result does not depend on the order of
/// the faces beyond the last bit of f32.
pub fn vertex_normals(
    positions: &[Vec3],
    triangles: &[[u32; 3]],
    weighting: NormalWeighting,
) -> Vec<Vec3> {
    let mut sum = vec![glam::DVec3::ZERO; positions.len()];
    for t in triangles {
        let [a, b, c] = t.map(|i| i as usize);
        if a >= positions.len() || b >= positions.len() || c >= positions.len() {
            continue;
        }
        let (p0, p1, p2) = (
            positions[a].as_dvec3(),
            positions[b].as_dvec3(),
            positions[c].as_dvec3(),
        );
        let cross = (p1 - p0).cross(p2 - p0);
        let len = cross.length();
        if !(len > 0.0 && len.is_finite()) {
            continue;
        }
        let unit = cross / len;
        match weighting {
            NormalWeighting::Uniform => {
                for i in [a, b, c] {
                    sum[i] += unit;
                }
            }
            NormalWeighting::Area => {
                for i in [a, b, c] {
                    sum[i] += cross;
                }
            }
            NormalWeighting::Angle => {
                let corners = [(a, p0, p1, p2), (b, p1, p2, p0), (c, p2, p0, p1)];
                for (i, p, q, r) in corners {
                    let angle = (q - p).angle_between(r - p);
                    if angle.is_finite() {
                        sum[i] += unit * angle;
                    }
                }
            }
        }
    }
    sum.into_iter()
        .map(|s| s.try_normalize().unwrap_or(glam::DVec3::ZERO).as_vec3())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quad_fan() -> Mesh {
        // Two triangles folded at 90 degrees along the x axis.
        Mesh {
            positions: vec![
                Vec3::new(0.0, 0.0, 0.0),
                Vec3::new(1.0, 0.0, 0.0),
                Vec3::new(0.0, 0.0, -1.0),
                Vec3::new(0.0, 1.0, 0.0),
            ],
            normals: vec![],
            texcoords: vec![],
            colors: vec![],
            triangles: vec![[0, 1, 2], [0, 1, 3]],
        }
    }

    #[test]
    fn uniform_normals_are_the_normalized_sum_of_face_normals() {
        let mut m = quad_fan();
        m.compute_normals(NormalWeighting::Uniform);
        // faces: +y and +z; shared vertices 0 and 1 get (0, 1, 1)/sqrt 2
        let s = std::f32::consts::FRAC_1_SQRT_2;
        assert!((m.normals[0] - Vec3::new(0.0, s, s)).length() < 1e-6);
        assert!((m.normals[1] - Vec3::new(0.0, s, s)).length() < 1e-6);
        assert!((m.normals[2] - Vec3::Y).length() < 1e-6);
        assert!((m.normals[3] - Vec3::Z).length() < 1e-6);
    }

    #[test]
    fn area_weighting_favours_the_bigger_face() {
        let mut m = quad_fan();
        m.positions[2] = Vec3::new(0.0, 0.0, -3.0); // the +y face is now 3x larger
        m.compute_normals(NormalWeighting::Area);
        let n = m.normals[0];
        assert!(n.y > n.z * 2.9 && n.y < n.z * 3.1, "{n}");
        m.compute_normals(NormalWeighting::Uniform);
        assert!((m.normals[0].y - m.normals[0].z).abs() < 1e-6);
    }

    #[test]
    fn angle_weighting_uses_corner_angles() {
        let mut m = quad_fan();
        m.compute_normals(NormalWeighting::Angle);
        // both corners at vertex 0 are right angles: equal weights
        assert!((m.normals[0].y - m.normals[0].z).abs() < 1e-6);
    }

    #[test]
    fn degenerate_faces_are_ignored_and_isolated_vertices_get_zero() {
        let mut m = Mesh {
            positions: vec![Vec3::ZERO, Vec3::X, Vec3::X * 2.0, Vec3::Y * 5.0],
            triangles: vec![[0, 1, 2]],
            ..Default::default()
        };
        m.compute_normals(NormalWeighting::Uniform);
        assert!(m.normals.iter().all(|n| *n == Vec3::ZERO));
    }

    #[test]
    fn faceted_copy_has_face_normals() {
        let m = quad_fan().faceted();
        assert_eq!(m.positions.len(), 6);
        assert_eq!(m.normals[0], Vec3::Y);
        assert_eq!(m.normals[3], Vec3::Z);
        assert!(m.validate().is_ok());
    }

    #[test]
    fn faceted_copy_keeps_the_corner_colors() {
        let mut m = quad_fan();
        m.colors = (0..4)
            .map(|i| Vec4::new(i as f32 / 4.0, 0.5, 0.25, 1.0))
            .collect();
        let f = m.faceted();
        assert_eq!(f.colors.len(), 6);
        assert_eq!(f.colors[3], m.colors[0]);
        assert_eq!(f.colors[5], m.colors[3]);
        assert!(f.validate().is_ok());
    }

    #[test]
    fn validate_rejects_colors_of_the_wrong_count_or_not_finite() {
        let mut m = quad_fan();
        m.colors = vec![Vec4::ONE; 3];
        assert!(m
            .validate()
            .unwrap_err()
            .contains("3 colors for 4 positions"));
        m.colors = vec![Vec4::ONE; 4];
        assert!(m.validate().is_ok());
        m.colors[2].x = f32::NAN;
        assert!(m.validate().unwrap_err().contains("vertex 2's color"));
    }

    #[test]
    fn validate_rejects_out_of_range_indices() {
        let mut m = quad_fan();
        m.triangles.push([0, 1, 9]);
        assert!(m.validate().unwrap_err().contains("vertex 9"));
    }
}

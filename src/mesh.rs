//! Triangle meshes: indexed vertices with a position and a normal each (and,
//! optionally, a texture coordinate and an RGBA color).
//!
//! A [`Mesh`] is what every loader and generator produces and what the renderer
//! consumes. A vertex is one (position, normal[, texcoord]) combination; formats that
//! index positions and normals separately (OBJ) are expanded to unique combinations
//! by their loader. Triangles are counter-clockwise seen from the front.

use glam::{Vec2, Vec3, Vec4};
use rayon::prelude::*;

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

/// What one non-degenerate face adds to the normal sum at each of its corners under
/// `weighting`, with its unit normal; `None` for a degenerate or non-finite face.
fn face_contributions(
    p: [glam::DVec3; 3],
    weighting: NormalWeighting,
) -> Option<(glam::DVec3, [glam::DVec3; 3])> {
    let [p0, p1, p2] = p;
    let cross = (p1 - p0).cross(p2 - p0);
    let len = cross.length();
    if !(len > 0.0 && len.is_finite()) {
        return None;
    }
    let unit = cross / len;
    let each = match weighting {
        NormalWeighting::Uniform => [unit; 3],
        NormalWeighting::Area => [cross; 3],
        NormalWeighting::Angle => [(p0, p1, p2), (p1, p2, p0), (p2, p0, p1)].map(|(p, q, r)| {
            let angle = (q - p).angle_between(r - p);
            if angle.is_finite() {
                unit * angle
            } else {
                glam::DVec3::ZERO
            }
        }),
    };
    Some((unit, each))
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
        let p = [a, b, c].map(|i| positions[i].as_dvec3());
        if let Some((_, each)) = face_contributions(p, weighting) {
            for (i, add) in [a, b, c].into_iter().zip(each) {
                sum[i] += add;
            }
        }
    }
    sum.into_iter()
        .map(|s| s.try_normalize().unwrap_or(glam::DVec3::ZERO).as_vec3())
        .collect()
}

/// The crease angle the command line uses by default, in degrees (see the README:
/// right-angled CAD edges split, tessellations with 7 or more segments per circle stay
/// smooth).
pub const DEFAULT_CREASE_DEG: f32 = 60.0;

/// The key two positions weld by: their bits, with -0 and +0 the same point.
pub(crate) fn weld_key(p: Vec3) -> [u32; 3] {
    p.to_array().map(|c| if c == 0.0 { 0 } else { c.to_bits() })
}

/// The position class of every vertex (equal [`weld_key`]s, one class), numbered in
/// the order of the classes' first vertices, and the number of classes. A sort of
/// (key, index) pairs rather than a hash map: no hashing per vertex, and the
/// numbering is the same as a map's in first-insertion order.
pub(crate) fn weld_classes(positions: &[Vec3]) -> (Vec<u32>, usize) {
    let mut order: Vec<([u32; 3], u32)> = positions
        .iter()
        .enumerate()
        .map(|(i, &p)| (weld_key(p), i as u32))
        .collect();
    order.par_sort_unstable();
    // each vertex's class representative: the first vertex at its position
    let mut class_of = vec![0u32; positions.len()];
    for run in order.chunk_by(|a, b| a.0 == b.0) {
        for &(_, i) in run {
            class_of[i as usize] = run[0].1;
        }
    }
    drop(order);
    // representatives come before the rest of their class, so one pass numbers them
    let mut count = 0u32;
    for i in 0..class_of.len() {
        let first = class_of[i] as usize;
        class_of[i] = if first == i {
            count += 1;
            count - 1
        } else {
            class_of[first]
        };
    }
    (class_of, count as usize)
}

/// A corner as grouping reads it: its face's normal for the crease test and the
/// face's contribution to the corner's normal (`None` for a degenerate face), and the
/// position classes at the other two corners of its triangle.
#[derive(Clone, Copy, Debug, Default)]
struct Slot {
    face: Option<(glam::DVec3, glam::DVec3)>,
    others: [u32; 2],
}

/// What grouping the corners at one position into smooth groups reads
/// ([`Mesh::compute_creased_normals`]).
struct Grouping<'a> {
    triangles: &'a [[u32; 3]],
    /// Each slot of `corners`.
    slots: &'a [Slot],
    /// The corners at each position class, class after class.
    corners: &'a [u32],
    /// Where each class's corners start in `corners` (one more entry: the end).
    start: &'a [u32],
    smooth_all: bool,
    cos_crease: f64,
}

impl Grouping<'_> {
    /// Groups the corners of `classes`: `groups` gets each corner slot's group (the
    /// slot of the group's number, as in `corners`) and `normals` each group's
    /// normal at that slot; both are the slots from `start[classes.start]` on.
    fn group(&self, classes: std::ops::Range<usize>, groups: &mut [u32], normals: &mut [Vec3]) {
        use glam::DVec3;
        let base = self.start[classes.start] as usize;
        let (mut parent, mut by_edge, mut local_group, mut sums) =
            (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        let vertex = |corner: u32| self.triangles[corner as usize / 3][corner as usize % 3];
        for c in classes {
            let (s0, s1) = (self.start[c] as usize, self.start[c + 1] as usize);
            let here = &self.corners[s0..s1];
            let slot = &self.slots[s0..s1];
            let out = &mut groups[s0 - base..s1 - base];
            let m = here.len();
            parent.clear();
            parent.extend(0..m as u32);
            if self.smooth_all {
                parent.fill(0);
            } else {
                // corners whose faces share an edge through this position, by the
                // class at the edge's other end
                by_edge.clear();
                for (l, c) in slot.iter().enumerate() {
                    if c.face.is_some() {
                        by_edge.extend(c.others.map(|other| (other, l as u32)));
                    }
                }
                by_edge.sort_unstable();
                for run in by_edge.chunk_by(|a, b| a.0 == b.0) {
                    // a manifold edge has two faces; a non-manifold one with many
                    // is compared with its neighbours in the run and with its first
                    // face only, which keeps this linear
                    for (i, &(_, li)) in run.iter().enumerate().skip(1) {
                        let firsts: &[(u32, u32)] = if i <= 8 { &run[..i] } else { &run[..1] };
                        let last = [run[i - 1]];
                        for &(_, lj) in firsts.iter().chain(&last) {
                            let (Some(a), Some(b)) =
                                (slot[li as usize].face, slot[lj as usize].face)
                            else {
                                continue;
                            };
                            if a.0.dot(b.0) >= self.cos_crease {
                                let (ra, rb) = (root(&mut parent, li), root(&mut parent, lj));
                                parent[ra.max(rb) as usize] = ra.min(rb);
                            }
                        }
                    }
                }
            }
            // a group per local root among valid corners, numbered in corner order
            local_group.clear();
            local_group.resize(m, u32::MAX);
            let mut count = 0u32;
            for (l, c) in slot.iter().enumerate() {
                if !self.smooth_all && c.face.is_none() {
                    continue;
                }
                let r = root(&mut parent, l as u32) as usize;
                if local_group[r] == u32::MAX {
                    local_group[r] = count;
                    count += 1;
                }
                out[l] = local_group[r];
            }
            // degenerate corners: their vertex's first group here, else the first group
            for l in 0..m {
                if out[l] != u32::MAX {
                    continue;
                }
                let v = vertex(here[l]);
                let same_vertex = (0..m)
                    .find_map(|o| (out[o] != u32::MAX && vertex(here[o]) == v).then_some(out[o]));
                out[l] = same_vertex.unwrap_or_else(|| {
                    count = count.max(1);
                    0
                });
            }
            // the normal of each group: its corners' contributions in triangle order
            sums.clear();
            sums.resize(count as usize, DVec3::ZERO);
            for (l, c) in slot.iter().enumerate() {
                if let Some((_, each)) = c.face {
                    sums[out[l] as usize] += each;
                }
            }
            for (g, s) in sums.iter().enumerate() {
                normals[s0 - base + g] = s.try_normalize().unwrap_or(DVec3::ZERO).as_vec3();
            }
            for g in out.iter_mut() {
                *g += s0 as u32;
            }
        }
    }
}

/// Union-find root with path halving.
fn root(parent: &mut [u32], mut i: u32) -> u32 {
    while parent[i as usize] != i {
        let up = parent[parent[i as usize] as usize];
        parent[i as usize] = up;
        i = up;
    }
    i
}

impl Mesh {
    /// Appends a copy of vertex `v` with every per-vertex attribute the mesh carries and
    /// returns its index. Every per-vertex array is copied here and only here, so a new
    /// attribute is one more line.
    ///
    /// # Panics
    ///
    /// When `v` is not a vertex of the mesh (a caller bug, never input).
    pub fn push_vertex_copy(&mut self, v: usize) -> u32 {
        fn copy<T: Copy>(a: &mut Vec<T>, v: usize, n: usize) {
            if a.len() == n {
                a.push(a[v]);
            }
        }
        let n = self.positions.len();
        copy(&mut self.normals, v, n);
        copy(&mut self.texcoords, v, n);
        copy(&mut self.colors, v, n);
        self.positions.push(self.positions[v]);
        n as u32
    }

    /// Replaces the vertex normals by ones computed from the faces with a crease angle.
    ///
    /// Corners are first grouped by exact position (bit-identical coordinates, -0 = +0),
    /// whatever other attributes their vertices carry: duplicated seam vertices
    /// (texture seams, patch borders) are smoothed across. Around each position, the
    /// corners whose faces share an edge there and whose face normals differ by at most
    /// `crease_deg` degrees are one smooth group (transitively); each group gets the
    /// normalized sum of its faces' contributions under `weighting` (for
    /// [`NormalWeighting::Uniform`] the lecture's sum of unit face normals). A vertex
    /// whose corners fall into several groups is split: the first group (in triangle
    /// order) keeps the vertex, each other one gets a copy ([`Mesh::push_vertex_copy`])
    /// and the triangles are re-pointed. Corners of degenerate faces join their vertex's
    /// first group.
    ///
    /// `facet_normals`, one per triangle or empty, are normals the file gave its faces
    /// (STL facets): one that is finite, non-zero and in the same hemisphere as the face's
    /// winding normal replaces it in the crease test (never in the sums).
    ///
    /// `crease_deg >= 180` (or NaN) makes each position one group: on a mesh whose
    /// positions are all distinct that is bit for bit [`Mesh::compute_normals`].
    pub fn compute_creased_normals(
        &mut self,
        weighting: NormalWeighting,
        crease_deg: f32,
        facet_normals: &[Vec3],
    ) {
        let n = self.positions.len();
        self.normals = Vec::new();
        let (class_of, class_count) = weld_classes(&self.positions);
        // the corners (triangle * 3 + k) at each class, in triangle order, each slot
        // with what grouping reads of its corner (so that it reads the slots in
        // order, not the faces at random)
        let mut start = vec![0u32; class_count + 1];
        for t in &self.triangles {
            if t.iter().all(|&i| (i as usize) < n) {
                for &i in t {
                    start[class_of[i as usize] as usize + 1] += 1;
                }
            }
        }
        for c in 0..class_count {
            start[c + 1] += start[c];
        }
        let mut fill = start.clone();
        let mut corners = vec![0u32; start[class_count] as usize];
        let mut slots = vec![Slot::default(); corners.len()];
        for (ti, t) in self.triangles.iter().enumerate() {
            if t.iter().any(|&i| i as usize >= n) {
                continue;
            }
            // the face's normal for the crease test and its corners' contributions
            let p = t.map(|i| self.positions[i as usize].as_dvec3());
            let face = face_contributions(p, weighting).map(|(unit, each)| {
                let test = facet_normals
                    .get(ti)
                    .and_then(|f| f.as_dvec3().try_normalize())
                    .filter(|f| f.dot(unit) > 0.0)
                    .unwrap_or(unit);
                (test, each)
            });
            let class = t.map(|i| class_of[i as usize]);
            for k in 0..3 {
                let c = class[k] as usize;
                let at = fill[c] as usize;
                fill[c] += 1;
                corners[at] = (ti * 3 + k) as u32;
                slots[at] = Slot {
                    face: face.map(|(test, each)| (test, each[k])),
                    others: [class[(k + 1) % 3], class[(k + 2) % 3]],
                };
            }
        }
        drop(fill);
        // the smooth groups, class by class: each class's groups are numbered by the
        // corner slots of the class (slot start[c] + the group's number in c), and a
        // group's normal is kept at its number's slot. Classes are independent, so
        // blocks of whole classes are grouped in parallel; the sums within a group
        // are in triangle order whatever the thread count.
        let grouping = Grouping {
            triangles: &self.triangles,
            slots: &slots,
            corners: &corners,
            start: &start,
            smooth_all: crease_deg.is_nan() || crease_deg >= 180.0,
            cos_crease: f64::from(crease_deg).to_radians().cos(),
        };
        let mut slot_group = vec![u32::MAX; corners.len()];
        let mut group_normal = vec![Vec3::ZERO; corners.len()];
        let mut blocks = Vec::new();
        {
            let per_block = class_count.div_ceil(256).max(1);
            let (mut groups, mut normals) = (&mut slot_group[..], &mut group_normal[..]);
            let mut c0 = 0;
            while c0 < class_count {
                let c1 = (c0 + per_block).min(class_count);
                let len = (start[c1] - start[c0]) as usize;
                let (g, g_rest) = std::mem::take(&mut groups).split_at_mut(len);
                let (s, s_rest) = std::mem::take(&mut normals).split_at_mut(len);
                (groups, normals) = (g_rest, s_rest);
                blocks.push((c0..c1, g, s));
                c0 = c1;
            }
        }
        blocks
            .into_par_iter()
            .for_each(|(classes, groups, normals)| grouping.group(classes, groups, normals));
        let mut group_of_corner = vec![u32::MAX; self.triangles.len() * 3];
        for (&corner, &g) in corners.iter().zip(&slot_group) {
            group_of_corner[corner as usize] = g;
        }
        drop((slot_group, corners, start, slots, class_of));
        // vertices: the first group seen at a vertex keeps it, others get copies
        let mut vertex_group = vec![u32::MAX; n];
        let mut copies: std::collections::HashMap<(u32, u32), u32> =
            std::collections::HashMap::new();
        let mut normals = vec![Vec3::ZERO; n];
        for ti in 0..self.triangles.len() {
            for k in 0..3 {
                let g = group_of_corner[ti * 3 + k];
                if g == u32::MAX {
                    continue; // a triangle with an index out of range: left alone
                }
                let v = self.triangles[ti][k];
                let slot = &mut vertex_group[v as usize];
                if *slot == u32::MAX {
                    *slot = g;
                    normals[v as usize] = group_normal[g as usize];
                } else if *slot != g {
                    let id = match copies.get(&(v, g)) {
                        Some(&id) => id,
                        None => {
                            let id = self.push_vertex_copy(v as usize);
                            normals.push(group_normal[g as usize]);
                            copies.insert((v, g), id);
                            id
                        }
                    };
                    self.triangles[ti][k] = id;
                }
            }
        }
        self.normals = normals;
    }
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

    /// A CAD-like box: 8 shared positions, 12 outward counter-clockwise triangles,
    /// no normals.
    pub(crate) fn cad_box() -> Mesh {
        let positions = (0..8)
            .map(|i| Vec3::new((i & 1) as f32, ((i >> 1) & 1) as f32, ((i >> 2) & 1) as f32))
            .collect();
        // each face as a quad (counter-clockwise seen from outside)
        let quads = [
            [0, 2, 3, 1], // z = 0, normal -z
            [4, 5, 7, 6], // z = 1, +z
            [0, 1, 5, 4], // y = 0, -y
            [2, 6, 7, 3], // y = 1, +y
            [0, 4, 6, 2], // x = 0, -x
            [1, 3, 7, 5], // x = 1, +x
        ];
        let triangles = quads
            .iter()
            .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
            .collect();
        Mesh {
            positions,
            triangles,
            ..Default::default()
        }
    }

    /// A closed cylinder along z with `n` side segments: side quads and two cap fans
    /// around centre vertices, sharing the rim vertices.
    fn cylinder(n: u32) -> Mesh {
        let mut m = Mesh::default();
        for z in [0.0, 1.0] {
            for i in 0..n {
                let a = i as f32 / n as f32 * std::f32::consts::TAU;
                m.positions.push(Vec3::new(a.cos(), a.sin(), z));
            }
        }
        m.positions.push(Vec3::ZERO);
        m.positions.push(Vec3::Z);
        let (bottom, top) = (2 * n, 2 * n + 1);
        for i in 0..n {
            let j = (i + 1) % n;
            m.triangles.push([i, j, n + j]);
            m.triangles.push([i, n + j, n + i]);
            m.triangles.push([bottom, j, i]);
            m.triangles.push([top, n + i, n + j]);
        }
        m
    }

    #[test]
    fn a_cad_box_without_normals_gets_three_normals_per_corner() {
        let mut m = cad_box();
        m.compute_creased_normals(NormalWeighting::Uniform, DEFAULT_CREASE_DEG, &[]);
        assert!(m.validate().is_ok());
        assert_eq!(m.positions.len(), 24, "8 corners x 3 faces");
        for t in &m.triangles {
            let p = t.map(|i| m.positions[i as usize]);
            let face = face_normal(p[0], p[1], p[2]).unwrap();
            for &i in t {
                assert_eq!(m.normals[i as usize], face, "triangle {t:?}");
            }
        }
        // each position carries its three face axes
        for corner in 0..8 {
            let p = cad_box().positions[corner];
            let mut axes: Vec<Vec3> = (0..m.positions.len())
                .filter(|&i| m.positions[i] == p)
                .map(|i| m.normals[i])
                .collect();
            axes.sort_by(|a, b| a.to_array().partial_cmp(&b.to_array()).unwrap());
            assert_eq!(axes.len(), 3);
            assert!(axes.iter().all(|n| n.abs().max_element() == 1.0));
        }
        // 180 degrees: today's smooth blob (one normal per corner, along the diagonal)
        let mut smooth = cad_box();
        smooth.compute_creased_normals(NormalWeighting::Uniform, 180.0, &[]);
        assert_eq!(smooth.positions.len(), 8);
    }

    #[test]
    fn a_cylinder_side_stays_smooth_while_its_caps_split() {
        let n = 16;
        let mut m = cylinder(n);
        m.compute_creased_normals(NormalWeighting::Uniform, DEFAULT_CREASE_DEG, &[]);
        assert!(m.validate().is_ok());
        // every rim vertex splits in two (side, cap); the cap centres stay
        assert_eq!(m.positions.len() as u32, 2 * n * 2 + 2);
        for (ti, t) in m.triangles.iter().enumerate() {
            for &i in t {
                let (p, nv) = (m.positions[i as usize], m.normals[i as usize]);
                if ti % 4 < 2 {
                    // side: horizontal, near the radial direction (not exactly: the
                    // lecture's rule counts each triangle once, and a rim vertex has
                    // two triangles of one side quad and one of the other)
                    let radial = Vec3::new(p.x, p.y, 0.0).normalize();
                    assert!(nv.z.abs() < 1e-6 && nv.dot(radial) > 0.99, "{p} {nv}");
                } else {
                    let cap = if ti % 4 == 2 { -Vec3::Z } else { Vec3::Z };
                    assert!((nv - cap).length() < 1e-6, "{p} {nv}");
                }
            }
        }
        // a four-sided "cylinder" (90 degree edges) is a box: its side splits too
        let mut square = cylinder(4);
        square.compute_creased_normals(NormalWeighting::Uniform, DEFAULT_CREASE_DEG, &[]);
        assert_eq!(square.positions.len(), 8 * 3 + 2);
    }

    /// An n x n grid of quads with bumpy heights: every position distinct, creases
    /// of all sizes.
    fn heightfield(n: u32) -> Mesh {
        let mut m = Mesh::default();
        for j in 0..=n {
            for i in 0..=n {
                let h = ((i * 7 + j * 13) % 5) as f32 * 0.3 + (i as f32 * 0.7).sin();
                m.positions.push(Vec3::new(i as f32, j as f32, h));
            }
        }
        for j in 0..n {
            for i in 0..n {
                let a = j * (n + 1) + i;
                m.triangles.push([a, a + 1, a + n + 2]);
                m.triangles.push([a, a + n + 2, a + n + 1]);
            }
        }
        m
    }

    #[test]
    fn crease_180_is_the_smooth_result_bit_for_bit() {
        let meshes = [cad_box(), cylinder(7), quad_fan(), heightfield(9)];
        for w in [
            NormalWeighting::Uniform,
            NormalWeighting::Area,
            NormalWeighting::Angle,
        ] {
            for m in &meshes {
                let mut old = m.clone();
                old.compute_normals(w);
                let mut new = m.clone();
                new.compute_creased_normals(w, 180.0, &[]);
                assert_eq!(new.positions, old.positions);
                assert_eq!(new.triangles, old.triangles);
                let bits = |v: &[Vec3]| {
                    v.iter()
                        .map(|n| n.to_array().map(f32::to_bits))
                        .collect::<Vec<_>>()
                };
                assert_eq!(bits(&new.normals), bits(&old.normals), "{w:?}");
            }
        }
    }

    /// A UV sphere whose seam column and poles are duplicated vertices (as a texture
    /// atlas or a patch export has them), with texture coordinates.
    fn seam_sphere(segments: u32, rings: u32) -> Mesh {
        let mut m = Mesh::default();
        for j in 0..=rings {
            let theta = j as f32 / rings as f32 * std::f32::consts::PI;
            for i in 0..=segments {
                let phi = if i == segments {
                    0.0
                } else {
                    i as f32 / segments as f32 * std::f32::consts::TAU
                };
                let p = if j == 0 {
                    Vec3::Z
                } else if j == rings {
                    -Vec3::Z
                } else {
                    Vec3::new(
                        theta.sin() * phi.cos(),
                        theta.sin() * phi.sin(),
                        theta.cos(),
                    )
                };
                m.positions.push(p);
                m.texcoords.push(Vec2::new(
                    i as f32 / segments as f32,
                    j as f32 / rings as f32,
                ));
            }
        }
        let at = |i: u32, j: u32| j * (segments + 1) + i;
        for j in 0..rings {
            for i in 0..segments {
                let (a, b, c, d) = (at(i, j), at(i, j + 1), at(i + 1, j + 1), at(i + 1, j));
                m.triangles.push([a, b, c]);
                m.triangles.push([a, c, d]);
            }
        }
        m
    }

    #[test]
    fn a_seam_duplicated_sphere_gets_no_seam() {
        let mesh = seam_sphere(16, 8);
        // without welding the seam and the poles show: the duplicates disagree
        let mut unwelded = mesh.clone();
        unwelded.compute_normals(NormalWeighting::Uniform);
        let seam = |m: &Mesh| {
            let mut worst = 0f32;
            for a in 0..m.positions.len() {
                for b in 0..a {
                    if m.positions[a] == m.positions[b] {
                        worst = worst.max((m.normals[a] - m.normals[b]).length());
                    }
                }
            }
            worst
        };
        assert!(seam(&unwelded) > 0.1, "{}", seam(&unwelded));
        let mut m = mesh.clone();
        m.compute_creased_normals(NormalWeighting::Uniform, DEFAULT_CREASE_DEG, &[]);
        assert_eq!(seam(&m), 0.0);
        assert_eq!(m.positions.len(), mesh.positions.len(), "nothing split");
        assert_eq!(m.texcoords, mesh.texcoords, "attributes are not merged");
        for (p, nv) in m.positions.iter().zip(&m.normals) {
            assert!(p.dot(*nv) > 0.99, "{p} {nv}");
        }
    }

    #[test]
    fn facet_normals_decide_creases_when_they_agree_with_the_winding() {
        // two triangles folded by 90 degrees (+y and +z); facet normals that call them
        // coplanar make the fold smooth; a facet normal not in the face's hemisphere
        // is ignored
        let fold = quad_fan();
        let diagonal = Vec3::new(0.0, 1.0, 1.0).normalize();
        let mut m = fold.clone();
        m.compute_creased_normals(NormalWeighting::Uniform, 60.0, &[diagonal, diagonal]);
        assert_eq!(
            m.positions.len(),
            4,
            "smooth: the facets say the faces are coplanar"
        );
        // the sums still use the winding's face normals
        let mut smooth = fold.clone();
        smooth.compute_normals(NormalWeighting::Uniform);
        assert_eq!(m.normals, smooth.normals);
        let mut m = fold.clone();
        m.compute_creased_normals(NormalWeighting::Uniform, 60.0, &[Vec3::Y, Vec3::Y]);
        assert_eq!(
            m.positions.len(),
            6,
            "+y is not in the hemisphere of the +z face"
        );
        let mut m = fold.clone();
        m.compute_creased_normals(NormalWeighting::Uniform, 60.0, &[Vec3::ZERO, Vec3::NAN]);
        assert_eq!(m.positions.len(), 6);
    }

    #[test]
    fn split_vertices_copy_every_attribute() {
        let mut m = cad_box();
        m.texcoords = (0..8).map(|i| Vec2::new(i as f32, 0.5)).collect();
        m.compute_creased_normals(NormalWeighting::Uniform, 30.0, &[]);
        assert!(m.validate().is_ok());
        for (i, p) in m.positions.iter().enumerate() {
            let original = cad_box().positions.iter().position(|q| q == p).unwrap();
            assert_eq!(m.texcoords[i], Vec2::new(original as f32, 0.5));
        }
    }

    #[test]
    fn degenerate_faces_do_not_split_vertices() {
        let mut m = quad_fan();
        m.triangles.push([0, 1, 1]);
        m.triangles.push([2, 2, 2]);
        m.compute_creased_normals(NormalWeighting::Uniform, 60.0, &[]);
        assert!(m.validate().is_ok());
        assert_eq!(
            m.positions.len(),
            6,
            "the fold splits vertices 0 and 1, nothing else"
        );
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

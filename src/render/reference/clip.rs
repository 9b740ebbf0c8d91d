//! Clipping in homogeneous clip space (Sutherland–Hodgman), before the divide by w.
//!
//! Triangles are clipped against the near and far planes (`-w <= z <= w`), which also
//! removes everything at or behind the eye for a perspective projection, and against a
//! wide guard band in x and y (`|x|, |y| <= g w`) that only matters for absurdly large
//! triangles: it keeps window coordinates small enough for exact 64-bit edge functions
//! (see [`super::raster`]). A triangle entirely inside every plane is passed through
//! untouched, so its vertices are bit-for-bit the transformed ones.

use glam::Vec4;

/// Most attributes a clip vertex carries besides its position.
pub const MAX_VARYINGS: usize = 16;

/// A vertex in clip space with the attributes interpolated across the triangle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClipVertex {
    pub pos_clip: Vec4,
    pub varyings: [f32; MAX_VARYINGS],
}

/// One clipping plane: a vertex is inside when `dot(plane, pos_clip) >= 0`.
type Plane = Vec4;

fn planes(guard: f32) -> [Plane; 6] {
    [
        Vec4::new(0.0, 0.0, 1.0, 1.0),    // near: z + w >= 0
        Vec4::new(0.0, 0.0, -1.0, 1.0),   // far: w - z >= 0
        Vec4::new(-1.0, 0.0, 0.0, guard), // x <= g w
        Vec4::new(1.0, 0.0, 0.0, guard),  // x >= -g w
        Vec4::new(0.0, -1.0, 0.0, guard), // y <= g w
        Vec4::new(0.0, 1.0, 0.0, guard),  // y >= -g w
    ]
}

/// True when a vertex is inside every clip plane (NaN is outside): a triangle of
/// three such vertices is passed through [`clip_triangle`] untouched, so the
/// pipeline can skip clipping it.
pub fn inside(pos_clip: Vec4, guard: f32) -> bool {
    planes(guard).iter().all(|p| p.dot(pos_clip) >= 0.0)
}

/// Clips the triangle `tri` and appends the resulting convex polygon's vertices to
/// `out` (cleared first). Fewer than three vertices means nothing is left.
///
/// `guard` is the guard band half-width in normalized device coordinates.
/// `n_varyings` is how many entries of `varyings` are in use.
pub fn clip_triangle(
    tri: &[ClipVertex; 3],
    guard: f32,
    n_varyings: usize,
    out: &mut Vec<ClipVertex>,
) {
    out.clear();
    let planes = planes(guard);
    let mut outside_any = false;
    for p in &planes {
        let d = tri.map(|v| p.dot(v.pos_clip));
        if d.iter().all(|&d| d < 0.0) {
            return; // entirely outside one plane
        }
        // NaN counts as outside
        if d.iter().any(|&d| d.is_nan() || d < 0.0) {
            outside_any = true;
        }
    }
    out.extend_from_slice(tri);
    if !outside_any {
        return;
    }
    let mut scratch: Vec<ClipVertex> = Vec::with_capacity(12);
    for p in &planes {
        if out.len() < 3 {
            break;
        }
        if out.iter().all(|v| p.dot(v.pos_clip) >= 0.0) {
            continue;
        }
        scratch.clear();
        for i in 0..out.len() {
            let a = out[i];
            let b = out[(i + 1) % out.len()];
            let da = p.dot(a.pos_clip);
            let db = p.dot(b.pos_clip);
            let a_in = da >= 0.0;
            let b_in = db >= 0.0;
            if a_in {
                scratch.push(a);
            }
            if a_in != b_in {
                // Interpolate from the inside vertex towards the outside one, so that a
                // shared edge clipped from either triangle gives the same point.
                let (inside, outside, di, d_o) = if a_in { (a, b, da, db) } else { (b, a, db, da) };
                let t = di / (di - d_o);
                scratch.push(lerp(&inside, &outside, t, n_varyings));
            }
        }
        std::mem::swap(out, &mut scratch);
    }
    if out.len() < 3 {
        out.clear();
    }
}

fn lerp(a: &ClipVertex, b: &ClipVertex, t: f32, n: usize) -> ClipVertex {
    let mut v = *a;
    v.pos_clip = a.pos_clip + (b.pos_clip - a.pos_clip) * t;
    for k in 0..n {
        v.varyings[k] = a.varyings[k] + (b.varyings[k] - a.varyings[k]) * t;
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f32, y: f32, z: f32, w: f32, a: f32) -> ClipVertex {
        let mut varyings = [0.0; MAX_VARYINGS];
        varyings[0] = a;
        ClipVertex {
            pos_clip: Vec4::new(x, y, z, w),
            varyings,
        }
    }

    #[test]
    fn inside_triangles_pass_through_unchanged() {
        let tri = [
            v(0.0, 0.0, 0.0, 1.0, 0.0),
            v(1.0, 0.0, 0.0, 1.0, 1.0),
            v(0.0, 1.0, 0.5, 1.0, 2.0),
        ];
        let mut out = Vec::new();
        clip_triangle(&tri, 10.0, 1, &mut out);
        assert_eq!(out, tri.to_vec());
    }

    #[test]
    fn triangles_behind_the_near_plane_vanish() {
        let tri = [
            v(0.0, 0.0, -2.0, 1.0, 0.0),
            v(1.0, 0.0, -3.0, 1.0, 0.0),
            v(0.0, 1.0, -2.0, 1.0, 0.0),
        ];
        let mut out = Vec::new();
        clip_triangle(&tri, 10.0, 1, &mut out);
        assert!(out.is_empty());
    }

    #[test]
    fn a_triangle_across_the_near_plane_becomes_a_quad_with_interpolated_attributes() {
        // one vertex in front of the near plane (z = -w), two behind it
        let tri = [
            v(0.0, 0.0, 0.0, 1.0, 0.0),
            v(1.0, 0.0, -3.0, 1.0, 1.0),
            v(0.0, 1.0, -3.0, 1.0, 1.0),
        ];
        let mut out = Vec::new();
        clip_triangle(&tri, 10.0, 1, &mut out);
        assert_eq!(out.len(), 3);
        for p in &out {
            assert!(p.pos_clip.z + p.pos_clip.w >= -1e-6);
        }
        // the cut is at z = -1, t = 1/3 along each edge
        assert!((out[1].varyings[0] - 1.0 / 3.0).abs() < 1e-6);
        let tri = [
            v(0.0, 0.0, -3.0, 1.0, 0.0),
            v(1.0, 0.0, 0.0, 1.0, 1.0),
            v(0.0, 1.0, 0.0, 1.0, 1.0),
        ];
        clip_triangle(&tri, 10.0, 1, &mut out);
        assert_eq!(out.len(), 4);
    }

    #[test]
    fn a_triangle_through_the_eye_plane_keeps_only_positive_w() {
        // perspective-like: w = -z_eye; one vertex behind the eye (w < 0)
        let tri = [
            v(0.0, 0.0, 1.0, 2.0, 0.0),
            v(1.0, 0.0, 1.0, 2.0, 0.0),
            v(0.0, 1.0, -3.0, -1.0, 0.0),
        ];
        let mut out = Vec::new();
        clip_triangle(&tri, 10.0, 1, &mut out);
        assert!(out.len() >= 3);
        for p in &out {
            assert!(p.pos_clip.w > 0.0, "{p:?}");
        }
    }

    #[test]
    fn nan_positions_do_not_panic() {
        let tri = [
            v(f32::NAN, 0.0, 0.0, 1.0, 0.0),
            v(1.0, 0.0, 0.0, 1.0, 0.0),
            v(0.0, 1.0, 0.0, 1.0, 0.0),
        ];
        let mut out = Vec::new();
        clip_triangle(&tri, 10.0, 1, &mut out);
    }
}

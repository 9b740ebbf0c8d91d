//! The primitive stage's reference: facing, culling and setup of an unclipped
//! triangle on its integer corners, binning, and the flat modes' polygon colors.

use super::raster;
use super::surface::SurfaceShader;
use super::to_rgba8;
use super::vertex::{eye_and_normal, eye_normal, eye_position};
use crate::lighting::{shade, Lighting, Material};
use crate::render::buffers::{Chunk, Transforms, VertexOut, Vertices, BAND_ROWS, SMALL};
use crate::scene::{Cull, Object, Shading};
use glam::{Vec3, Vec4};

/// Twice the signed window-space area of three vertices (`raster::facing`'s, on
/// their 32-bit corners): positive counter-clockwise.
#[inline(always)]
pub(crate) fn signed_area2([a, b, c]: [&VertexOut; 3]) -> i64 {
    (b.fx as i64 - a.fx as i64) * (c.fy as i64 - a.fy as i64)
        - (c.fx as i64 - a.fx as i64) * (b.fy as i64 - a.fy as i64)
}

/// Whether `cull` drops a triangle of this facing.
#[inline(always)]
pub(crate) fn culled(cull: Cull, front_facing: bool) -> bool {
    match cull {
        Cull::None => false,
        Cull::Back => !front_facing,
        Cull::Front => front_facing,
    }
}

/// `raster::setup` of three unclipped vertices of a frame `height` rows high, on
/// their 32-bit corners: the same Setup without widening them to a
/// [`WindowVertex`] and narrowing them back.
#[inline(always)]
pub(crate) fn setup_corners([a, b, c]: [&VertexOut; 3], height: u32) -> Option<raster::Setup> {
    let area = signed_area2([a, b, c]);
    let basis = raster::Basis::new([a.x, b.x, c.x], [a.y, b.y, c.y], area < 0);
    let depth = raster::DepthPlane::from_basis(&basis, [a.z, b.z, c.z], height as i32 - 1);
    // clockwise: corners 1 and 2 swapped, as `raster::setup` does
    let (b, c, order) = match area.cmp(&0) {
        std::cmp::Ordering::Equal => return None,
        std::cmp::Ordering::Greater => (b, c, [0, 1, 2]),
        std::cmp::Ordering::Less => (c, b, [0, 2, 1]),
    };
    Some(raster::Setup {
        fx: [a.fx, b.fx, c.fx],
        fy: [a.fy, b.fy, c.fy],
        area2: area.abs(),
        depth,
        inv_w: [a.inv_w, b.inv_w, c.inv_w],
        order,
        basis,
    })
}

/// The vertex color a flat-shaded polygon is lit with, where there are vertex
/// colors: GL_FLAT's provoking (last) vertex's, as GL takes it; the centroid
/// mode's polygon is lit at its centroid, so it takes the color there, the mean
/// of its three corners' (one color for a face whose corners share it, as STL
/// facet colors do).
pub(crate) fn flat_vertex_color(object: &Object, idx: &[usize; 3]) -> Option<Vec4> {
    let c = object.vertex_colors()?;
    match object.shading {
        Shading::FlatProvoking => Some(c[idx[2]]),
        _ => Some((c[idx[0]] + c[idx[1]] + c[idx[2]]) / 3.0),
    }
}

/// Bins unclipped triangle `k` of the chunk into the bands of its rows of pixel
/// centers `[y0, y1)`, marked [`SMALL`] where it fits a packet, with the flat color
/// of the face it shows (`back`: the back color).
#[inline(always)]
pub(crate) fn bin_unclipped(
    out: &mut Chunk,
    k: usize,
    flat: Option<([u8; 4], [u8; 4])>,
    back: bool,
    small: bool,
    (y0, y1): (u32, u32),
) {
    if let Some((f, b)) = flat {
        out.flat.resize(k, [0; 4]);
        out.flat.push(if back { b } else { f });
    }
    let entry = if small { k as u32 | SMALL } else { k as u32 };
    for band in (y0 / BAND_ROWS)..=((y1 - 1) / BAND_ROWS) {
        out.bins[band as usize].push(entry);
    }
}

/// Where and with which normal a flat-shaded polygon is lit: its provoking vertex
/// (GL_FLAT), or its centroid with the face normal; `None` for smooth shading.
pub(crate) fn flat_input(
    object: &Object,
    idx: &[usize; 3],
    normals: &[Vec3],
    t: &Transforms,
) -> Option<(Vec3, Vec3)> {
    let mesh = &object.mesh;
    let eye = |i: usize| {
        let n = normals.get(i).copied().unwrap_or(Vec3::ZERO);
        eye_and_normal(t, object.normalize, mesh.positions[i], n)
    };
    match object.shading {
        Shading::FlatProvoking => Some(eye(idx[2])), // GL's provoking vertex: the last
        Shading::Flat => {
            let p = idx.map(|i| mesh.positions[i]);
            let n = crate::mesh::face_normal(p[0], p[1], p[2]).unwrap_or(Vec3::ZERO);
            let n_eye = eye_normal(t, object.normalize, n);
            let eye = idx.map(|i| eye_position(t, mesh.positions[i]));
            let centroid = (eye[0] + eye[1] + eye[2]) / 3.0;
            Some((centroid, n_eye))
        }
        Shading::Gouraud | Shading::Phong => None,
    }
}

/// One color per polygon for the flat modes, RGBA8: (front, back).
#[allow(clippy::too_many_arguments)]
pub(crate) fn flat_colors(
    object: &Object,
    idx: &[usize; 3],
    verts: &Vertices,
    normals: &[Vec3],
    t: &Transforms,
    lighting: &Lighting,
    two_side: bool,
    surface: Option<&SurfaceShader>,
) -> Option<([u8; 4], [u8; 4])> {
    let (pos_eye, normal_eye) = flat_input(object, idx, normals, t)?;
    let color = flat_vertex_color(object, idx);
    let (material, back_material) = match color {
        Some(c) => (
            object.material.with_color(c),
            object.back_material.with_color(c),
        ),
        None => (object.material, object.back_material),
    };
    // Optics (beyond OpenGL): lit once per polygon, environment included; the
    // tangent is the provoking vertex's or the mean of the three.
    if let Some(s) = surface {
        let tangent = match (object.shading, verts.tangents.is_empty()) {
            (_, true) => Vec3::ZERO,
            (Shading::FlatProvoking, false) => verts.tangent(idx[2]),
            _ => idx.iter().map(|&i| verts.tangent(i)).sum::<Vec3>(),
        };
        let lit = |m: &Material, n: Vec3| s.shade(m, lighting, pos_eye, n, normal_eye, tangent);
        let front = lit(&material, normal_eye);
        let back = if two_side {
            lit(&back_material, -normal_eye)
        } else {
            front
        };
        return Some((to_rgba8(front.color()), to_rgba8(back.color())));
    }
    let front = shade(&material, lighting, pos_eye, normal_eye);
    let back = if two_side {
        shade(&back_material, lighting, pos_eye, -normal_eye)
    } else {
        front
    };
    Some((to_rgba8(front.color()), to_rgba8(back.color())))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn setup_corners_is_raster_setup() {
        let mut rng = crate::test_rng::XorShift64(0x51ed_270b);
        let mut next = move || rng.next();
        for trial in 0..20000 {
            // small, huge and degenerate triangles (a shared coordinate now and then)
            let range = [1 << 10, 1 << 30][trial % 2];
            let mut coord = || (next() % range) as i32 - (range / 2) as i32;
            let mut v: [VertexOut; 3] = std::array::from_fn(|k| VertexOut {
                fx: coord(),
                fy: coord(),
                z: k as f32 * 0.25,
                inv_w: 1.0 + k as f32,
                x: coord() as f32 / 256.0,
                y: coord() as f32 / 256.0,
                finite: true,
                inside: true,
            });
            if trial % 7 == 0 {
                v[2].fx = v[0].fx;
                v[2].fy = v[1].fy;
            }
            if trial % 11 == 0 {
                v[1] = v[0];
            }
            let want = raster::setup(&v.map(|v| v.window()), 600);
            let got = setup_corners([&v[0], &v[1], &v[2]], 600);
            assert_eq!(format!("{got:?}"), format!("{want:?}"), "trial {trial}");
        }
    }
}

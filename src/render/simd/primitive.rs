//! The primitive stage's loop over a run of triangles: flat colors, clipping,
//! viewport, facing, culling and binning, as [`reference::primitive`] does them one
//! triangle at a time, with two kernels where a SIMD width was detected: the flat
//! colors a register at a time (a block of triangles ahead), and the unclipped
//! triangles' tests eight at a time ([`packet::classify`]).

#[cfg(target_arch = "x86_64")]
use super::fast;
#[cfg(target_arch = "x86_64")]
use super::packet;
use super::{prefetch, vertex, window_vertex};
use crate::lighting::{shade, Lighting};
use crate::render::buffers::*;
use crate::render::clip::{clip_triangle, ClipVertex};
use crate::render::raster::{self, facing, setup, WindowVertex};
#[cfg(target_arch = "x86_64")]
use crate::render::reference::primitive::flat_input;
use crate::render::reference::primitive::{bin_unclipped, culled, flat_colors, signed_area2};
use crate::render::reference::vertex::clip_position;
use crate::render::surface::SurfaceShader;
#[cfg(target_arch = "x86_64")]
use crate::render::to_rgba8;
use crate::render::Stats;
use crate::scene::{Object, Shading};
use glam::Vec3;

/// The primitive stage for a run of triangles: flat colors, clipping, viewport,
/// facing, culling, setup and binning.
#[allow(clippy::too_many_arguments)]
pub(crate) fn prepare_chunk(
    out: &mut Chunk,
    tris: &[[u32; 3]],
    object: &Object,
    verts: &Vertices,
    normals: &[Vec3],
    t: &Transforms,
    lighting: &Lighting,
    two_side: bool,
    n_varyings: usize,
    surface: Option<&SurfaceShader>,
    simd: bool,
    flat_kernel: Option<&vertex::Kernel>,
) {
    let h = t.height;
    // reuse the chunk's arrays from the last frame
    out.clipped.clear();
    out.varyings.clear();
    out.flat.clear();
    let n_bands = h.div_ceil(BAND_ROWS) as usize;
    out.bins.truncate(n_bands);
    out.bins.resize_with(n_bands, Vec::new);
    for bin in &mut out.bins {
        bin.clear();
    }
    out.stats = Stats::default();
    let mut poly = Vec::with_capacity(12);
    // The flat colors a register at a time (`flat_colors_simd`), a block of
    // triangles ahead (small enough that their vertices are still in cache for the
    // loop below).
    const FLAT_BLOCK: usize = 256;
    let flat_simd = cfg!(target_arch = "x86_64")
        && simd
        && surface.is_none()
        && matches!(object.shading, Shading::Flat | Shading::FlatProvoking);
    let mut flat_block = Vec::with_capacity(if flat_simd { FLAT_BLOCK } else { 0 });
    // triangle k's flat colors (front, back): from the block, or one at a time
    let flat_of = |flat_block: &[([u8; 4], [u8; 4])], k: usize, idx: &[usize; 3]| match flat_simd {
        true => Some(flat_block[k % FLAT_BLOCK]),
        false => flat_colors(object, idx, verts, normals, t, lighting, two_side, surface),
    };
    // the unclipped triangles' tests eight at a time (`packet::classify`)
    #[cfg(target_arch = "x86_64")]
    let classify = simd;
    #[cfg(target_arch = "x86_64")]
    let mut classes = packet::Classes {
        kind: [packet::SCALAR; packet::LANES],
        y0: [0; packet::LANES],
        y1: [0; packet::LANES],
    };
    for (k, tri) in tris.iter().enumerate() {
        #[cfg(target_arch = "x86_64")]
        if flat_simd && k % FLAT_BLOCK == 0 {
            let block = &tris[k..(k + FLAT_BLOCK).min(tris.len())];
            flat_colors_simd(
                block,
                object,
                normals,
                t,
                lighting,
                two_side,
                flat_kernel,
                &mut flat_block,
            );
        }
        #[cfg(target_arch = "x86_64")]
        if classify && k % packet::LANES == 0 {
            let group = &tris[k..(k + packet::LANES).min(tris.len())];
            // SAFETY: `simd` means a detected `fast::Width` (AVX2).
            classes = unsafe { packet::classify(group, &verts.v, t.width, h, object.cull) };
        }
        out.stats.triangles += 1;
        // the vertices of the triangle 16 on, which the vertex stage wrote out to
        // memory (a mesh without shared vertices, like the faceted sphere, reads
        // each once and otherwise waits on it)
        if let Some(ahead) = tris.get(k + 16) {
            for &i in ahead {
                if let Some(v) = verts.v.get(i as usize) {
                    prefetch(v);
                }
            }
        }
        // the kind `packet::classify` found (`SCALAR`: the tests below)
        #[cfg(target_arch = "x86_64")]
        let kind = match classify {
            true => classes.kind[k % packet::LANES],
            false => packet::SCALAR,
        };
        #[cfg(target_arch = "x86_64")]
        match kind {
            packet::DROPPED => {
                out.stats.dropped_nonfinite += 1;
                continue;
            }
            packet::CULLED => {
                out.stats.culled += 1;
                continue;
            }
            packet::EMPTY => continue,
            _ => {}
        }
        let idx = tri.map(|i| i as usize);
        #[cfg(target_arch = "x86_64")]
        let tested = kind != packet::SCALAR;
        #[cfg(not(target_arch = "x86_64"))]
        let tested = false;
        if !tested && !idx.iter().all(|&i| verts.v[i].finite) {
            out.stats.dropped_nonfinite += 1;
            continue;
        }
        let flat = flat_of(&flat_block, k, &idx);
        #[cfg(target_arch = "x86_64")]
        if tested {
            // binned (every other kind went above)
            let lane = k % packet::LANES;
            let back = two_side && kind & packet::FRONT == 0;
            let rows = (classes.y0[lane] as u32, classes.y1[lane] as u32);
            bin_unclipped(out, k, flat, back, kind & packet::FITS != 0, rows);
            continue;
        }
        let corner = idx.map(|i| &verts.v[i]);
        if corner.iter().all(|v| v.inside) {
            // What `emit` does with an unclipped triangle, on its integer corners
            // (no setup: the raster stage makes it): the same tests in the same
            // order, so the same triangles are binned.
            let [a, b, c] = corner;
            if !(a.inv_w > 0.0 && b.inv_w > 0.0 && c.inv_w > 0.0) {
                continue;
            }
            let area = signed_area2(corner);
            if area == 0 {
                continue;
            }
            let front_facing = area > 0;
            if culled(object.cull, front_facing) {
                out.stats.culled += 1;
                continue;
            }
            // raster::row_span and raster::spans_a_column
            let (y0, y1) = raster::centers([a.fy, b.fy, c.fy], 0, h as i64);
            let (x0, x1) = raster::centers([a.fx, b.fx, c.fx], 0, t.width as i64);
            if y0 >= y1 || x0 >= x1 {
                continue;
            }
            #[cfg(target_arch = "x86_64")]
            let small = packet::fits([a.fx, b.fx, c.fx], [a.fy, b.fy, c.fy]);
            #[cfg(not(target_arch = "x86_64"))]
            let small = false;
            let back = two_side && !front_facing;
            bin_unclipped(out, k, flat, back, small, (y0 as u32, y1 as u32));
            continue;
        }
        let emit = |clipped: Option<[&ClipVertex; 3]>, win: [WindowVertex; 3], out: &mut Chunk| {
            if !win.iter().all(|v| v.inv_w > 0.0) {
                return;
            }
            let Some(front_facing) = facing(&win) else {
                return;
            };
            if culled(object.cull, front_facing) {
                out.stats.culled += 1;
                return;
            }
            let Some(s) = setup(&win, h) else { return };
            let Some((y0, y1)) = raster::row_span(&s, h) else {
                return;
            };
            if !raster::spans_a_column(&s, t.width) {
                return;
            }
            let back_lit = two_side && !front_facing;
            let flat_rgba = flat
                .map(|(f, b)| if back_lit { b } else { f })
                .unwrap_or([0; 4]);
            let entry = match clipped {
                None => k as u32,
                Some(_) => CLIPPED | out.clipped.len() as u32,
            };
            for band in (y0 / BAND_ROWS)..=((y1 - 1) / BAND_ROWS) {
                out.bins[band as usize].push(entry);
            }
            let Some(clipped) = clipped else {
                if flat.is_some() {
                    out.flat.resize(k, [0; 4]);
                    out.flat.push(flat_rgba);
                }
                return;
            };
            let at = out.varyings.len() as u32;
            for v in clipped {
                out.varyings.extend_from_slice(&v.varyings[..n_varyings]);
            }
            out.clipped.push(Prepared {
                setup: s,
                corners: Corners::Clipped(at),
                flat_rgba,
                back_lit,
            });
        };
        let input =
            idx.map(|i| verts.clip_vertex(i, clip_position(&t.mvp, object.mesh.positions[i])));
        clip_triangle(&input, t.guard, n_varyings, &mut poly);
        for k in 1..poly.len().saturating_sub(1) {
            let sub = [&poly[0], &poly[k], &poly[k + 1]];
            let win = sub.map(|v| window_vertex(v.pos_clip, t.half_w, t.half_h, h));
            emit(Some(sub), win, out);
        }
    }
}

/// The flat colors (front, back) of a run of triangles a register at a time: GL_FLAT
/// on `kernel`'s lanes (the vertex stage's, 16 with AVX-512), the centroid mode
/// eight at a time with AVX2; the same bits as [`flat_colors`] one at a time.
#[cfg(target_arch = "x86_64")]
#[allow(clippy::too_many_arguments)]
fn flat_colors_simd(
    tris: &[[u32; 3]],
    object: &Object,
    normals: &[Vec3],
    t: &Transforms,
    lighting: &Lighting,
    two_side: bool,
    kernel: Option<&vertex::Kernel>,
    out: &mut Vec<([u8; 4], [u8; 4])>,
) {
    let input = |tri: &[u32; 3]| {
        let idx = tri.map(|i| i as usize);
        flat_input(object, &idx, normals, t).unwrap_or_default()
    };
    out.clear();
    // GL_FLAT: the vertex stage's lanes (16 with AVX-512), transform included
    let done = match (object.shading, kernel) {
        (Shading::FlatProvoking, Some(k)) => {
            k.provoking_colors(tris, &object.mesh.positions, normals, two_side, out)
        }
        _ => 0,
    };
    let mut groups = tris[done..].chunks_exact(8);
    for g in &mut groups {
        let inputs: [(Vec3, Vec3); 8] = std::array::from_fn(|k| input(&g[k]));
        let pos: [Vec3; 8] = std::array::from_fn(|k| inputs[k].0);
        let n: [Vec3; 8] = std::array::from_fn(|k| inputs[k].1);
        // SAFETY: only called when a `fast::Width` was detected (AVX2).
        let front = unsafe { fast::shade_8_rgba(&object.material, lighting, &pos, &n) };
        let back = if two_side {
            let neg: [Vec3; 8] = std::array::from_fn(|k| -n[k]);
            // SAFETY: as above.
            unsafe { fast::shade_8_rgba(&object.back_material, lighting, &pos, &neg) }
        } else {
            front
        };
        out.extend(front.into_iter().zip(back));
    }
    for (p, n) in groups.remainder().iter().map(input) {
        let front = shade(&object.material, lighting, p, n);
        let back = if two_side {
            shade(&object.back_material, lighting, p, -n)
        } else {
            front
        };
        out.push((to_rgba8(front.color()), to_rgba8(back.color())));
    }
}

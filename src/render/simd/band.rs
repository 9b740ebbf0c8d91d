//! The raster stage's loop over one band's bins: each triangle to the first kernel
//! that takes it (the tiny ones in packets, flat and Gouraud ones a row a register,
//! Phong fragments in batches), else to the reference ([`reference::band`]). With
//! a SIMD width the loop itself is compiled for AVX2 and FMA ([`draw_band_avx2`]),
//! its scans and closures inlined: the same results, since Rust never fuses a
//! multiply and an add by itself and `mul_add` is one rounding either way.

use super::{fast, prefetch};
#[cfg(target_arch = "x86_64")]
use super::{packet, small};
use crate::lighting::Lighting;
use crate::render::buffers::*;
use crate::render::reference::band::{
    corner_varyings, draw_flat, draw_shaded, varying_planes, BandRows,
};
use crate::scene::Object;

/// What every band of an object's draw needs (see [`crate::render::draw_prepared`]).
pub(crate) struct BandContext<'a> {
    pub(crate) prepared: &'a PreparedObject,
    pub(crate) object: &'a Object,
    pub(crate) lighting: &'a Lighting,
    pub(crate) width: usize,
    pub(crate) phong_width: Option<fast::Width>,
    pub(crate) batched_gouraud: bool,
    pub(crate) flat: bool,
    pub(crate) small_simd: bool,
    /// Tiny triangles sixteen at a time ([`packet::MAX_LANES`], AVX-512).
    pub(crate) wide_packets: bool,
}

/// Draws band `b` of the frame (see [`draw_band`]): compiled for AVX2 and FMA where
/// the context's kernels need them, plain otherwise.
#[inline]
pub(crate) fn draw(ctx: &BandContext, b: usize, color: &mut [u8], depth: &mut [u32]) -> u64 {
    #[cfg(target_arch = "x86_64")]
    if ctx.small_simd {
        // SAFETY: `small_simd` implies a detected `fast::Width` (AVX2 and FMA).
        return unsafe { draw_band_avx2(ctx, b, color, depth) };
    }
    draw_band(ctx, b, color, depth)
}

/// [`draw_band`] compiled for AVX2 and FMA: the band loop with its scans and
/// closures inlined and the SIMD kernels inlined into it. No result changes: Rust
/// never fuses a multiply and an add by itself, and `mul_add` is one rounding
/// either way.
///
/// # Safety
/// The CPU must support AVX2 and FMA (every [`fast::Width`] has them).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn draw_band_avx2(ctx: &BandContext, b: usize, color: &mut [u8], depth: &mut [u32]) -> u64 {
    draw_band(ctx, b, color, depth)
}

/// Draws band `b` of the frame: GL rows [32 b, 32 b + rows), depth in GL order,
/// color in image order (so the band's color rows run from GL row y0 + rows - 1
/// down to y0). Returns the number of fragments shaded.
#[inline(always)]
fn draw_band(ctx: &BandContext, b: usize, color: &mut [u8], depth: &mut [u32]) -> u64 {
    let BandContext {
        prepared,
        object,
        lighting,
        width,
        phong_width,
        batched_gouraud,
        flat,
        small_simd,
        wide_packets,
    } = *ctx;
    let y0 = b as u32 * BAND_ROWS;
    let rows = (depth.len() / width) as u32;
    let rows_at = BandRows { width, y0, rows };
    let rect = rows_at.rect();
    let mut shaded = 0;
    // Phong fragments of this band's triangles, shaded a batch at a time
    let mut phong = phong_width.map(fast::Fragments::new);
    #[cfg(target_arch = "x86_64")]
    let packets = small_simd
        && (flat || batched_gouraud)
        && packet::takes(prepared.verts.v.len(), prepared.verts.varyings.len());
    #[cfg(target_arch = "x86_64")]
    let mut packet = packet::Packet::new(wide_packets);
    #[cfg(target_arch = "x86_64")]
    let packet_colors = match flat {
        true => packet::Colors::Flat,
        false => packet::Colors::Gouraud {
            varyings: &prepared.verts.varyings,
            stride: prepared.verts.stride,
            front: PRIMARY,
            back: prepared.two_side.then_some(BACK),
        },
    };
    #[cfg(target_arch = "x86_64")]
    let draw_packet = |packet: &mut packet::Packet, depth: &mut [u32], color: &mut [u8]| {
        let mut target = small::Band {
            depth,
            color,
            width: width as u32,
            y0,
            rows,
            top: prepared.verts.height as i32 - 1,
        };
        // SAFETY: `packets` implies `small_simd`, so a detected `fast::Width` (AVX2).
        unsafe { packet.draw(&prepared.verts.v, packet_colors, &mut target) }
    };
    for (chunk, (i, &entry)) in prepared
        .chunks
        .iter()
        .flat_map(|c| c.bins[b].iter().enumerate().map(move |t| (c, t)))
    {
        #[cfg(target_arch = "x86_64")]
        if packets {
            // the tiny triangles eight at a time; any other drawn after the packet
            if entry & (SMALL | CLIPPED) == SMALL {
                let k = (entry & !SMALL) as usize;
                if let Some(&ids) = object.mesh.triangles.get(chunk.first + k) {
                    packet.push(ids, chunk.flat.get(k).copied().unwrap_or([0; 4]));
                    if packet.is_full() {
                        shaded += draw_packet(&mut packet, depth, color);
                    }
                }
                continue;
            }
            shaded += draw_packet(&mut packet, depth, color);
        }
        prefetch_ahead(prepared, object, chunk, &chunk.bins[b], i);
        let Some(tri) = chunk.triangle(entry, object, &prepared.verts, prepared.two_side) else {
            continue;
        };
        let tri = &tri;
        #[cfg(target_arch = "x86_64")]
        if small_simd && (flat || batched_gouraud) {
            let planes;
            let paint = if flat {
                small::Paint::Flat(tri.flat_rgba)
            } else {
                let vary = corner_varyings(prepared, chunk, tri);
                planes = varying_planes(object, tri, &vary);
                small::Paint::Gouraud(&planes)
            };
            let mut target = small::Band {
                depth: &mut *depth,
                color: &mut *color,
                width: width as u32,
                y0,
                rows,
                top: prepared.verts.height as i32 - 1,
            };
            // SAFETY: `small_simd` implies a detected `fast::Width` (AVX2, FMA and
            // POPCNT), and `wide_packets` one with AVX-512F.
            let drawn = unsafe {
                small::draw(&tri.setup, &mut target, paint)
                    .or_else(|| small::draw_wide(&tri.setup, &mut target, paint))
                    .or_else(|| small::draw_runs(&tri.setup, &mut target, paint, wide_packets))
            };
            if let Some(n) = drawn {
                shaded += n;
                continue;
            }
        }
        if flat {
            shaded += draw_flat(&tri.setup, tri.flat_rgba, rows_at, depth, color);
            continue;
        }
        let vary = corner_varyings(prepared, chunk, tri);
        if let Some(batch) = phong.as_mut() {
            batch.set_back_lit(tri.back_lit, object, lighting, color);
            let t = fast::PhongTriangle {
                setup: &tri.setup,
                vary,
            };
            let mut band = fast::PhongBand {
                depth: &mut *depth,
                width,
                y0,
                rows,
            };
            shaded += batch.push_triangle(&t, rect, &mut band, object, lighting, color);
            continue;
        }
        shaded += draw_shaded(
            object,
            lighting,
            (prepared.surface.as_ref(), prepared.color_at),
            tri,
            &vary,
            rows_at,
            depth,
            color,
        );
    }
    #[cfg(target_arch = "x86_64")]
    if packets {
        shaded += draw_packet(&mut packet, depth, color);
    }
    if let Some(batch) = phong.as_mut() {
        batch.flush(object, lighting, color);
    }
    shaded
}

/// Asks the cache for what the band loop will read soon: the corners of the
/// triangle 8 places on in the band's bin, and the vertices and corner varyings of
/// the one 4 places on (whose corners were asked for 4 triangles ago). Small
/// triangles scattered over a big mesh (the bunny) otherwise wait on memory for
/// every one.
#[inline(always)]
fn prefetch_ahead(
    prepared: &PreparedObject,
    object: &Object,
    chunk: &Chunk,
    bin: &[u32],
    i: usize,
) {
    let triangles = &object.mesh.triangles;
    let corners = |entry: u32| match entry & CLIPPED {
        0 => triangles.get(chunk.first + (entry & !SMALL) as usize),
        _ => None,
    };
    match bin.get(i + 8) {
        Some(&e) if e & CLIPPED != 0 => {
            if let Some(p) = chunk.clipped.get((e & !CLIPPED) as usize) {
                prefetch(p);
            }
        }
        Some(&e) => {
            if let Some(c) = corners(e) {
                prefetch(c);
            }
        }
        None => {}
    }
    let Some(&e) = bin.get(i + 4) else { return };
    match corners(e) {
        Some(ids) => {
            for &id in ids {
                if let Some(v) = prepared.verts.v.get(id as usize) {
                    prefetch(v);
                }
                if let Some(v) = prepared
                    .verts
                    .varyings
                    .get(id as usize * prepared.n_varyings)
                {
                    prefetch(v);
                }
            }
        }
        None => {
            if let Some(Corners::Clipped(at)) = chunk
                .clipped
                .get((e & !CLIPPED) as usize)
                .map(|p| p.corners)
            {
                if let Some(v) = chunk.varyings.get(at as usize) {
                    prefetch(v);
                }
            }
        }
    }
}

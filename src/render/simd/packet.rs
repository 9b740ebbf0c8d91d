//! Tiny flat and Gouraud triangles eight at a time, one per AVX2 lane, or sixteen
//! with AVX-512 (steps 1 and 2 below in `avx512`, the rest shared).
//!
//! A dense mesh's triangles cover a pixel or two each (the 1M-triangle bench sphere
//! averages 1.3). One at a time ([`super::small`]), each waits on its own chain of
//! loads, setup, box and edge arithmetic before its first pixel; here the setup,
//! the edge functions and the depths of eight triangles are computed side by side,
//! one triangle a lane, and only the depth test and the writes go one triangle
//! after another, in submission order, so that the result is the one-at-a-time
//! result:
//!
//! 1. load the eight triangles' corners, set up their depth planes from the float
//!    positions ([`crate::render::raster::Basis`]), orient them (a clockwise triangle's
//!    corners 1 and 2 swapped, as [`crate::render::raster::setup`]), and find each one's box
//!    of pixel centers inside the band;
//! 2. at every position of the packet's largest box (at most [`MAX_W`] x [`MAX_H`]),
//!    evaluate the eight triangles' edge functions, coverage and quantized depth in
//!    the arithmetic of [`super::small`] (and so of the scalar path);
//! 3. triangle by triangle, pixel by pixel: the depth test, the depth write, and the
//!    color (flat) or a note of the fragment (Gouraud);
//! 4. Gouraud: the planes of each triangle's colors, a triangle a lane
//!    ([`crate::render::raster::Varyings`]' arithmetic), then the noted fragments'
//!    colors eight at a time from their triangles' planes, written in the order
//!    they were noted, so that a later triangle's color overwrites an earlier one's
//!    at a shared pixel as it would have.
//!
//! The primitive stage marks the triangles this path takes ([`crate::render::buffers::SMALL`]): not
//! clipped, and a box of pixel centers at most [`MAX_W`] x [`MAX_H`] in the frame
//! (so at most that in any band).

#![cfg(target_arch = "x86_64")]

use super::fast::GouraudPlanes;
use super::small::Band;
use crate::lanes::avx2::F32x8;
use crate::render::buffers::VertexOut;
use crate::render::raster::ONE;
use crate::render::raster::{varying_plane, Basis};
use std::arch::x86_64::*;

/// Triangles in an AVX2 packet, one per lane of a register, and in a group of
/// [`classify`].
pub const LANES: usize = 8;

/// Triangles in an AVX-512 packet: one per lane of a 16-lane register. The
/// packet's arrays are this long whichever ISA draws it.
pub const MAX_LANES: usize = 16;

/// The widest box of pixel centers (in the frame) of a packet triangle.
pub const MAX_W: i64 = 8;

/// The tallest box of pixel centers (in the frame) of a packet triangle.
pub const MAX_H: i64 = 8;

/// Box positions: row-major, [`MAX_W`] a row.
const POSITIONS: usize = (MAX_W * MAX_H) as usize;

/// Eight or sixteen (or fewer) triangles waiting to be drawn together.
pub struct Packet {
    n: usize,
    /// The triangles it holds when full: [`LANES`] (AVX2) or [`MAX_LANES`] (AVX-512).
    lanes: usize,
    /// Each lane's vertex indices, corner by corner (original order).
    ids: [[i32; MAX_LANES]; 3],
    /// Each lane's flat color (flat modes), RGBA8 in memory order.
    flat: [u32; MAX_LANES],
    /// Kept from packet to packet (12 KB that would be zeroed for each otherwise).
    scratch: Box<Scratch>,
}

/// What [`Packet::draw`] computes at each position of the box, and its list of
/// Gouraud fragments. Only what a draw wrote is read back.
struct Scratch {
    /// Quantized depth, by position then lane.
    depth: [[i32; MAX_LANES]; POSITIONS],
    /// Gouraud's fragments that passed: (color pixel, lane).
    notes: [(u32, u32); MAX_LANES * POSITIONS],
    /// Their columns and llvmpipe rows, as the planes take them.
    note_x: [f32; MAX_LANES * POSITIONS],
    note_y: [f32; MAX_LANES * POSITIONS],
}

/// What steps 1 and 2 of a draw leave for steps 3 and 4, lane by lane.
struct Boxes {
    /// The covered positions of each lane's box, a bit each (position `dy * 8 + dx`).
    masks: [u64; MAX_LANES],
    /// Each lane's box's first pixel center.
    xs: [i32; MAX_LANES],
    ys: [i32; MAX_LANES],
    /// -1 where the lane's corners 1 and 2 were swapped (clockwise), else 0.
    swaps: [i32; MAX_LANES],
    /// Each lane's corners' 1/w, in the original order.
    inv_ws: [[f32; MAX_LANES]; 3],
    /// Each lane's [`crate::render::raster::Basis::values`].
    basis: [[f32; MAX_LANES]; 6],
}

impl Boxes {
    /// The masks from the two words of coverage bits a lane (rows 0 to 3, rows 4 to
    /// 7), the rest zero for the steps to fill.
    fn with_masks(halves: &[[u32; MAX_LANES]; 2]) -> Boxes {
        Boxes {
            masks: std::array::from_fn(|t| halves[0][t] as u64 | (halves[1][t] as u64) << 32),
            xs: [0; MAX_LANES],
            ys: [0; MAX_LANES],
            swaps: [0; MAX_LANES],
            inv_ws: [[0.0; MAX_LANES]; 3],
            basis: [[0.0; MAX_LANES]; 6],
        }
    }
}

/// How a packet's triangles are colored.
#[derive(Clone, Copy)]
pub enum Colors<'a> {
    /// The flat modes: each triangle's own color (given to [`Packet::push`]).
    Flat,
    /// Gouraud: the vertices' varyings (`stride` floats a vertex), with the front
    /// colors at `front` and, under two-sided lighting, the back ones at `back`.
    Gouraud {
        varyings: &'a [f32],
        stride: usize,
        front: usize,
        back: Option<usize>,
    },
}

impl Packet {
    /// A packet of [`MAX_LANES`] triangles drawn with AVX-512 (`wide`; the CPU must
    /// have AVX-512F when it is drawn), or of [`LANES`] drawn with AVX2.
    pub fn new(wide: bool) -> Packet {
        Packet {
            n: 0,
            lanes: if wide { MAX_LANES } else { LANES },
            ids: [[0; MAX_LANES]; 3],
            flat: [0; MAX_LANES],
            scratch: Box::new(Scratch {
                depth: [[0; MAX_LANES]; POSITIONS],
                notes: [(0, 0); MAX_LANES * POSITIONS],
                note_x: [0.0; MAX_LANES * POSITIONS],
                note_y: [0.0; MAX_LANES * POSITIONS],
            }),
        }
    }

    pub fn is_full(&self) -> bool {
        self.n == self.lanes
    }

    /// Adds a triangle (vertex indices in the original order, and its flat color).
    /// The caller draws the packet when it is full.
    #[inline(always)]
    pub fn push(&mut self, ids: [u32; 3], flat: [u8; 4]) {
        debug_assert!(self.n < self.lanes);
        let t = self.n.min(self.lanes - 1);
        for (lanes, id) in self.ids.iter_mut().zip(ids) {
            // in i32 for the gathers: the band loop takes packets only for meshes
            // whose indices fit (`takes`); `draw` skips a negative one
            lanes[t] = id as i32;
        }
        self.flat[t] = u32::from_ne_bytes(flat);
        self.n = t + 1;
    }

    /// Draws the packet's triangles into the band, in the order they were pushed,
    /// and empties it. Returns the number of pixels written.
    ///
    /// Every triangle must have been marked by the primitive stage (unclipped,
    /// non-zero area, a box of pixel centers of at most `MAX_W` x `MAX_H` in the
    /// frame) and its indices must be vertices of `verts` (and, for Gouraud, have
    /// their colors in `varyings`); a triangle that is not is skipped.
    ///
    /// # Safety
    /// The CPU must support AVX2 and FMA (every [`super::fast::Width`] has them) and,
    /// for a packet made with `new(true)`, AVX-512F.
    #[target_feature(enable = "avx2,fma")]
    pub unsafe fn draw(&mut self, verts: &[VertexOut], colors: Colors, band: &mut Band) -> u64 {
        let n = std::mem::take(&mut self.n);
        if n == 0 {
            return 0;
        }
        // Lanes past `n` repeat lane 0, and a triangle whose indices are out of range
        // (never, after `Mesh::validate`) is replaced by lane 0's and skipped, so that
        // every gather below reads inside the arrays. In range: a vertex of `verts`
        // and, for Gouraud, with both color sets inside `varyings`.
        if !takes(verts.len(), 0) {
            return 0;
        }
        let limit = match colors {
            Colors::Flat => verts.len(),
            Colors::Gouraud {
                varyings,
                stride,
                front,
                back,
            } => match front.max(back.unwrap_or(0)) + 7 <= stride {
                true => verts.len().min(varyings.len() / stride),
                false => 0,
            },
        };
        let limit = _mm256_set1_epi32(limit as i32); // at most `verts.len()`: an i32
                                                     // (an 8-lane register at a time; lane 0's indices replace a bad lane's)
        let first = [0, 1, 2].map(|c| _mm256_set1_epi32(self.ids[c][0]));
        let mut live = [0i32; MAX_LANES];
        for half in 0..self.lanes / LANES {
            let lane = _mm256_add_epi32(
                _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7),
                _mm256_set1_epi32((half * LANES) as i32),
            );
            let mut valid = _mm256_cmpgt_epi32(_mm256_set1_epi32(n as i32), lane);
            let mut ids = [_mm256_setzero_si256(); 3];
            for (c, ids) in ids.iter_mut().enumerate() {
                *ids = _mm256_loadu_si256(self.ids[c][half * LANES..].as_ptr().cast());
                let inside = _mm256_andnot_si256(
                    _mm256_cmpgt_epi32(_mm256_setzero_si256(), *ids),
                    _mm256_cmpgt_epi32(limit, *ids),
                );
                valid = _mm256_and_si256(valid, inside);
            }
            if half == 0 && _mm256_movemask_epi8(valid) & 0xf != 0xf {
                return 0; // lane 0 is not drawable (never)
            }
            for (c, ids) in ids.iter().enumerate() {
                let kept = _mm256_blendv_epi8(first[c], *ids, valid);
                _mm256_storeu_si256(self.ids[c][half * LANES..].as_mut_ptr().cast(), kept);
            }
            _mm256_storeu_si256(live[half * LANES..].as_mut_ptr().cast(), valid);
        }
        match colors {
            Colors::Flat => self.draw_with::<false>(verts, colors, band, n, &live),
            Colors::Gouraud { varyings, .. } if takes(verts.len(), varyings.len()) => {
                self.draw_with::<true>(verts, colors, band, n, &live)
            }
            Colors::Gouraud { .. } => 0,
        }
    }

    /// Steps 1 and 2 with the packet's ISA, then 3 and 4.
    #[target_feature(enable = "avx2,fma")]
    ///
    /// # Safety
    /// the CPU must support AVX2 and FMA, and AVX-512F for a packet of sixteen (`Packet::new` makes one only after detecting it); `n` triangles of the packet are set and `live` holds their indices.
    unsafe fn draw_with<const GOURAUD: bool>(
        &mut self,
        verts: &[VertexOut],
        colors: Colors,
        band: &mut Band,
        n: usize,
        live: &[i32; MAX_LANES],
    ) -> u64 {
        let boxes = if self.lanes == MAX_LANES {
            // SAFETY: a wide packet is made for a CPU with AVX-512F (`new`).
            avx512::boxes::<GOURAUD>(&self.ids, &mut self.scratch, verts, band, live)
        } else {
            boxes_avx2::<GOURAUD>(&self.ids, &mut self.scratch, verts, band, live)
        };
        match boxes {
            Some(boxes) => self.finish::<GOURAUD>(&boxes, colors, band, n),
            None => 0,
        }
    }

    /// Steps 3 and 4 of a draw, from `boxes`.
    #[target_feature(enable = "avx2,fma")]
    ///
    /// # Safety
    /// the CPU must support AVX2 and FMA; `boxes` comes from this packet's step 2 for the same band.
    unsafe fn finish<const GOURAUD: bool>(
        &mut self,
        boxes: &Boxes,
        colors: Colors,
        band: &mut Band,
        n: usize,
    ) -> u64 {
        let Boxes {
            masks,
            xs,
            ys,
            swaps,
            inv_ws,
            basis,
        } = boxes;
        let Scratch {
            depth: depth_at,
            notes,
            note_x,
            note_y,
        } = &mut *self.scratch;
        // 3. in order: the depth test and writes
        let width = band.width as usize;
        let (y0, rows) = (band.y0 as usize, band.rows as usize);
        let mut shaded = 0;
        // Gouraud's fragments that passed: (color pixel, lane), column and row
        let mut noted = 0;
        for t in 0..n {
            let mut m = masks[t];
            while m != 0 {
                let p = m.trailing_zeros() as usize;
                m &= m - 1;
                // inside the band: the box was clamped to it
                let px = xs[t] as usize + p % MAX_W as usize;
                let py = ys[t] as usize + p / MAX_W as usize;
                let q = depth_at[p][t] as u32;
                let Some(d) = band.depth.get_mut((py - y0) * width + px) else {
                    continue;
                };
                if q < *d {
                    *d = q;
                    shaded += 1;
                    let c = (y0 + rows - 1 - py) * width + px;
                    if GOURAUD {
                        notes[noted] = (c as u32, t as u32);
                        note_x[noted] = px as f32;
                        note_y[noted] = (band.top - py as i32) as f32;
                        noted += 1;
                    } else if let Some(rgba) = band.color.get_mut(c * 4..c * 4 + 4) {
                        rgba.copy_from_slice(&self.flat[t].to_ne_bytes());
                    }
                }
            }
        }

        // 4. Gouraud: the colors of the noted fragments, eight at a time
        if let (
            true,
            Colors::Gouraud {
                varyings,
                stride,
                front,
                back,
            },
        ) = (GOURAUD, colors)
        {
            // What each lane's fragments share, a register of lanes (two for a packet
            // of sixteen): the planes of its 1/w and of its vertices' colors (of the
            // face it shows), set up once a packet and picked for each fragment by a
            // permute, where gathering its corners for every fragment cost 28
            // gathers for each eight.
            let vbase = varyings.as_ptr();
            let halves = if noted == 0 { 0 } else { n.div_ceil(LANES) };
            let zero = F32x8(_mm256_setzero_ps());
            let mut lane_planes = [GouraudPlanes {
                w: [zero; 3],
                c: [[zero; 3]; 7],
            }; 2];
            for (h, planes) in lane_planes.iter_mut().enumerate().take(halves) {
                let at8 = h * LANES;
                let load = |v: &[f32; MAX_LANES]| F32x8(_mm256_loadu_ps(v[at8..].as_ptr()));
                let swapped = _mm256_loadu_si256(swaps[at8..].as_ptr().cast());
                let values = basis.each_ref().map(load);
                let lane_basis = Basis::from_values(values, _mm256_castsi256_ps(swapped));
                let inv_w = inv_ws.each_ref().map(load);
                // each triangle's colors: front, or back for a back face when
                // two-sided (a clockwise triangle is back-facing)
                let at = match back {
                    Some(b) => _mm256_blendv_epi8(
                        _mm256_set1_epi32(front as i32),
                        _mm256_set1_epi32(b as i32),
                        swapped,
                    ),
                    None => _mm256_set1_epi32(front as i32),
                };
                let mut corners = [[zero; 7]; 3];
                for (c, ids) in self.ids.iter().enumerate() {
                    let id = _mm256_loadu_si256(ids[at8..].as_ptr().cast());
                    let vat = _mm256_add_epi32(
                        _mm256_mullo_epi32(id, _mm256_set1_epi32(stride as i32)),
                        at,
                    );
                    for (i, ch) in corners[c].iter_mut().enumerate() {
                        // SAFETY: each vertex's varyings hold both color sets (checked
                        // in `draw`; lanes past `n` repeat lane 0), so
                        // `id * stride + at + i` is inside `varyings`.
                        *ch = F32x8(_mm256_i32gather_ps::<4>(
                            vbase,
                            _mm256_add_epi32(vat, _mm256_set1_epi32(i as i32)),
                        ));
                    }
                }
                planes.w = lane_basis.plane(inv_w);
                for (i, p) in planes.c.iter_mut().enumerate() {
                    let a = [corners[0][i], corners[1][i], corners[2][i]];
                    *p = varying_plane(&lane_basis, inv_w, a);
                }
            }
            let mut start = 0;
            while start < noted {
                let count = (noted - start).min(8);
                let mut lane = [0i32; 8];
                let (mut x, mut y) = ([0.0f32; 8], [0.0f32; 8]);
                for j in 0..8 {
                    let at = start + j.min(count - 1);
                    lane[j] = notes[at].1 as i32;
                    (x[j], y[j]) = (note_x[at], note_y[at]);
                }
                let lane = _mm256_loadu_si256(lane.as_ptr().cast());
                // each fragment's lane's value of a register of lanes per half
                let in_half = _mm256_and_si256(lane, _mm256_set1_epi32(LANES as i32 - 1));
                let upper = _mm256_castsi256_ps(_mm256_cmpgt_epi32(
                    lane,
                    _mm256_set1_epi32(LANES as i32 - 1),
                ));
                let pick = |a: F32x8, b: F32x8| {
                    let lo = _mm256_permutevar8x32_ps(a.0, in_half);
                    F32x8(match halves {
                        2 => _mm256_blendv_ps(lo, _mm256_permutevar8x32_ps(b.0, in_half), upper),
                        _ => lo,
                    })
                };
                let [p0, p1] = &lane_planes;
                // (loops, not `array::from_fn`: see `GouraudPlanes::splat`)
                let mut planes = *p0;
                for k in 0..3 {
                    planes.w[k] = pick(p0.w[k], p1.w[k]);
                    for i in 0..7 {
                        planes.c[i][k] = pick(p0.c[i][k], p1.c[i][k]);
                    }
                }
                let x = F32x8(_mm256_loadu_ps(x.as_ptr()));
                let y = F32x8(_mm256_loadu_ps(y.as_ptr()));
                let rgba = super::fast::gouraud_rgba(&planes, x, y);
                let mut out = [0u32; 8];
                _mm256_storeu_si256(out.as_mut_ptr().cast(), rgba);
                // in the order noted: a later triangle's color lands last
                for (j, &rgba) in out.iter().enumerate().take(count) {
                    let c = notes[start + j].0 as usize * 4;
                    if let Some(px) = band.color.get_mut(c..c + 4) {
                        px.copy_from_slice(&rgba.to_ne_bytes());
                    }
                }
                start += count;
            }
        }
        shaded
    }
}

/// Steps 1 and 2 of [`Packet::draw`] with AVX2, eight triangles: corners,
/// orientation, boxes and plane bases; then at every position of the packet's box,
/// coverage and quantized depth, into `scratch`. `None` where no box has a pixel
/// center.
#[target_feature(enable = "avx2,fma")]
///
/// # Safety
/// the CPU must support AVX2 and FMA; every id in `ids` indexes `verts` (the triangles were validated against the vertex array).
unsafe fn boxes_avx2<const GOURAUD: bool>(
    ids: &[[i32; MAX_LANES]; 3],
    scratch: &mut Scratch,
    verts: &[VertexOut],
    band: &Band,
    live: &[i32; MAX_LANES],
) -> Option<Boxes> {
    // 1. corners, orientation, boxes
    let mut x = [_mm256_setzero_si256(); 3];
    let mut y = [_mm256_setzero_si256(); 3];
    let mut z = [_mm256_setzero_ps(); 3];
    let mut inv_w = [_mm256_setzero_ps(); 3];
    // the float window positions, for the depth plane
    let mut xf = [F32x8(_mm256_setzero_ps()); 3];
    let mut yf = xf;
    for c in 0..3 {
        // SAFETY: every index is a vertex of `verts` (checked in `draw`).
        let [fx, fy, zc, inv_wc, xc, yc, _, _] = records(verts, &ids[c]);
        x[c] = _mm256_castps_si256(fx);
        y[c] = _mm256_castps_si256(fy);
        z[c] = zc;
        inv_w[c] = inv_wc;
        xf[c] = F32x8(xc);
        yf[c] = F32x8(yc);
    }
    // twice the signed area: exact in 32 bits for boxes this small (every
    // difference is below (MAX_W + 1) pixels, 2^12 units)
    let dxb = _mm256_sub_epi32(x[1], x[0]);
    let dyb = _mm256_sub_epi32(y[1], y[0]);
    let dxc = _mm256_sub_epi32(x[2], x[0]);
    let dyc = _mm256_sub_epi32(y[2], y[0]);
    let area = _mm256_sub_epi32(_mm256_mullo_epi32(dxb, dyc), _mm256_mullo_epi32(dxc, dyb));
    // clockwise: corners 1 and 2 swapped, as `raster::setup`
    let swap = _mm256_cmpgt_epi32(_mm256_setzero_si256(), area);
    let area = _mm256_abs_epi32(area);
    // the depth plane from the corners in their own order (`raster::setup`'s)
    let basis = Basis::new(xf, yf, _mm256_castsi256_ps(swap));
    let plane = basis.plane(z.map(F32x8));
    swap_12(&mut x, swap);
    swap_12(&mut y, swap);
    let live_v = _mm256_and_si256(
        _mm256_loadu_si256(live.as_ptr().cast()),
        // (zero area never reaches here; skipped if it did)
        _mm256_cmpgt_epi32(area, _mm256_setzero_si256()),
    );
    // the box of pixel centers inside the band
    let (x_start, x_end) = centers(&x, 0, band.width as i32);
    let (y_start, y_end) = centers(&y, band.y0 as i32, (band.y0 + band.rows) as i32);
    // box sizes; a lane that is not live (or has no center in the band) is 0 wide
    let wx = _mm256_and_si256(_mm256_sub_epi32(x_end, x_start), live_v);
    let wy = _mm256_and_si256(_mm256_sub_epi32(y_end, y_start), live_v);
    let wx = _mm256_max_epi32(
        _mm256_min_epi32(wx, _mm256_set1_epi32(MAX_W as i32)),
        _mm256_setzero_si256(),
    );
    let wy = _mm256_max_epi32(
        _mm256_min_epi32(wy, _mm256_set1_epi32(MAX_H as i32)),
        _mm256_setzero_si256(),
    );
    let (w_max, h_max) = (hmax(wx), hmax(wy));
    if w_max == 0 || h_max == 0 {
        return None;
    }

    // the edge functions at each box's first pixel center (`small_box`'s)
    let Edges {
        biased: mut biased_row,
        step_x,
        step_y,
    } = edges(&x, &y, x_start, y_start);

    // 2. every position of the packet's box: coverage (as bits of a mask per
    // lane) and quantized depth
    let depth_at = &mut scratch.depth;
    // positions 0..32 (rows 0 to 3) and 32..64 (rows 4 to 7), a bit each
    let mut bits = [_mm256_setzero_si256(); 2];
    for dy in 0..h_max {
        let mut biased = biased_row;
        let in_rows = _mm256_cmpgt_epi32(wy, _mm256_set1_epi32(dy));
        // the depth plane's row: counted down from the frame's top
        let row = _mm256_sub_epi32(_mm256_set1_epi32(band.top - dy), y_start);
        let row = F32x8(_mm256_cvtepi32_ps(row));
        let word = &mut bits[(dy / 4) as usize];
        for dx in 0..w_max {
            let p = (dy * MAX_W as i32 + dx) as usize;
            let or = _mm256_or_si256(_mm256_or_si256(biased[0], biased[1]), biased[2]);
            let in_box = _mm256_and_si256(in_rows, _mm256_cmpgt_epi32(wx, _mm256_set1_epi32(dx)));
            let covered = _mm256_andnot_si256(_mm256_srai_epi32::<31>(or), in_box);
            let bit = _mm256_set1_epi32(1 << (p % 32));
            *word = _mm256_or_si256(*word, _mm256_and_si256(covered, bit));
            let column = _mm256_add_epi32(x_start, _mm256_set1_epi32(dx));
            let column = F32x8(_mm256_cvtepi32_ps(column));
            let zw = crate::render::raster::plane_depth(plane, column, row).0;
            _mm256_storeu_si256(
                depth_at[p].as_mut_ptr().cast(),
                super::depth::quantize_depth(zw),
            );
            for k in 0..3 {
                biased[k] = _mm256_add_epi32(biased[k], step_x[k]);
            }
        }
        for k in 0..3 {
            biased_row[k] = _mm256_add_epi32(biased_row[k], step_y[k]);
        }
    }
    // (lanes past the eighth: none covered)
    let mut halves = [[0u32; MAX_LANES]; 2];
    _mm256_storeu_si256(halves[0].as_mut_ptr().cast(), bits[0]);
    _mm256_storeu_si256(halves[1].as_mut_ptr().cast(), bits[1]);
    let mut boxes = Boxes::with_masks(&halves);
    _mm256_storeu_si256(boxes.xs.as_mut_ptr().cast(), x_start);
    _mm256_storeu_si256(boxes.ys.as_mut_ptr().cast(), y_start);
    _mm256_storeu_si256(boxes.swaps.as_mut_ptr().cast(), swap);
    for (out, v) in boxes.inv_ws.iter_mut().zip(inv_w) {
        _mm256_storeu_ps(out.as_mut_ptr(), v);
    }
    for (out, v) in boxes.basis.iter_mut().zip(basis.values()) {
        _mm256_storeu_ps(out.as_mut_ptr(), v.0);
    }
    Some(boxes)
}

/// Steps 1 and 2 of [`Packet::draw`] with AVX-512F, sixteen triangles a register:
/// the arithmetic of [`boxes_avx2`] lane by lane (so of [`super::small`] and the
/// scalar path), with mask registers for its compares.
mod avx512 {
    use super::{Band, Boxes, Scratch, VertexOut, MAX_H, MAX_LANES, MAX_W, ONE};
    use crate::lanes::avx512::F32x16;
    use std::arch::x86_64::*;

    /// See the module. `None` where no box has a pixel center.
    ///
    /// # Safety
    /// The CPU must support AVX-512F; every index in `ids` must be a vertex of
    /// `verts` (as [`super::Packet::draw`] checks).
    #[target_feature(enable = "avx512f,avx2,fma")]
    pub(super) unsafe fn boxes<const GOURAUD: bool>(
        ids: &[[i32; MAX_LANES]; 3],
        scratch: &mut Scratch,
        verts: &[VertexOut],
        band: &Band,
        live: &[i32; MAX_LANES],
    ) -> Option<Boxes> {
        const WORDS: i32 = (std::mem::size_of::<VertexOut>() / 4) as i32;
        let set1 = _mm512_set1_epi32;
        let zero = _mm512_setzero_si512();
        // 1. corners, orientation, boxes
        let mut x = [zero; 3];
        let mut y = [zero; 3];
        let mut z = [_mm512_setzero_ps(); 3];
        let mut inv_w = [_mm512_setzero_ps(); 3];
        // the float window positions, for the depth plane
        let mut xf = [F32x16(_mm512_setzero_ps()); 3];
        let mut yf = xf;
        for c in 0..3 {
            let at = _mm512_mullo_epi32(_mm512_loadu_si512(ids[c].as_ptr().cast()), set1(WORDS));
            // SAFETY: every index is a vertex of `verts` (checked in `draw`).
            let field = |offset: usize| {
                let at = _mm512_add_epi32(at, set1((offset / 4) as i32));
                _mm512_i32gather_epi32::<4>(at, verts.as_ptr().cast())
            };
            x[c] = field(std::mem::offset_of!(VertexOut, fx));
            y[c] = field(std::mem::offset_of!(VertexOut, fy));
            z[c] = _mm512_castsi512_ps(field(std::mem::offset_of!(VertexOut, z)));
            inv_w[c] = _mm512_castsi512_ps(field(std::mem::offset_of!(VertexOut, inv_w)));
            xf[c] = F32x16(_mm512_castsi512_ps(field(std::mem::offset_of!(
                VertexOut, x
            ))));
            yf[c] = F32x16(_mm512_castsi512_ps(field(std::mem::offset_of!(
                VertexOut, y
            ))));
        }
        let dxb = _mm512_sub_epi32(x[1], x[0]);
        let dyb = _mm512_sub_epi32(y[1], y[0]);
        let dxc = _mm512_sub_epi32(x[2], x[0]);
        let dyc = _mm512_sub_epi32(y[2], y[0]);
        let area = _mm512_sub_epi32(_mm512_mullo_epi32(dxb, dyc), _mm512_mullo_epi32(dxc, dyb));
        // clockwise: corners 1 and 2 swapped, as `raster::setup`
        let swap = _mm512_cmplt_epi32_mask(area, zero);
        let area = _mm512_abs_epi32(area);
        // the depth plane from the corners in their own order (`raster::setup`'s)
        let basis = crate::render::raster::Basis::new(xf, yf, swap);
        let plane = basis.plane(z.map(F32x16));
        (x[1], x[2]) = (
            _mm512_mask_blend_epi32(swap, x[1], x[2]),
            _mm512_mask_blend_epi32(swap, x[2], x[1]),
        );
        (y[1], y[2]) = (
            _mm512_mask_blend_epi32(swap, y[1], y[2]),
            _mm512_mask_blend_epi32(swap, y[2], y[1]),
        );
        let live = _mm512_cmpneq_epi32_mask(_mm512_loadu_si512(live.as_ptr().cast()), zero)
            // (zero area never reaches here; skipped if it did)
            & _mm512_cmpgt_epi32_mask(area, zero);
        // the box of pixel centers inside the band
        let (x_start, x_end) = centers(&x, 0, band.width as i32);
        let (y_start, y_end) = centers(&y, band.y0 as i32, (band.y0 + band.rows) as i32);
        // box sizes; a lane that is not live (or has no center in the band) is 0 wide
        let clamp =
            |v: __m512i, max: i64| _mm512_max_epi32(_mm512_min_epi32(v, set1(max as i32)), zero);
        let wx = clamp(_mm512_maskz_sub_epi32(live, x_end, x_start), MAX_W);
        let wy = clamp(_mm512_maskz_sub_epi32(live, y_end, y_start), MAX_H);
        let (w_max, h_max) = (_mm512_reduce_max_epi32(wx), _mm512_reduce_max_epi32(wy));
        if w_max == 0 || h_max == 0 {
            return None;
        }

        // the edge functions at each box's first pixel center (`small_box`'s)
        let px = _mm512_add_epi32(
            _mm512_mullo_epi32(x_start, set1(ONE as i32)),
            set1(ONE as i32 / 2),
        );
        let py = _mm512_add_epi32(
            _mm512_mullo_epi32(y_start, set1(ONE as i32)),
            set1(ONE as i32 / 2),
        );
        let mut biased_row = [zero; 3];
        let mut step_x = [zero; 3];
        let mut step_y = [zero; 3];
        for (k, (i, j)) in [(1, 2), (2, 0), (0, 1)].into_iter().enumerate() {
            let dx = _mm512_sub_epi32(x[j], x[i]);
            let dy = _mm512_sub_epi32(y[j], y[i]);
            // the fill rule: an edge going down, or right along a row, is inclusive
            let inclusive = _mm512_cmplt_epi32_mask(dy, zero)
                | (_mm512_cmpeq_epi32_mask(dy, zero) & _mm512_cmpgt_epi32_mask(dx, zero));
            let e = _mm512_sub_epi32(
                _mm512_mullo_epi32(dx, _mm512_sub_epi32(py, y[i])),
                _mm512_mullo_epi32(dy, _mm512_sub_epi32(px, x[i])),
            );
            // bias -1 where not inclusive
            biased_row[k] = _mm512_mask_sub_epi32(e, !inclusive, e, set1(1));
            step_x[k] = _mm512_mullo_epi32(_mm512_sub_epi32(zero, dy), set1(ONE as i32));
            step_y[k] = _mm512_mullo_epi32(dx, set1(ONE as i32));
        }

        // 2. every position of the packet's box: coverage (as bits of a mask per
        // lane) and quantized depth
        let depth_at = &mut scratch.depth;
        // positions 0..32 (rows 0 to 3) and 32..64 (rows 4 to 7), a bit each
        let mut bits = [zero; 2];
        for dy in 0..h_max {
            let mut biased = biased_row;
            let in_rows = _mm512_cmpgt_epi32_mask(wy, set1(dy));
            let word = &mut bits[(dy / 4) as usize];
            // the depth plane's row: counted down from the frame's top
            let row = F32x16(_mm512_cvtepi32_ps(_mm512_sub_epi32(
                set1(band.top - dy),
                y_start,
            )));
            for dx in 0..w_max {
                let p = (dy * MAX_W as i32 + dx) as usize;
                let or = _mm512_or_si512(_mm512_or_si512(biased[0], biased[1]), biased[2]);
                let in_box = in_rows & _mm512_cmpgt_epi32_mask(wx, set1(dx));
                let covered = _mm512_mask_cmpge_epi32_mask(in_box, or, zero);
                *word = _mm512_mask_or_epi32(*word, covered, *word, set1(1 << (p % 32)));
                let column = F32x16(_mm512_cvtepi32_ps(_mm512_add_epi32(x_start, set1(dx))));
                let zw = crate::render::raster::plane_depth(plane, column, row).0;
                _mm512_storeu_si512(
                    depth_at[p].as_mut_ptr().cast(),
                    super::super::depth::quantize_depth_16(zw),
                );
                for k in 0..3 {
                    biased[k] = _mm512_add_epi32(biased[k], step_x[k]);
                }
            }
            for k in 0..3 {
                biased_row[k] = _mm512_add_epi32(biased_row[k], step_y[k]);
            }
        }
        let mut halves = [[0u32; MAX_LANES]; 2];
        _mm512_storeu_si512(halves[0].as_mut_ptr().cast(), bits[0]);
        _mm512_storeu_si512(halves[1].as_mut_ptr().cast(), bits[1]);
        let mut boxes = Boxes::with_masks(&halves);
        _mm512_storeu_si512(boxes.xs.as_mut_ptr().cast(), x_start);
        _mm512_storeu_si512(boxes.ys.as_mut_ptr().cast(), y_start);
        _mm512_storeu_si512(
            boxes.swaps.as_mut_ptr().cast(),
            _mm512_maskz_mov_epi32(swap, set1(-1)),
        );
        for (out, v) in boxes.inv_ws.iter_mut().zip(inv_w) {
            _mm512_storeu_ps(out.as_mut_ptr(), v);
        }
        for (out, v) in boxes.basis.iter_mut().zip(basis.values()) {
            _mm512_storeu_ps(out.as_mut_ptr(), v.0);
        }
        Some(boxes)
    }

    /// [`super::centers`] in sixteen lanes.
    #[inline(always)]
    ///
    /// # Safety
    /// the CPU must support AVX-512F (register operations only).
    unsafe fn centers(c: &[__m512i; 3], lo: i32, hi: i32) -> (__m512i, __m512i) {
        const _: () = assert!(ONE == 256);
        let half = ONE as i32 / 2;
        let min = _mm512_min_epi32(_mm512_min_epi32(c[0], c[1]), c[2]);
        let max = _mm512_max_epi32(_mm512_max_epi32(c[0], c[1]), c[2]);
        let first = _mm512_srai_epi32::<8>(_mm512_add_epi32(min, _mm512_set1_epi32(half - 1)));
        let last = _mm512_srai_epi32::<8>(_mm512_sub_epi32(max, _mm512_set1_epi32(half)));
        (
            _mm512_max_epi32(first, _mm512_set1_epi32(lo)),
            _mm512_min_epi32(
                _mm512_add_epi32(last, _mm512_set1_epi32(1)),
                _mm512_set1_epi32(hi),
            ),
        )
    }
}

/// The first 32-bit word of each lane's vertex `ids[lane]` in a `VertexOut` array.
#[inline(always)]
///
/// # Safety
/// the CPU must support AVX2 (register arithmetic only; the words are gathered by the caller, which owns the bounds).
unsafe fn vertex_words(ids: __m256i) -> __m256i {
    const WORDS: i32 = (std::mem::size_of::<VertexOut>() / 4) as i32;
    _mm256_mullo_epi32(ids, _mm256_set1_epi32(WORDS))
}

/// The 32-bit word at byte `offset` (a field's, a multiple of 4) of each lane's
/// vertex, whose first word is `words` ([`vertex_words`]).
///
/// # Safety
/// AVX2; every lane's vertex is in `verts` and `offset` inside a `VertexOut`.
#[inline(always)]
unsafe fn gather_field(verts: &[VertexOut], words: __m256i, offset: usize) -> __m256i {
    debug_assert!(offset.is_multiple_of(4) && offset < std::mem::size_of::<VertexOut>());
    let at = _mm256_add_epi32(words, _mm256_set1_epi32((offset / 4) as i32));
    _mm256_i32gather_epi32::<4>(verts.as_ptr().cast(), at)
}

/// The vertex records of the first eight lanes' vertices `ids`, field by field:
/// `fx`, `fy`, `z`, `inv_w`, `x`, `y`, the flags and a zero register, each as the
/// bits of a register of eight lanes. Each record is loaded whole (its seven words,
/// a masked load, so nothing past it is read) and the eight are transposed: six
/// gathers a corner cost more (AMD's gathers are slow).
///
/// # Safety
/// AVX2; the first eight indices are vertices of `verts`.
#[inline(always)]
unsafe fn records(verts: &[VertexOut], ids: &[i32; MAX_LANES]) -> [__m256; 8] {
    // the record layout the transpose assumes is asserted beside `VertexOut`
    let words = _mm256_setr_epi32(-1, -1, -1, -1, -1, -1, -1, 0);
    let base = verts.as_ptr();
    let r: [__m256; 8] =
        std::array::from_fn(|l| _mm256_maskload_ps(base.add(ids[l] as usize).cast(), words));
    // an 8x8 transpose: pairs, then quads within each half, then the halves
    let t = [
        _mm256_unpacklo_ps(r[0], r[1]),
        _mm256_unpackhi_ps(r[0], r[1]),
        _mm256_unpacklo_ps(r[2], r[3]),
        _mm256_unpackhi_ps(r[2], r[3]),
        _mm256_unpacklo_ps(r[4], r[5]),
        _mm256_unpackhi_ps(r[4], r[5]),
        _mm256_unpacklo_ps(r[6], r[7]),
        _mm256_unpackhi_ps(r[6], r[7]),
    ];
    // fields k and k + 4 of lanes 0-3 (first four) and of lanes 4-7 (last four)
    let q = [
        _mm256_shuffle_ps::<0x44>(t[0], t[2]),
        _mm256_shuffle_ps::<0xee>(t[0], t[2]),
        _mm256_shuffle_ps::<0x44>(t[1], t[3]),
        _mm256_shuffle_ps::<0xee>(t[1], t[3]),
        _mm256_shuffle_ps::<0x44>(t[4], t[6]),
        _mm256_shuffle_ps::<0xee>(t[4], t[6]),
        _mm256_shuffle_ps::<0x44>(t[5], t[7]),
        _mm256_shuffle_ps::<0xee>(t[5], t[7]),
    ];
    [
        _mm256_permute2f128_ps::<0x20>(q[0], q[4]),
        _mm256_permute2f128_ps::<0x20>(q[1], q[5]),
        _mm256_permute2f128_ps::<0x20>(q[2], q[6]),
        _mm256_permute2f128_ps::<0x20>(q[3], q[7]),
        _mm256_permute2f128_ps::<0x31>(q[0], q[4]),
        _mm256_permute2f128_ps::<0x31>(q[1], q[5]),
        _mm256_permute2f128_ps::<0x31>(q[2], q[6]),
        _mm256_permute2f128_ps::<0x31>(q[3], q[7]),
    ]
}

/// Swaps corners 1 and 2 of `v` in the lanes set in `swap`: a clockwise triangle's,
/// as `raster::setup` orders them.
#[inline(always)]
///
/// # Safety
/// the CPU must support AVX2 (register operations only).
unsafe fn swap_12(v: &mut [__m256i; 3], swap: __m256i) {
    let (b, c) = (v[1], v[2]);
    v[1] = _mm256_blendv_epi8(b, c, swap);
    v[2] = _mm256_blendv_epi8(c, b, swap);
}

/// The smallest of three corners' coordinates, per lane.
#[inline(always)]
///
/// # Safety
/// the CPU must support AVX2 (register operations only).
unsafe fn min3(v: &[__m256i; 3]) -> __m256i {
    _mm256_min_epi32(_mm256_min_epi32(v[0], v[1]), v[2])
}

/// The largest of three corners' coordinates, per lane.
#[inline(always)]
///
/// # Safety
/// the CPU must support AVX2 (register operations only).
unsafe fn max3(v: &[__m256i; 3]) -> __m256i {
    _mm256_max_epi32(_mm256_max_epi32(v[0], v[1]), v[2])
}

/// [`crate::render::raster::centers`] in eight lanes: the pixel centers `[first, end)` that
/// three corners' coordinates span, inside `[lo, hi)`. The first center is at or
/// after the minimum, the last at or before the maximum; the arithmetic shift is
/// the floor division by `ONE`.
#[inline(always)]
///
/// # Safety
/// the CPU must support AVX2 (register operations only).
unsafe fn centers(c: &[__m256i; 3], lo: i32, hi: i32) -> (__m256i, __m256i) {
    const _: () = assert!(ONE == 256);
    let half = ONE as i32 / 2;
    let first = _mm256_srai_epi32::<8>(_mm256_add_epi32(min3(c), _mm256_set1_epi32(half - 1)));
    let last = _mm256_srai_epi32::<8>(_mm256_sub_epi32(max3(c), _mm256_set1_epi32(half)));
    (
        _mm256_max_epi32(first, _mm256_set1_epi32(lo)),
        _mm256_min_epi32(
            _mm256_add_epi32(last, _mm256_set1_epi32(1)),
            _mm256_set1_epi32(hi),
        ),
    )
}

/// The largest of eight lanes.
#[inline(always)]
///
/// # Safety
/// the CPU must support AVX2 (register operations only).
unsafe fn hmax(v: __m256i) -> i32 {
    let m = _mm_max_epi32(_mm256_castsi256_si128(v), _mm256_extracti128_si256::<1>(v));
    let m = _mm_max_epi32(m, _mm_shuffle_epi32::<0b01_00_11_10>(m));
    let m = _mm_max_epi32(m, _mm_shuffle_epi32::<0b10_11_00_01>(m));
    _mm_cvtsi128_si32(m)
}

/// Eight counter-clockwise triangles' edge functions (edge k opposite corner k) at
/// the pixel center `(x_start, y_start)` of each lane, with the fill rule's bias,
/// and their steps a pixel in x and y: `small_box`'s, in 32 bits.
struct Edges {
    /// The edge functions, less one where the edge is not inclusive: a pixel is
    /// covered where all three are non-negative.
    biased: [__m256i; 3],
    step_x: [__m256i; 3],
    step_y: [__m256i; 3],
}

/// The [`Edges`] of oriented corners `x`, `y` (fixed point) at each lane's pixel
/// `(x_start, y_start)`. Exact for corners within `MAX_W + 1` pixels of the pixel.
#[inline(always)]
///
/// # Safety
/// the CPU must support AVX2 (register operations only).
unsafe fn edges(x: &[__m256i; 3], y: &[__m256i; 3], x_start: __m256i, y_start: __m256i) -> Edges {
    let one = _mm256_set1_epi32(ONE as i32);
    let half = _mm256_set1_epi32(ONE as i32 / 2);
    let px = _mm256_add_epi32(_mm256_mullo_epi32(x_start, one), half);
    let py = _mm256_add_epi32(_mm256_mullo_epi32(y_start, one), half);
    let zero = _mm256_setzero_si256();
    let mut out = Edges {
        biased: [zero; 3],
        step_x: [zero; 3],
        step_y: [zero; 3],
    };
    for (k, (i, j)) in [(1, 2), (2, 0), (0, 1)].into_iter().enumerate() {
        let dx = _mm256_sub_epi32(x[j], x[i]);
        let dy = _mm256_sub_epi32(y[j], y[i]);
        // the fill rule: an edge going down, or right along a row, is inclusive
        let inclusive = _mm256_or_si256(
            _mm256_cmpgt_epi32(zero, dy),
            _mm256_and_si256(_mm256_cmpeq_epi32(dy, zero), _mm256_cmpgt_epi32(dx, zero)),
        );
        let e = _mm256_sub_epi32(
            _mm256_mullo_epi32(dx, _mm256_sub_epi32(py, y[i])),
            _mm256_mullo_epi32(dy, _mm256_sub_epi32(px, x[i])),
        );
        // bias -1 where not inclusive (the compare's all-ones is -1)
        out.biased[k] = _mm256_add_epi32(e, _mm256_andnot_si256(inclusive, _mm256_set1_epi32(-1)));
        out.step_x[k] = _mm256_mullo_epi32(_mm256_sub_epi32(zero, dy), one);
        out.step_y[k] = _mm256_mullo_epi32(dx, one);
    }
    out
}

/// Whether the band loop may draw an object's triangles in packets: the gathers'
/// 32-bit offsets (`VertexOut`s of five words, varyings) must reach every vertex.
pub fn takes(vertices: usize, varyings: usize) -> bool {
    vertices <= (i32::MAX / 8) as usize && varyings <= i32::MAX as usize
}

/// Whether the primitive stage may mark a triangle for packets: its box of pixel
/// centers (`raster::centers`), not clamped to the frame, is at most [`MAX_W`] x
/// [`MAX_H`]. That bounds the corners' extent (under `MAX_W + 1` pixels), and so
/// the packet's 32-bit edge functions; a sliver from far outside the frame with a
/// few pixels in it does not fit.
#[inline(always)]
pub fn fits(x: [i32; 3], y: [i32; 3]) -> bool {
    let (x0, x1) = crate::render::raster::centers(x, i64::MIN, i64::MAX);
    let (y0, y1) = crate::render::raster::centers(y, i64::MIN, i64::MAX);
    x1 - x0 <= MAX_W && y1 - y0 <= MAX_H
}

/// What the primitive stage does with each of (up to) eight triangles, found by
/// [`classify`]: the tests of its per-triangle path for unclipped triangles, in
/// its order, eight at a time.
pub struct Classes {
    /// Per lane: [`SCALAR`], [`DROPPED`], [`CULLED`], [`EMPTY`] or [`BIN`] (with
    /// [`FRONT`] and [`FITS`] bits).
    pub kind: [i32; LANES],
    /// Per lane, for [`BIN`]: the rows of pixel centers in the frame, `[y0, y1)`.
    pub y0: [i32; LANES],
    pub y1: [i32; LANES],
}

/// The triangle needs the per-triangle path (clipping, a large or odd one).
pub const SCALAR: i32 = 0;
/// A vertex is not finite: dropped (and counted).
pub const DROPPED: i32 = 1;
/// Culled (and counted).
pub const CULLED: i32 = 2;
/// Nothing to draw: a vertex behind the eye, zero area, or no pixel center.
pub const EMPTY: i32 = 3;
/// Binned: into the bands of rows `y0..y1`.
pub const BIN: i32 = 4;
/// With [`BIN`]: counter-clockwise (front-facing).
pub const FRONT: i32 = 1 << 8;
/// With [`BIN`]: its box fits a packet ([`fits`]).
pub const FITS: i32 = 1 << 9;

/// The largest extent (fixed-point units) of a triangle that [`classify`] bins: its
/// twice-area is exact in 32 bits (each product below 2^30).
const CLASSIFY_SPAN: i32 = (1 << 15) - 1;

/// The primitive stage's tests for the unclipped triangles among `tris` (at most
/// eight; the others are [`SCALAR`]), as its per-triangle path does them: finite
/// vertices, inside the clip volume, in front of the eye, non-zero area, culling,
/// a pixel center in the `width` x `height` frame.
///
/// # Safety
/// The CPU must support AVX2 (every [`super::fast::Width`] has it).
#[target_feature(enable = "avx2,fma")]
pub unsafe fn classify(
    tris: &[[u32; 3]],
    verts: &[VertexOut],
    width: u32,
    height: u32,
    cull: crate::scene::Cull,
) -> Classes {
    let mut classes = Classes {
        kind: [SCALAR; LANES],
        y0: [0; LANES],
        y1: [0; LANES],
    };
    let count = tris.len().min(LANES);
    if count == 0 || !takes(verts.len(), 0) {
        return classes;
    }
    // the indices, lanes past `count` repeating the first triangle's
    let mut ids = [[0i32; LANES]; 3];
    for t in 0..LANES {
        let tri = tris[if t < count { t } else { 0 }];
        for c in 0..3 {
            ids[c][t] = tri[c] as i32;
        }
    }
    const _: () = assert!(
        std::mem::offset_of!(VertexOut, inside) == std::mem::offset_of!(VertexOut, finite) + 1
    );
    let n_verts = _mm256_set1_epi32(verts.len() as i32);
    let zero = _mm256_setzero_si256();
    let mut valid = _mm256_set1_epi32(-1);
    let mut x = [zero; 3];
    let mut y = [zero; 3];
    let mut finite = _mm256_set1_epi32(-1);
    let mut inside = _mm256_set1_epi32(-1);
    let mut ahead = _mm256_set1_epi32(-1);
    for c in 0..3 {
        let id = _mm256_loadu_si256(ids[c].as_ptr().cast());
        // an index outside the vertices (never, after `Mesh::validate`) reads vertex
        // 0 and leaves the triangle to the per-triangle path
        let ok = _mm256_andnot_si256(
            _mm256_cmpgt_epi32(zero, id),
            _mm256_cmpgt_epi32(n_verts, id),
        );
        valid = _mm256_and_si256(valid, ok);
        let at = vertex_words(_mm256_and_si256(id, ok));
        // SAFETY: every index is a vertex of `verts` (`ok`).
        let field = |offset: usize| gather_field(verts, at, offset);
        x[c] = field(std::mem::offset_of!(VertexOut, fx));
        y[c] = field(std::mem::offset_of!(VertexOut, fy));
        let w = _mm256_castsi256_ps(field(std::mem::offset_of!(VertexOut, inv_w)));
        // `finite` and `inside`, the first two bytes of their word
        let flags = field(std::mem::offset_of!(VertexOut, finite));
        // a bool's byte is 0 or 1: `false` where the byte is zero
        let unset =
            |m: i32| _mm256_cmpeq_epi32(_mm256_and_si256(flags, _mm256_set1_epi32(m)), zero);
        finite = _mm256_andnot_si256(unset(0xff), finite);
        inside = _mm256_andnot_si256(unset(0xff00), inside);
        ahead = _mm256_and_si256(
            ahead,
            _mm256_castps_si256(_mm256_cmp_ps::<_CMP_GT_OQ>(w, _mm256_setzero_ps())),
        );
    }
    let (min_x, max_x, min_y, max_y) = (min3(&x), max3(&x), min3(&y), max3(&y));
    // extents as unsigned (a difference of 2^31 wraps negative: too big)
    let span = _mm256_set1_epi32(CLASSIFY_SPAN);
    let too_big = |d: __m256i| _mm256_cmpeq_epi32(_mm256_min_epu32(d, span), span);
    let big = _mm256_or_si256(
        too_big(_mm256_sub_epi32(max_x, min_x)),
        too_big(_mm256_sub_epi32(max_y, min_y)),
    );
    let area = _mm256_sub_epi32(
        _mm256_mullo_epi32(_mm256_sub_epi32(x[1], x[0]), _mm256_sub_epi32(y[2], y[0])),
        _mm256_mullo_epi32(_mm256_sub_epi32(x[2], x[0]), _mm256_sub_epi32(y[1], y[0])),
    );
    let front = _mm256_cmpgt_epi32(area, zero);
    let culled = match cull {
        crate::scene::Cull::None => zero,
        crate::scene::Cull::Back => _mm256_andnot_si256(front, _mm256_set1_epi32(-1)),
        crate::scene::Cull::Front => front,
    };
    // the box of pixel centers in the frame
    let (x0, x1) = centers(&x, 0, width as i32);
    let (y0, y1) = centers(&y, 0, height as i32);
    let no_center = _mm256_andnot_si256(
        _mm256_and_si256(_mm256_cmpgt_epi32(x1, x0), _mm256_cmpgt_epi32(y1, y0)),
        _mm256_set1_epi32(-1),
    );
    // `fits`: the box not clamped to the frame (the corners are within 2^30, so
    // these do not overflow)
    let (fx0, fx1) = centers(&x, i32::MIN, i32::MAX);
    let (fy0, fy1) = centers(&y, i32::MIN, i32::MAX);
    let fits_box = _mm256_andnot_si256(
        _mm256_or_si256(
            _mm256_cmpgt_epi32(_mm256_sub_epi32(fx1, fx0), _mm256_set1_epi32(MAX_W as i32)),
            _mm256_cmpgt_epi32(_mm256_sub_epi32(fy1, fy0), _mm256_set1_epi32(MAX_H as i32)),
        ),
        _mm256_set1_epi32(-1),
    );
    // the kinds from the last test to the first: each earlier test overrides
    let set = |kind: __m256i, m: __m256i, v: i32| _mm256_blendv_epi8(kind, _mm256_set1_epi32(v), m);
    let mut kind = _mm256_or_si256(
        _mm256_set1_epi32(BIN),
        _mm256_or_si256(
            _mm256_and_si256(front, _mm256_set1_epi32(FRONT)),
            _mm256_and_si256(fits_box, _mm256_set1_epi32(FITS)),
        ),
    );
    kind = set(kind, no_center, EMPTY);
    kind = set(kind, culled, CULLED);
    kind = set(kind, _mm256_cmpeq_epi32(area, zero), EMPTY);
    kind = set(kind, big, SCALAR);
    kind = set(
        kind,
        _mm256_andnot_si256(ahead, _mm256_set1_epi32(-1)),
        EMPTY,
    );
    kind = set(
        kind,
        _mm256_andnot_si256(inside, _mm256_set1_epi32(-1)),
        SCALAR,
    );
    kind = set(
        kind,
        _mm256_andnot_si256(finite, _mm256_set1_epi32(-1)),
        DROPPED,
    );
    kind = _mm256_and_si256(kind, valid);
    // A triangle whose box of pixel centers in the frame is a line of at most
    // three and which covers none of them draws nothing: `EMPTY`. A dense mesh has
    // many (nearly half of the 1M-triangle bench sphere's boxes of one to three
    // centers); found here, on the corners at hand, they cost neither a bin entry
    // nor a packet lane. (Larger boxes are rarely empty: not worth the test. Only
    // triangles that fit a packet are tested: their edge functions fit 32 bits.)
    let (wx, wy) = (_mm256_sub_epi32(x1, x0), _mm256_sub_epi32(y1, y0));
    let one = _mm256_set1_epi32(1);
    let len = _mm256_max_epi32(wx, wy);
    let line = _mm256_and_si256(
        _mm256_cmpeq_epi32(_mm256_min_epi32(wx, wy), one),
        _mm256_cmpgt_epi32(_mm256_set1_epi32(4), len),
    );
    let to_test = _mm256_and_si256(
        line,
        _mm256_cmpeq_epi32(
            _mm256_and_si256(kind, _mm256_set1_epi32(0xff | FITS)),
            _mm256_set1_epi32(BIN | FITS),
        ),
    );
    if _mm256_movemask_epi8(to_test) != 0 {
        // counter-clockwise corners, as `raster::setup` (and `Packet::draw`) order them
        let swap = _mm256_cmpgt_epi32(zero, area);
        swap_12(&mut x, swap);
        swap_12(&mut y, swap);
        let Edges {
            mut biased,
            step_x,
            step_y,
            ..
        } = edges(&x, &y, x0, y0);
        // along the row, or down the column of a one-wide box
        let along_x = _mm256_cmpgt_epi32(wx, one);
        let mut covered = zero;
        for j in 0..3 {
            let in_box = _mm256_cmpgt_epi32(len, _mm256_set1_epi32(j));
            let or = _mm256_or_si256(_mm256_or_si256(biased[0], biased[1]), biased[2]);
            covered = _mm256_or_si256(
                covered,
                _mm256_andnot_si256(_mm256_srai_epi32::<31>(or), in_box),
            );
            for k in 0..3 {
                let step = _mm256_blendv_epi8(step_y[k], step_x[k], along_x);
                biased[k] = _mm256_add_epi32(biased[k], step);
            }
        }
        kind = set(kind, _mm256_andnot_si256(covered, to_test), EMPTY);
    }
    _mm256_storeu_si256(classes.kind.as_mut_ptr().cast(), kind);
    _mm256_storeu_si256(classes.y0.as_mut_ptr().cast(), y0);
    _mm256_storeu_si256(classes.y1.as_mut_ptr().cast(), y1);
    for k in &mut classes.kind[count..] {
        *k = SCALAR;
    }
    classes
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::raster::{centers, quantize_depth, Varyings, WindowVertex, DEPTH_CLEAR};
    use crate::render::reference::primitive::setup_corners;
    use crate::render::simd::small::Paint;

    /// The scalar reference for one triangle: `small`'s (`raster::scan_tested` with
    /// the band loop's depth test and the scalar colors).
    fn reference(
        verts: &[VertexOut],
        ids: [u32; 3],
        flat: [u8; 4],
        colors: Colors,
        band: &mut Band,
    ) -> u64 {
        let height = (band.top + 1) as u32;
        let s = setup_corners(ids.map(|i| &verts[i as usize]), height).expect("non-zero area");
        let planes;
        let paint = match colors {
            Colors::Flat => Paint::Flat(flat),
            Colors::Gouraud {
                varyings,
                stride,
                front,
                back,
            } => {
                let vary = ids.map(|i| &varyings[i as usize * stride..(i as usize + 1) * stride]);
                // a clockwise triangle (corners swapped) is back-facing
                let at = match (back, s.order[1] == 2) {
                    (Some(b), true) => b,
                    _ => front,
                };
                planes = Varyings::new(&s, &vary, at, 7);
                Paint::Gouraud(&planes)
            }
        };
        crate::render::simd::small::tests::reference(&s, band, paint)
    }

    /// Runs of up to eight (AVX2) random tiny triangles, overlapping each other (so that
    /// the order of the depth test and of the colors matters), over and across a
    /// band's edges, flat and Gouraud (one- and two-sided): the bytes and the count
    /// of drawing them one at a time the scalar way.
    #[test]
    fn packets_give_the_scalar_bytes() {
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
        {
            packets_match_the_scalar_path(false);
        }
    }

    /// The same with AVX-512's packets of up to sixteen.
    #[test]
    fn wide_packets_give_the_scalar_bytes_needs_avx512() {
        if crate::lanes::isa_or_skip(
            crate::render::simd::fast::Width::detect(None).is_some_and(|w| w.is_avx512()),
            "AVX-512",
            "wide_packets_give_the_scalar_bytes",
        ) {
            packets_match_the_scalar_path(true);
        }
    }

    fn packets_match_the_scalar_path(wide: bool) {
        let lanes = if wide { MAX_LANES } else { LANES };
        let mut rng = crate::test_rng::XorShift64(0x2545_f491_4f6c_dd1d);
        let (width, height, rows, y0) = (24u32, 120u32, 32u32, 32u32);
        let n = (width * rows) as usize;
        let stride = 14;
        let (mut drawn, mut pixels) = (0, 0);
        for trial in 0..5000 {
            // a cluster of vertices a few pixels across, near the band (or its edges)
            let (cx, cy) = (
                rng.unit() * (width as f32 + 4.0) - 2.0,
                y0 as f32 - 4.0 + rng.unit() * (rows as f32 + 8.0),
            );
            // (up to boxes past the packet's largest, which `fits` leaves out)
            let size = [1.0, 2.0, 3.5, 5.0, 8.5][(trial / 3) % 5];
            let verts: Vec<VertexOut> = (0..12)
                .map(|_| {
                    let mut p = [cx + rng.unit() * size, cy + rng.unit() * size];
                    if trial % 5 == 0 {
                        // on the half-pixel grid: edges through pixel centers
                        p = p.map(|c| (c * 2.0).round() / 2.0);
                    }
                    // few distinct depths: equal depths test the order too
                    let z = (rng.unit() * 4.0).floor() / 4.0 + 0.1;
                    let w = WindowVertex::new(p[0], p[1], z, 0.5 + rng.unit(), height);
                    VertexOut::new(w, true, true)
                })
                .collect();
            let varyings: Vec<f32> = (0..12 * stride).map(|_| rng.unit() * 1.2 - 0.1).collect();
            // the triangles the primitive stage would mark
            let mut tris = Vec::new();
            for _ in 0..200 {
                if tris.len() == 1 + trial % lanes {
                    break;
                }
                let ids = [0; 3].map(|_| (rng.next() % 12) as u32);
                let c = ids.map(|i| &verts[i as usize]);
                if setup_corners(c, height).is_none() {
                    continue;
                }
                let x = centers(c.map(|v| v.fx), 0, width as i64);
                let y = centers(c.map(|v| v.fy), 0, height as i64);
                if x.0 < x.1 && y.0 < y.1 && fits(c.map(|v| v.fx), c.map(|v| v.fy)) {
                    tris.push((ids, [0; 4].map(|_| rng.next() as u8)));
                }
            }
            let colors = match trial % 3 {
                0 => Colors::Flat,
                k => Colors::Gouraud {
                    varyings: &varyings,
                    stride,
                    front: 0,
                    back: (k == 2).then_some(7),
                },
            };
            let depth0: Vec<u32> = (0..n)
                .map(|i| match i % 3 {
                    0 => DEPTH_CLEAR,
                    _ => quantize_depth(rng.unit()),
                })
                .collect();
            let color0: Vec<u8> = (0..n * 4).map(|i| (i * 7) as u8).collect();
            let (mut d1, mut c1) = (depth0.clone(), color0.clone());
            let (mut d2, mut c2) = (depth0.clone(), color0.clone());
            let mut want = 0;
            let mut packet = Packet::new(wide);
            for &(ids, flat) in &tris {
                let mut band = Band {
                    depth: &mut d1,
                    color: &mut c1,
                    width,
                    y0,
                    rows,
                    top: height as i32 - 1,
                };
                want += reference(&verts, ids, flat, colors, &mut band);
                packet.push(ids, flat);
            }
            let mut band = Band {
                depth: &mut d2,
                color: &mut c2,
                width,
                y0,
                rows,
                top: height as i32 - 1,
            };
            // SAFETY: AVX2 and FMA, and for a wide packet AVX-512F, checked by the
            // callers.
            let got = unsafe { packet.draw(&verts, colors, &mut band) };
            assert_eq!(got, want, "trial {trial}: count");
            assert!(d1 == d2, "trial {trial}: depth");
            assert!(c1 == c2, "trial {trial}: color");
            assert!(packet.n == 0, "trial {trial}: the packet emptied");
            drawn += tris.len();
            pixels += want;
        }
        assert!(
            drawn > 15000 && pixels > 7000,
            "{drawn} triangles, {pixels} pixels"
        );
    }
    /// `classify` against the primitive stage's per-triangle tests, on triangles of
    /// random vertices: small and large, clockwise and not, degenerate, with
    /// vertices not finite, outside the clip volume or behind the eye, under every
    /// cull mode, and short groups.
    #[test]
    fn classify_is_the_per_triangle_tests() {
        use crate::render::reference::primitive::{culled, signed_area2};
        use crate::scene::Cull;
        if !crate::lanes::avx2::available() {
            return;
        }
        let mut rng = crate::test_rng::XorShift64(0x0123_4567_89ab_cdef);
        let mut next = move || rng.next();
        let (width, height) = (200u32, 150u32);
        let mut kinds = [0usize; 5];
        for trial in 0..4000 {
            let scale = [300i64, 2_000, 60_000, 1 << 30][trial % 4];
            let (cx, cy) = (
                (next() % (width as u64 * 300)) as i64 - 4000,
                (next() % (height as u64 * 300)) as i64 - 4000,
            );
            let verts: Vec<VertexOut> = (0..10)
                .map(|_| {
                    let r = next();
                    let c = |v: u64| (v % (2 * scale as u64)) as i64 - scale;
                    let fx = (cx + c(r)).clamp(-(1 << 30), 1 << 30) as i32;
                    let fy = (cy + c(r >> 20)).clamp(-(1 << 30), 1 << 30) as i32;
                    let odd = next() % 40;
                    VertexOut {
                        fx,
                        fy,
                        z: 0.5,
                        inv_w: if odd == 0 { 0.0 } else { 1.0 },
                        x: 0.0,
                        y: 0.0,
                        finite: odd != 1,
                        inside: odd > 2,
                    }
                })
                .collect();
            let n = 1 + trial % LANES;
            let tris: Vec<[u32; 3]> = (0..n)
                .map(|_| [0; 3].map(|_| (next() % 10) as u32))
                .collect();
            let cull = [Cull::None, Cull::Back, Cull::Front][trial % 3];
            // SAFETY: AVX2 and FMA checked above.
            let got = unsafe { classify(&tris, &verts, width, height, cull) };
            for (t, tri) in tris.iter().enumerate() {
                let c = tri.map(|i| &verts[i as usize]);
                let x = centers(c.map(|v| v.fx), 0, width as i64);
                let y = centers(c.map(|v| v.fy), 0, height as i64);
                let area = signed_area2(c);
                let want = if !c.iter().all(|v| v.finite) {
                    DROPPED
                } else if !c.iter().all(|v| v.inside) {
                    SCALAR
                } else if !c.iter().all(|v| v.inv_w > 0.0) {
                    EMPTY
                } else if got.kind[t] == SCALAR {
                    // declined (too large for 32 bits): allowed only for large ones
                    let ext = |v: [i32; 3]| v.iter().max().unwrap() - v.iter().min().unwrap();
                    assert!(
                        ext(c.map(|v| v.fx)).max(ext(c.map(|v| v.fy))) >= CLASSIFY_SPAN,
                        "trial {trial} lane {t}: a small triangle declined"
                    );
                    SCALAR
                } else if area == 0 {
                    EMPTY
                } else if culled(cull, area > 0) {
                    CULLED
                } else if x.0 >= x.1
                    || y.0 >= y.1
                    || fits(c.map(|v| v.fx), c.map(|v| v.fy))
                        && (x.1 - x.0).min(y.1 - y.0) == 1
                        && (x.1 - x.0).max(y.1 - y.0) <= 3
                        && {
                            // a box of one to three centers in a line, none covered
                            let s = setup_corners(c, height).expect("non-zero area");
                            let mut covered = 0;
                            crate::render::raster::scan(&s, [0, 0, width, height], |_| {
                                covered += 1
                            });
                            covered == 0
                        }
                {
                    EMPTY
                } else {
                    let front = if area > 0 { FRONT } else { 0 };
                    let small = if fits(c.map(|v| v.fx), c.map(|v| v.fy)) {
                        FITS
                    } else {
                        0
                    };
                    assert_eq!(
                        (got.y0[t] as i64, got.y1[t] as i64),
                        y,
                        "trial {trial} lane {t}: rows"
                    );
                    BIN | front | small
                };
                assert_eq!(got.kind[t], want, "trial {trial} lane {t}: {c:?}");
                kinds[(want & 0xff) as usize] += 1;
            }
            assert!(got.kind[n..].iter().all(|&k| k == SCALAR));
        }
        assert!(kinds.iter().all(|&k| k > 100), "kinds seen: {kinds:?}");
    }
}

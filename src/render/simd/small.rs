//! Flat and Gouraud triangles, their rows eight pixels a register with AVX2:
//! coverage, depth, the depth test and the color of triangles whose bounding box
//! is at most [`MAX_WIDTH`] pixels wide and [`MAX_SPAN`] units a side (nearly all
//! of a dense mesh's: the 1M-triangle bench sphere's cover one or two pixels each)
//! in [`draw`] and [`draw_wide`], and of bigger ones row run by row run in
//! [`draw_runs`] (8 or 16 lanes, one generic body over [`super::fast::RowLanes`]).
//!
//! It computes what [`crate::render::raster::scan_tested`] and the scalar fragment code
//! compute, in the same arithmetic, so the bytes are the same (tests say so):
//!
//! - the edge functions are exact integers; here they are 32-bit, which holds them
//!   for triangles of at most [`MAX_SPAN`] fixed-point units a side (checked), and
//!   in [`draw_runs`] 32-bit or f64 (exact below 2^53) run by run;
//! - the depth is the same two fused multiply-adds on the triangle's depth plane
//!   ([`crate::render::raster::plane_depth`], on eight or sixteen lanes);
//! - depth is quantized as [`crate::render::raster::quantize_depth`] does, rounded to the
//!   nearest integer with halves to even (the conversion's default rounding);
//! - Gouraud colors go through [`super::fast::GouraudPlanes::channels`] (the
//!   planes of [`crate::render::raster::Varyings`], then `Shade::color` and
//!   `to_rgba8`, eight or sixteen lanes at a time).
//!
//! A triangle [`draw`] or [`draw_wide`] does not take (too big, or touching the
//! band's last pixels, where a row's last register would pass the end of the
//! buffer) makes it return `None`, and the caller tries the next; [`draw_runs`]
//! takes every triangle of a band at least a register wide.

#![cfg(target_arch = "x86_64")]

use super::depth::{plane_depth_8, quantize_depth};
use super::fast::{to_levels, GouraudPlanes, RowLanes};
use crate::lanes::avx2::F32x8;
use crate::render::raster::{Setup, Varyings, ONE};
use std::arch::x86_64::*;

/// The widest bounding box (in pixel centers) this path takes: eight registers a
/// row.
pub const MAX_WIDTH: i64 = 64;

/// The largest extent of a triangle, in fixed-point units, for which its edge
/// functions fit in 32 bits: 64 pixels (2^14). A row's last register reaches at
/// most 71 pixels past the box's first vertex, so an edge function is at most
/// 2^14 * 2^14 + 2^14 * 71 * 2^8, below 2^30.
const MAX_SPAN: i32 = 64 * ONE as i32;

/// How the covered pixels that pass the depth test are colored.
#[derive(Clone, Copy)]
pub enum Paint<'a> {
    /// One color for the whole triangle (the flat modes), RGBA8 in memory order.
    Flat([u8; 4]),
    /// Gouraud: the planes of the seven colors of the face the triangle shows
    /// ([`crate::render::reference::band::varying_planes`]).
    Gouraud(&'a Varyings),
}

/// [`Paint`] as a register writes it: the flat color, or the Gouraud planes
/// splatted once for the triangle. (On the stack for one triangle's draw: boxing
/// the large variant would allocate for each.)
#[derive(Clone, Copy)]
#[allow(clippy::large_enum_variant)]
enum Ink8 {
    Flat(i32),
    Gouraud(GouraudPlanes<F32x8>),
}

impl Ink8 {
    #[inline(always)]
    fn new(paint: Paint) -> Ink8 {
        match paint {
            Paint::Flat(c) => Ink8::Flat(i32::from_ne_bytes(c)),
            Paint::Gouraud(v) => Ink8::Gouraud(GouraudPlanes::splat(v)),
        }
    }
}

/// A band of the frame, as the band loop of `draw_prepared` holds it.
pub struct Band<'a> {
    /// Depth, GL row order: row `y` at `(y - y0) * width`.
    pub depth: &'a mut [u32],
    /// Color, image row order: row `y` at `(y0 + rows - 1 - y) * width`, 4 bytes a pixel.
    pub color: &'a mut [u8],
    pub width: u32,
    pub y0: u32,
    pub rows: u32,
    /// The frame's top GL row (its height - 1), from which the depth planes count
    /// their rows down ([`crate::render::raster::DepthPlane`]).
    pub top: i32,
}

/// Draws `s` into the band if it is small enough for this path: returns the number
/// of pixels written, or `None` (nothing touched) for the caller's scalar path.
///
/// What [`draw`] needs of a triangle it takes: its box of pixel centers
/// inside the band, and its edge functions at the box's first pixel.
struct Box {
    x_start: i64,
    x_end: i64,
    y_start: i64,
    y_end: i64,
    /// Edge k (opposite vertex k) at pixel (x_start, y_start), with and without
    /// the fill rule's bias, and its steps per pixel in x and y.
    e: [i32; 3],
    bias: [i32; 3],
    step_x: [i32; 3],
    step_y: [i32; 3],
}

/// The triangle's [`Box`]: `Err(None)` when this path does not take it, `Err(Some(0))`
/// when it has no pixel center in the band.
#[inline(always)]
fn small_box(s: &Setup, band: &Band) -> Result<Box, Option<u64>> {
    let (x, y) = (s.fx, s.fy);
    let extent = |c: [i32; 3]| c[0].max(c[1]).max(c[2]) - c[0].min(c[1]).min(c[2]);
    if extent(x) > MAX_SPAN || extent(y) > MAX_SPAN {
        return Err(None);
    }
    // the pixel centers of the box, inside the band (as `raster::scan_runs`)
    let (x_start, x_end) = crate::render::raster::centers(x, 0, band.width as i64);
    let (y_start, y_end) =
        crate::render::raster::centers(y, band.y0 as i64, (band.y0 + band.rows) as i64);
    if x_start >= x_end || y_start >= y_end {
        return Err(Some(0));
    }
    if x_end - x_start > MAX_WIDTH {
        return Err(None);
    }
    let width = band.width as usize;
    // the row's registers of eight lanes from x_start must stay inside both buffers
    // on every row touched
    let lanes = ((x_end - x_start + 7) & !7) as usize;
    let depth_last = (y_end - 1 - band.y0 as i64) as usize * width + x_start as usize + lanes;
    let color_last =
        (band.y0 + band.rows - y_start as u32) as usize * width - width + x_start as usize + lanes;
    if depth_last > band.depth.len() || color_last * 4 > band.color.len() {
        return Err(None);
    }
    // Edge k is opposite vertex k; its value is vertex k's screen-space weight. In
    // 32 bits: every difference below is at most MAX_SPAN (the pixel centers lie in
    // the box).
    let px = (x_start * ONE + ONE / 2) as i32;
    let py = (y_start * ONE + ONE / 2) as i32;
    let one = ONE as i32;
    let mut b = Box {
        x_start,
        x_end,
        y_start,
        y_end,
        e: [0; 3],
        bias: [0; 3],
        step_x: [0; 3],
        step_y: [0; 3],
    };
    for (k, (i, j)) in [(1, 2), (2, 0), (0, 1)].into_iter().enumerate() {
        let (dx, dy) = (x[j] - x[i], y[j] - y[i]);
        let inclusive = dy < 0 || (dy == 0 && dx > 0);
        b.e[k] = dx * (py - y[i]) - dy * (px - x[i]);
        b.bias[k] = if inclusive { 0 } else { -1 };
        b.step_x[k] = -dy * one;
        b.step_y[k] = dx * one;
    }
    Ok(b)
}

/// Draws `s` into the band if it is small enough for this path: returns the number
/// of pixels written, or `None` (nothing touched) for the caller's scalar path.
///
/// # Safety
/// The CPU must support AVX2 (every [`super::fast::Width`] has it).
#[target_feature(enable = "avx2,fma")]
pub unsafe fn draw(s: &Setup, band: &mut Band, paint: Paint) -> Option<u64> {
    let bx = match small_box(s, band) {
        Ok(b) => b,
        Err(n) => return n,
    };
    let (x_start, x_end, y_start, y_end) = (bx.x_start, bx.x_end, bx.y_start, bx.y_end);
    if x_end - x_start > 8 {
        // (not a call to `draw_wide` here: a call anywhere in this function made
        // every call of it, nearly all for narrow boxes, 20% slower)
        return None;
    }
    let lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
    let mut biased = edge_lanes(&bx, lane);
    let step_y = bx.step_y;
    let in_box = _mm256_cmpgt_epi32(_mm256_set1_epi32((x_end - x_start) as i32), lane);
    let ink = Ink8::new(paint);
    let mut shaded = 0;
    for j in y_start..y_end {
        // covered where all three biased edge values are >= 0: no sign bit in their or
        let or = _mm256_or_si256(_mm256_or_si256(biased[0], biased[1]), biased[2]);
        let covered = _mm256_andnot_si256(_mm256_srai_epi32::<31>(or), in_box);
        // No branch on the coverage or the depth test: for triangles of a pixel or
        // two they are coin flips, and a mispredicted branch costs more than the
        // masked loads and stores it would skip.
        shaded += register(s, band, &ink, x_start as usize, j, covered);
        for k in 0..3 {
            biased[k] = _mm256_add_epi32(biased[k], _mm256_set1_epi32(step_y[k]));
        }
    }
    Some(shaded)
}

/// [`draw`] for the boxes more than one register wide that it declines: each row a
/// register at a time, empty registers skipped. `None` (nothing touched) for a
/// triangle this path does not take either.
///
/// # Safety
/// The CPU must support AVX2 (every [`super::fast::Width`] has it).
#[target_feature(enable = "avx2,fma")]
pub unsafe fn draw_wide(s: &Setup, band: &mut Band, paint: Paint) -> Option<u64> {
    let bx = match small_box(s, band) {
        Ok(b) => b,
        Err(n) => return n,
    };
    let (x_start, x_end, y_start, y_end) = (bx.x_start, bx.x_end, bx.y_start, bx.y_end);
    let lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
    let mut biased = edge_lanes(&bx, lane);
    let ink = Ink8::new(paint);
    let registers = (x_end - x_start + 7) / 8;
    let step_8 = bx.step_x.map(|v| _mm256_set1_epi32(8 * v));
    let mut shaded = 0;
    // covered where all three biased edge values are >= 0: no sign bit in their or
    let coverage = |biased: &[__m256i; 3], in_box: __m256i| {
        let or = _mm256_or_si256(_mm256_or_si256(biased[0], biased[1]), biased[2]);
        _mm256_andnot_si256(_mm256_srai_epi32::<31>(or), in_box)
    };
    let add = |v: &mut [__m256i; 3], d: [__m256i; 3]| {
        for k in 0..3 {
            v[k] = _mm256_add_epi32(v[k], d[k]);
        }
    };
    let step_y = bx.step_y.map(|v| _mm256_set1_epi32(v));
    // wider rows skip their empty registers
    for j in y_start..y_end {
        let mut bw = biased;
        for r in 0..registers {
            let left = _mm256_set1_epi32((x_end - x_start - 8 * r) as i32);
            let covered = coverage(&bw, _mm256_cmpgt_epi32(left, lane));
            if _mm256_testz_si256(covered, covered) == 0 {
                let x = x_start as usize + 8 * r as usize;
                shaded += register(s, band, &ink, x, j, covered);
            }
            add(&mut bw, step_8);
        }
        add(&mut biased, step_y);
    }
    Some(shaded)
}

/// The triangles [`draw`] and [`draw_wide`] decline (a box over [`MAX_WIDTH`]
/// pixels wide, or over [`MAX_SPAN`] units a side): each row's run of the pixels
/// its edges may cover ([`crate::render::raster::scan_runs`]) eight pixels a register.
/// A run's edge values are taken in 32 bits where they fit; past that, exactly in
/// f64 (integers below 2^52, so every sum is exact) and converted to f32 as the
/// scalar path's `e as f32` is, with the coverage tested on the converted values
/// (covered is `e >= -bias`, 0 or 1: the conversion keeps every value's sign and
/// the small integers exact, so the test gives the same answer). A run with
/// larger values goes a pixel at a time ([`crate::render::raster::scan_run`], with the
/// band loop's depth test and colors). `None` (nothing touched) for a band
/// narrower than a register, or buffers shorter than its rows.
///
/// With `avx512` (and a band at least 16 pixels wide), sixteen pixels a register.
/// One body for both widths: [`draw_runs_lanes`].
///
/// # Safety
/// The CPU must support AVX2, FMA and POPCNT (every [`super::fast::Width`] has
/// them), and AVX-512F if `avx512`.
#[target_feature(enable = "avx2,fma,popcnt")]
pub unsafe fn draw_runs(s: &Setup, band: &mut Band, paint: Paint, avx512: bool) -> Option<u64> {
    let px = band.width as usize * band.rows as usize;
    // (every register ends inside its row, so buffers that hold the band's rows are
    // all the stores need)
    if band.width < 8 || band.depth.len() < px || band.color.len() < px * 4 {
        return None;
    }
    if avx512 && band.width >= 16 {
        // SAFETY: AVX-512F (the caller's contract for `avx512`).
        return Some(draw_runs_16(s, band, paint));
    }
    Some(draw_runs_lanes::<F32x8>(s, band, paint))
}

/// [`draw_runs_lanes`] sixteen pixels a register.
///
/// # Safety
/// The CPU must support AVX-512F and POPCNT; the band must hold its rows and be at
/// least 16 pixels wide.
#[target_feature(enable = "avx512f,avx2,fma,popcnt")]
unsafe fn draw_runs_16(s: &Setup, band: &mut Band, paint: Paint) -> u64 {
    draw_runs_lanes::<crate::lanes::avx512::F32x16>(s, band, paint)
}

/// [`draw_runs`] a register of `L` at a time: one body for every width (AVX2's 8
/// lanes, AVX-512's 16, and the portable lanes in the tests), the same
/// operations as the scalar reference's lane by lane, Gouraud's planes splatted
/// once for the triangle. A run goes a register at a time where its edge values
/// over the run and a register either side fit in i32 or exactly in f64
/// ([`crate::render::raster::Run::wide_edges`]; the lanes outside the run are masked
/// off, so their wrapped values do not matter), else a pixel at a time.
///
/// # Safety
/// `L`'s methods must be runnable here (as for
/// [`super::fast::RowLanes`]); the band must hold its rows and be at least `L::N`
/// pixels wide.
#[inline(always)]
unsafe fn draw_runs_lanes<L: RowLanes>(s: &Setup, band: &mut Band, paint: Paint) -> u64 {
    let width = band.width as i64;
    let n = L::N as i64;
    let rect = [0, band.y0, band.width, band.y0 + band.rows];
    let (flat, planes) = match paint {
        Paint::Flat(c) => (Some([u32::from_ne_bytes(c); 16]), None),
        Paint::Gouraud(v) => (None, Some(GouraudPlanes::<L>::splat(v))),
    };
    let mut shaded = 0;
    crate::render::raster::scan_runs(s, rect, |run| {
        // every register of the run starts at most N pixels before lo (a shift back
        // from the row's end) and ends at most N past hi
        let Some(wide) = run.wide_edges(run.lo as i64 - n, run.hi as i64 + n) else {
            shaded += run_pixels(s, band, paint, run);
            return;
        };
        let mut lane_step = [L::splat_i(0); 3];
        let mut threshold = [L::splat_i(0); 3];
        for k in 0..3 {
            lane_step[k] = L::mul_i(L::lane_ids(), L::splat_i(run.step_x[k] as i32));
            threshold[k] = L::threshold(run.bias[k]);
        }
        let j = run.y as i64;
        let y = L::splat((band.top - run.y as i32) as f32);
        let depth_row = (j - band.y0 as i64) as usize * band.width as usize;
        let color_row = (band.y0 + band.rows - 1 - run.y) as usize * band.width as usize;
        let mut x = run.lo as i64;
        while x < run.hi as i64 {
            // the register's pixels [xs, xs + N), shifted back to end inside the row
            let xs = x.min(width - n);
            let valid = L::between((x - xs) as usize, (run.hi as i64 - xs) as usize);
            let e0 = [run.edge_at(0, xs), run.edge_at(1, xs), run.edge_at(2, xs)];
            let covered = if wide {
                L::wide_edges(e0, run.step_x, run.bias, valid)
            } else {
                L::narrow_edges(e0, &lane_step, &threshold, valid)
            };
            x = xs + n;
            if L::none(covered) {
                continue;
            }
            let q = L::depth(s, xs, j);
            // SAFETY: `depth_row + xs + N <= depth.len()` and `(color_row + xs + N)
            // * 4 <= color.len()` (`draw_runs` checked that the band holds its rows,
            // and `xs + N <= width`); masked lanes are not accessed.
            let dp = band.depth.as_mut_ptr().add(depth_row + xs as usize);
            let pass = L::depth_test(dp, covered, q);
            let cp = band.color.as_mut_ptr().add((color_row + xs as usize) * 4);
            shaded += L::count(pass) as u64;
            if let Some(rgba) = &flat {
                L::store_masked(cp.cast(), pass, rgba);
                continue;
            }
            let Some(planes) = planes.as_ref().filter(|_| !L::none(pass)) else {
                continue;
            };
            let x = L::to_f32(L::add_i(L::splat_i(xs as i32), L::lane_ids()));
            let [r, g, b, a] = planes.channels(x, y);
            let mut words = [0; 16];
            L::pack_rgba8(
                to_levels(r),
                to_levels(g),
                to_levels(b),
                to_levels(a),
                &mut words,
            );
            L::store_masked(cp.cast(), pass, &words);
        }
    });
    shaded
}

/// The pixels of `run` one at a time: [`crate::render::raster::scan_run`] with the band
/// loop's depth test and colors (the scalar reference's own code).
fn run_pixels(s: &Setup, band: &mut Band, paint: Paint, run: &crate::render::raster::Run) -> u64 {
    let rows_at = crate::render::reference::band::BandRows {
        width: band.width as usize,
        y0: band.y0,
        rows: band.rows,
    };
    let depth = &mut *band.depth;
    let color = &mut *band.color;
    let mut shaded = 0;
    let top = band.top;
    crate::render::raster::scan_run(
        s,
        run,
        |x, y, z| {
            let d = &mut depth[rows_at.depth_index(x, y)];
            let pass = z < *d;
            if pass {
                *d = z;
            }
            pass
        },
        |f| {
            let rgba = scalar_rgba(paint, f.x, f.y, top);
            let at = rows_at.color_index(f.x, f.y) * 4;
            color[at..at + 4].copy_from_slice(&rgba);
            shaded += 1;
        },
    );
    shaded
}

/// The scalar fragment code's color of the pixel of column `x`, GL row `j` in a
/// frame whose top GL row is `top`, RGBA8 in memory order.
pub(crate) fn scalar_rgba(paint: Paint, x: u32, j: u32, top: i32) -> [u8; 4] {
    match paint {
        Paint::Flat(c) => c,
        Paint::Gouraud(v) => {
            let mut out = [0.0; crate::render::raster::MAX_PLANES];
            v.at(x, j, top, &mut out);
            crate::render::to_rgba8(crate::render::buffers::get_shade(&out, v.from()).color())
        }
    }
}

/// The edge functions of the box's first row at eight pixels from x_start, with
/// the fill rule's bias.
#[inline(always)]
///
/// # Safety
/// the CPU must support AVX2 (register operations only).
unsafe fn edge_lanes(bx: &Box, lane: __m256i) -> [__m256i; 3] {
    // (a loop, not `array::from_fn`: its closure was once left out of line, and so
    // compiled without AVX2, when an unrelated kernel changed)
    let mut out = [_mm256_setzero_si256(); 3];
    for (k, out) in out.iter_mut().enumerate() {
        let along = _mm256_mullo_epi32(lane, _mm256_set1_epi32(bx.step_x[k]));
        let e = _mm256_add_epi32(_mm256_set1_epi32(bx.e[k]), along);
        *out = _mm256_add_epi32(e, _mm256_set1_epi32(bx.bias[k]));
    }
    out
}

/// One register of a row for [`draw`] and [`draw_wide`]: the eight
/// pixels from `x` of GL row `j`, with coverage `covered`; returns the pixels
/// written. (A function forced inline, not a closure: a closure called twice was
/// compiled on its own and passed every register through memory.)
#[inline(always)]
///
/// # Safety
/// the CPU must support AVX2 and FMA (register operations only).
unsafe fn register(
    s: &Setup,
    band: &mut Band,
    ink: &Ink8,
    x: usize,
    j: i64,
    covered: __m256i,
) -> u64 {
    let width = band.width as usize;
    let q = quantize_depth(plane_depth_8(s, x as i64, j));
    let at = (j - band.y0 as i64) as usize * width + x;
    // SAFETY: `at + 8 <= depth.len()` (`draw` checked it for the last row and
    // register).
    let dp = band.depth.as_mut_ptr().add(at) as *mut i32;
    let old = _mm256_maskload_epi32(dp, covered);
    // stored depths are all in the top 2^24 of the u32s: the signed compare is the
    // unsigned one
    let pass = _mm256_and_si256(covered, _mm256_cmpgt_epi32(old, q));
    _mm256_maskstore_epi32(dp, pass, q);
    let row = (band.y0 + band.rows - 1 - j as u32) as usize * width;
    // SAFETY: `(row + x + 8) * 4 <= color.len()` (`draw` checked it for the first
    // row, the last in memory, and the last register).
    let cp = band.color.as_mut_ptr().add((row + x) * 4) as *mut i32;
    let bits = _mm256_movemask_ps(_mm256_castsi256_ps(pass));
    match ink {
        Ink8::Flat(c) => _mm256_maskstore_epi32(cp, pass, _mm256_set1_epi32(*c)),
        // (the Gouraud color is worth a branch)
        Ink8::Gouraud(planes) if bits != 0 => {
            use crate::lanes::Real;
            let lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
            let xs = F32x8(_mm256_cvtepi32_ps(_mm256_add_epi32(
                _mm256_set1_epi32(x as i32),
                lane,
            )));
            let y = F32x8::splat((band.top - j as i32) as f32);
            let rgba = super::fast::gouraud_rgba(planes, xs, y);
            _mm256_maskstore_epi32(cp, pass, rgba);
        }
        Ink8::Gouraud(_) => {}
    }
    bits.count_ones() as u64
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::render::raster::{quantize_depth, setup, WindowVertex, DEPTH_MAX};
    use crate::render::simd::depth::quantize_depth_16;

    /// The scalar reference: `raster::scan_tested` (each row run through
    /// `raster::scan_run`) with the band loop's depth test and the scalar colors,
    /// that is [`run_pixels`] for every run.
    pub(crate) fn reference(s: &Setup, band: &mut Band, paint: Paint) -> u64 {
        let rect = [0, band.y0, band.width, band.y0 + band.rows];
        let mut shaded = 0;
        crate::render::raster::scan_runs(s, rect, |run| {
            shaded += run_pixels(s, band, paint, run);
        });
        shaded
    }

    /// Random small and not so small triangles, everywhere in a band and across its
    /// edges (the right column, the first and last rows), over random depths: the
    /// same depth, colors and count as the scalar path, or `None` and nothing touched.
    /// The eight- and sixteen-lane depth quantizers give `raster::quantize_depth`'s
    /// values: exact halves below 2^23 (to even), the odd integers from 2^23 up,
    /// both ends, outside [0, 1], NaN and random depths.
    #[test]
    fn the_lane_quantizers_are_the_scalar_one() {
        if !crate::lanes::avx2::available() {
            eprintln!("no AVX2 and FMA on this CPU: the lane quantizers were not checked");
            return;
        }
        let max = DEPTH_MAX as f32;
        let mut zs: Vec<f32> = vec![0.0, -0.0, 1.0, -1.0, 2.0, f32::NAN, f32::INFINITY, 1e-30];
        for q in [
            0u32,
            1,
            2,
            1000,
            (1 << 22) - 1,
            1 << 22,
            (1 << 23) - 1,
            1 << 23,
            (1 << 23) + 1,
        ] {
            // depths whose product with DEPTH_MAX lands on or next to q + 1/2
            let z = (q as f32 + 0.5) / max;
            zs.extend([
                z,
                f32::from_bits(z.to_bits() + 1),
                f32::from_bits(z.to_bits() - 1),
            ]);
        }
        for k in 0..4000u32 {
            // the top of the range, where the product is an integer or a half
            zs.push(1.0 - k as f32 * f32::EPSILON / 2.0);
        }
        let mut rng = crate::test_rng::XorShift64(3);
        zs.extend((0..4000).map(|_| rng.unit()));
        while !zs.len().is_multiple_of(16) {
            zs.push(0.5);
        }
        #[target_feature(enable = "avx2,fma")]
        fn eight(z: &[f32]) -> [u32; 8] {
            let mut out = [0u32; 8];
            // SAFETY: eight floats in and out; AVX2 checked by the caller.
            unsafe {
                let q = super::quantize_depth(_mm256_loadu_ps(z.as_ptr()));
                _mm256_storeu_si256(out.as_mut_ptr().cast(), q);
            }
            out
        }
        #[target_feature(enable = "avx512f")]
        fn sixteen(z: &[f32]) -> [u32; 16] {
            let mut out = [0u32; 16];
            // SAFETY: sixteen floats in and out; AVX-512F checked by the caller.
            unsafe {
                let q = quantize_depth_16(_mm512_loadu_ps(z.as_ptr()));
                _mm512_storeu_si512(out.as_mut_ptr().cast(), q);
            }
            out
        }
        let wide = crate::lanes::isa_or_skip(
            crate::lanes::avx512::available(),
            "AVX-512",
            "small: the 16-lane depth quantization check",
        );
        for z in zs.chunks_exact(16) {
            let want: Vec<u32> = z
                .iter()
                .map(|&z| crate::render::raster::quantize_depth(z))
                .collect();
            // SAFETY: AVX2 and FMA checked above.
            let got8: Vec<u32> = z
                .chunks_exact(8)
                .flat_map(|z| unsafe { eight(z) })
                .collect();
            assert_eq!(got8, want, "eight lanes, depths {z:?}");
            if wide {
                assert_eq!(
                    // SAFETY: AVX-512F checked.
                    unsafe { sixteen(z) }.to_vec(),
                    want,
                    "sixteen lanes, depths {z:?}"
                );
            }
        }
    }

    /// A band of `rows` rows of `width` pixels from GL row `y0`, over `depth` and
    /// `color`.
    fn test_band<'a>(
        depth: &'a mut [u32],
        color: &'a mut [u8],
        [width, y0, rows]: [u32; 3],
    ) -> Band<'a> {
        Band {
            depth,
            color,
            width,
            y0,
            rows,
            top: FRAME_HEIGHT as i32 - 1,
        }
    }

    /// The height of the frame the test bands are in.
    const FRAME_HEIGHT: u32 = 128;

    /// A band's starting depth (a third cleared, the rest random) and colors for
    /// `n` pixels, and three corners' random varyings (front and back colors).
    fn random_band(
        rng: &mut crate::test_rng::XorShift64,
        n: usize,
    ) -> (Vec<u32>, Vec<u8>, Vec<Vec<f32>>) {
        let depth: Vec<u32> = (0..n)
            .map(|i| match i % 3 {
                0 => crate::render::raster::DEPTH_CLEAR,
                _ => quantize_depth(rng.unit()),
            })
            .collect();
        let color: Vec<u8> = (0..n * 4).map(|i| (i * 7) as u8).collect();
        let shades: Vec<Vec<f32>> = (0..3)
            .map(|_| (0..14).map(|_| rng.unit() * 1.2 - 0.1).collect())
            .collect();
        (depth, color, shades)
    }

    /// The planes of `shades`' front or back colors on triangle `s`.
    pub(crate) fn test_planes(s: &Setup, back: bool, shades: &[Vec<f32>]) -> Varyings {
        let vary = [&shades[0][..], &shades[1][..], &shades[2][..]];
        Varyings::new(s, &vary, if back { 7 } else { 0 }, 7)
    }

    /// A flat color, or Gouraud with `planes`.
    fn test_paint(flat: bool, planes: &Varyings) -> Paint<'_> {
        match flat {
            true => Paint::Flat([1, 2, 3, 4]),
            false => Paint::Gouraud(planes),
        }
    }

    /// Triangles bigger than [`draw_wide`] takes, from a hundred pixels to millions
    /// across, through [`draw_runs`] over a band whose rows are not a whole number
    /// of registers (so the last register of a row is shifted back): the same
    /// depth, colors and count as the scalar path. The sizes give runs of every
    /// kind, edge values in i32, in f64 and past 2^52 (a pixel at a time), and the
    /// test checks that each kind came up. The runs go eight pixels a register
    /// with AVX2, sixteen with AVX-512 where it is here, and eight and sixteen
    /// over the portable lanes on any CPU ([`draw_runs_lanes`], the one body).
    #[test]
    fn big_triangles_give_the_scalar_bytes() {
        use crate::lanes::Portable;
        let avx2_here = crate::lanes::isa_or_skip(
            crate::lanes::avx2::available(),
            "AVX2",
            "small: big triangles' 8-pixel runs with AVX2 (the portable lanes ran)",
        );
        let avx512_here = avx2_here
            && crate::lanes::isa_or_skip(
                crate::lanes::avx512::available(),
                "AVX-512",
                "small: big triangles' 16-pixel runs with AVX-512 (the portable lanes ran)",
            );
        let mut rng = crate::test_rng::XorShift64(0x2545_f491_4f6c_dd1d);
        let (width, rows, y0) = (301u32, 24u32, 40u32);
        let n = (width * rows) as usize;
        let mut kinds = [0u32; 3];
        for trial in 0..600 {
            let size = [100.0, 1000.0, 1e5, 3e6][trial % 4];
            let mut p: [[f32; 2]; 3] = [0; 3].map(|_| {
                [
                    width as f32 / 2.0 + (rng.unit() - 0.5) * size,
                    (y0 + rows / 2) as f32 + (rng.unit() - 0.5) * size,
                ]
            });
            if trial % 3 == 0 {
                // a right angle on pixel centers, its legs along a row and a column
                // of them (where the fill rule decides), the row and column in the
                // band, the legs' directions either way
                let c = [
                    (rng.unit() * width as f32).floor() + 0.5,
                    (y0 as f32 + rng.unit() * rows as f32).floor() + 0.5,
                ];
                let leg = |r: f32| (r - 0.5).signum() * size;
                p = [
                    c,
                    [c[0] + leg(rng.unit()), c[1]],
                    [c[0], c[1] + leg(rng.unit())],
                ];
            }
            let v = p
                .map(|p| WindowVertex::new(p[0], p[1], rng.unit(), 0.5 + rng.unit(), FRAME_HEIGHT));
            let Some(s) = setup(&v, FRAME_HEIGHT) else {
                continue;
            };
            crate::render::raster::scan_runs(&s, [0, y0, width, y0 + rows], |run| {
                let kind = match run.wide_edges(run.lo as i64, run.hi as i64 - 1) {
                    Some(false) => 0,
                    Some(true) => 1,
                    None => 2,
                };
                kinds[kind] += 1;
            });
            let (depth0, color0, shades) = random_band(&mut rng, n);
            let planes = test_planes(&s, trial / 8 % 2 == 1, &shades);
            let paint = test_paint(trial / 4 % 2 == 0, &planes);
            let (mut d1, mut c1) = (depth0.clone(), color0.clone());
            let want = reference(
                &s,
                &mut test_band(&mut d1, &mut c1, [width, y0, rows]),
                paint,
            );
            let widths: &[&str] = match (avx2_here, avx512_here) {
                (true, true) => &["avx2", "avx512", "portable8", "portable16"],
                (true, false) => &["avx2", "portable8", "portable16"],
                _ => &["portable8", "portable16"],
            };
            for &lanes in widths {
                let (mut d2, mut c2) = (depth0.clone(), color0.clone());
                let mut target = test_band(&mut d2, &mut c2, [width, y0, rows]);
                // SAFETY: AVX2 and FMA where named, AVX-512F for "avx512" (checked
                // above); the portable lanes need nothing. The band holds its rows
                // and is wider than sixteen pixels.
                let got = unsafe {
                    match lanes {
                        "avx2" => draw_runs(&s, &mut target, paint, false).unwrap(),
                        "avx512" => draw_runs(&s, &mut target, paint, true).unwrap(),
                        "portable8" => draw_runs_lanes::<Portable<8>>(&s, &mut target, paint),
                        _ => draw_runs_lanes::<Portable<16>>(&s, &mut target, paint),
                    }
                };
                assert_eq!(got, want, "trial {trial}, {lanes}: count");
                assert!(d1 == d2, "trial {trial}, {lanes}: depth");
                assert!(c1 == c2, "trial {trial}, {lanes}: color");
            }
        }
        assert!(
            kinds.iter().all(|&k| k > 100),
            "runs of each kind: {kinds:?}"
        );
    }

    #[test]
    fn small_triangles_give_the_scalar_bytes() {
        if !crate::lanes::avx2::available() {
            return;
        }
        let mut rng = crate::test_rng::XorShift64(0x9e37_79b9_7f4a_7c15);
        let (width, rows, y0) = (96u32, 32u32, 64u32);
        let n = (width * rows) as usize;
        let (mut taken, mut declined) = (0, 0);
        for trial in 0..20000 {
            let size = [1.5, 4.0, 9.0, 20.0, 50.0, 75.0][trial % 6];
            let (cx, cy) = (
                rng.unit() * 100.0 - size,
                y0 as f32 + rng.unit() * 40.0 - size / 2.0,
            );
            let v = [0; 3].map(|_| {
                let mut p = [cx + rng.unit() * size, cy + rng.unit() * size];
                if trial % 5 == 0 {
                    // on the half-pixel grid: edges through pixel centers
                    p = p.map(|c| (c * 2.0).round() / 2.0);
                }
                WindowVertex::new(p[0], p[1], rng.unit(), 0.5 + rng.unit(), FRAME_HEIGHT)
            });
            let Some(s) = setup(&v, FRAME_HEIGHT) else {
                continue;
            };
            let (depth0, color0, shades) = random_band(&mut rng, n);
            let planes = test_planes(&s, trial / 12 % 2 == 1, &shades);
            let paint = test_paint(trial / 6 % 2 == 0, &planes);
            let (mut d1, mut c1) = (depth0.clone(), color0.clone());
            let want = reference(
                &s,
                &mut test_band(&mut d1, &mut c1, [width, y0, rows]),
                paint,
            );
            let (mut d2, mut c2) = (depth0.clone(), color0.clone());
            let mut target = test_band(&mut d2, &mut c2, [width, y0, rows]);
            // SAFETY: AVX2 and FMA checked above. (As the band loop calls them.)
            let drawn = unsafe {
                draw(&s, &mut target, paint).or_else(|| draw_wide(&s, &mut target, paint))
            };
            match drawn {
                Some(got) => {
                    taken += 1;
                    assert_eq!(got, want, "trial {trial}: count");
                    assert!(d1 == d2, "trial {trial}: depth");
                    assert!(c1 == c2, "trial {trial}: color");
                }
                None => {
                    declined += 1;
                    assert!(d2 == depth0 && c2 == color0, "trial {trial}: touched");
                }
            }
        }
        assert!(
            taken > 15000 && declined > 300,
            "{taken} taken, {declined} declined"
        );
    }
}

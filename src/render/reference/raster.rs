//! Triangle rasterization with OpenGL's rules as Mesa's llvmpipe applies them.
//!
//! - Window coordinates have y up (GL); pixel (i, j) has its center at
//!   (i + 0.5, j + 0.5).
//! - Vertex window positions are snapped to 1/256 pixel (8 sub-pixel bits, round to
//!   nearest), and coverage is decided exactly with 64-bit integer edge functions.
//! - Fill rule: a pixel whose center lies exactly on an edge is covered when that edge
//!   is a left edge or a horizontal edge at the bottom of the triangle, and not for a
//!   right or top edge; so a pixel on an edge shared by two triangles is drawn once.
//! - Depth: the snapped positions decide coverage only. Depth comes from the plane
//!   through the exact, unsnapped float window positions, set up and evaluated in
//!   llvmpipe's f32 arithmetic ([`DepthPlane`]: its vertex order, its y-down rows,
//!   the fused multiply-adds where it has them), quantized to a 24-bit buffer with
//!   halves to even, test LESS. At a silhouette fold, where a front and a back face
//!   share an edge and overlap on screen, this keeps llvmpipe's face at the pixel
//!   centers within 1/512 pixel of the edge that both cover.
//! - Attributes: perspective-correct, as llvmpipe interpolates them: the plane of
//!   each varying times the corners' 1/w through the same float positions, and the
//!   plane of 1/w, both at the pixel, their ratio a multiply by the reciprocal
//!   ([`Varyings`], [`varying_plane`], [`pixel_w`]).
//!
//! This module does no file I/O and keeps no state beyond its arguments.

/// Sub-pixel bits of the snapped vertex positions.
pub const SUBPIXEL_BITS: u32 = 8;
/// One pixel in fixed-point units.
pub const ONE: i64 = 1 << SUBPIXEL_BITS;
/// The largest representable depth value (24-bit buffer).
pub const DEPTH_MAX: u32 = (1 << 24) - 1;

/// What the depth buffer holds for depth value `q` is `q + DEPTH_BASE`: the same
/// order (signed or unsigned: every value is in the top 2^24 of the u32s), and the
/// far plane, which a frame is cleared to, is `u32::MAX`, every byte 0xff, so the
/// clear is a memset.
pub const DEPTH_BASE: u32 = !DEPTH_MAX;

/// The depth buffer's cleared value: the far plane, [`DEPTH_MAX`] stored.
pub const DEPTH_CLEAR: u32 = DEPTH_BASE + DEPTH_MAX;
const _: () = assert!(DEPTH_CLEAR == u32::MAX);

/// A vertex after the viewport transform and snapping.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WindowVertex {
    /// Window x and y (y up, GL window coordinates) in 1/256 pixel.
    pub fx: i64,
    pub fy: i64,
    /// The exact float window position llvmpipe sets the depth plane up from: x,
    /// and y down from the top of the frame (its framebuffer's y).
    pub x: f32,
    pub y: f32,
    /// Window depth in [0, 1].
    pub z: f32,
    /// 1 / w_clip, for perspective-correct interpolation.
    pub inv_w: f32,
}

impl WindowVertex {
    /// A vertex at window position (x, y), y up, in pixels, snapped, in a frame
    /// `height` rows high (llvmpipe's y is `height - y`, snapped there).
    pub fn new(x: f32, y: f32, z: f32, inv_w: f32, height: u32) -> WindowVertex {
        let y_down = height as f32 - y;
        WindowVertex {
            fx: snap(x),
            fy: ((height as i64) << SUBPIXEL_BITS) - snap(y_down),
            x,
            y: y_down,
            z,
            inv_w,
        }
    }
}

/// Snaps a window coordinate to the 1/256 pixel grid, rounding halves to even as
/// llvmpipe's `lrintf` does (a vertex exactly half-way between two grid points goes
/// to the even one: rounding it away from zero moved edges across pixel centers).
#[inline]
pub fn snap(c: f32) -> i64 {
    // c * 256 is exact in f64; adding and removing 1.5 * 2^52 rounds it to an integer
    // with ties to even, like `round_ties_even` but without a libm call on baseline x86-64
    const MAGIC: f64 = 6755399441055744.0;
    let v = c as f64 * ONE as f64;
    if v.abs() < (1u64 << 51) as f64 {
        ((v + MAGIC) - MAGIC) as i64
    } else {
        v as i64
    }
}

/// Converts a window depth in [0, 1] to the 24-bit depth value, as the depth buffer
/// stores it (plus [`DEPTH_BASE`]): `f32(clamp(z, 0, 1) * (2^24 - 1))` rounded to
/// the nearest integer, halves to even, as llvmpipe stores it.
#[inline]
pub fn quantize_depth(z: f32) -> u32 {
    let v = z.clamp(0.0, 1.0) * DEPTH_MAX as f32;
    // halves to even as `round_ties_even`, without its libm call on baseline x86-64:
    // below 2^23, adding and removing 2^23 rounds to an integer in the current
    // (nearest-even) mode; from 2^23 on, every f32 is an integer (a NaN becomes 0)
    const MAGIC: f32 = (1u32 << 23) as f32;
    let r = if v < MAGIC { (v + MAGIC) - MAGIC } else { v };
    (r as u32).wrapping_add(DEPTH_BASE)
}

/// A triangle's depth as llvmpipe rasterizes it: the plane through the exact float
/// window positions, `z = fma(dzdy, y, fma(dzdx, x, a0))` at the pixel of column `x`
/// and row `y` counted down from the top of the frame (llvmpipe's framebuffer rows),
/// `y = top - j` for GL row `j`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DepthPlane {
    pub dzdx: f32,
    pub dzdy: f32,
    pub a0: f32,
    /// The frame's top GL row (its height - 1): llvmpipe's row 0.
    pub top: i32,
}

impl DepthPlane {
    /// The depth plane of a triangle whose [`Basis`] is `basis`, from its vertices'
    /// depths `z` (original order).
    #[inline(always)]
    pub fn from_basis(basis: &Basis<f32>, z: [f32; 3], top: i32) -> DepthPlane {
        let [dzdx, dzdy, a0] = basis.plane(z);
        DepthPlane {
            dzdx,
            dzdy,
            a0,
            top,
        }
    }

    /// The depth at the pixel of column `x`, GL row `j`, before quantizing.
    #[inline(always)]
    pub fn at(&self, x: u32, j: u32) -> f32 {
        let (x, y) = plane_xy(x, j, self.top);
        plane_depth([self.dzdx, self.dzdy, self.a0], x, y)
    }
}

/// Where the planes take the pixel of column `x`, GL row `j` of a frame whose top
/// GL row is `top`: the column, and llvmpipe's row, counted down from the top
/// (integers far below 2^24, exact in f32).
#[inline(always)]
pub fn plane_xy(x: u32, j: u32, top: i32) -> (f32, f32) {
    (x as f32, (top - j as i32) as f32)
}

/// What every plane of a triangle shares in llvmpipe's setup (lp_state_setup.c):
/// its vertex order (v0, v1, v2, or v1, v0, v2 where the snapped area is
/// negative), the edge deltas over the area and the first vertex's position
/// relative to pixel centers, from the exact float window positions (y down).
#[derive(Clone, Copy)]
pub struct Basis<R: crate::lanes::Real> {
    dy20_ooa: R,
    dy01_ooa: R,
    dx01_ooa: R,
    dx20_ooa: R,
    x0c: R,
    y0c: R,
    swap: R::Mask,
}

impl<R: crate::lanes::Real> Basis<R> {
    /// The basis of the triangle at float window positions `x`, `y` (y down).
    #[inline(always)]
    pub fn new(x: [R; 3], y: [R; 3], swap: R::Mask) -> Basis<R> {
        let order = |v: [R; 3]| {
            [
                R::select(swap, v[1], v[0]),
                R::select(swap, v[0], v[1]),
                v[2],
            ]
        };
        let ([x0, x1, x2], [y0, y1, y2]) = (order(x), order(y));
        let (dx01, dy01) = (x0 - x1, y0 - y1);
        let (dx20, dy20) = (x2 - x0, y2 - y0);
        let ooa = R::splat(1.0) / (dx01 * dy20 - dy01 * dx20);
        let half = R::splat(0.5);
        Basis {
            dy20_ooa: dy20 * ooa,
            dy01_ooa: dy01 * ooa,
            dx01_ooa: dx01 * ooa,
            dx20_ooa: dx20 * ooa,
            x0c: x0 - half,
            y0c: y0 - half,
            swap,
        }
    }

    /// Its numbers other than the order, for lanes kept in memory between stages
    /// ([`Basis::from_values`] takes them back).
    #[inline(always)]
    pub fn values(&self) -> [R; 6] {
        [
            self.dy20_ooa,
            self.dy01_ooa,
            self.dx01_ooa,
            self.dx20_ooa,
            self.x0c,
            self.y0c,
        ]
    }

    /// The basis of [`Basis::values`] `v` and order `swap`.
    #[inline(always)]
    pub fn from_values(v: [R; 6], swap: R::Mask) -> Basis<R> {
        let [dy20_ooa, dy01_ooa, dx01_ooa, dx20_ooa, x0c, y0c] = v;
        Basis {
            dy20_ooa,
            dy01_ooa,
            dx01_ooa,
            dx20_ooa,
            x0c,
            y0c,
            swap,
        }
    }

    /// The plane `[dadx, dady, a0]` of the values `a` at the three vertices (in
    /// their original order).
    #[inline(always)]
    pub fn plane(&self, a: [R; 3]) -> [R; 3] {
        let a0 = R::select(self.swap, a[1], a[0]);
        let a1 = R::select(self.swap, a[0], a[1]);
        let (da01, da20) = (a0 - a1, a[2] - a0);
        let dadx = da01 * self.dy20_ooa - da20 * self.dy01_ooa;
        let dady = da20 * self.dx01_ooa - da01 * self.dx20_ooa;
        [dadx, dady, a0 - (dadx * self.x0c + dady * self.y0c)]
    }
}

impl Basis<f32> {
    /// The same basis on every lane of `R`.
    #[inline(always)]
    pub fn splat<R: crate::lanes::Real>(&self) -> Basis<R> {
        let (one, zero) = (R::splat(1.0), R::splat(0.0));
        Basis {
            dy20_ooa: R::splat(self.dy20_ooa),
            dy01_ooa: R::splat(self.dy01_ooa),
            dx01_ooa: R::splat(self.dx01_ooa),
            dx20_ooa: R::splat(self.dx20_ooa),
            x0c: R::splat(self.x0c),
            y0c: R::splat(self.y0c),
            swap: if self.swap {
                one.gt(zero)
            } else {
                zero.gt(one)
            },
        }
    }
}

impl std::fmt::Debug for Basis<f32> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Basis")
            .field("dy20_ooa", &self.dy20_ooa)
            .field("dy01_ooa", &self.dy01_ooa)
            .field("dx01_ooa", &self.dx01_ooa)
            .field("dx20_ooa", &self.dx20_ooa)
            .field("x0c", &self.x0c)
            .field("y0c", &self.y0c)
            .field("swap", &self.swap)
            .finish()
    }
}

/// The plane of a varying, perspective-correct as llvmpipe sets it up: the plane of
/// its values `a` at the three vertices (original order) times their 1/w `inv_w`
/// (lp_state_setup.c's `apply_perspective_corr`, then [`Basis::plane`]).
#[inline(always)]
pub fn varying_plane<R: crate::lanes::Real>(basis: &Basis<R>, inv_w: [R; 3], a: [R; 3]) -> [R; 3] {
    basis.plane([a[0] * inv_w[0], a[1] * inv_w[1], a[2] * inv_w[2]])
}

/// What the varyings' planes are multiplied by at a pixel (lp_bld_interp.c): the
/// reciprocal of the 1/w plane `w_plane` ([`Basis::plane`] of the corners' 1/w) at
/// column `x`, llvmpipe row `y`.
#[inline(always)]
pub fn pixel_w<R: crate::lanes::Real>(w_plane: [R; 3], x: R, y: R) -> R {
    R::splat(1.0) / plane_depth(w_plane, x, y)
}

/// A varying's value at a pixel: its plane ([`varying_plane`]) at column `x`,
/// llvmpipe row `y`, times that pixel's [`pixel_w`] `w`.
#[inline(always)]
pub fn varying_at<R: crate::lanes::Real>(p: [R; 3], x: R, y: R, w: R) -> R {
    plane_depth(p, x, y) * w
}

/// A triangle's varyings as llvmpipe interpolates them, for one pixel at a time:
/// the 1/w plane and the planes of `n` consecutive varyings.
#[derive(Clone, Copy, Debug)]
pub struct Varyings {
    w: [f32; 3],
    planes: [[f32; 3]; MAX_PLANES],
    from: usize,
    n: usize,
}

/// The most varyings a [`Varyings`] holds (a vertex's, see `clip::MAX_VARYINGS`).
pub const MAX_PLANES: usize = 16;

impl Varyings {
    /// The planes of varyings `from..from + n` (at most [`MAX_PLANES`]) of the
    /// three corners `vary` (original order) of triangle `s`.
    #[inline(always)]
    pub fn new(s: &Setup, vary: &[&[f32]; 3], from: usize, n: usize) -> Varyings {
        let inv_w = s.original_inv_w();
        let n = n.min(MAX_PLANES);
        let mut planes = [[0.0; 3]; MAX_PLANES];
        for (i, p) in planes.iter_mut().enumerate().take(n) {
            let at = |v: &[f32]| v.get(from + i).copied().unwrap_or(0.0);
            *p = varying_plane(&s.basis, inv_w, [at(vary[0]), at(vary[1]), at(vary[2])]);
        }
        Varyings {
            w: s.basis.plane(inv_w),
            planes,
            from,
            n,
        }
    }

    /// The plane of 1/w.
    #[inline(always)]
    pub fn w_plane(&self) -> [f32; 3] {
        self.w
    }

    /// The varyings' planes, the first for varying [`Varyings::from`].
    #[inline(always)]
    pub fn planes(&self) -> &[[f32; 3]] {
        &self.planes[..self.n]
    }

    /// The first varying it holds.
    #[inline(always)]
    pub fn from(&self) -> usize {
        self.from
    }

    /// The varyings at the pixel of column `x`, GL row `j` of a frame whose top GL
    /// row is `top`, into `out[from..from + n]` (`out` laid out as a vertex's
    /// varyings).
    #[inline(always)]
    pub fn at(&self, x: u32, j: u32, top: i32, out: &mut [f32]) {
        let (x, y) = plane_xy(x, j, top);
        let w = pixel_w(self.w, x, y);
        let out = out.iter_mut().skip(self.from);
        for (o, p) in out.zip(&self.planes[..self.n]) {
            *o = varying_at(*p, x, y, w);
        }
    }
}

/// The plane `[dzdx, dzdy, a0]` at column `x`, llvmpipe row `y`:
/// `fma(dzdy, y, fma(dzdx, x, a0))`, on any lanes.
#[inline(always)]
pub fn plane_depth<R: crate::lanes::Real>(p: [R; 3], x: R, y: R) -> R {
    p[1].mul_add(y, p[0].mul_add(x, p[2]))
}

/// A triangle ready for scanning: snapped, counter-clockwise (positive area).
#[derive(Clone, Copy, Debug)]
pub struct Setup {
    /// Snapped positions (1/256 pixel).
    pub fx: [i32; 3],
    pub fy: [i32; 3],
    /// Twice the signed area in fixed-point units squared (> 0).
    pub area2: i64,
    /// The depth plane (from the float positions, not the snapped ones).
    pub depth: DepthPlane,
    pub inv_w: [f32; 3],
    /// The original vertex each corner came from (0..3), as corners 1 and 2 are
    /// swapped to make the triangle counter-clockwise.
    pub order: [u8; 3],
    /// What the planes of its varyings share (from the float positions, as the
    /// depth plane's).
    pub basis: Basis<f32>,
}

impl Setup {
    /// The corners' 1/w in the original vertex order.
    #[inline(always)]
    pub fn original_inv_w(&self) -> [f32; 3] {
        let mut w = [0.0; 3];
        for k in 0..3 {
            w[self.order[k] as usize] = self.inv_w[k];
        }
        w
    }
}

/// The window-space orientation of a triangle: `Some(true)` counter-clockwise (front
/// facing with GL's default glFrontFace), `Some(false)` clockwise, `None` zero area
/// after snapping.
#[inline]
pub fn facing(v: &[WindowVertex; 3]) -> Option<bool> {
    let area = signed_area2(&v.map(|v| v.fx), &v.map(|v| v.fy));
    match area.cmp(&0) {
        std::cmp::Ordering::Greater => Some(true),
        std::cmp::Ordering::Less => Some(false),
        std::cmp::Ordering::Equal => None,
    }
}

#[inline]
fn signed_area2(x: &[i64; 3], y: &[i64; 3]) -> i64 {
    (x[1] - x[0]) * (y[2] - y[0]) - (x[2] - x[0]) * (y[1] - y[0])
}

/// Snaps and orients a triangle of a frame `height` rows high; `None` when its
/// snapped area is zero.
#[inline]
pub fn setup(v: &[WindowVertex; 3], height: u32) -> Option<Setup> {
    let fx = v.map(|v| v.fx);
    let fy = v.map(|v| v.fy);
    let mut inv_w = v.map(|v| v.inv_w);
    let mut order = [0, 1, 2];
    let mut area2 = signed_area2(&fx, &fy);
    if area2 == 0 {
        return None;
    }
    // window coordinates are bounded by the guard band (see `clip`), far inside i32
    let narrow = |c: i64| i32::try_from(c).ok();
    let mut fx = [narrow(fx[0])?, narrow(fx[1])?, narrow(fx[2])?];
    let mut fy = [narrow(fy[0])?, narrow(fy[1])?, narrow(fy[2])?];
    let basis = Basis::new(v.map(|v| v.x), v.map(|v| v.y), area2 < 0);
    let depth = DepthPlane::from_basis(&basis, v.map(|v| v.z), height as i32 - 1);
    if area2 < 0 {
        fx.swap(1, 2);
        fy.swap(1, 2);
        inv_w.swap(1, 2);
        order.swap(1, 2);
        area2 = -area2;
    }
    Some(Setup {
        fx,
        fy,
        area2,
        depth,
        inv_w,
        order,
        basis,
    })
}

/// An edge function `E(p) = (b - a) x (p - a)`, positive inside a counter-clockwise
/// triangle, with the fill-rule bias folded in: `value + bias > 0` means covered.
#[derive(Clone, Copy, Debug)]
struct Edge {
    /// Value at the first pixel center of the current row.
    row: i64,
    /// Change per pixel step in x and in y.
    step_x: i64,
    step_y: i64,
    /// 0 for an inclusive (left or bottom) edge, -1 otherwise, so that `E + bias >= 0`
    /// is the coverage test.
    bias: i64,
}

impl Edge {
    fn new(ax: i64, ay: i64, bx: i64, by: i64, px: i64, py: i64) -> Edge {
        let dx = bx - ax;
        let dy = by - ay;
        // inside a CCW triangle (y up) a left edge runs downwards, a bottom edge runs +x
        let inclusive = dy < 0 || (dy == 0 && dx > 0);
        Edge {
            row: dx * (py - ay) - dy * (px - ax),
            step_x: -dy * ONE,
            step_y: dx * ONE,
            bias: if inclusive { 0 } else { -1 },
        }
    }
}

/// A covered pixel handed to the fragment stage.
#[derive(Clone, Copy, Debug)]
pub struct Fragment {
    /// Pixel column and row, row 0 at the bottom (GL window coordinates).
    pub x: u32,
    pub y: u32,
    /// Quantized depth.
    pub depth: u32,
}

/// The rows `[y0, y1)` of an image `height` rows high whose pixel centers the
/// triangle's bounding box may cover; `None` when there is none.
#[inline]
pub fn row_span(s: &Setup, height: u32) -> Option<(u32, u32)> {
    let (y0, y1) = centers(s.fy, 0, height as i64);
    (y0 < y1).then_some((y0 as u32, y1 as u32))
}

/// True when the triangle's bounding box holds a pixel center of the `width`-wide
/// image in x (tiny triangles between centers cover nothing and are dropped early).
#[inline]
pub fn spans_a_column(s: &Setup, width: u32) -> bool {
    let (x0, x1) = centers(s.fx, 0, width as i64);
    x0 < x1
}

/// The pixels `[first, end)` whose centers lie between the least and the greatest
/// of three fixed-point coordinates `c` (one axis of a triangle's box), clipped to
/// `[lo, hi)`; empty when `first >= end`.
#[inline(always)]
pub(crate) fn centers(c: [i32; 3], lo: i64, hi: i64) -> (i64, i64) {
    let (min, max) = (c[0].min(c[1]).min(c[2]), c[0].max(c[1]).max(c[2]));
    let first = first_center(min as i64).max(lo);
    (first, (last_center(max as i64) + 1).min(hi))
}

/// The first pixel whose center is at or after the fixed-point coordinate `m`.
#[inline]
fn first_center(m: i64) -> i64 {
    (m - ONE / 2 + ONE - 1).div_euclid(ONE)
}

/// The last pixel whose center is at or before `m`.
#[inline]
fn last_center(m: i64) -> i64 {
    (m - ONE / 2).div_euclid(ONE)
}

/// Scans the covered pixels of `s` inside the rectangle `[x0, x1) x [y0, y1)` (GL
/// window pixels) and calls `frag` for each, in rows bottom to top, left to right.
/// The depth test is the caller's (it owns the buffer).
pub fn scan(s: &Setup, rect: [u32; 4], frag: impl FnMut(&Fragment)) {
    scan_tested(s, rect, |_, _, _| true, frag)
}

/// Bounding boxes at most this many pixels wide are tested pixel by pixel, without
/// computing each row's covered run first, and runs this short have their pixels
/// tested as a bitmask (at most 64).
const NARROW_BOX: i64 = 12;

/// [`scan`] with an early test: `test(x, y, depth)` runs for every covered pixel
/// (the caller's depth test) and only the pixels it passes go to `frag`.
pub fn scan_tested(
    s: &Setup,
    rect: [u32; 4],
    mut test: impl FnMut(u32, u32, u32) -> bool,
    mut frag: impl FnMut(&Fragment),
) {
    scan_runs(s, rect, |run| scan_run(s, run, &mut test, &mut frag));
}

/// The pixels of one row that may be covered, `[lo, hi)` on row `y`, with the
/// three edge functions there: each pixel is still tested against them.
#[derive(Clone, Copy, Debug)]
pub struct Run {
    pub y: u32,
    pub lo: u32,
    pub hi: u32,
    /// The edge functions at pixel `lo`'s center (edge k is opposite vertex k).
    pub e: [i64; 3],
    /// Their change per pixel in x.
    pub step_x: [i64; 3],
    /// The fill rule: pixel covered where `e + bias >= 0` for all three.
    pub bias: [i64; 3],
}

impl Run {
    /// Edge `k` at pixel `x` of the row (any `x`, inside the run or not).
    #[inline(always)]
    pub fn edge_at(&self, k: usize, x: i64) -> i64 {
        self.e[k] + (x - self.lo as i64) * self.step_x[k]
    }

    /// How a SIMD row takes the edge values of pixels `from` to `to`: `Some(false)`
    /// in i32 (below 2^31), `Some(true)` exactly in f64 (below 2^52, so every sum
    /// of them is exact), `None` not at all. The edges are linear along the row:
    /// both ends in range means every pixel between is.
    #[inline(always)]
    pub fn wide_edges(&self, from: i64, to: i64) -> Option<bool> {
        let within = |bound: i64| {
            (0..3).all(|k| [from, to].iter().all(|&x| self.edge_at(k, x).abs() < bound))
        };
        if within(1 << 31) {
            Some(false)
        } else if within(1 << 52) {
            Some(true)
        } else {
            None
        }
    }
}

/// The quantized depth of the pixel of column `x`, GL row `j` ([`DepthPlane::at`]).
#[inline(always)]
pub fn pixel_depth(s: &Setup, x: u32, j: u32) -> u32 {
    quantize_depth(s.depth.at(x, j))
}

/// The covered pixels of one run through the depth test `test` and, where it
/// passes, to `frag` ([`scan_tested`] for one row).
#[inline(always)]
pub fn scan_run(
    s: &Setup,
    run: &Run,
    mut test: impl FnMut(u32, u32, u32) -> bool,
    mut frag: impl FnMut(&Fragment),
) {
    let (bias, step) = (run.bias, run.step_x);
    if run.hi - run.lo <= NARROW_BOX as u32 {
        // Each pixel's test as a bit, without branches (a tiny triangle's coverage
        // is unpredictable), then the covered pixels in order.
        let mut e = [0, 1, 2].map(|k| run.e[k] + bias[k]);
        let mut mask = 0u64;
        for k in 0..run.hi - run.lo {
            let outside = (e[0] | e[1] | e[2]) < 0;
            mask |= ((!outside) as u64) << k;
            for (v, s) in e.iter_mut().zip(&step) {
                *v += s;
            }
        }
        // (the covered-pixel code is written out here and below: one closure for
        // both made the tiny-triangle bench about 17% slower)
        while mask != 0 {
            let k = mask.trailing_zeros();
            mask &= mask - 1;
            let i = run.lo + k;
            let depth = pixel_depth(s, i, run.y);
            if test(i, run.y, depth) {
                frag(&Fragment {
                    x: i,
                    y: run.y,
                    depth,
                });
            }
        }
        return;
    }
    let mut e = run.e;
    for i in run.lo..run.hi {
        if e[0] + bias[0] >= 0 && e[1] + bias[1] >= 0 && e[2] + bias[2] >= 0 {
            let depth = pixel_depth(s, i, run.y);
            if test(i, run.y, depth) {
                frag(&Fragment {
                    x: i,
                    y: run.y,
                    depth,
                });
            }
        }
        for k in 0..3 {
            e[k] += step[k];
        }
    }
}

/// The rows of `s` inside the rectangle `[x0, x1) x [y0, y1)` (GL window pixels),
/// bottom to top, each as the run of pixels its edges may cover (rows without one
/// are skipped).
#[inline(always)]
pub fn scan_runs(s: &Setup, rect: [u32; 4], mut each: impl FnMut(&Run)) {
    let [rx0, ry0, rx1, ry1] = rect;
    // pixel i's center is i * ONE + ONE / 2
    let (x_start, x_end) = centers(s.fx, rx0 as i64, rx1 as i64);
    let (y_start, y_end) = centers(s.fy, ry0 as i64, ry1 as i64);
    if x_start >= x_end || y_start >= y_end {
        return;
    }
    let px = x_start * ONE + ONE / 2;
    let py = y_start * ONE + ONE / 2;
    let (x, y) = (s.fx.map(i64::from), s.fy.map(i64::from));
    // edge k is opposite vertex k: its value is vertex k's screen-space weight
    let mut edges = [
        Edge::new(x[1], y[1], x[2], y[2], px, py),
        Edge::new(x[2], y[2], x[0], y[0], px, py),
        Edge::new(x[0], y[0], x[1], y[1], px, py),
    ];
    for j in y_start..y_end {
        // The pixels of this row inside all three edges form one run [lo, hi): find
        // it from the edge values instead of testing every pixel of the bounding box
        // (each pixel is still tested, so this only skips work).
        let (mut lo, mut hi) = (x_start, x_end);
        // Narrow boxes skip it: testing a few pixels is cheaper than the divisions.
        let narrow = x_end - x_start <= NARROW_BOX;
        for edge in edges.iter().filter(|_| !narrow) {
            // covered where row + k * step_x + bias >= 0, k = i - x_start
            let (v, step) = (edge.row + edge.bias, edge.step_x);
            if step > 0 {
                // k >= ceil(-v / step)
                let k = (-v).div_euclid(step) + ((-v).rem_euclid(step) != 0) as i64;
                lo = lo.max(x_start + k);
            } else if step < 0 {
                // k <= floor(v / -step)
                let k = v.div_euclid(-step);
                hi = hi.min(x_start + k + 1);
            } else if v < 0 {
                hi = lo; // this edge excludes the whole row
            }
        }
        if lo < hi {
            each(&Run {
                y: j as u32,
                lo: lo as u32,
                hi: hi as u32,
                e: edges.map(|e| e.row + (lo - x_start) * e.step_x),
                step_x: edges.map(|e| e.step_x),
                bias: edges.map(|e| e.bias),
            });
        }
        for edge in &mut edges {
            edge.row += edge.step_y;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn wv(x: f32, y: f32) -> WindowVertex {
        WindowVertex::new(x, y, 0.5, 1.0, 32)
    }

    fn covered(tri: [WindowVertex; 3], w: u32, h: u32) -> Vec<(u32, u32)> {
        let mut out = Vec::new();
        if let Some(s) = setup(&tri, 32) {
            scan(&s, [0, 0, w, h], |f| out.push((f.x, f.y)));
        }
        out
    }

    #[test]
    fn pixel_centers_on_left_and_bottom_edges_are_covered() {
        // the square [1, 3] x [1, 3] as two triangles: its edges pass through no center,
        // so shift by half a pixel: [0.5, 2.5]^2 passes exactly through centers
        let a = wv(0.5, 0.5);
        let b = wv(2.5, 0.5);
        let c = wv(2.5, 2.5);
        let d = wv(0.5, 2.5);
        let mut px = covered([a, b, c], 4, 4);
        px.extend(covered([a, c, d], 4, 4));
        px.sort();
        // left column x = 0 (center 0.5) and bottom row y = 0 are in; right x = 2, top y = 2 are out
        assert_eq!(px, vec![(0, 0), (0, 1), (1, 0), (1, 1)]);
    }

    #[test]
    fn clockwise_triangles_cover_the_same_pixels() {
        let ccw = covered([wv(0.3, 0.2), wv(7.7, 1.1), wv(3.0, 6.5)], 8, 8);
        let mut cw = covered([wv(0.3, 0.2), wv(3.0, 6.5), wv(7.7, 1.1)], 8, 8);
        let mut ccw2 = ccw.clone();
        ccw2.sort();
        cw.sort();
        assert_eq!(ccw2, cw);
        assert!(!ccw.is_empty());
    }

    #[test]
    fn zero_area_after_snapping_is_dropped() {
        assert!(setup(&[wv(1.0, 1.0), wv(2.0, 2.0), wv(3.0, 3.0)], 32).is_none());
        assert!(setup(&[wv(1.0, 1.0), wv(1.0001, 1.0), wv(1.0, 1.0001)], 32).is_none());
    }

    #[test]
    fn snapping_rounds_halves_to_even() {
        // regression: 936.5 / 256 px rounded away from zero moved a shared edge of the
        // faceted bench sphere across a pixel center
        assert_eq!(snap(239736.5 / 256.0), 239736);
        assert_eq!(snap(239737.5 / 256.0), 239738);
        assert_eq!(snap(-0.5 / 256.0), 0);
        assert_eq!(snap(1.25), 320);
    }

    #[test]
    fn the_row_runs_match_a_per_pixel_edge_test() {
        // brute force: every pixel center of the rectangle against the three edge
        // functions computed from scratch, with the fill rule
        let mut seed = 0x2545_f491u64;
        let mut next = |scale: f32| {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 40) as f32 / (1u64 << 24) as f32) * scale
        };
        for trial in 0..2000 {
            let snap_half = |v: f32| {
                if trial % 3 == 0 {
                    (v * 2.0).round() / 2.0
                } else {
                    v
                }
            };
            let tri = [0; 3].map(|_| wv(snap_half(next(40.0) - 4.0), snap_half(next(30.0) - 3.0)));
            let Some(s) = setup(&tri, 32) else { continue };
            let mut got = Vec::new();
            scan(&s, [0, 0, 32, 24], |f| got.push((f.x, f.y)));
            let (x, y) = (s.fx.map(i64::from), s.fy.map(i64::from));
            let mut want = Vec::new();
            for j in 0..24i64 {
                for i in 0..32i64 {
                    let (px, py) = (i * ONE + ONE / 2, j * ONE + ONE / 2);
                    let inside = [(1, 2), (2, 0), (0, 1)].iter().all(|&(a, b)| {
                        let (dx, dy) = (x[b] - x[a], y[b] - y[a]);
                        let e = dx * (py - y[a]) - dy * (px - x[a]);
                        let inclusive = dy < 0 || (dy == 0 && dx > 0);
                        e > 0 || (e == 0 && inclusive)
                    });
                    if inside {
                        want.push((i as u32, j as u32));
                    }
                }
            }
            assert_eq!(got, want, "trial {trial}");
        }
    }

    #[test]
    fn varyings_are_the_perspective_correct_values_at_the_pixel_centers() {
        // In f64 from the float positions: screen weights b_k of the pixel center,
        // the value sum(b_k w_k a_k) / sum(b_k w_k). The planes agree to rounding.
        let mut rng = crate::test_rng::XorShift64(7);
        let mut checked = 0;
        for _ in 0..200 {
            let mut p = || 2.0 + 28.0 * rng.unit();
            let (xs, ys) = ([p(), p(), p()], [p(), p(), p()]);
            let inv_w = [0.2 + rng.unit(), 0.2 + rng.unit(), 0.2 + rng.unit()];
            let tri = [0, 1, 2].map(|k| WindowVertex::new(xs[k], ys[k], 0.5, inv_w[k], 32));
            let Some(s) = setup(&tri, 32) else { continue };
            let a = [rng.unit() * 4.0 - 2.0, rng.unit(), 1.0];
            let corners = [0, 1, 2].map(|k| [a[k], 1.0]);
            let vary = [&corners[0][..], &corners[1][..], &corners[2][..]];
            let planes = Varyings::new(&s, &vary, 0, 2);
            // window y up, as `tri`'s
            let (x, y) = (xs.map(|v| v as f64), ys.map(|v| v as f64));
            let area = (x[1] - x[0]) * (y[2] - y[0]) - (x[2] - x[0]) * (y[1] - y[0]);
            scan(&s, [0, 0, 32, 32], |f| {
                let (px, py) = (f.x as f64 + 0.5, f.y as f64 + 0.5);
                let b = [0, 1, 2].map(|k| {
                    let (i, j) = ((k + 1) % 3, (k + 2) % 3);
                    ((x[j] - x[i]) * (py - y[i]) - (y[j] - y[i]) * (px - x[i])) / area
                });
                let den: f64 = (0..3).map(|k| b[k] * inv_w[k] as f64).sum();
                let num: f64 = (0..3).map(|k| b[k] * inv_w[k] as f64 * a[k] as f64).sum();
                let mut v = [0.0; 2];
                planes.at(f.x, f.y, s.depth.top, &mut v);
                assert!(
                    (v[0] as f64 - num / den).abs() < 2e-5,
                    "{} {}",
                    v[0],
                    num / den
                );
                assert!((v[1] - 1.0).abs() < 2e-6, "{}", v[1]);
                checked += 1;
            });
        }
        assert!(checked > 10_000, "{checked}");
    }

    /// The depth of the plane through three points at `c`, in f64 (barycentric).
    fn plane_at(p: [(f64, f64); 3], z: [f32; 3], c: (f64, f64)) -> f64 {
        let cross = |a: (f64, f64), b: (f64, f64), c: (f64, f64)| {
            (b.0 - a.0) * (c.1 - a.1) - (b.1 - a.1) * (c.0 - a.0)
        };
        let area = cross(p[0], p[1], p[2]);
        let w = [
            cross(p[1], p[2], c),
            cross(p[2], p[0], c),
            cross(p[0], p[1], c),
        ];
        (0..3).map(|k| w[k] / area * z[k] as f64).sum()
    }

    #[test]
    fn a_silhouette_fold_keeps_the_face_nearer_on_the_exact_plane() {
        // Regression: with depth from the snapped positions the other face won here.
        // Two triangles share the edge P-Q and both lie to its right (a fold): A's
        // depth falls away from the edge, B's rises, so their planes cross on the
        // exact edge. Pixel (4, 5)'s center is covered by both (the snapped edge
        // passes left of it) but lies just left of the exact edge, where B's plane
        // is the nearer; the planes through the snapped corners cross on the
        // snapped edge instead and put A nearer there. llvmpipe keeps B.
        let h = 16;
        let (p, q) = ((4.507875f32, 0.36f32), (4.497224f32, 7.533f32));
        let v = |(x, y): (f32, f32), z: f32| WindowVertex::new(x, y, z, 1.0, h);
        let a = [v(p, 0.5), v(q, 0.55), v((7.6, 3.3), 0.2)];
        let b = [v(q, 0.55), v(p, 0.5), v((6.9, 5.2), 0.9)];
        let exact = |t: &[WindowVertex; 3]| {
            let pts = t.map(|v| (v.x as f64, v.y as f64));
            plane_at(pts, t.map(|v| v.z), (4.5, h as f64 - 5.5))
        };
        let snapped = |t: &[WindowVertex; 3]| {
            let pts = t.map(|v| (v.fx as f64 / ONE as f64, v.fy as f64 / ONE as f64));
            plane_at(pts, t.map(|v| v.z), (4.5, 5.5))
        };
        assert!(exact(&b) < exact(&a) - 1e-5, "B nearer on the exact planes");
        assert!(
            snapped(&a) < snapped(&b) - 1e-5,
            "A nearer on the snapped ones"
        );
        // drawn in either order with the LESS test, B is kept at the pixel
        for order in [[(&a, 1u8), (&b, 2)], [(&b, 2), (&a, 1)]] {
            let mut depth = vec![DEPTH_CLEAR; 16 * 16];
            let mut face = vec![0u8; 16 * 16];
            for (t, tag) in order {
                let s = setup(t, h).unwrap();
                let test = |x: u32, y: u32, z: u32| {
                    let at = (y * 16 + x) as usize;
                    let pass = z < depth[at];
                    if pass {
                        depth[at] = z;
                        face[at] = tag;
                    }
                    pass
                };
                scan_tested(&s, [0, 0, 16, 16], test, |_| {});
            }
            assert_eq!(face[5 * 16 + 4], 2, "order {:?}", order.map(|o| o.1));
        }
    }

    #[test]
    fn facing_follows_the_winding() {
        assert_eq!(
            facing(&[wv(0.0, 0.0), wv(1.0, 0.0), wv(0.0, 1.0)]),
            Some(true)
        );
        assert_eq!(
            facing(&[wv(0.0, 0.0), wv(0.0, 1.0), wv(1.0, 0.0)]),
            Some(false)
        );
    }
}

//! The SIMD fragment stage: per-pixel Phong shading of batches of up to 256
//! fragments, light by light, 16 lanes a register with AVX-512 or 8 with AVX2,
//! through the same [`crate::lighting::MaterialTerms`] code as the scalar reference
//! ([`crate::lighting::shade_fragment`]), so the bytes are the same (tests say so); and
//! Gouraud's vertex lighting and colors with AVX2 (for `small`'s kernels).
//!
//! Phong fragments are gathered across triangles ([`Fragments`]): their eye-space
//! position and normal are interpolated when they are pushed, in the scalar
//! reference's arithmetic, so a batch is full however small the triangles are.

use crate::lanes::Lanes;
use crate::lighting::{
    shade_lanes, Cosines, Lighting, Material, MaterialTerms, SpecularExponent, Sums,
};
use crate::render::raster::{Run, Setup, Varyings};
use crate::scene::Object;
use glam::Vec3;

/// Eight lanes from `f(0..8)` (the closure is inlined: no indirect calls).
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn lanes_v3(f: impl Fn(usize) -> glam::Vec3) -> crate::lanes::V3<crate::lanes::avx2::F32x8> {
    use crate::lanes::avx2::F32x8;
    let v: [glam::Vec3; 8] = std::array::from_fn(f);
    crate::lanes::V3::new(
        F32x8::load(&std::array::from_fn(|k| v[k].x)),
        F32x8::load(&std::array::from_fn(|k| v[k].y)),
        F32x8::load(&std::array::from_fn(|k| v[k].z)),
    )
}

/// The most Phong fragments shaded together. A batch is shaded light by light,
/// and each light in two passes over its fragments, a register at a time: its
/// attenuation and cosines ([`MaterialTerms::incidence`]: square root,
/// division), then its terms
/// ([`MaterialTerms::add_light`]: division, power), the second pass of light j in
/// the loop of light j + 1's first; the sums wait in the batch between lights.
/// Every register's work in a pass is then
/// independent of the one before, so the core overlaps several registers' chains
/// by itself, with the light's constants in registers. Shading each register
/// through every light in turn needed four registers side by side (the lane type
/// `X2<X2<_>>`, since removed)
/// to hide those chains, and spilled. Measured on the 1080p grid with four point
/// lights, one thread, AVX-512: 26.3 ms a frame that way, 26.3 light by light in
/// one pass, 24.1 in two (and 41 with two registers side by side, which spill).
/// Width 8 (AVX2): 39.5 and 37.2.
pub const BATCH: usize = 256;

/// Room for a batch and one register of fragments past it: a row of pixels is
/// appended a register at a time ([`Fragments::push_triangle`]), and what goes beyond
/// the batch waits for the next.
const SLOTS: usize = BATCH + 16;

/// A SIMD width whose instructions this CPU has been checked to run. Only
/// [`Width::detect`] makes one, so holding one is the proof that the functions
/// compiled for its target features may be called.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Width(Isa);

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
enum Isa {
    /// 8 lanes a register (AVX2).
    Avx2,
    /// 16 lanes a register (AVX-512F, and AVX2 for the paths without a 16-lane form).
    Avx512,
    /// The portable lanes of 8 and 16 (plain arrays): only the tests make them, to
    /// run the Phong batch shader's generic body at both widths on any CPU.
    #[cfg(test)]
    Portable8,
    #[cfg(test)]
    Portable16,
}

impl Width {
    /// The widest SIMD this CPU runs with at most `max_lanes` f32 lanes a register
    /// (`None`: no limit); `None` where that is fewer than AVX2's eight.
    pub fn detect(max_lanes: Option<usize>) -> Option<Width> {
        let max = max_lanes.unwrap_or(usize::MAX);
        #[cfg(target_arch = "x86_64")]
        {
            use crate::lanes::{avx2, avx512};
            if max >= 16 && avx512::available() && avx2::available() {
                return Some(Width(Isa::Avx512));
            }
            if max >= 8 && avx2::available() {
                return Some(Width(Isa::Avx2));
            }
        }
        let _ = max;
        None
    }

    /// True for the AVX-512 width.
    pub fn is_avx512(self) -> bool {
        self.0 == Isa::Avx512
    }

    /// The number of f32 lanes a register.
    pub fn lanes(self) -> usize {
        match self.0 {
            Isa::Avx2 => 8,
            Isa::Avx512 => 16,
            #[cfg(test)]
            Isa::Portable8 => 8,
            #[cfg(test)]
            Isa::Portable16 => 16,
        }
    }

    /// The portable lanes of `lanes` (8 or 16), for the tests.
    #[cfg(test)]
    pub(crate) fn portable(lanes: usize) -> Width {
        match lanes {
            8 => Width(Isa::Portable8),
            16 => Width(Isa::Portable16),
            _ => panic!("portable lanes of 8 or 16, not {lanes}"),
        }
    }

    /// The most fragments a Phong batch holds.
    pub fn batch(self) -> usize {
        BATCH
    }
}

/// Phong fragments of any triangles of one object waiting to be shaded together:
/// where each goes, and its interpolated eye-space position and (not yet normalized)
/// normal, one lane each. All of them are front-lit or all back-lit
/// ([`Fragments::set_back_lit`] flushes when that changes).
pub struct Fragments {
    width: Width,
    len: usize,
    back_lit: bool,
    /// Pixel offsets into the color buffer (in pixels).
    at: [u32; SLOTS],
    pos: [[f32; SLOTS]; 3],
    normal: [[f32; SLOTS]; 3],
    /// While shading: the direction to the viewer, `n.v` and `v.v`
    /// ([`crate::lighting::ViewTerms`]), and the sums between lights.
    view: [[f32; SLOTS]; 3],
    n_dot_v: [f32; SLOTS],
    v_dot_v: [f32; SLOTS],
    primary: [[f32; SLOTS]; 3],
    secondary: [[f32; SLOTS]; 3],
    /// While shading: one light's cosines (`n.L` and the two for its specular
    /// term) and attenuation times spot factor.
    cosines: [[[f32; SLOTS]; 3]; 2],
    k: [[f32; SLOTS]; 2],
    /// What the front and back materials give every batch, worked out at the
    /// first one (every batch of a `Fragments` is of one object and lighting).
    constants: Option<[MaterialConstants; 2]>,
}

/// A material's specular exponent, and the sums before any light
/// ([`MaterialTerms::sums`] in one lane: splatted, the same bits as in every
/// lane). Kept instead of worked out per batch: the exponent takes a call of the
/// C library's `exp2`, and loading the material's colors at the start of a batch
/// stalled it (about 50 ns a batch on the probe, likely a load waiting on the
/// stores to the batch just before).
#[derive(Clone, Copy, Debug)]
struct MaterialConstants {
    exponent: SpecularExponent,
    primary: Vec3,
}

/// The shortest row run [`Fragments::push_triangle`] scans a register at a time
/// (shorter ones go a pixel at a time).
pub const MIN_SIMD_RUN: u32 = 2;

/// What [`Fragments::push_triangle`] needs of a Phong triangle: its setup and its
/// corners' varyings (original order), from which the kernels set up the planes
/// ([`phong_planes`]).
pub struct PhongTriangle<'a> {
    pub setup: &'a Setup,
    pub vary: [&'a [f32]; 3],
}

/// The planes of a Phong triangle's fragments, a lane each: the eye-space position
/// x, y, z and normal x, y, z, then 1/w (lane 7 unused), as `[dadx, dady, a0]`
/// registers: [`crate::render::raster::Varyings`]' arithmetic, seven planes in the
/// operations of one (the 1/w lane is `varying_plane` of 1, which is the plane of
/// 1/w to the bit).
#[inline(always)]
fn phong_planes<L: crate::lanes::Lanes>(setup: &Setup, vary: &[&[f32]; 3]) -> [L; 3] {
    use crate::render::buffers::{NORMAL_EYE, POS_EYE};
    const _: () = assert!(POS_EYE == 0 && NORMAL_EYE == 3);
    // (a function, not a closure: see `GouraudPlanes::channels`)
    #[inline(always)]
    fn corner<L: crate::lanes::Lanes>(v: &[f32]) -> L {
        let mut a = [0.0; 16];
        a[..6].copy_from_slice(&v[..6]);
        a[6] = 1.0;
        L::load_lanes(&a)
    }
    let inv_w = setup.original_inv_w();
    crate::render::raster::varying_plane(
        &setup.basis.splat::<L>(),
        [L::splat(inv_w[0]), L::splat(inv_w[1]), L::splat(inv_w[2])],
        [corner(vary[0]), corner(vary[1]), corner(vary[2])],
    )
}

/// [`phong_planes`] stored, a plane a column, for the fragments taken a pixel at a
/// time ([`Fragments::push_pixels`]).
#[derive(Clone, Copy)]
struct PhongColumns([[f32; 8]; 3]);

impl PhongColumns {
    #[inline(always)]
    fn new<L: crate::lanes::Lanes>(planes: &[L; 3]) -> PhongColumns {
        let mut c = [[0.0; 16]; 3];
        for (c, p) in c.iter_mut().zip(planes) {
            p.store_lanes(c);
        }
        PhongColumns(c.map(|c| [c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]]))
    }

    /// The interpolated position and normal at the pixel of column `x`, GL row
    /// `j`, of a frame whose top GL row is `top` (`raster::Varyings::at`).
    #[inline(always)]
    fn at(&self, x: u32, j: u32, top: i32) -> (Vec3, Vec3) {
        use crate::render::raster::{pixel_w, plane_xy, varying_at};
        let (x, y) = plane_xy(x, j, top);
        let [dx, dy, a0] = &self.0;
        let w = pixel_w([dx[6], dy[6], a0[6]], x, y);
        let v = |i: usize| varying_at([dx[i], dy[i], a0[i]], x, y, w);
        (Vec3::new(v(0), v(1), v(2)), Vec3::new(v(3), v(4), v(5)))
    }
}

/// The band of the frame a triangle's fragments go to ([`Fragments::push_triangle`]):
/// `rows` rows of `width` pixels from GL row `y0` up, depth in GL order (row `y0`
/// first), and color rows in image order (GL row `y0 + rows - 1` first).
pub struct PhongBand<'a> {
    pub depth: &'a mut [u32],
    pub width: usize,
    pub y0: u32,
    pub rows: u32,
}

impl PhongBand<'_> {
    /// The color buffer index (in pixels) of GL row `y`'s x = 0.
    #[inline(always)]
    fn color_row(&self, y: u32) -> usize {
        (self.y0 + self.rows - 1 - y) as usize * self.width
    }
}

/// Whether a register at a time may scan `run`, and how: `Some(false)` with its
/// edge values in i32, `Some(true)` exactly in f64 (where they do not fit in i32 but
/// stay below 2^52: see [`wide_edges_avx512`]), `None` a pixel at a time. It must be
/// at least [`MIN_SIMD_RUN`] long, inside its depth row (`depth_len` long), and with
/// every color index below 2^32.
#[inline(always)]
fn simd_run(run: &Run, depth_len: usize, color_row: usize) -> Option<bool> {
    if run.hi - run.lo < MIN_SIMD_RUN
        || run.hi as usize > depth_len
        || color_row + (run.hi as usize) > u32::MAX as usize
    {
        return None;
    }
    // `run.wide_edges(lo, hi - 1)` (the lanes past the run's end are masked off),
    // written out on the run's own values: through the helper the bunny's frames,
    // a short run each few pixels, were 1 to 3% slower in alternating runs
    let last = (run.hi - 1 - run.lo) as i64;
    let within = |bound: i64| {
        (0..3).all(|k| {
            [run.e[k], run.e[k] + last * run.step_x[k]]
                .iter()
                .all(|v| v.abs() < bound)
        })
    };
    if within(1 << 31) {
        Some(false)
    } else if within(1 << 52) {
        Some(true)
    } else {
        None
    }
}

impl Fragments {
    pub fn new(width: Width) -> Fragments {
        Fragments {
            width,
            len: 0,
            back_lit: false,
            at: [0; SLOTS],
            pos: [[0.0; SLOTS]; 3],
            normal: [[0.0; SLOTS]; 3],
            view: [[0.0; SLOTS]; 3],
            n_dot_v: [0.0; SLOTS],
            v_dot_v: [0.0; SLOTS],
            primary: [[0.0; SLOTS]; 3],
            secondary: [[0.0; SLOTS]; 3],
            cosines: [[[0.0; SLOTS]; 3]; 2],
            k: [[0.0; SLOTS]; 2],
            constants: None,
        }
    }

    /// Adds a fragment for pixel `at` (an index into `color` in pixels, below 2^32);
    /// flushes (shades and writes the batch) when that fills it.
    #[inline]
    pub fn push(
        &mut self,
        at: usize,
        pos: Vec3,
        normal: Vec3,
        object: &Object,
        lighting: &Lighting,
        color: &mut [u8],
    ) {
        let k = self.len;
        self.at[k] = at as u32;
        for (c, (p, n)) in pos
            .to_array()
            .into_iter()
            .zip(normal.to_array())
            .enumerate()
        {
            self.pos[c][k] = p;
            self.normal[c][k] = n;
        }
        self.len = k + 1;
        if self.len >= self.width.batch() {
            self.flush(object, lighting, color);
        }
    }

    /// The fragments of `t` inside `rect` ([`crate::render::raster::scan_runs`]'s, with the
    /// depth test against `band`), a register of pixels at a time where a row's run
    /// is long enough (its edge values in i32, or exactly in f64 where they outgrow
    /// it: [`simd_run`]), else one pixel at a time.
    /// Flushes as batches fill. Returns how many fragments passed.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    pub fn push_triangle(
        &mut self,
        t: &PhongTriangle,
        rect: [u32; 4],
        band: &mut PhongBand,
        object: &Object,
        lighting: &Lighting,
        color: &mut [u8],
    ) -> u64 {
        match self.width.0 {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: `Width(Isa::Avx2)` is only made after detecting AVX2, FMA and
            // POPCNT (`avx2::available`).
            Isa::Avx2 => unsafe {
                push_triangle_avx2(self, t, rect, band, object, lighting, color)
            },
            #[cfg(target_arch = "x86_64")]
            // SAFETY: `Width(Isa::Avx512)` is only made after detecting AVX-512F and
            // what `avx2::available` checks (POPCNT among it).
            Isa::Avx512 => unsafe {
                push_triangle_avx512(self, t, rect, band, object, lighting, color)
            },
            #[cfg(test)]
            // SAFETY: the portable lanes need no CPU feature.
            Isa::Portable8 => unsafe {
                push_triangle_lanes::<crate::lanes::Portable<8>>(
                    self, t, rect, band, object, lighting, color,
                )
            },
            #[cfg(test)]
            // SAFETY: as above.
            Isa::Portable16 => unsafe {
                push_triangle_lanes::<crate::lanes::Portable<16>>(
                    self, t, rect, band, object, lighting, color,
                )
            },
            #[cfg(not(target_arch = "x86_64"))]
            _ => unreachable!("no SIMD width is detected off x86-64"),
        }
    }

    /// The fragments of row run `run` of `t` one pixel at a time
    /// ([`crate::render::raster::scan_run`], with the depth test against `depth_row`, the
    /// row's depth buffer indexed by x); `color_row` is the color buffer index (in
    /// pixels) of the row's x = 0. Returns how many passed.
    #[allow(clippy::too_many_arguments)]
    fn push_pixels(
        &mut self,
        t: &PhongTriangle,
        planes: &PhongColumns,
        run: &Run,
        depth_row: &mut [u32],
        color_row: usize,
        object: &Object,
        lighting: &Lighting,
        color: &mut [u8],
    ) -> u64 {
        let test = |x: u32, _: u32, z: u32| {
            let d = &mut depth_row[x as usize];
            let pass = z < *d;
            if pass {
                *d = z;
            }
            pass
        };
        let mut passed = 0;
        crate::render::raster::scan_run(t.setup, run, test, |f| {
            // interpolated as `fragment_color` does (normalized in the batch)
            let (pos_eye, normal) = planes.at(f.x, f.y, t.setup.depth.top);
            self.push(
                color_row + f.x as usize,
                pos_eye,
                normal,
                object,
                lighting,
                color,
            );
            passed += 1;
        });
        passed
    }

    /// After appending a register of fragments: shades a full batch, and moves what
    /// is past it to the front.
    #[inline(always)]
    fn after_append(&mut self, object: &Object, lighting: &Lighting, color: &mut [u8]) {
        let cap = self.width.batch();
        if self.len >= cap {
            self.shade_first(cap, object, lighting, color);
            // A fixed-size copy of the sixteen slots past the batch, inlined: with
            // `copy_within` the call to the C library's memmove (its AVX-512 version
            // on this machine) made the AVX2 kernel after it about 25% slower.
            fn front<T: Copy>(lane: &mut [T; SLOTS], cap: usize) {
                let tail: [T; 16] = std::array::from_fn(|i| lane[cap + i]);
                lane[..16].copy_from_slice(&tail);
            }
            for lane in self.pos.iter_mut().chain(self.normal.iter_mut()) {
                front(lane, cap);
            }
            front(&mut self.at, cap);
            self.len -= cap;
        }
    }

    /// Makes the following fragments front-lit (`false`) or back-lit, flushing the
    /// waiting ones if that changes.
    #[inline]
    pub fn set_back_lit(
        &mut self,
        back_lit: bool,
        object: &Object,
        lighting: &Lighting,
        color: &mut [u8],
    ) {
        if back_lit != self.back_lit {
            self.flush(object, lighting, color);
            self.back_lit = back_lit;
        }
    }

    /// Shades the waiting fragments and writes their colors, in the order they came
    /// (so of two fragments of one pixel the later stays, as when drawn one by one).
    pub fn flush(&mut self, object: &Object, lighting: &Lighting, color: &mut [u8]) {
        // (never more than a batch waits, so this shades at most one)
        self.after_append(object, lighting, color);
        if self.len > 0 {
            self.shade_first(self.len, object, lighting, color);
            self.len = 0;
        }
    }

    /// Shades the first `n` waiting fragments (`1..=` a batch) and writes them.
    fn shade_first(&mut self, n: usize, object: &Object, lighting: &Lighting, color: &mut [u8]) {
        debug_assert!(n >= 1 && n <= self.width.batch() && n <= self.len);
        match self.width.0 {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: `Width(Isa::Avx2)` is only made after detecting AVX2.
            Isa::Avx2 => unsafe { flush_phong_avx2(self, n, object, lighting, color) },
            #[cfg(target_arch = "x86_64")]
            // SAFETY: `Width(Isa::Avx512)` is only made after detecting AVX-512F.
            Isa::Avx512 => unsafe { flush_phong_avx512(self, n, object, lighting, color) },
            #[cfg(test)]
            Isa::Portable8 => {
                shade_fragments::<crate::lanes::Portable<8>>(self, n, object, lighting, color)
            }
            #[cfg(test)]
            Isa::Portable16 => {
                shade_fragments::<crate::lanes::Portable<16>>(self, n, object, lighting, color)
            }
            #[cfg(not(target_arch = "x86_64"))]
            _ => unreachable!("no SIMD width is detected off x86-64"),
        }
    }
}

/// `to_rgba8` of each lane's `Shade::color` (the sum of primary and secondary
/// clamped, the primary's alpha), RGBA8 in memory order, into the first `L::N`
/// words of `out`: clamped, times 255, rounded to nearest even.
#[inline(always)]
pub(crate) fn shade_rgba8<L: crate::lanes::Lanes>(
    s: &crate::lighting::ShadeLanes<L>,
    out: &mut [u32],
) {
    let c = s.primary.add(s.secondary).clamp01();
    let q = |x: L| (x * L::splat(255.0)).round();
    // alpha is already in [0, 1]
    let a = L::splat((s.alpha * 255.0).round_ties_even());
    L::pack_rgba8(q(c.x), q(c.y), q(c.z), a, out);
}

/// The Phong fragment shader over `L`'s lanes: normalize (the normal and the view
/// vector from one division, [`crate::lighting::unit_normal_and_view`]), negate for
/// back-lit, the lighting equation, clamp and quantize, as `fragment_color`
/// ([`crate::lighting::shade_fragment`]) and `to_rgba8` do one fragment at a time,
/// for the first `n` waiting fragments, light by light ([`BATCH`]; [`MaterialTerms`]
/// gives the same bits as `shade_fragment`). The lanes
/// past `n` in the last register repeat fragment `n - 1` and are not written
/// (nothing waits past `n` unless `n` is a whole number of registers).
#[inline(always)]
fn shade_fragments<L: crate::lanes::Lanes>(
    f: &mut Fragments,
    n: usize,
    object: &Object,
    lighting: &Lighting,
    color: &mut [u8],
) {
    debug_assert!((1..=BATCH).contains(&n) && n <= f.len);
    let end = n.div_ceil(L::N) * L::N;
    for lane in f.pos.iter_mut().chain(f.normal.iter_mut()) {
        let last = lane[n - 1];
        lane[n..end].fill(last);
    }
    let material: &Material = if f.back_lit {
        &object.back_material
    } else {
        &object.material
    };
    let constants = f.constants.get_or_insert_with(|| {
        [&object.material, &object.back_material].map(|m| {
            let exponent = SpecularExponent::new(m.shininess, lighting.specular);
            let p = MaterialTerms::with_exponent(m, lighting, exponent)
                .sums::<f32>()
                .primary;
            MaterialConstants {
                exponent,
                primary: p.to_vec3(),
            }
        })
    })[f.back_lit as usize];
    // The common model gets loops of its own, each light's compiled for its shape
    // ([`by_shape`]); with every model's and light's branches left in the loops,
    // the grid's frames on one thread were 2 to 3% slower in alternating runs.
    let terms = MaterialTerms::with_exponent(material, lighting, constants.exponent);
    let primary = constants.primary;
    match terms.common() {
        Some(common) => shade_lights::<L, true>(f, n, &common, lighting, primary, color),
        None => shade_lights::<L, false>(f, n, &terms, lighting, primary, color),
    }
}

/// Runs `$body` with `$lt`, a [`crate::lighting::LightTerms`], rebuilt with its
/// [`crate::lighting::LightShape`] a constant where it is one of the common
/// shapes, so that each of them gets a copy of `$body` compiled for it alone (the
/// light-kind specialization llvmpipe's JIT does); any other shape runs `$body` as
/// it is, its branches taken at run time. The same shape either way, so the same
/// bits. (A macro: a closure would not be compiled for the caller's target features.)
macro_rules! by_shape {
    ($specialize:expr, $lt:ident, $body:block) => {{
        use crate::lighting::{LightShape, LightTerms};
        match $lt.shape {
            _ if !$specialize => $body,
            LightShape::ATTENUATED => {
                let $lt = LightTerms {
                    shape: LightShape::ATTENUATED,
                    ..$lt
                };
                $body
            }
            LightShape::POSITIONAL => {
                let $lt = LightTerms {
                    shape: LightShape::POSITIONAL,
                    ..$lt
                };
                $body
            }
            LightShape::DIRECTIONAL => {
                let $lt = LightTerms {
                    shape: LightShape::DIRECTIONAL,
                    ..$lt
                };
                $body
            }
            _ => $body,
        }
    }};
}

/// [`shade_fragments`]' passes over the batch (its first `n` fragments, the last
/// register's spare lanes filled), for `terms` and the sums before any light
/// `primary`: with `SPECIALIZE` (for [`MaterialTerms::common`]'s terms) each
/// light's loop is compiled for its shape ([`by_shape`]).
#[inline(always)]
fn shade_lights<L: crate::lanes::Lanes, const SPECIALIZE: bool>(
    f: &mut Fragments,
    n: usize,
    terms: &MaterialTerms,
    lighting: &Lighting,
    primary: Vec3,
    color: &mut [u8],
) {
    use crate::lanes::V3;
    let end = n.div_ceil(L::N) * L::N;
    let lights = &lighting.lights;
    // the secondary sums stay zero without separate specular
    let separate = terms.separate_specular();
    // (functions, not closures, marked to be inlined: a closure or a function left
    // out of line is not compiled for the caller's target features)
    #[inline(always)]
    fn load<L: crate::lanes::Lanes>(v: &[[f32; SLOTS]; 3], i: usize) -> V3<L> {
        V3::new(
            L::load_lanes(&v[0][i..]),
            L::load_lanes(&v[1][i..]),
            L::load_lanes(&v[2][i..]),
        )
    }
    #[inline(always)]
    fn store<L: crate::lanes::Lanes>(v: &mut [[f32; SLOTS]; 3], i: usize, x: V3<L>) {
        x.x.store_lanes(&mut v[0][i..]);
        x.y.store_lanes(&mut v[1][i..]);
        x.z.store_lanes(&mut v[2][i..]);
    }
    #[inline(always)]
    fn sums<L: crate::lanes::Lanes>(f: &Fragments, i: usize, separate: bool) -> Sums<L> {
        Sums {
            primary: load::<L>(&f.primary, i),
            secondary: if separate {
                load::<L>(&f.secondary, i)
            } else {
                V3::splat(glam::Vec3::ZERO)
            },
        }
    }
    // Light j's terms go with light j + 1's incidence in one loop: the divider's
    // work beside the other units' (each light's cosines and attenuation in one
    // of two buffers).
    #[inline(always)]
    fn incidence<L: crate::lanes::Lanes>(
        f: &mut Fragments,
        terms: &MaterialTerms,
        light_terms: &crate::lighting::LightTerms,
        light: &crate::lighting::EyeLight,
        slot: usize,
        i: usize,
    ) {
        let view = crate::lighting::ViewTerms {
            v: load(&f.view, i),
            n_dot_v: L::load_lanes(&f.n_dot_v[i..]),
            v_dot_v: L::load_lanes(&f.v_dot_v[i..]),
        };
        let (pos, normal) = (load::<L>(&f.pos, i), load(&f.normal, i));
        let (c, k) = terms.incidence(light_terms, light, pos, normal, &view);
        store(&mut f.cosines[slot], i, V3::new(c.n_dot_l, c.a, c.b));
        k.store_lanes(&mut f.k[slot][i..]);
    }
    #[inline(always)]
    fn add<L: crate::lanes::Lanes>(
        f: &mut Fragments,
        terms: &MaterialTerms,
        light_terms: &crate::lighting::LightTerms,
        slot: usize,
        i: usize,
        separate: bool,
    ) {
        let k = L::load_lanes(&f.k[slot][i..]);
        if !L::any(L::not(k.eq(L::splat(0.0)))) {
            return;
        }
        let c = load::<L>(&f.cosines[slot], i);
        let c = Cosines {
            n_dot_l: c.x,
            a: c.y,
            b: c.z,
        };
        let s = terms.add_light(light_terms, c, k, sums(f, i, separate));
        store(&mut f.primary, i, s.primary);
        if separate {
            store(&mut f.secondary, i, s.secondary);
        }
    }
    // The normal's and the view vector's normalizations (bound by the divider)
    // go with the first light's incidence.
    #[inline(always)]
    fn first_pass<L: crate::lanes::Lanes>(
        f: &mut Fragments,
        end: usize,
        terms: &MaterialTerms,
        first: Option<(&crate::lighting::EyeLight, &crate::lighting::LightTerms)>,
        local_viewer: bool,
        primary: Vec3,
        separate: bool,
    ) {
        for i in (0..end).step_by(L::N) {
            let (mut normal, view) = crate::lighting::unit_normal_and_view(
                load::<L>(&f.normal, i),
                load::<L>(&f.pos, i),
                local_viewer,
            );
            if f.back_lit {
                normal = normal.neg();
            }
            let view_terms = crate::lighting::ViewTerms::new(normal, view);
            store(&mut f.normal, i, normal);
            store(&mut f.view, i, view);
            view_terms.n_dot_v.store_lanes(&mut f.n_dot_v[i..]);
            view_terms.v_dot_v.store_lanes(&mut f.v_dot_v[i..]);
            store(&mut f.primary, i, V3::<L>::splat(primary));
            if separate {
                store(&mut f.secondary, i, V3::<L>::splat(Vec3::ZERO));
            }
            if let Some((first, first_terms)) = first {
                incidence::<L>(f, terms, first_terms, first, 0, i);
            }
        }
    }
    let local_viewer = lighting.local_viewer;
    match lights.first() {
        Some(first) => {
            let first_terms = terms.light_terms(first);
            by_shape!(SPECIALIZE, first_terms, {
                first_pass::<L>(
                    f,
                    end,
                    terms,
                    Some((first, &first_terms)),
                    local_viewer,
                    primary,
                    separate,
                )
            })
        }
        None => first_pass::<L>(f, end, terms, None, local_viewer, primary, separate),
    }
    for (j, light) in lights.iter().enumerate() {
        let light_terms = terms.light_terms(light);
        match lights.get(j + 1) {
            Some(next) => {
                let next_terms = terms.light_terms(next);
                by_shape!(SPECIALIZE, next_terms, {
                    for i in (0..end).step_by(L::N) {
                        incidence::<L>(f, terms, &next_terms, next, (j + 1) % 2, i);
                        add::<L>(f, terms, &light_terms, j % 2, i, separate);
                    }
                })
            }
            None => {
                for i in (0..end).step_by(L::N) {
                    add::<L>(f, terms, &light_terms, j % 2, i, separate);
                }
            }
        }
    }
    for i in (0..end).step_by(L::N) {
        let mut px = [0u32; 16];
        shade_rgba8(&terms.end(sums::<L>(f, i, separate)), &mut px);
        L::write_pixels(&px, &f.at[i..n.min(i + L::N)], color);
    }
}

/// [`shade_fragments`] with AVX2, eight lanes a register.
///
/// # Safety
/// The CPU must support AVX2 ([`crate::lanes::avx2::available`]; every [`Width`] has it).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn flush_phong_avx2(
    f: &mut Fragments,
    n: usize,
    object: &Object,
    lighting: &Lighting,
    color: &mut [u8],
) {
    shade_fragments::<crate::lanes::avx2::F32x8>(f, n, object, lighting, color)
}

/// [`shade_fragments`] with AVX-512, sixteen lanes a register.
///
/// # Safety
/// The CPU must support AVX-512F ([`crate::lanes::avx512::available`]).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn flush_phong_avx512(
    f: &mut Fragments,
    n: usize,
    object: &Object,
    lighting: &Lighting,
    color: &mut [u8],
) {
    shade_fragments::<crate::lanes::avx512::F32x16>(f, n, object, lighting, color)
}

/// The coverage of sixteen pixels whose edge values are
/// `e0 + lane * step` (edge k at the first pixel `e0[k]`, below 2^52 at every
/// pixel), for the rows of triangles too big for i32 edge values: exactly in f64
/// (every product and sum is an integer below 2^53), then converted to f32.
/// Covered is `e >= -bias` (0 or 1) tested on the converted values: the conversion
/// keeps every value's sign and the small integers exact, so the answer is the integer
/// test's. `valid` masks the lanes inside the run. Out of line: the kernels' hot
/// loop keeps its registers for the common runs, whose values fit in i32 (inlined,
/// this path's constants made the bunny's frames 13% slower).
///
/// # Safety
/// The CPU must support AVX-512F.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
#[inline(never)]
pub(crate) unsafe fn wide_edges_avx512(
    e0: [i64; 3],
    step: [i64; 3],
    bias: [i64; 3],
    valid: std::arch::x86_64::__mmask16,
) -> std::arch::x86_64::__mmask16 {
    use std::arch::x86_64::*;
    let low = _mm512_setr_pd(0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0);
    let high = _mm512_setr_pd(8.0, 9.0, 10.0, 11.0, 12.0, 13.0, 14.0, 15.0);
    let mut covered = valid;
    for k in 0..3 {
        let (start, step) = (_mm512_set1_pd(e0[k] as f64), _mm512_set1_pd(step[k] as f64));
        let lo = _mm512_cvtpd_ps(_mm512_fmadd_pd(low, step, start));
        let hi = _mm512_cvtpd_ps(_mm512_fmadd_pd(high, step, start));
        let e = _mm512_castpd_ps(_mm512_insertf64x4::<1>(
            _mm512_castps_pd(_mm512_castps256_ps512(lo)),
            _mm256_castps_pd(hi),
        ));
        let least = _mm512_set1_ps(-bias[k] as f32);
        covered &= _mm512_cmp_ps_mask::<_CMP_GE_OQ>(e, least);
    }
    covered
}

/// [`wide_edges_avx512`] for the runs whose edge values fit in i32: the values
/// `e0 + lane * step` (`lane_step`: `lane * step` per edge) in wrapping i32
/// arithmetic, which is exact wherever a value fits, covered where `e >= least`
/// (`-bias`), within `valid`.
///
/// # Safety
/// The CPU must support AVX-512F.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
pub(crate) unsafe fn narrow_edges_avx512(
    e0: [i64; 3],
    lane_step: &[std::arch::x86_64::__m512i; 3],
    least: &[std::arch::x86_64::__m512i; 3],
    valid: std::arch::x86_64::__mmask16,
) -> std::arch::x86_64::__mmask16 {
    use std::arch::x86_64::*;
    let e: [__m512i; 3] =
        std::array::from_fn(|k| _mm512_add_epi32(_mm512_set1_epi32(e0[k] as i32), lane_step[k]));
    valid
        & _mm512_cmpge_epi32_mask(e[0], least[0])
        & _mm512_cmpge_epi32_mask(e[1], least[1])
        & _mm512_cmpge_epi32_mask(e[2], least[2])
}

/// [`wide_edges_avx512`] in eight lanes (`valid` and the coverage as all-ones
/// lanes).
///
/// # Safety
/// The CPU must support AVX2 and FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
#[inline(never)]
unsafe fn wide_edges_avx2(
    e0: [i64; 3],
    step: [i64; 3],
    bias: [i64; 3],
    valid: std::arch::x86_64::__m256i,
) -> std::arch::x86_64::__m256i {
    use std::arch::x86_64::*;
    let low = _mm256_setr_pd(0.0, 1.0, 2.0, 3.0);
    let high = _mm256_setr_pd(4.0, 5.0, 6.0, 7.0);
    let mut covered = _mm256_castsi256_ps(valid);
    for k in 0..3 {
        let (start, step) = (_mm256_set1_pd(e0[k] as f64), _mm256_set1_pd(step[k] as f64));
        let lo = _mm256_cvtpd_ps(_mm256_fmadd_pd(low, step, start));
        let hi = _mm256_cvtpd_ps(_mm256_fmadd_pd(high, step, start));
        let e = _mm256_set_m128(hi, lo);
        let least = _mm256_set1_ps(-bias[k] as f32);
        covered = _mm256_and_ps(covered, _mm256_cmp_ps::<_CMP_GE_OQ>(e, least));
    }
    _mm256_castps_si256(covered)
}

/// What [`push_triangle_lanes`] needs of a register beyond [`Lanes`]: i32 lanes for
/// the edge and depth tests, a mask of lanes, and packing the passing lanes to the
/// front of a store. AVX2's eight lanes, AVX-512's sixteen and the portable lanes
/// (on every target; the tests run the kernel over them at both widths) implement
/// it. As for [`Lanes`], only reach the intrinsic types' methods from functions
/// compiled for their features after the CPU was checked.
pub(crate) trait RowLanes: Lanes {
    /// i32 lanes.
    type I: Copy;
    /// Which lanes.
    type M: Copy;
    /// What [`RowLanes::store_packed`] permutes the lanes by.
    type Pack: Copy;
    /// Lanes `0, 1, ..., N - 1`.
    fn lane_ids() -> Self::I;
    fn splat_i(v: i32) -> Self::I;
    /// `a + b` lane by lane, wrapping.
    fn add_i(a: Self::I, b: Self::I) -> Self::I;
    /// `a * b` lane by lane, wrapping.
    fn mul_i(a: Self::I, b: Self::I) -> Self::I;
    /// The first `min(n, N)` lanes.
    fn first(n: usize) -> Self::M;
    /// Lanes `from..min(to, N)`.
    fn between(from: usize, to: usize) -> Self::M;
    /// An edge's bias in the form [`RowLanes::narrow_edges`] compares with.
    fn threshold(bias: i64) -> Self::I;
    /// The coverage of the lanes whose edge values are `e0 + lane_step` (edge `k`:
    /// `lane_step[k]` is `lane * step`) in wrapping i32 arithmetic, which is exact
    /// wherever a value fits: covered where `e + bias >= 0` for every edge
    /// (`threshold` from [`RowLanes::threshold`]), within `valid`.
    fn narrow_edges(
        e0: [i64; 3],
        lane_step: &[Self::I; 3],
        threshold: &[Self::I; 3],
        valid: Self::M,
    ) -> Self::M;
    /// [`RowLanes::narrow_edges`] exactly in f64, for values up to 2^52 (see
    /// [`wide_edges_avx512`]).
    fn wide_edges(e0: [i64; 3], step: [i64; 3], bias: [i64; 3], valid: Self::M) -> Self::M;
    fn none(m: Self::M) -> bool;
    fn count(m: Self::M) -> usize;
    /// `raster::pixel_depth` quantized and stored plus `DEPTH_BASE`
    /// (`raster::quantize_depth`) at the lanes' pixels from column `x` of GL row `j`.
    fn depth(s: &Setup, x: i64, j: i64) -> Self::I;
    /// The depth test (LESS, unsigned) of `depth` against the lanes of `covered`
    /// at `at`, and the write where it passes; returns which passed.
    ///
    /// # Safety
    /// `at` points to `N` u32s of which the lanes of `covered` may be read and
    /// written; the others are not accessed.
    unsafe fn depth_test(at: *mut u32, covered: Self::M, depth: Self::I) -> Self::M;
    /// The i32 lanes as f32 (exact below 2^24).
    fn to_f32(v: Self::I) -> Self;
    /// The lanes of `m` of `words[..N]` into `dst` (the others are not accessed).
    ///
    /// # Safety
    /// The lanes of `m` of `dst[..N]` are writable.
    unsafe fn store_masked(dst: *mut u32, m: Self::M, words: &[u32; 16]);
    /// The permutation that puts the lanes of `m` first, in order.
    fn pack(m: Self::M) -> Self::Pack;
    /// `v`'s lanes permuted by `p` into `dst[..N]` (the lanes past the packed ones
    /// repeat some lane).
    ///
    /// # Safety
    /// `dst` points to `N` writable floats.
    unsafe fn store_packed(v: Self, p: Self::Pack, dst: *mut f32);
    /// `first + lane` of the lanes permuted by `p` into `dst[..N]`.
    ///
    /// # Safety
    /// `dst` points to `N` writable u32s.
    unsafe fn store_pixels(first: i32, p: Self::Pack, dst: *mut u32);
}

/// [`Fragments::push_triangle`], a register of `L` at a time: coverage, depth and
/// the depth test as [`crate::render::raster::scan_run`] computes them (the same
/// IEEE operations lane by lane; edge values in i32, or in f64 for big triangles,
/// as [`simd_run`] says), the position and normal from their planes as
/// [`PhongColumns::at`], and the passing lanes packed onto the batch in pixel
/// order. The triangle's constants are set up once for all its rows. One body for
/// every width: [`push_triangle_avx2`], [`push_triangle_avx512`] and the portable
/// lanes.
///
/// # Safety
/// `L`'s methods must be runnable here: the caller is compiled for its target
/// features and the CPU has them (nothing for the portable lanes).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
unsafe fn push_triangle_lanes<L: RowLanes>(
    f: &mut Fragments,
    t: &PhongTriangle,
    rect: [u32; 4],
    band: &mut PhongBand,
    object: &Object,
    lighting: &Lighting,
    color: &mut [u8],
) -> u64 {
    let s = t.setup;
    let lanes = phong_planes::<L>(s, &t.vary);
    let columns = PhongColumns::new(&lanes);
    // the planes' coefficients by component, each plane's on every lane (loops,
    // not closures: a closure left out of line is not compiled for the caller's
    // target features)
    let mut planes = [[L::splat(0.0); 3]; 7];
    for (i, p) in planes.iter_mut().enumerate() {
        for (c, p) in p.iter_mut().enumerate() {
            *p = L::splat(columns.0[c][i]);
        }
    }
    let pos = [planes[0], planes[1], planes[2]];
    let normal = [planes[3], planes[4], planes[5]];
    let w_plane = planes[6];
    // the edges' bias (as thresholds) and step along a row are the triangle's:
    // from its first run
    type Edges<L> = ([<L as RowLanes>::I; 3], [<L as RowLanes>::I; 3]);
    let mut edges: Option<Edges<L>> = None;
    let mut passed = 0;
    let mut waiting: Option<Waiting<L>> = None;
    crate::render::raster::scan_runs(s, rect, |run| {
        let row = (run.y - band.y0) as usize * band.width;
        let color_row = band.color_row(run.y);
        let depth_row = &mut band.depth[row..row + band.width];
        let Some(wide) = simd_run(run, depth_row.len(), color_row) else {
            // (the waiting register first: the fragments stay in order)
            if let Some(before) = waiting.take() {
                passed += append(f, &before, &pos, &normal, object, lighting, color);
            }
            passed += f.push_pixels(
                t, &columns, run, depth_row, color_row, object, lighting, color,
            );
            return;
        };
        let (threshold, lane_step) = *edges.get_or_insert_with(|| {
            let mut e = ([L::splat_i(0); 3], [L::splat_i(0); 3]);
            for k in 0..3 {
                e.0[k] = L::threshold(run.bias[k]);
                e.1[k] = L::mul_i(L::lane_ids(), L::splat_i(run.step_x[k] as i32));
            }
            e
        });
        let n = (run.hi - run.lo) as usize;
        let mut x0 = 0;
        while x0 < n {
            let valid = L::first(n - x0);
            let e0 = [0, 1, 2].map(|k| run.e[k] + x0 as i64 * run.step_x[k]);
            let covered = if wide {
                L::wide_edges(e0, run.step_x, run.bias, valid)
            } else {
                L::narrow_edges(e0, &lane_step, &threshold, valid)
            };
            if L::none(covered) {
                x0 += L::N;
                continue;
            }
            let x = (run.lo as usize + x0) as i64;
            let depth = L::depth(s, x, run.y as i64);
            // SAFETY (of the pointer): `run.lo + x0 < run.hi <= depth_row.len()`
            // (`simd_run`); lanes past the run are not in `covered`, and are not
            // accessed.
            let at = depth_row.as_mut_ptr().add(run.lo as usize + x0);
            let pass = L::depth_test(at, covered, depth);
            if !L::none(pass) {
                // raster::pixel_w at the lanes' columns (integers, exact in f32)
                let x = L::to_f32(L::add_i(L::splat_i(x as i32), L::lane_ids()));
                let y = L::splat((s.depth.top - run.y as i32) as f32);
                let w = w_plane[1].mul_add(y, w_plane[0].mul_add(x, w_plane[2]));
                let w = L::splat(1.0) / w;
                // The register before this one goes to the batch now, this one at
                // the next: its division's latency is then behind other work
                // instead of in front of its stores (one register's chain filled
                // the scheduler, and the next register waited).
                let ready = Waiting {
                    x,
                    y,
                    w,
                    pass,
                    pixel: (color_row + run.lo as usize + x0) as i32,
                };
                if let Some(before) = waiting.replace(ready) {
                    passed += append(f, &before, &pos, &normal, object, lighting, color);
                }
            }
            x0 += L::N;
        }
    });
    if let Some(last) = waiting {
        passed += append(f, &last, &pos, &normal, object, lighting, color);
    }
    passed
}

/// A register of passing fragments waiting to go to the batch
/// ([`push_triangle_lanes`]): their columns and row as the planes take them, their
/// `pixel_w`, which lanes passed, and the first lane's pixel.
struct Waiting<L: RowLanes> {
    x: L,
    y: L,
    w: L,
    pass: L::M,
    pixel: i32,
}

/// Appends a waiting register's fragments to the batch, packed (the passing
/// lanes' permutation worked out once, then each value through it), and shades the
/// batch if that fills it. Returns how many. (A function inlined into the kernel,
/// intrinsics and all: tests/codegen.rs checks; as a closure the grid's frames
/// were 3% slower.)
///
/// # Safety
/// As [`push_triangle_lanes`]; `f` has room for a register past its length
/// (`SLOTS` is a batch and a register).
#[inline(always)]
unsafe fn append<L: RowLanes>(
    f: &mut Fragments,
    v: &Waiting<L>,
    pos: &[[L; 3]; 3],
    normal: &[[L; 3]; 3],
    object: &Object,
    lighting: &Lighting,
    color: &mut [u8],
) -> u64 {
    // raster::varying_at
    #[inline(always)]
    fn interp<L: RowLanes>(p: &[L; 3], v: &Waiting<L>) -> L {
        p[1].mul_add(v.y, p[0].mul_add(v.x, p[2])) * v.w
    }
    let k = f.len;
    // SAFETY (of the stores): `k < batch <= SLOTS - 16`, so a register fits.
    debug_assert!(k + L::N <= SLOTS);
    let order = L::pack(v.pass);
    for i in 0..3 {
        L::store_packed(interp(&pos[i], v), order, f.pos[i].as_mut_ptr().add(k));
        L::store_packed(
            interp(&normal[i], v),
            order,
            f.normal[i].as_mut_ptr().add(k),
        );
    }
    L::store_pixels(v.pixel, order, f.at.as_mut_ptr().add(k));
    let count = L::count(v.pass);
    f.len = k + count;
    f.after_append(object, lighting, color);
    count as u64
}

/// [`push_triangle_lanes`] with AVX-512F, sixteen pixels at a time.
///
/// # Safety
/// The CPU must support AVX-512F and POPCNT.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,popcnt")]
#[allow(clippy::too_many_arguments)]
unsafe fn push_triangle_avx512(
    f: &mut Fragments,
    t: &PhongTriangle,
    rect: [u32; 4],
    band: &mut PhongBand,
    object: &Object,
    lighting: &Lighting,
    color: &mut [u8],
) -> u64 {
    push_triangle_lanes::<crate::lanes::avx512::F32x16>(f, t, rect, band, object, lighting, color)
}

/// [`push_triangle_lanes`] with AVX2, eight pixels at a time.
///
/// # Safety
/// The CPU must support AVX2, FMA and POPCNT.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma,popcnt")]
#[allow(clippy::too_many_arguments)]
unsafe fn push_triangle_avx2(
    f: &mut Fragments,
    t: &PhongTriangle,
    rect: [u32; 4],
    band: &mut PhongBand,
    object: &Object,
    lighting: &Lighting,
    color: &mut [u8],
) -> u64 {
    push_triangle_lanes::<crate::lanes::avx2::F32x8>(f, t, rect, band, object, lighting, color)
}

#[cfg(target_arch = "x86_64")]
impl RowLanes for crate::lanes::avx512::F32x16 {
    type I = std::arch::x86_64::__m512i;
    type M = std::arch::x86_64::__mmask16;
    type Pack = std::arch::x86_64::__m512i;
    // SAFETY (of every block below): register operations of AVX-512F, which the
    // caller's features include (the trait's contract); POPCNT for `count`.
    #[inline(always)]
    fn lane_ids() -> Self::I {
        use std::arch::x86_64::*;
        unsafe { _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15) }
    }
    #[inline(always)]
    fn splat_i(v: i32) -> Self::I {
        unsafe { std::arch::x86_64::_mm512_set1_epi32(v) }
    }
    #[inline(always)]
    fn add_i(a: Self::I, b: Self::I) -> Self::I {
        unsafe { std::arch::x86_64::_mm512_add_epi32(a, b) }
    }
    #[inline(always)]
    fn mul_i(a: Self::I, b: Self::I) -> Self::I {
        unsafe { std::arch::x86_64::_mm512_mullo_epi32(a, b) }
    }
    #[inline(always)]
    fn first(n: usize) -> Self::M {
        if n >= 16 {
            0xffff
        } else {
            ((1u32 << n) - 1) as u16
        }
    }
    #[inline(always)]
    fn between(from: usize, to: usize) -> Self::M {
        Self::first(to) & !Self::first(from)
    }
    #[inline(always)]
    fn threshold(bias: i64) -> Self::I {
        // covered where e + bias >= 0, that is e >= -bias
        Self::splat_i((-bias) as i32)
    }
    #[inline(always)]
    fn narrow_edges(
        e0: [i64; 3],
        step: &[Self::I; 3],
        least: &[Self::I; 3],
        valid: Self::M,
    ) -> Self::M {
        unsafe { narrow_edges_avx512(e0, step, least, valid) }
    }
    #[inline(always)]
    fn wide_edges(e0: [i64; 3], step: [i64; 3], bias: [i64; 3], valid: Self::M) -> Self::M {
        unsafe { wide_edges_avx512(e0, step, bias, valid) }
    }
    #[inline(always)]
    fn none(m: Self::M) -> bool {
        m == 0
    }
    #[inline(always)]
    fn count(m: Self::M) -> usize {
        m.count_ones() as usize
    }
    #[inline(always)]
    fn depth(s: &Setup, x: i64, j: i64) -> Self::I {
        unsafe { super::depth::quantize_depth_16(super::depth::plane_depth_16(s, x, j)) }
    }
    #[inline(always)]
    unsafe fn depth_test(at: *mut u32, covered: Self::M, depth: Self::I) -> Self::M {
        use std::arch::x86_64::*;
        // (masked lanes are not accessed: the trait's contract)
        let old = _mm512_maskz_loadu_epi32(covered, at.cast());
        let pass = _mm512_mask_cmplt_epu32_mask(covered, depth, old);
        _mm512_mask_storeu_epi32(at.cast(), pass, depth);
        pass
    }
    #[inline(always)]
    fn to_f32(v: Self::I) -> Self {
        unsafe { Self(std::arch::x86_64::_mm512_cvtepi32_ps(v)) }
    }
    #[inline(always)]
    unsafe fn store_masked(dst: *mut u32, m: Self::M, words: &[u32; 16]) {
        use std::arch::x86_64::*;
        _mm512_mask_storeu_epi32(dst.cast(), m, _mm512_loadu_si512(words.as_ptr().cast()))
    }
    #[inline(always)]
    fn pack(m: Self::M) -> Self::Pack {
        // (a compress costs two shuffles, a permutation one: the passing lanes'
        // indices packed to the front once; the lanes past them are lane 0)
        unsafe { std::arch::x86_64::_mm512_maskz_compress_epi32(m, Self::lane_ids()) }
    }
    #[inline(always)]
    unsafe fn store_packed(v: Self, p: Self::Pack, dst: *mut f32) {
        use std::arch::x86_64::*;
        _mm512_storeu_ps(dst, _mm512_permutexvar_ps(p, v.0))
    }
    #[inline(always)]
    unsafe fn store_pixels(first: i32, p: Self::Pack, dst: *mut u32) {
        use std::arch::x86_64::*;
        _mm512_storeu_si512(dst.cast(), _mm512_add_epi32(_mm512_set1_epi32(first), p))
    }
}

/// For AVX2's left-packing: for each 8-bit mask, the indices of its set bits in
/// order (a byte each, low byte first).
#[cfg(target_arch = "x86_64")]
const PACK8: [u64; 256] = {
    let mut table = [0u64; 256];
    let mut m = 0;
    while m < 256 {
        let (mut v, mut at, mut i) = (0u64, 0, 0);
        while i < 8 {
            if m & (1 << i) != 0 {
                v |= (i as u64) << (8 * at);
                at += 1;
            }
            i += 1;
        }
        table[m] = v;
        m += 1;
    }
    table
};

#[cfg(target_arch = "x86_64")]
impl RowLanes for crate::lanes::avx2::F32x8 {
    type I = std::arch::x86_64::__m256i;
    /// All-ones lanes.
    type M = std::arch::x86_64::__m256i;
    type Pack = std::arch::x86_64::__m256i;
    // SAFETY (of every block below): register operations of AVX2 and FMA, which
    // the caller's features include (the trait's contract); POPCNT for `count`.
    #[inline(always)]
    fn lane_ids() -> Self::I {
        unsafe { std::arch::x86_64::_mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7) }
    }
    #[inline(always)]
    fn splat_i(v: i32) -> Self::I {
        unsafe { std::arch::x86_64::_mm256_set1_epi32(v) }
    }
    #[inline(always)]
    fn add_i(a: Self::I, b: Self::I) -> Self::I {
        unsafe { std::arch::x86_64::_mm256_add_epi32(a, b) }
    }
    #[inline(always)]
    fn mul_i(a: Self::I, b: Self::I) -> Self::I {
        unsafe { std::arch::x86_64::_mm256_mullo_epi32(a, b) }
    }
    #[inline(always)]
    fn first(n: usize) -> Self::M {
        use std::arch::x86_64::*;
        unsafe { _mm256_cmpgt_epi32(_mm256_set1_epi32(n.min(8) as i32), Self::lane_ids()) }
    }
    #[inline(always)]
    fn between(from: usize, to: usize) -> Self::M {
        use std::arch::x86_64::*;
        unsafe { _mm256_andnot_si256(Self::first(from), Self::first(to)) }
    }
    #[inline(always)]
    fn threshold(bias: i64) -> Self::I {
        // covered where e + bias >= 0, that is e > -bias - 1 (AVX2 compares
        // greater only)
        Self::splat_i((-bias - 1) as i32)
    }
    #[inline(always)]
    fn narrow_edges(
        e0: [i64; 3],
        step: &[Self::I; 3],
        above: &[Self::I; 3],
        valid: Self::M,
    ) -> Self::M {
        use std::arch::x86_64::*;
        unsafe {
            let e = |k: usize| _mm256_add_epi32(_mm256_set1_epi32(e0[k] as i32), step[k]);
            _mm256_and_si256(
                _mm256_and_si256(valid, _mm256_cmpgt_epi32(e(0), above[0])),
                _mm256_and_si256(
                    _mm256_cmpgt_epi32(e(1), above[1]),
                    _mm256_cmpgt_epi32(e(2), above[2]),
                ),
            )
        }
    }
    #[inline(always)]
    fn wide_edges(e0: [i64; 3], step: [i64; 3], bias: [i64; 3], valid: Self::M) -> Self::M {
        unsafe { wide_edges_avx2(e0, step, bias, valid) }
    }
    #[inline(always)]
    fn none(m: Self::M) -> bool {
        unsafe { std::arch::x86_64::_mm256_testz_si256(m, m) != 0 }
    }
    #[inline(always)]
    fn count(m: Self::M) -> usize {
        use std::arch::x86_64::*;
        unsafe { (_mm256_movemask_ps(_mm256_castsi256_ps(m)) as u32).count_ones() as usize }
    }
    #[inline(always)]
    fn depth(s: &Setup, x: i64, j: i64) -> Self::I {
        unsafe { super::depth::quantize_depth(super::depth::plane_depth_8(s, x, j)) }
    }
    #[inline(always)]
    unsafe fn depth_test(at: *mut u32, covered: Self::M, depth: Self::I) -> Self::M {
        use std::arch::x86_64::*;
        // (masked lanes are not accessed: the trait's contract)
        let old = _mm256_maskload_epi32(at.cast(), covered);
        // unsigned depth < old
        let sign = _mm256_set1_epi32(i32::MIN);
        let less = _mm256_cmpgt_epi32(_mm256_xor_si256(old, sign), _mm256_xor_si256(depth, sign));
        let pass = _mm256_and_si256(covered, less);
        _mm256_maskstore_epi32(at.cast(), pass, depth);
        pass
    }
    #[inline(always)]
    fn to_f32(v: Self::I) -> Self {
        unsafe { Self(std::arch::x86_64::_mm256_cvtepi32_ps(v)) }
    }
    #[inline(always)]
    unsafe fn store_masked(dst: *mut u32, m: Self::M, words: &[u32; 16]) {
        use std::arch::x86_64::*;
        _mm256_maskstore_epi32(dst.cast(), m, _mm256_loadu_si256(words.as_ptr().cast()))
    }
    #[inline(always)]
    fn pack(m: Self::M) -> Self::Pack {
        use std::arch::x86_64::*;
        unsafe {
            let bits = _mm256_movemask_ps(_mm256_castsi256_ps(m)) as usize;
            _mm256_cvtepu8_epi32(_mm_cvtsi64_si128(PACK8[bits] as i64))
        }
    }
    #[inline(always)]
    unsafe fn store_packed(v: Self, p: Self::Pack, dst: *mut f32) {
        use std::arch::x86_64::*;
        _mm256_storeu_ps(dst, _mm256_permutevar8x32_ps(v.0, p))
    }
    #[inline(always)]
    unsafe fn store_pixels(first: i32, p: Self::Pack, dst: *mut u32) {
        use std::arch::x86_64::*;
        let pixel = _mm256_add_epi32(_mm256_set1_epi32(first), Self::lane_ids());
        _mm256_storeu_si256(dst.cast(), _mm256_permutevar8x32_epi32(pixel, p))
    }
}

/// The portable lanes: each lane the scalar reference's operation (edges in
/// wrapping i32 or exact f64, `raster::DepthPlane::at` and `raster::quantize_depth`),
/// so the kernel's lane logic runs, and is tested, at 8 and 16 lanes on any CPU.
impl<const N: usize> RowLanes for crate::lanes::Portable<N> {
    type I = [i32; N];
    type M = [bool; N];
    type Pack = [usize; N];
    #[inline(always)]
    fn lane_ids() -> Self::I {
        std::array::from_fn(|k| k as i32)
    }
    #[inline(always)]
    fn splat_i(v: i32) -> Self::I {
        [v; N]
    }
    #[inline(always)]
    fn add_i(a: Self::I, b: Self::I) -> Self::I {
        std::array::from_fn(|k| a[k].wrapping_add(b[k]))
    }
    #[inline(always)]
    fn mul_i(a: Self::I, b: Self::I) -> Self::I {
        std::array::from_fn(|k| a[k].wrapping_mul(b[k]))
    }
    #[inline(always)]
    fn first(n: usize) -> Self::M {
        std::array::from_fn(|k| k < n)
    }
    #[inline(always)]
    fn between(from: usize, to: usize) -> Self::M {
        std::array::from_fn(|k| from <= k && k < to)
    }
    #[inline(always)]
    fn threshold(bias: i64) -> Self::I {
        [(-bias) as i32; N]
    }
    #[inline(always)]
    fn narrow_edges(
        e0: [i64; 3],
        step: &[Self::I; 3],
        least: &[Self::I; 3],
        valid: Self::M,
    ) -> Self::M {
        std::array::from_fn(|l| {
            valid[l] && (0..3).all(|k| (e0[k] as i32).wrapping_add(step[k][l]) >= least[k][l])
        })
    }
    #[inline(always)]
    fn wide_edges(e0: [i64; 3], step: [i64; 3], bias: [i64; 3], valid: Self::M) -> Self::M {
        // as `wide_edges_avx512`: exact in f64, compared in f32
        std::array::from_fn(|l| {
            valid[l]
                && (0..3).all(|k| {
                    let e = (l as f64).mul_add(step[k] as f64, e0[k] as f64) as f32;
                    e >= -bias[k] as f32
                })
        })
    }
    #[inline(always)]
    fn none(m: Self::M) -> bool {
        !m.contains(&true)
    }
    #[inline(always)]
    fn count(m: Self::M) -> usize {
        m.iter().filter(|&&b| b).count()
    }
    #[inline(always)]
    fn depth(s: &Setup, x: i64, j: i64) -> Self::I {
        use crate::render::raster::quantize_depth;
        std::array::from_fn(|l| quantize_depth(s.depth.at(x as u32 + l as u32, j as u32)) as i32)
    }
    #[inline(always)]
    unsafe fn depth_test(at: *mut u32, covered: Self::M, depth: Self::I) -> Self::M {
        std::array::from_fn(|l| {
            if !covered[l] {
                return false;
            }
            // SAFETY: lane `l` of `at` is one the caller lets us read and write.
            let old = unsafe { at.add(l) };
            let pass = (depth[l] as u32) < unsafe { *old };
            if pass {
                unsafe { *old = depth[l] as u32 };
            }
            pass
        })
    }
    #[inline(always)]
    fn to_f32(v: Self::I) -> Self {
        Self(v.map(|v| v as f32))
    }
    #[inline(always)]
    unsafe fn store_masked(dst: *mut u32, m: Self::M, words: &[u32; 16]) {
        for (l, &m) in m.iter().enumerate() {
            if m {
                // SAFETY: lane `l` is writable (the caller's promise).
                unsafe { *dst.add(l) = words[l] };
            }
        }
    }
    #[inline(always)]
    fn pack(m: Self::M) -> Self::Pack {
        let mut p = [0; N];
        let mut at = 0;
        for (l, &m) in m.iter().enumerate() {
            if m {
                p[at] = l;
                at += 1;
            }
        }
        p
    }
    #[inline(always)]
    unsafe fn store_packed(v: Self, p: Self::Pack, dst: *mut f32) {
        for (k, &l) in p.iter().enumerate() {
            // SAFETY: `dst` holds N floats (the caller's promise).
            unsafe { *dst.add(k) = v.0[l] };
        }
    }
    #[inline(always)]
    unsafe fn store_pixels(first: i32, p: Self::Pack, dst: *mut u32) {
        for (k, &l) in p.iter().enumerate() {
            // SAFETY: `dst` holds N u32s (the caller's promise).
            unsafe { *dst.add(k) = (first + l as i32) as u32 };
        }
    }
}

/// [`crate::lighting::shade`] at eight points as RGBA8: `to_rgba8(shade(..).color())`.
///
/// # Safety
/// The CPU must support AVX2 (every [`Width`] has it).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
pub(crate) unsafe fn shade_8_rgba(
    material: &Material,
    lighting: &Lighting,
    pos: &[glam::Vec3; 8],
    normal: &[glam::Vec3; 8],
) -> [[u8; 4]; 8] {
    use crate::lanes::avx2::F32x8;
    let p = lanes_v3(|k| pos[k]);
    let n = lanes_v3(|k| normal[k]);
    let s = shade_lanes::<F32x8>(material, lighting, p, n);
    let mut out = [0u32; 8];
    shade_rgba8(&s, &mut out);
    out.map(u32::to_ne_bytes)
}

/// A channel as `to_rgba8` quantizes it, in levels: clamped to [0, 1] (NaN to 0),
/// times 255, rounded to nearest even (an integer in [0, 255], for
/// [`crate::lanes::Lanes::pack_rgba8`] or a truncating conversion).
#[inline(always)]
pub(crate) fn to_levels<R: crate::lanes::Real>(x: R) -> R {
    (x.max(R::splat(0.0)).min(R::splat(1.0)) * R::splat(255.0)).round()
}

/// Four channels to RGBA8 in memory order, each as `to_rgba8` quantizes: clamped
/// (NaN to 0), times 255, rounded to nearest even.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
#[inline]
///
/// # Safety
/// the CPU must support AVX2 and FMA (register operations only; no memory is touched).
pub(crate) unsafe fn pack_rgba(
    r: crate::lanes::avx2::F32x8,
    g: crate::lanes::avx2::F32x8,
    b: crate::lanes::avx2::F32x8,
    a: crate::lanes::avx2::F32x8,
) -> std::arch::x86_64::__m256i {
    use std::arch::x86_64::*;
    let q = |x: crate::lanes::avx2::F32x8| _mm256_cvttps_epi32(to_levels(x).0);
    let rg = _mm256_or_si256(q(r), _mm256_slli_epi32::<8>(q(g)));
    let ba = _mm256_or_si256(_mm256_slli_epi32::<16>(q(b)), _mm256_slli_epi32::<24>(q(a)));
    _mm256_or_si256(rg, ba)
}

/// Gouraud's color at eight pixels of a triangle with planes `planes`, at columns
/// `x` and llvmpipe row `y`: RGBA8 in memory order, as
/// `to_rgba8(get_shade(..).color())` of the reference's [`Varyings`].
///
/// # Safety
/// The CPU must support AVX2 (every [`Width`] has it).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
#[inline]
pub unsafe fn gouraud_rgba(
    planes: &GouraudPlanes<crate::lanes::avx2::F32x8>,
    x: crate::lanes::avx2::F32x8,
    y: crate::lanes::avx2::F32x8,
) -> std::arch::x86_64::__m256i {
    let [r, g, b, a] = planes.channels(x, y);
    pack_rgba(r, g, b, a)
}

/// A Gouraud triangle's planes on lanes (one triangle's splatted, or a triangle a
/// lane): 1/w's and its seven colors' (primary RGBA, secondary RGB), as
/// [`Varyings`] holds them.
#[derive(Clone, Copy)]
pub struct GouraudPlanes<R: crate::lanes::Real> {
    pub w: [R; 3],
    pub c: [[R; 3]; 7],
}

impl<R: crate::lanes::Real> GouraudPlanes<R> {
    /// One triangle's planes (its seven colors from [`Varyings::from`]) on every lane.
    #[inline(always)]
    pub fn splat(v: &Varyings) -> GouraudPlanes<R> {
        // (loops, not `array::from_fn` or `map`: their closures can be compiled out
        // of line, without the caller's target features; tests/codegen.rs checks)
        let zero = R::splat(0.0);
        let mut planes = GouraudPlanes {
            w: [zero; 3],
            c: [[zero; 3]; 7],
        };
        for (w, v) in planes.w.iter_mut().zip(v.w_plane()) {
            *w = R::splat(v);
        }
        for (c, p) in planes.c.iter_mut().zip(v.planes()) {
            for (c, p) in c.iter_mut().zip(p) {
                *c = R::splat(*p);
            }
        }
        planes
    }

    /// The color channels at columns `x`, llvmpipe row `y`: each varying as
    /// [`Varyings::at`] gives it, then primary plus secondary clamped as
    /// `Shade::color` does (alpha not clamped; the quantizer clamps everything once
    /// more, as `to_rgba8`).
    #[inline(always)]
    pub fn channels(&self, x: R, y: R) -> [R; 4] {
        use crate::lanes::V3;
        use crate::render::raster::{pixel_w, varying_at};
        let w = pixel_w(self.w, x, y);
        // (a function, not a closure: a closure is compiled on its own, without the
        // caller's target features, and then calls every SIMD operation out of line)
        #[inline(always)]
        fn at<R: crate::lanes::Real>(p: &[[R; 3]; 7], i: usize, x: R, y: R, w: R) -> R {
            varying_at(p[i], x, y, w)
        }
        let c = &self.c;
        let primary = V3::new(at(c, 0, x, y, w), at(c, 1, x, y, w), at(c, 2, x, y, w));
        let alpha = at(c, 3, x, y, w);
        let secondary = V3::new(at(c, 4, x, y, w), at(c, 5, x, y, w), at(c, 6, x, y, w));
        let c = primary.add(secondary).clamp01();
        [c.x, c.y, c.z, alpha]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lighting::{shade_fragment, Light, LightModel, Specular};
    use glam::{Vec3, Vec4};

    /// [`wide_edges_avx512`] on plain values: the coverage bits.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f")]
    ///
    /// # Safety
    /// the CPU must support AVX-512F (checked by the test before the call).
    unsafe fn wide_lanes_16(e0: [i64; 3], step: [i64; 3], bias: [i64; 3], valid: u16) -> u16 {
        wide_edges_avx512(e0, step, bias, valid)
    }

    /// [`wide_edges_avx2`] on plain values: the coverage bits.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    ///
    /// # Safety
    /// the CPU must support AVX2 and FMA (checked by the test before the call).
    unsafe fn wide_lanes_8(e0: [i64; 3], step: [i64; 3], bias: [i64; 3], valid: u8) -> u8 {
        use std::arch::x86_64::*;
        let bit = |l: i32| -(((valid >> l) & 1) as i32);
        let valid = _mm256_setr_epi32(
            bit(0),
            bit(1),
            bit(2),
            bit(3),
            bit(4),
            bit(5),
            bit(6),
            bit(7),
        );
        let covered = wide_edges_avx2(e0, step, bias, valid);
        _mm256_movemask_ps(_mm256_castsi256_ps(covered)) as u8
    }

    /// Which rows the SIMD kernels take and how (a regression test: rows of
    /// triangles over about 180 pixels a side, whose edge values outgrow i32, went
    /// a pixel at a time): i32 values, f64 ones up to 2^52, none past that or for
    /// runs too short or outside the depth row.
    #[test]
    fn simd_run_takes_big_triangles_rows_in_f64() {
        let run = |e: i64, step: i64, lo: u32, hi: u32| Run {
            y: 0,
            lo,
            hi,
            e: [e, 1, 1],
            step_x: [step, 0, 0],
            bias: [0; 3],
        };
        assert_eq!(simd_run(&run(1000, 256, 0, 20), 64, 0), Some(false));
        // a 1000-pixel triangle: edge values about 2^36
        assert_eq!(
            simd_run(&run(1 << 36, -(1 << 18), 0, 20), 64, 0),
            Some(true)
        );
        assert_eq!(
            simd_run(&run(i32::MAX as i64 - 100, 256, 0, 20), 64, 0),
            Some(true)
        );
        assert_eq!(simd_run(&run(1 << 53, 1, 0, 20), 64, 0), None);
        assert_eq!(simd_run(&run(1000, 256, 0, 1), 64, 0), None);
        assert_eq!(simd_run(&run(1000, 256, 0, 65), 64, 0), None);
        assert_eq!(
            simd_run(&run(1000, 256, 0, 20), 64, u32::MAX as usize),
            None
        );
    }

    /// The f64 edge lanes of the rows of big triangles give the integer coverage
    /// test, lane by lane, at both
    /// widths: edge values from the fill rule's 0 and 1 (on either side) to 2^51,
    /// with steps of every sign and size, and every lane mask.
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn wide_edge_lanes_are_the_scalar_ones() {
        if !crate::lanes::avx2::available() {
            return;
        }
        let avx512 = crate::lanes::isa_or_skip(
            crate::lanes::avx512::available(),
            "AVX-512",
            "fast: the 16-lane wide edges",
        );
        let mut rng = crate::test_rng::XorShift64(0x5851_f42d_4c95_7f2d);
        let big = |rng: &mut crate::test_rng::XorShift64| {
            let v = (rng.next() >> (12 + rng.next() % 52)) as i64;
            match rng.next() % 2 {
                0 => -v,
                _ => v,
            }
        };
        let (mut inside, mut outside) = (0, 0);
        for trial in 0..4000 {
            let step: [i64; 3] = std::array::from_fn(|_| match rng.next() % 4 {
                0 => 0,
                1 => (rng.next() % 5) as i64 - 2,
                _ => big(&mut rng) >> 6,
            });
            // the first lane where an edge is near zero a few lanes on (so that
            // the fill rule decides inside the register), or anywhere
            let e0: [i64; 3] = std::array::from_fn(|k| match rng.next() % 3 {
                0 => -step[k] * (rng.next() % 16) as i64 + (rng.next() % 3) as i64 - 1,
                _ => big(&mut rng),
            });
            let bias: [i64; 3] = std::array::from_fn(|_| -((rng.next() % 2) as i64));
            let valid = rng.next() as u16;
            let lanes = |n: usize| {
                (0..n)
                    .filter(move |&l| (0..3).all(|k| (e0[k] + l as i64 * step[k]).abs() < 1 << 52))
            };
            let want = |l: usize| {
                let e: [i64; 3] = std::array::from_fn(|k| e0[k] + l as i64 * step[k]);
                (0..3).all(|k| e[k] + bias[k] >= 0)
            };
            let mut check = |l: usize, covered: bool, valid: bool| {
                let c = want(l);
                assert_eq!(covered, c && valid, "trial {trial} lane {l}");
                if c {
                    inside += 1;
                } else {
                    outside += 1;
                }
            };
            // SAFETY: AVX2 and FMA checked above, AVX-512F where used.
            unsafe {
                if avx512 {
                    let covered = wide_lanes_16(e0, step, bias, valid);
                    for l in lanes(16) {
                        let bit = |m: u16| m >> l & 1 == 1;
                        check(l, bit(covered), bit(valid));
                    }
                }
                let covered = wide_lanes_8(e0, step, bias, valid as u8);
                for l in lanes(8) {
                    let bit = |m: u8| m >> l & 1 == 1;
                    check(l, bit(covered), bit(valid as u8));
                }
            }
        }
        assert!(
            inside > 2000 && outside > 2000,
            "{inside} covered, {outside} not"
        );
    }

    /// [`Fragments::push_triangle`] at every width this CPU runs and at the portable
    /// lanes of 8 and 16 (the same generic body, so its 16-lane logic runs on any
    /// CPU), against the scalar reference of each pixel (`raster::scan_run`, its
    /// depth test, `raster::Varyings::at` and `shade_fragment`): random triangles
    /// of every size (rows a pixel at a time, in i32 and in f64 edge values) across
    /// a band, over random depths, several to a batch, front and back lit. The
    /// same colors, depths and counts.
    #[test]
    fn pushed_triangles_give_the_scalar_bytes() {
        use crate::render::raster::{scan_run, scan_runs, setup, WindowVertex};
        crate::lanes::isa_or_skip(
            Width::detect(None).is_some_and(|w| w.is_avx512()),
            "AVX-512",
            "pushed triangles at AVX-512's 16 lanes (the portable 16 lanes ran)",
        );
        let mut widths: Vec<Width> = [Some(8), None]
            .into_iter()
            .filter_map(Width::detect)
            .collect();
        widths.dedup();
        widths.extend([Width::portable(8), Width::portable(16)]);
        let lights = [
            Light::point(Vec3::new(1.0, 2.0, 3.0), Vec3::new(0.9, 0.7, 0.5)),
            Light {
                specular: Vec4::ONE,
                ..Light::directional(Vec3::new(-1.0, 0.5, 1.0), Vec3::splat(0.6))
            },
        ];
        let model = LightModel {
            local_viewer: true,
            two_side: true,
            ..LightModel::default()
        };
        let lighting = Lighting::new(&model, &lights, &glam::Mat4::IDENTITY, Specular::BlinnPhong);
        let material = Material {
            specular: Vec4::new(0.8, 0.6, 0.4, 1.0),
            shininess: 24.0,
            ..Material::default()
        };
        let mut object = Object::new(
            std::sync::Arc::new(crate::Mesh::default()),
            material,
            crate::scene::Shading::Phong,
        );
        object.back_material.diffuse = Vec4::new(0.2, 0.9, 0.3, 1.0);
        const HEIGHT: u32 = 200;
        let (width, rows, y0) = (120usize, 32u32, 64u32);
        let rect = [0, y0, width as u32, y0 + rows];
        let n = width * rows as usize;
        let mut rng = crate::test_rng::XorShift64(0xd1b5_4a32_d192_ed03);
        let (mut fragments, mut kinds) = (0u64, [0u32; 3]);
        for trial in 0..600 {
            // a few triangles into one band and batch, as the band loop pushes them
            let mut tris = Vec::new();
            for k in 0..1 + trial % 4 {
                let size = [1.5, 6.0, 30.0, 150.0, 1e4, 3e6][(trial + k) % 6];
                let (cx, cy) = (
                    rng.unit() * width as f32,
                    y0 as f32 + rng.unit() * rows as f32,
                );
                let v = [0; 3].map(|_| {
                    let mut p = [
                        cx + (rng.unit() - 0.5) * size,
                        cy + (rng.unit() - 0.5) * size,
                    ];
                    if (trial + k) % 3 == 0 {
                        // on the half-pixel grid: edges through pixel centers, where
                        // the fill rule decides
                        p = p.map(|c| (c * 2.0).round() / 2.0);
                    }
                    WindowVertex::new(p[0], p[1], rng.unit(), 0.5 + rng.unit(), HEIGHT)
                });
                let Some(s) = setup(&v, HEIGHT) else {
                    continue;
                };
                let vary: Vec<Vec<f32>> = (0..3)
                    .map(|_| {
                        (0..6)
                            .map(|i| rng.unit() * 4.0 - 2.0 - (i == 2) as u8 as f32 * 3.0)
                            .collect()
                    })
                    .collect();
                scan_runs(&s, rect, |run| {
                    kinds[match simd_run(run, width, 0) {
                        Some(false) => 0,
                        Some(true) => 1,
                        None => 2,
                    }] += 1;
                });
                tris.push((s, vary));
            }
            let back_lit = trial % 3 == 0;
            let depth0: Vec<u32> = (0..n)
                .map(|_| crate::render::raster::quantize_depth(rng.unit() * 1.5))
                .collect();
            let color0: Vec<u8> = (0..4 * n).map(|i| (i * 7) as u8).collect();
            // the reference, a pixel at a time
            let (mut d1, mut c1) = (depth0.clone(), color0.clone());
            let mut want = 0;
            let m = if back_lit {
                &object.back_material
            } else {
                &object.material
            };
            for (s, vary) in &tris {
                let corners = [&vary[0][..], &vary[1][..], &vary[2][..]];
                let planes = Varyings::new(s, &corners, 0, 6);
                scan_runs(s, rect, |run| {
                    let row = (run.y - y0) as usize * width;
                    let color_row = (y0 + rows - 1 - run.y) as usize * width;
                    let test = |x: u32, _: u32, z: u32| {
                        let d = &mut d1[row + x as usize];
                        let pass = z < *d;
                        if pass {
                            *d = z;
                        }
                        pass
                    };
                    scan_run(s, run, test, |f| {
                        let mut v = [0.0; 6];
                        planes.at(f.x, f.y, s.depth.top, &mut v);
                        let (p, nrm) = (Vec3::new(v[0], v[1], v[2]), Vec3::new(v[3], v[4], v[5]));
                        let rgba = crate::render::to_rgba8(
                            shade_fragment(m, &lighting, p, nrm, back_lit).color(),
                        );
                        let at = 4 * (color_row + f.x as usize);
                        c1[at..at + 4].copy_from_slice(&rgba);
                        want += 1;
                    });
                });
            }
            fragments += want;
            for &w in &widths {
                let (mut d2, mut c2) = (depth0.clone(), color0.clone());
                let mut batch = Fragments::new(w);
                batch.set_back_lit(back_lit, &object, &lighting, &mut c2);
                let mut got = 0;
                for (s, vary) in &tris {
                    let t = PhongTriangle {
                        setup: s,
                        vary: [&vary[0][..], &vary[1][..], &vary[2][..]],
                    };
                    let mut band = PhongBand {
                        depth: &mut d2,
                        width,
                        y0,
                        rows,
                    };
                    got += batch.push_triangle(&t, rect, &mut band, &object, &lighting, &mut c2);
                }
                batch.flush(&object, &lighting, &mut c2);
                assert_eq!(got, want, "trial {trial}, {w:?}: count");
                assert!(d1 == d2, "trial {trial}, {w:?}: depth");
                assert!(c1 == c2, "trial {trial}, {w:?}: color");
            }
        }
        assert!(
            fragments > 100_000 && kinds.iter().all(|&k| k > 100),
            "{fragments} fragments, runs of each kind {kinds:?}"
        );
    }

    /// Every batch length of every width here (so each of the one-, two- and
    /// four-chain kernels) against the scalar fragment shader, front and back lit.
    #[test]
    fn every_batch_length_gives_the_scalar_bytes() {
        crate::lanes::isa_or_skip(
            Width::detect(None).is_some_and(|w| w.is_avx512()),
            "AVX-512",
            "every_batch_length at AVX-512's 16 lanes (the portable 16 lanes ran)",
        );
        let mut rng = crate::test_rng::XorShift32(0x1234_5678);
        let mut next = move || {
            let s = rng.next();
            s as f32 / u32::MAX as f32
        };
        let mut v3 = |s: f32| Vec3::new(next() - 0.5, next() - 0.5, next() - 0.5) * s;
        let lights: Vec<Light> = (0..3)
            .map(|k| Light {
                position: if k == 0 {
                    v3(2.0).extend(0.0)
                } else {
                    v3(4.0).extend(1.0)
                },
                // (one without an ambient color: `add_light` sums no ambient term)
                ambient: match k {
                    1 => Vec4::W,
                    _ => Vec4::new(0.1, 0.05, 0.0, 1.0),
                },
                specular: Vec4::ONE,
                spot_cutoff: if k == 2 { 60.0 } else { 180.0 },
                spot_exponent: 4.0,
                attenuation: [0.5, 0.3, 0.2],
                ..Light::point(Vec3::ZERO, Vec3::new(0.9, 0.7, 0.5))
            })
            .collect();
        // the batch shader's kinds of light, specular models and sums: the three
        // lights above under Blinn-Phong and a local viewer; none; one (so no light
        // is paired with the next one's incidence); two of them (a constant
        // attenuation on one) under Phong's model, an infinite viewer and separate
        // specular; and the constant one before the directional one under
        // Blinn-Phong
        let mut constant = lights[1];
        constant.attenuation = [0.7, 0.0, 0.0];
        let models = [
            (lights.clone(), true, false, Specular::BlinnPhong),
            (Vec::new(), true, false, Specular::BlinnPhong),
            (vec![lights[1]], true, false, Specular::BlinnPhong),
            (vec![lights[2], constant], false, true, Specular::Phong),
            // (a point light of constant attenuation under the common model)
            (vec![constant, lights[0]], true, false, Specular::BlinnPhong),
        ];
        for (lights, local_viewer, separate_specular, specular) in models {
            let model = LightModel {
                local_viewer,
                two_side: true,
                separate_specular,
                ..LightModel::default()
            };
            let lighting = Lighting::new(&model, &lights, &glam::Mat4::IDENTITY, specular);
            check_batches(&lighting, &mut v3);
        }
    }

    /// [`every_batch_length_gives_the_scalar_bytes`] under one lighting, for
    /// materials of each of the batch shader's models: an odd shininess (Blinn-Phong
    /// raises the cosine), an even one (the common model, under Blinn-Phong: its
    /// loops compiled for each light's shape), and one that is not integral.
    fn check_batches(lighting: &Lighting, v3: &mut impl FnMut(f32) -> Vec3) {
        for (front, back) in [(37.0, 3.0), (36.0, 8.0), (12.5, 0.5)] {
            check_material(lighting, front, back, v3);
        }
    }

    /// [`check_batches`] for one pair of shininesses.
    fn check_material(
        lighting: &Lighting,
        front: f32,
        back: f32,
        v3: &mut impl FnMut(f32) -> Vec3,
    ) {
        let material = Material {
            specular: Vec4::new(0.8, 0.6, 0.4, 1.0),
            shininess: front,
            ..Material::default()
        };
        let mut object = Object::new(
            std::sync::Arc::new(crate::Mesh::default()),
            material,
            crate::scene::Shading::Phong,
        );
        object.back_material = Material {
            diffuse: Vec4::new(0.2, 0.9, 0.3, 0.5),
            shininess: back,
            ..material
        };
        // every width this CPU runs, and the portable lanes of 8 and 16: the same
        // generic body as AVX2's and AVX-512's, so its 16-lane logic runs here too
        let mut widths: Vec<Width> = [Some(8), None]
            .into_iter()
            .filter_map(Width::detect)
            .collect();
        widths.extend([Width::portable(8), Width::portable(16)]);
        for width in widths {
            for len in 1..=width.batch() {
                for back_lit in [false, true] {
                    let frags: Vec<(Vec3, Vec3)> = (0..len)
                        .map(|k| {
                            // (zero, tiny and huge normals, and a fragment at the eye:
                            // the normalizations' degenerate lanes)
                            let n = match k % 11 {
                                5 => Vec3::ZERO,
                                7 => v3(3.0) * 1e-25,
                                9 => v3(3.0) * 1e25,
                                _ => v3(3.0),
                            };
                            let p = match k % 13 {
                                6 => Vec3::ZERO,
                                _ => v3(4.0) - Vec3::Z * 2.0,
                            };
                            (p, n)
                        })
                        .collect();
                    let mut color = vec![0u8; 4 * len];
                    let mut batch = Fragments::new(width);
                    batch.set_back_lit(back_lit, &object, lighting, &mut color);
                    for (k, &(p, n)) in frags.iter().enumerate() {
                        batch.push(k, p, n, &object, lighting, &mut color);
                    }
                    batch.flush(&object, lighting, &mut color);
                    for (k, &(p, n)) in frags.iter().enumerate() {
                        let material = match back_lit {
                            true => &object.back_material,
                            false => &object.material,
                        };
                        let s = shade_fragment(material, lighting, p, n, back_lit);
                        let want = crate::render::to_rgba8(s.color());
                        assert_eq!(
                            color[4 * k..4 * k + 4],
                            want,
                            "{width:?}, {len} fragments, back {back_lit}, fragment {k}, {lighting:?}"
                        );
                    }
                }
            }
        }
    }
}

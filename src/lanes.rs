//! Lanes of f32: the one numeric vocabulary the lighting equation is written in, so
//! that the scalar reference and the SIMD paths run the *same* sequence of IEEE
//! operations and give the same bits.
//!
//! [`Real`] is implemented for `f32` (the scalar reference, one lane), for the
//! crate's portable lanes of 8 and 16 (plain arrays, on every target) and, on x86-64,
//! for the crate's AVX2 and AVX-512 registers (eight and sixteen lanes). Every operation is an exactly rounded IEEE
//! operation (add, sub, mul, div, sqrt, and the fused multiply-add `mul_add`, which
//! is rounded once) or a comparison and select with the same NaN rule in both;
//! nothing is fused but what calls `mul_add`. `pow` is not the C library's: it is built from
//! [`Real::log2`] and [`Real::exp2`], defined here once for both lane types, because a
//! SIMD path cannot call `powf` and still match it bit for bit. An exponent shared by
//! every lane and integral (most shininesses and spot exponents) is raised by
//! repeated squaring instead ([`Real::pow_by`]).
//!
//! The register types are not public: their safe methods run AVX2 or AVX-512
//! instructions, which is sound only inside functions compiled for those features
//! after the CPU was checked, and only the crate can promise that. So safe code
//! outside the crate cannot reach an intrinsic:
//!
//! ```compile_fail
//! // error[E0603]: module `avx2` is private
//! let x = polyshade::lanes::avx2::F32x8::splat(2.0).sqrt();
//! ```
//!
//! while the scalar lane type is the same on every target:
//!
//! ```
//! use polyshade::lanes::Real;
//! assert_eq!(Real::sqrt(4.0f32), 2.0);
//! ```

use std::ops::{Add, Div, Mul, Neg, Sub};

/// A lane-wise f32 number type.
pub trait Real:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// A per-lane boolean.
    type Mask: Copy;
    fn splat(v: f32) -> Self;
    fn sqrt(self) -> Self;
    /// `self * a + b` with one rounding (exact, as the other operations are: the
    /// same bits from `f32::mul_add` and from the FMA instructions).
    fn mul_add(self, a: Self, b: Self) -> Self;
    /// `if self > other { self } else { other }` per lane (so NaN gives `other`).
    fn max(self, other: Self) -> Self;
    /// `if self < other { self } else { other }` per lane (so NaN gives `other`).
    fn min(self, other: Self) -> Self;
    fn gt(self, other: Self) -> Self::Mask;
    fn le(self, other: Self) -> Self::Mask;
    fn eq(self, other: Self) -> Self::Mask;
    fn and(a: Self::Mask, b: Self::Mask) -> Self::Mask;
    fn or(a: Self::Mask, b: Self::Mask) -> Self::Mask;
    fn not(a: Self::Mask) -> Self::Mask;
    /// `if mask { a } else { b }` per lane.
    fn select(mask: Self::Mask, a: Self, b: Self) -> Self;
    /// True when every lane is true (lets a path skip work none of its lanes needs).
    fn all(mask: Self::Mask) -> bool;
    /// True when some lane is true.
    fn any(mask: Self::Mask) -> bool;
    /// Round to the nearest integer, halves to even.
    fn round(self) -> Self;
    /// `2^n` for integral `n` in [-126, 127], built from the exponent bits.
    fn exp2_int(n: Self) -> Self;
    /// Splits a positive normal number into `(exponent, mantissa)` with the
    /// mantissa in [1, 2): `x = mantissa * 2^exponent`.
    fn frexp(self) -> (Self, Self);
    fn is_finite(self) -> Self::Mask;

    /// log2(x) for x > 0 (about 2e-7 relative); `-inf` for zero, negative and
    /// subnormal inputs.
    #[inline(always)]
    fn log2(self) -> Self {
        let (e, m) = self.frexp();
        // bring the mantissa to [sqrt(1/2), sqrt(2)) so that ln(m) is small
        let big = m.gt(Self::splat(std::f32::consts::SQRT_2));
        let m = Self::select(big, m * Self::splat(0.5), m);
        let e = Self::select(big, e + Self::splat(1.0), e);
        // ln(m) = 2 atanh(s) with s = (m - 1) / (m + 1), |s| <= 0.1716
        let s = (m - Self::splat(1.0)) / (m + Self::splat(1.0));
        let s2 = s * s;
        let c = Self::splat;
        let series = s2.mul_add(c(1.0 / 9.0), c(1.0 / 7.0));
        let series = series.mul_add(s2, c(1.0 / 5.0));
        let series = series.mul_add(s2, c(1.0 / 3.0));
        let series = series.mul_add(s2, c(1.0));
        let log2_m = s * series * Self::splat(2.0 * std::f32::consts::LOG2_E);
        let ok = self.gt(Self::splat(f32::MIN_POSITIVE * 0.999_999));
        Self::select(ok, e + log2_m, Self::splat(f32::NEG_INFINITY))
    }

    /// 2^y (about 2e-7 relative); 0 below 2^-126 (no subnormals), `2^128` clamps to
    /// the largest power.
    #[inline(always)]
    fn exp2(self) -> Self {
        let y = self.min(Self::splat(127.0));
        let tiny = y.gt(Self::splat(-126.0));
        let y = y.max(Self::splat(-126.0));
        let n = y.round();
        let f = y - n; // [-0.5, 0.5]
                       // 2^f = e^(f ln 2): Taylor to degree 7, error below 5e-9
        let c = |k: f64| {
            let mut v = 1.0f64;
            for i in 1..=k as u32 {
                v *= std::f64::consts::LN_2 / i as f64;
            }
            Self::splat(v as f32)
        };
        let p = c(7.0).mul_add(f, c(6.0));
        let p = p.mul_add(f, c(5.0));
        let p = p.mul_add(f, c(4.0));
        let p = p.mul_add(f, c(3.0));
        let p = p.mul_add(f, c(2.0));
        let p = p.mul_add(f, c(1.0));
        let p = p.mul_add(f, Self::splat(1.0));
        Self::select(tiny, p * Self::exp2_int(n), Self::splat(0.0))
    }

    /// `x^e` for `x >= 0` with OpenGL's `x^0 = 1` and `0^e = 0` for `e > 0`.
    #[inline(always)]
    fn pow(self, e: Self) -> Self {
        let r = (e * self.log2()).exp2();
        let r = Self::select(self.gt(Self::splat(0.0)), r, Self::splat(0.0));
        Self::select(e.eq(Self::splat(0.0)), Self::splat(1.0), r)
    }

    /// `x^e` for `x >= 0` and one exponent for every lane (a material's shininess, a
    /// spot exponent): [`Real::pow_by`] with [`Power::new`]`(e)`.
    #[inline(always)]
    fn pow_uniform(self, e: f32) -> Self {
        self.pow_by(&Power::new(e))
    }

    /// `x^e` for `x >= 0` and the exponent `p` of every lane, with [`Real::pow`]'s
    /// conventions. An integral `e` up to 1024 is raised by repeated squaring, a
    /// handful of products where `pow` spends two polynomials and a division per
    /// lane (the error is of the same order: `x^e` multiplies any relative error of
    /// `x` by `e` either way); any other `e` goes to [`Real::pow`].
    ///
    /// No subnormal is ever made (they cost a microcode assist per lane, and the
    /// workers do not flush them): a base below [`Power`]'s floor `2^(-125/e)`,
    /// whose power would fall below `2^-125`, is taken as 0 before squaring, so every
    /// partial product is at least the (normal) result, and the result is 0 as
    /// `exp2` gives below `2^-126`.
    #[inline(always)]
    fn pow_by(self, p: &Power) -> Self {
        let (n, floor) = match *p {
            Power::Squares { n, floor } => (n, floor),
            Power::Real(e) => return self.pow(Self::splat(e)),
        };
        let mut base = Self::select(self.gt(Self::splat(floor)), self, Self::splat(0.0));
        // the product of base^(2^i) over the set bits i of n; starting from 1 (1 x
        // base is exact), the bits unrolled (n < 2^11): a compare and a branch each,
        // no counter
        let mut acc = match n & 1 {
            0 => Self::splat(1.0),
            _ => base,
        };
        for i in 1..11 {
            if n >> i == 0 {
                break;
            }
            base = base * base;
            if (n >> i) & 1 == 1 {
                acc = acc * base;
            }
        }
        acc
    }
}

/// An exponent shared by every lane of a [`Real::pow_by`], with what its squaring
/// needs worked out once for all of them (a spot exponent once per light, in
/// `EyeLight`; a shininess once per call of `lighting::shade_lanes`).
///
/// Its kind is a variant, not a field, so that a copy rebuilt as one variant where a
/// loop over lanes is compiled (as `lighting::MaterialTerms::common` does) takes
/// the other variant's code out of that loop.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Power {
    /// An integral exponent `n` in `1..=1024`, raised by repeated squaring; bases
    /// below `floor`, `2^(-125/n)`, are taken as 0.
    Squares { n: u32, floor: f32 },
    /// Any other exponent, raised by [`Real::pow`].
    Real(f32),
}

impl Power {
    pub fn new(e: f32) -> Power {
        if (1.0..=1024.0).contains(&e) && e.fract() == 0.0 {
            // (f64 and the C library once per exponent: the same value for every
            // lane type, so the same bits everywhere)
            let floor = (-125.0 / e as f64).exp2() as f32;
            Power::Squares { n: e as u32, floor }
        } else {
            Power::Real(e)
        }
    }
}

impl Real for f32 {
    type Mask = bool;
    #[inline(always)]
    fn splat(v: f32) -> Self {
        v
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f32::sqrt(self)
    }
    #[inline(always)]
    fn mul_add(self, a: Self, b: Self) -> Self {
        f32::mul_add(self, a, b)
    }
    #[inline(always)]
    fn max(self, other: Self) -> Self {
        if self > other {
            self
        } else {
            other
        }
    }
    #[inline(always)]
    fn min(self, other: Self) -> Self {
        if self < other {
            self
        } else {
            other
        }
    }
    #[inline(always)]
    fn gt(self, other: Self) -> bool {
        self > other
    }
    #[inline(always)]
    fn le(self, other: Self) -> bool {
        self <= other
    }
    #[inline(always)]
    fn eq(self, other: Self) -> bool {
        self == other
    }
    #[inline(always)]
    fn and(a: bool, b: bool) -> bool {
        a & b
    }
    #[inline(always)]
    fn or(a: bool, b: bool) -> bool {
        a | b
    }
    #[inline(always)]
    fn not(a: bool) -> bool {
        !a
    }
    #[inline(always)]
    fn select(mask: bool, a: Self, b: Self) -> Self {
        if mask {
            a
        } else {
            b
        }
    }
    #[inline(always)]
    fn all(mask: bool) -> bool {
        mask
    }
    #[inline(always)]
    fn any(mask: bool) -> bool {
        mask
    }
    #[inline(always)]
    fn round(self) -> Self {
        self.round_ties_even()
    }
    #[inline(always)]
    fn exp2_int(n: Self) -> Self {
        f32::from_bits((((n as i32) + 127) as u32) << 23)
    }
    #[inline(always)]
    fn frexp(self) -> (Self, Self) {
        let bits = self.to_bits();
        let e = ((bits >> 23) & 0xff) as i32 - 127;
        let m = f32::from_bits((bits & 0x007f_ffff) | 0x3f80_0000);
        (e as f32, m)
    }
    #[inline(always)]
    fn is_finite(self) -> bool {
        f32::is_finite(self)
    }
}

/// Three lanes-of-f32 vectors: the lighting equation's points and directions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct V3<R> {
    pub x: R,
    pub y: R,
    pub z: R,
}

impl V3<f32> {
    /// The one-lane vector as a `glam::Vec3` (the inverse of [`V3::splat`]).
    #[inline(always)]
    pub fn to_vec3(self) -> glam::Vec3 {
        glam::Vec3::new(self.x, self.y, self.z)
    }
}

// Named methods rather than operator traits: the order of every operation stays
// visible where the lighting equation is written.
#[allow(clippy::should_implement_trait)]
impl<R: Real> V3<R> {
    #[inline(always)]
    pub fn new(x: R, y: R, z: R) -> Self {
        V3 { x, y, z }
    }
    #[inline(always)]
    pub fn splat(v: glam::Vec3) -> Self {
        V3::new(R::splat(v.x), R::splat(v.y), R::splat(v.z))
    }
    #[inline(always)]
    pub fn dot(self, o: Self) -> R {
        self.x * o.x + self.y * o.y + self.z * o.z
    }
    /// `self * s + acc` a component at a time, rounded once.
    #[inline(always)]
    pub fn mul_add(self, s: R, acc: Self) -> Self {
        V3::new(
            self.x.mul_add(s, acc.x),
            self.y.mul_add(s, acc.y),
            self.z.mul_add(s, acc.z),
        )
    }
    /// The dot product with two fused multiply-adds: `z z' + (y y' + x x')`.
    #[inline(always)]
    pub fn dot_fused(self, o: Self) -> R {
        self.z.mul_add(o.z, self.y.mul_add(o.y, self.x * o.x))
    }
    #[inline(always)]
    pub fn add(self, o: Self) -> Self {
        V3::new(self.x + o.x, self.y + o.y, self.z + o.z)
    }
    #[inline(always)]
    pub fn sub(self, o: Self) -> Self {
        V3::new(self.x - o.x, self.y - o.y, self.z - o.z)
    }
    /// Component-wise product.
    #[inline(always)]
    pub fn mul(self, o: Self) -> Self {
        V3::new(self.x * o.x, self.y * o.y, self.z * o.z)
    }
    #[inline(always)]
    pub fn scale(self, s: R) -> Self {
        V3::new(self.x * s, self.y * s, self.z * s)
    }
    #[inline(always)]
    pub fn neg(self) -> Self {
        V3::new(-self.x, -self.y, -self.z)
    }
    #[inline(always)]
    pub fn div(self, s: R) -> Self {
        V3::new(self.x / s, self.y / s, self.z / s)
    }
    /// `sqrt(v.v)`.
    #[inline(always)]
    pub fn length(self) -> R {
        self.dot(self).sqrt()
    }
    /// `v * (1 / |v|)`, or zero where that is not finite and positive (glam's
    /// `normalize_or_zero`).
    #[inline(always)]
    pub fn normalize_or_zero(self) -> Self {
        let rcp = R::splat(1.0) / self.length();
        let ok = R::and(rcp.is_finite(), rcp.gt(R::splat(0.0)));
        let n = self.scale(rcp);
        V3::new(
            R::select(ok, n.x, R::splat(0.0)),
            R::select(ok, n.y, R::splat(0.0)),
            R::select(ok, n.z, R::splat(0.0)),
        )
    }
    #[inline(always)]
    pub fn select(mask: R::Mask, a: Self, b: Self) -> Self {
        V3::new(
            R::select(mask, a.x, b.x),
            R::select(mask, a.y, b.y),
            R::select(mask, a.z, b.z),
        )
    }
    /// Each component through `max(0)` then `min(1)`: NaN becomes 0.
    #[inline(always)]
    pub fn clamp01(self) -> Self {
        let c = |v: R| v.max(R::splat(0.0)).min(R::splat(1.0));
        V3::new(c(self.x), c(self.y), c(self.z))
    }
}

#[cfg(target_arch = "x86_64")]
pub(crate) mod avx2 {
    //! Eight f32 lanes in an AVX2 register. Only reach these through functions
    //! compiled with `#[target_feature(enable = "avx2,fma")]` after checking the CPU.
    use super::Real;
    use std::arch::x86_64::*;
    use std::ops::{Add, Div, Mul, Neg, Sub};

    #[derive(Clone, Copy, Debug)]
    #[repr(transparent)]
    pub struct F32x8(pub __m256);

    impl F32x8 {
        #[inline(always)]
        pub fn load(a: &[f32; 8]) -> Self {
            // SAFETY: `a` is eight readable floats; AVX2 per the module's rule.
            unsafe { F32x8(_mm256_loadu_ps(a.as_ptr())) }
        }
        #[inline(always)]
        pub fn store(self, a: &mut [f32; 8]) {
            // SAFETY: `a` is eight writable floats; AVX2 per the module's rule.
            unsafe { _mm256_storeu_ps(a.as_mut_ptr(), self.0) }
        }
    }

    macro_rules! binop {
        ($tr:ident, $f:ident, $intr:ident) => {
            impl $tr for F32x8 {
                type Output = F32x8;
                #[inline(always)]
                fn $f(self, o: F32x8) -> F32x8 {
                    // SAFETY: register operations only; AVX2 per the module's rule.
                    unsafe { F32x8($intr(self.0, o.0)) }
                }
            }
        };
    }
    binop!(Add, add, _mm256_add_ps);
    binop!(Sub, sub, _mm256_sub_ps);
    binop!(Mul, mul, _mm256_mul_ps);
    binop!(Div, div, _mm256_div_ps);

    impl Neg for F32x8 {
        type Output = F32x8;
        #[inline(always)]
        fn neg(self) -> F32x8 {
            // SAFETY: register operations only; AVX2 per the module's rule.
            unsafe { F32x8(_mm256_xor_ps(self.0, _mm256_set1_ps(-0.0))) }
        }
    }

    impl Real for F32x8 {
        type Mask = __m256;
        #[inline(always)]
        fn splat(v: f32) -> Self {
            // SAFETY: register operations only; AVX2 per the module's rule.
            unsafe { F32x8(_mm256_set1_ps(v)) }
        }
        #[inline(always)]
        fn sqrt(self) -> Self {
            // SAFETY: register operations only; AVX2 per the module's rule.
            unsafe { F32x8(_mm256_sqrt_ps(self.0)) }
        }
        #[inline(always)]
        fn mul_add(self, a: Self, b: Self) -> Self {
            // SAFETY: register operations only; FMA per the module's rule.
            unsafe { F32x8(_mm256_fmadd_ps(self.0, a.0, b.0)) }
        }
        #[inline(always)]
        fn max(self, o: Self) -> Self {
            // _mm256_max_ps(a, b) is `a > b ? a : b`
            // SAFETY: register operations only; AVX2 per the module's rule.
            unsafe { F32x8(_mm256_max_ps(self.0, o.0)) }
        }
        #[inline(always)]
        fn min(self, o: Self) -> Self {
            // SAFETY: register operations only; AVX2 per the module's rule.
            unsafe { F32x8(_mm256_min_ps(self.0, o.0)) }
        }
        #[inline(always)]
        fn gt(self, o: Self) -> __m256 {
            // SAFETY: register operations only; AVX2 per the module's rule.
            unsafe { _mm256_cmp_ps::<_CMP_GT_OQ>(self.0, o.0) }
        }
        #[inline(always)]
        fn le(self, o: Self) -> __m256 {
            // SAFETY: register operations only; AVX2 per the module's rule.
            unsafe { _mm256_cmp_ps::<_CMP_LE_OQ>(self.0, o.0) }
        }
        #[inline(always)]
        fn eq(self, o: Self) -> __m256 {
            // SAFETY: register operations only; AVX2 per the module's rule.
            unsafe { _mm256_cmp_ps::<_CMP_EQ_OQ>(self.0, o.0) }
        }
        #[inline(always)]
        fn and(a: __m256, b: __m256) -> __m256 {
            // SAFETY: register operations only; AVX2 per the module's rule.
            unsafe { _mm256_and_ps(a, b) }
        }
        #[inline(always)]
        fn or(a: __m256, b: __m256) -> __m256 {
            // SAFETY: register operations only; AVX2 per the module's rule.
            unsafe { _mm256_or_ps(a, b) }
        }
        #[inline(always)]
        fn not(a: __m256) -> __m256 {
            // SAFETY: register operations only; AVX2 per the module's rule.
            unsafe { _mm256_xor_ps(a, _mm256_castsi256_ps(_mm256_set1_epi32(-1))) }
        }
        #[inline(always)]
        fn select(mask: __m256, a: Self, b: Self) -> Self {
            // SAFETY: register operations only; AVX2 per the module's rule.
            unsafe { F32x8(_mm256_blendv_ps(b.0, a.0, mask)) }
        }
        #[inline(always)]
        fn all(mask: __m256) -> bool {
            // SAFETY: register operations only; AVX2 per the module's rule.
            unsafe { _mm256_movemask_ps(mask) == 0xff }
        }
        #[inline(always)]
        fn any(mask: __m256) -> bool {
            // SAFETY: register operations only; AVX2 per the module's rule.
            unsafe { _mm256_movemask_ps(mask) != 0 }
        }
        #[inline(always)]
        fn round(self) -> Self {
            // SAFETY: register operations only; AVX2 per the module's rule.
            unsafe {
                F32x8(_mm256_round_ps::<
                    { _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC },
                >(self.0))
            }
        }
        #[inline(always)]
        fn exp2_int(n: Self) -> Self {
            // SAFETY: register operations only; AVX2 per the module's rule.
            unsafe {
                let i = _mm256_cvttps_epi32(n.0);
                let bits = _mm256_slli_epi32::<23>(_mm256_add_epi32(i, _mm256_set1_epi32(127)));
                F32x8(_mm256_castsi256_ps(bits))
            }
        }
        #[inline(always)]
        fn frexp(self) -> (Self, Self) {
            // SAFETY: register operations only; AVX2 per the module's rule.
            unsafe {
                let bits = _mm256_castps_si256(self.0);
                let e = _mm256_sub_epi32(
                    _mm256_and_si256(_mm256_srli_epi32::<23>(bits), _mm256_set1_epi32(0xff)),
                    _mm256_set1_epi32(127),
                );
                let m = _mm256_or_si256(
                    _mm256_and_si256(bits, _mm256_set1_epi32(0x007f_ffff)),
                    _mm256_set1_epi32(0x3f80_0000),
                );
                (F32x8(_mm256_cvtepi32_ps(e)), F32x8(_mm256_castsi256_ps(m)))
            }
        }
        #[inline(always)]
        fn is_finite(self) -> __m256 {
            // SAFETY: register operations only; AVX2 per the module's rule.
            unsafe {
                let abs = _mm256_andnot_ps(_mm256_set1_ps(-0.0), self.0);
                _mm256_cmp_ps::<_CMP_LT_OQ>(abs, _mm256_set1_ps(f32::INFINITY))
            }
        }
    }

    /// True when this CPU can run the AVX2 paths.
    pub fn available() -> bool {
        // (POPCNT came before AVX2 on every CPU; the batch code counts mask bits)
        is_x86_feature_detected!("avx2")
            && is_x86_feature_detected!("fma")
            && is_x86_feature_detected!("popcnt")
    }
}

/// A lane type the SIMD fragment paths load from and store to arrays of `N` floats.
/// Only reach its methods from functions compiled for the type's target features,
/// after checking the CPU (as for every SIMD lane type here).
pub trait Lanes: Real {
    /// The number of lanes.
    const N: usize;
    /// The first `N` floats of `s` (which must hold at least `N`).
    fn load_lanes(s: &[f32]) -> Self;
    /// Into the first `N` floats of `s` (which must hold at least `N`).
    fn store_lanes(self, s: &mut [f32]);
    /// Lanes holding integers in [0, 255] packed as RGBA8 (`r` in the low byte) into
    /// the first `N` words of `out`: the bytes `v as u8` gives for each.
    fn pack_rgba8(r: Self, g: Self, b: Self, a: Self, out: &mut [u32]);
    /// Writes word `words[k]` as pixel `at[k]` of `color` (four bytes a pixel, in
    /// memory order) for each `k < at.len()` (at most `N`), in that order (so of two
    /// lanes of one pixel the later stays). Panics where a pixel is past `color`'s
    /// end.
    #[inline(always)]
    fn write_pixels(words: &[u32; 16], at: &[u32], color: &mut [u8]) {
        write_pixels_one_by_one(words, at, color)
    }
}

/// [`Lanes::write_pixels`] a pixel at a time.
#[inline(always)]
fn write_pixels_one_by_one(words: &[u32; 16], at: &[u32], color: &mut [u8]) {
    for (&at, w) in at.iter().zip(words) {
        let at = at as usize * 4;
        color[at..at + 4].copy_from_slice(&w.to_le_bytes());
    }
}

/// `N` f32 lanes in a plain array, each lane [`Real`]'s `f32` operation: no
/// intrinsics, so it runs on every target (and is what a target without x86 SIMD
/// would run). It gives the scalar reference's bits by construction; the tests run
/// the generic SIMD kernels over it at 8 and 16 lanes, so their lane logic (tails,
/// masks, the 16-lane batching) is checked on CPUs without AVX-512, and only the
/// thin intrinsic layer ([`avx2`], [`avx512`]) needs the real ISA.
///
/// The renderer's dispatch does not pick them yet (a CPU without AVX2 takes the
/// scalar reference); only the tests run kernels over them.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(not(test), allow(dead_code))]
pub(crate) struct Portable<const N: usize>(pub(crate) [f32; N]);

macro_rules! portable_binop {
    ($tr:ident, $f:ident) => {
        impl<const N: usize> $tr for Portable<N> {
            type Output = Self;
            #[inline(always)]
            fn $f(self, o: Self) -> Self {
                Portable(std::array::from_fn(|k| $tr::$f(self.0[k], o.0[k])))
            }
        }
    };
}
portable_binop!(Add, add);
portable_binop!(Sub, sub);
portable_binop!(Mul, mul);
portable_binop!(Div, div);

impl<const N: usize> Neg for Portable<N> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Portable(self.0.map(|v| -v))
    }
}

#[cfg_attr(not(test), allow(dead_code))]
impl<const N: usize> Portable<N> {
    #[inline(always)]
    fn map(self, f: impl Fn(f32) -> f32) -> Self {
        Portable(self.0.map(f))
    }
    #[inline(always)]
    fn zip(self, o: Self, f: impl Fn(f32, f32) -> f32) -> Self {
        Portable(std::array::from_fn(|k| f(self.0[k], o.0[k])))
    }
    #[inline(always)]
    fn test(self, o: Self, f: impl Fn(f32, f32) -> bool) -> [bool; N] {
        std::array::from_fn(|k| f(self.0[k], o.0[k]))
    }
}

impl<const N: usize> Real for Portable<N> {
    type Mask = [bool; N];
    #[inline(always)]
    fn splat(v: f32) -> Self {
        Portable([v; N])
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        self.map(f32::sqrt)
    }
    #[inline(always)]
    fn mul_add(self, a: Self, b: Self) -> Self {
        Portable(std::array::from_fn(|k| {
            f32::mul_add(self.0[k], a.0[k], b.0[k])
        }))
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        self.zip(o, Real::max)
    }
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        self.zip(o, Real::min)
    }
    #[inline(always)]
    fn gt(self, o: Self) -> [bool; N] {
        self.test(o, |a, b| a > b)
    }
    #[inline(always)]
    fn le(self, o: Self) -> [bool; N] {
        self.test(o, |a, b| a <= b)
    }
    #[inline(always)]
    fn eq(self, o: Self) -> [bool; N] {
        self.test(o, |a, b| a == b)
    }
    #[inline(always)]
    fn and(a: [bool; N], b: [bool; N]) -> [bool; N] {
        std::array::from_fn(|k| a[k] & b[k])
    }
    #[inline(always)]
    fn or(a: [bool; N], b: [bool; N]) -> [bool; N] {
        std::array::from_fn(|k| a[k] | b[k])
    }
    #[inline(always)]
    fn not(a: [bool; N]) -> [bool; N] {
        a.map(|m| !m)
    }
    #[inline(always)]
    fn select(mask: [bool; N], a: Self, b: Self) -> Self {
        Portable(std::array::from_fn(
            |k| if mask[k] { a.0[k] } else { b.0[k] },
        ))
    }
    #[inline(always)]
    fn all(mask: [bool; N]) -> bool {
        mask.iter().all(|&m| m)
    }
    #[inline(always)]
    fn any(mask: [bool; N]) -> bool {
        mask.iter().any(|&m| m)
    }
    #[inline(always)]
    fn round(self) -> Self {
        self.map(Real::round)
    }
    #[inline(always)]
    fn exp2_int(n: Self) -> Self {
        n.map(<f32 as Real>::exp2_int)
    }
    #[inline(always)]
    fn frexp(self) -> (Self, Self) {
        (self.map(|v| v.frexp().0), self.map(|v| v.frexp().1))
    }
    #[inline(always)]
    fn is_finite(self) -> [bool; N] {
        self.0.map(f32::is_finite)
    }
}

impl<const N: usize> Lanes for Portable<N> {
    const N: usize = N;
    #[inline(always)]
    fn load_lanes(s: &[f32]) -> Self {
        Portable(std::array::from_fn(|k| s[k]))
    }
    #[inline(always)]
    fn store_lanes(self, s: &mut [f32]) {
        s[..N].copy_from_slice(&self.0);
    }
    #[inline(always)]
    fn pack_rgba8(r: Self, g: Self, b: Self, a: Self, out: &mut [u32]) {
        // `as i32` truncates as `cvttps` does; the lanes hold integers in [0, 255]
        for (k, o) in out[..N].iter_mut().enumerate() {
            let c = |v: Self| (v.0[k] as i32 as u32) & 0xff;
            *o = c(r) | c(g) << 8 | c(b) << 16 | c(a) << 24;
        }
    }
}

/// For a test that needs an instruction set this CPU lacks: says so on the test
/// output (written past the test harness's capture, so `cargo test` shows it) and
/// returns false, or panics where `POLYSHADE_REQUIRE_<ISA>=1` (e.g.
/// `POLYSHADE_REQUIRE_AVX512=1`) asks for every such test to run. True where the
/// CPU has it.
#[cfg(test)]
pub(crate) fn isa_or_skip(have: bool, isa: &str, test: &str) -> bool {
    use std::io::Write;
    if have {
        return true;
    }
    let var = format!("POLYSHADE_REQUIRE_{}", isa.replace('-', "").to_uppercase());
    if std::env::var_os(&var).is_some_and(|v| v == "1") {
        panic!("{isa} not on this CPU and {var}=1: {test} cannot run");
    }
    let _ = writeln!(
        std::io::stderr(),
        "{isa} not on this CPU: {test} skipped ({var}=1 makes it fail)"
    );
    false
}

#[cfg(target_arch = "x86_64")]
impl Lanes for avx2::F32x8 {
    const N: usize = 8;
    #[inline(always)]
    fn load_lanes(s: &[f32]) -> Self {
        let s: &[f32; 8] = s[..8].try_into().expect("eight floats");
        avx2::F32x8::load(s)
    }
    #[inline(always)]
    fn store_lanes(self, s: &mut [f32]) {
        let s: &mut [f32; 8] = (&mut s[..8]).try_into().expect("eight floats");
        self.store(s)
    }
    #[inline(always)]
    fn pack_rgba8(r: Self, g: Self, b: Self, a: Self, out: &mut [u32]) {
        use std::arch::x86_64::*;
        let out = &mut out[..8];
        // SAFETY: `out` holds eight words (sliced above); only reached from AVX2
        // functions (the trait's contract).
        unsafe {
            let i = |v: Self| _mm256_cvttps_epi32(v.0);
            let rg = _mm256_or_si256(i(r), _mm256_slli_epi32::<8>(i(g)));
            let ba = _mm256_or_si256(_mm256_slli_epi32::<16>(i(b)), _mm256_slli_epi32::<24>(i(a)));
            _mm256_storeu_si256(out.as_mut_ptr().cast(), _mm256_or_si256(rg, ba));
        }
    }
}

#[cfg(target_arch = "x86_64")]
pub(crate) mod avx512 {
    //! Sixteen f32 lanes in an AVX-512 register, with `__mmask16` masks. It uses
    //! AVX-512F only. Only reach these through functions compiled with
    //! `#[target_feature(enable = "avx512f")]` after checking the CPU ([`available`]).
    use super::{Lanes, Real};
    use std::arch::x86_64::*;
    use std::ops::{Add, Div, Mul, Neg, Sub};

    #[derive(Clone, Copy, Debug)]
    #[repr(transparent)]
    pub struct F32x16(pub __m512);

    impl F32x16 {
        #[inline(always)]
        pub fn load(a: &[f32; 16]) -> Self {
            // SAFETY: `a` is sixteen readable floats; AVX-512F per the module's rule.
            unsafe { F32x16(_mm512_loadu_ps(a.as_ptr())) }
        }
        #[inline(always)]
        pub fn store(self, a: &mut [f32; 16]) {
            // SAFETY: `a` is sixteen writable floats; AVX-512F per the module's rule.
            unsafe { _mm512_storeu_ps(a.as_mut_ptr(), self.0) }
        }
        #[inline(always)]
        fn bits(self) -> __m512i {
            // SAFETY: a bit cast; AVX-512F per the module's rule.
            unsafe { _mm512_castps_si512(self.0) }
        }
        #[inline(always)]
        fn from_bits(v: __m512i) -> Self {
            // SAFETY: a bit cast; AVX-512F per the module's rule.
            unsafe { F32x16(_mm512_castsi512_ps(v)) }
        }
    }

    macro_rules! binop {
        ($tr:ident, $f:ident, $intr:ident) => {
            impl $tr for F32x16 {
                type Output = F32x16;
                #[inline(always)]
                fn $f(self, o: F32x16) -> F32x16 {
                    // SAFETY: one exactly rounded IEEE operation per lane; AVX-512F
                    // per the module's rule.
                    unsafe { F32x16($intr(self.0, o.0)) }
                }
            }
        };
    }
    binop!(Add, add, _mm512_add_ps);
    binop!(Sub, sub, _mm512_sub_ps);
    binop!(Mul, mul, _mm512_mul_ps);
    binop!(Div, div, _mm512_div_ps);

    impl Neg for F32x16 {
        type Output = F32x16;
        #[inline(always)]
        fn neg(self) -> F32x16 {
            // SAFETY: flips the sign bits (as f32's `-`); AVX-512F per the module's rule.
            unsafe { F32x16::from_bits(_mm512_xor_si512(self.bits(), _mm512_set1_epi32(i32::MIN))) }
        }
    }

    impl Real for F32x16 {
        type Mask = __mmask16;
        #[inline(always)]
        fn splat(v: f32) -> Self {
            // SAFETY: AVX-512F per the module's rule.
            unsafe { F32x16(_mm512_set1_ps(v)) }
        }
        #[inline(always)]
        fn sqrt(self) -> Self {
            // SAFETY: exactly rounded; AVX-512F per the module's rule.
            unsafe { F32x16(_mm512_sqrt_ps(self.0)) }
        }
        #[inline(always)]
        fn mul_add(self, a: Self, b: Self) -> Self {
            // SAFETY: one rounding; AVX-512F per the module's rule.
            unsafe { F32x16(_mm512_fmadd_ps(self.0, a.0, b.0)) }
        }
        #[inline(always)]
        fn max(self, o: Self) -> Self {
            // SAFETY: vmaxps(a, b) is `a > b ? a : b` (NaN or equal gives `b`), the
            // scalar rule; AVX-512F per the module's rule.
            unsafe { F32x16(_mm512_max_ps(self.0, o.0)) }
        }
        #[inline(always)]
        fn min(self, o: Self) -> Self {
            // SAFETY: vminps(a, b) is `a < b ? a : b`; AVX-512F per the module's rule.
            unsafe { F32x16(_mm512_min_ps(self.0, o.0)) }
        }
        #[inline(always)]
        fn gt(self, o: Self) -> __mmask16 {
            // SAFETY: AVX-512F per the module's rule.
            unsafe { _mm512_cmp_ps_mask::<_CMP_GT_OQ>(self.0, o.0) }
        }
        #[inline(always)]
        fn le(self, o: Self) -> __mmask16 {
            // SAFETY: AVX-512F per the module's rule.
            unsafe { _mm512_cmp_ps_mask::<_CMP_LE_OQ>(self.0, o.0) }
        }
        #[inline(always)]
        fn eq(self, o: Self) -> __mmask16 {
            // SAFETY: AVX-512F per the module's rule.
            unsafe { _mm512_cmp_ps_mask::<_CMP_EQ_OQ>(self.0, o.0) }
        }
        #[inline(always)]
        fn and(a: __mmask16, b: __mmask16) -> __mmask16 {
            a & b
        }
        #[inline(always)]
        fn or(a: __mmask16, b: __mmask16) -> __mmask16 {
            a | b
        }
        #[inline(always)]
        fn not(a: __mmask16) -> __mmask16 {
            !a
        }
        #[inline(always)]
        fn select(mask: __mmask16, a: Self, b: Self) -> Self {
            // SAFETY: lane i from `a` where mask bit i is set, else from `b`;
            // AVX-512F per the module's rule.
            unsafe { F32x16(_mm512_mask_blend_ps(mask, b.0, a.0)) }
        }
        #[inline(always)]
        fn all(mask: __mmask16) -> bool {
            mask == 0xffff
        }
        #[inline(always)]
        fn any(mask: __mmask16) -> bool {
            mask != 0
        }
        #[inline(always)]
        fn round(self) -> Self {
            // SAFETY: scale 0, round to nearest even, no exceptions: f32's
            // `round_ties_even`; AVX-512F per the module's rule.
            unsafe {
                F32x16(_mm512_roundscale_ps::<
                    { _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC },
                >(self.0))
            }
        }
        #[inline(always)]
        fn exp2_int(n: Self) -> Self {
            // SAFETY: integer ops on the lanes' bits; AVX-512F per the module's rule.
            unsafe {
                let i = _mm512_cvttps_epi32(n.0);
                F32x16::from_bits(_mm512_slli_epi32::<23>(_mm512_add_epi32(
                    i,
                    _mm512_set1_epi32(127),
                )))
            }
        }
        #[inline(always)]
        fn frexp(self) -> (Self, Self) {
            // SAFETY: integer ops on the lanes' bits; AVX-512F per the module's rule.
            unsafe {
                let bits = self.bits();
                let e = _mm512_sub_epi32(
                    _mm512_and_si512(_mm512_srli_epi32::<23>(bits), _mm512_set1_epi32(0xff)),
                    _mm512_set1_epi32(127),
                );
                let m = _mm512_or_si512(
                    _mm512_and_si512(bits, _mm512_set1_epi32(0x007f_ffff)),
                    _mm512_set1_epi32(0x3f80_0000),
                );
                (F32x16(_mm512_cvtepi32_ps(e)), F32x16::from_bits(m))
            }
        }
        #[inline(always)]
        fn is_finite(self) -> __mmask16 {
            // SAFETY: |x| < inf on the bits with the sign cleared; AVX-512F per the
            // module's rule.
            unsafe {
                let abs =
                    F32x16::from_bits(_mm512_and_si512(self.bits(), _mm512_set1_epi32(i32::MAX)));
                _mm512_cmp_ps_mask::<_CMP_LT_OQ>(abs.0, _mm512_set1_ps(f32::INFINITY))
            }
        }
    }

    impl Lanes for F32x16 {
        const N: usize = 16;
        #[inline(always)]
        fn load_lanes(s: &[f32]) -> Self {
            let s: &[f32; 16] = s[..16].try_into().expect("sixteen floats");
            F32x16::load(s)
        }
        #[inline(always)]
        fn store_lanes(self, s: &mut [f32]) {
            let s: &mut [f32; 16] = (&mut s[..16]).try_into().expect("sixteen floats");
            self.store(s)
        }
        #[inline(always)]
        fn pack_rgba8(r: Self, g: Self, b: Self, a: Self, out: &mut [u32]) {
            let out = &mut out[..16];
            // SAFETY: `out` holds sixteen words (sliced above); AVX-512F per the
            // module's rule.
            unsafe {
                let i = |v: Self| _mm512_cvttps_epi32(v.0);
                let rg = _mm512_or_si512(i(r), _mm512_slli_epi32::<8>(i(g)));
                let ba =
                    _mm512_or_si512(_mm512_slli_epi32::<16>(i(b)), _mm512_slli_epi32::<24>(i(a)));
                _mm512_storeu_si512(out.as_mut_ptr().cast(), _mm512_or_si512(rg, ba));
            }
        }
        /// A whole register of pixels inside `color` as one scatter (which writes
        /// the lanes of one pixel in lane order, as the trait asks), else one pixel
        /// at a time.
        #[inline(always)]
        fn write_pixels(words: &[u32; 16], at: &[u32], color: &mut [u8]) {
            if let Ok(at) = <&[u32; 16]>::try_from(at) {
                // SAFETY: sixteen words each; AVX-512F per the module's rule. The
                // scatter's pixels are below `color.len() / 4` (checked), so its
                // byte offsets, four a pixel, are inside `color`, and the indices
                // (below 2^30 where `color` fits the address space's half) are
                // nonnegative as i32.
                unsafe {
                    let idx = _mm512_loadu_si512(at.as_ptr().cast());
                    let last = _mm512_reduce_max_epu32(idx) as usize;
                    if last < color.len() / 4 && color.len() / 4 <= i32::MAX as usize {
                        let w = _mm512_loadu_si512(words.as_ptr().cast());
                        _mm512_i32scatter_epi32::<4>(color.as_mut_ptr().cast(), idx, w);
                        return;
                    }
                }
            }
            super::write_pixels_one_by_one(words, at, color)
        }
    }

    /// True when this CPU can run the AVX-512 paths (AVX-512F is all they use).
    pub fn available() -> bool {
        is_x86_feature_detected!("avx512f")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pow_log2_exp2_are_accurate() {
        let mut worst: f64 = 0.0;
        for i in 1..2000 {
            let x = i as f32 / 2000.0;
            for e in [0.5f32, 1.0, 2.0, 8.0, 24.0, 32.0, 64.0, 100.0, 128.0] {
                let got = Real::pow(x, e) as f64;
                let want = (x as f64).powf(e as f64);
                if want > 1e-30 {
                    worst = worst.max(((got - want) / want).abs());
                }
            }
        }
        assert!(worst < 2e-5, "worst relative error {worst}");
        assert_eq!(Real::pow(0.0f32, 0.0), 1.0);
        assert_eq!(Real::pow_uniform(0.0f32, 0.0), 1.0);
        assert_eq!(Real::pow_uniform(0.0f32, 3.0), 0.0);
        assert_eq!(Real::pow_uniform(1.0f32, 77.0), 1.0);
        assert_eq!(Real::pow_uniform(0.5f32, 3.0), 0.125);
        assert_eq!(Real::pow(0.0f32, 3.0), 0.0);
        assert_eq!(Real::pow(0.3f32, 0.0), 1.0);
        assert_eq!(Real::pow(1.0f32, 77.0), 1.0);
        assert_eq!(Real::log2(8.0f32), 3.0);
        assert_eq!(Real::log2(0.0f32), f32::NEG_INFINITY);
        assert_eq!(Real::exp2(-200.0f32), 0.0);
    }

    #[cfg(target_arch = "x86_64")]
    #[test]
    fn avx2_lanes_give_the_scalar_bits() {
        use avx2::F32x8;
        if !avx2::available() {
            return;
        }
        #[target_feature(enable = "avx2,fma")]
        /// # Safety
        /// the CPU must support AVX2 and FMA (checked by the test before the call).
        unsafe fn check(xs: &[f32; 8], es: &[f32; 8]) -> [f32; 8] {
            let x = F32x8::load(xs);
            let e = F32x8::load(es);
            let r = x.pow(e) + (x / e).sqrt().max(x) - x.round() * F32x8::splat(0.5);
            let mut out = [0.0; 8];
            r.store(&mut out);
            out
        }
        let mut rng = crate::test_rng::XorShift32(12345);
        let mut next = move || {
            let s = rng.next();
            s as f32 / u32::MAX as f32
        };
        for _ in 0..20000 {
            let xs: [f32; 8] = std::array::from_fn(|_| next() * 1.5);
            let es: [f32; 8] = std::array::from_fn(|_| (next() * 128.0).round());
            // SAFETY: AVX2 was detected above.
            let simd = unsafe { check(&xs, &es) };
            for k in 0..8 {
                let (x, e) = (xs[k], es[k]);
                let scalar = x.pow(e) + Real::max(Real::sqrt(x / e), x) - Real::round(x) * 0.5;
                assert_eq!(simd[k].to_bits(), scalar.to_bits(), "x {x} e {e}");
            }
        }
    }

    #[test]
    fn pow_uniform_is_accurate_and_never_subnormal() {
        let mut worst: f64 = 0.0;
        for i in 0..=4000 {
            let x = i as f32 / 4000.0;
            for e in [
                0.0f32, 0.5, 1.0, 2.0, 3.0, 7.0, 10.5, 30.0, 60.0, 128.0, 1000.0,
            ] {
                let got = Real::pow_uniform(x, e);
                assert!(got == 0.0 || got.is_normal(), "{x}^{e} = {got:e}");
                let want = (x as f64).powf(e as f64);
                if want > 1e-30 {
                    worst = worst.max(((got as f64 - want) / want).abs());
                } else {
                    // only powers that underflow the normal range are flushed
                    assert!(
                        want < 1e-37 || got > 0.0,
                        "{x}^{e} = {got:e}, want {want:e}"
                    );
                }
            }
        }
        // x^1000 multiplies x's half-ulp rounding of the products by up to ~2^10
        assert!(worst < 1e-4, "worst relative error {worst}");
    }

    /// Everything a lane type does, as one value per operation, for comparing lane
    /// types bit for bit.
    #[inline(always)]
    fn every_operation<R: Real>(x: R, e: R) -> [R; 17] {
        let v = V3::new(x, e, x - e).normalize_or_zero();
        [
            x.pow(e),
            (x / e).sqrt(),
            x.max(e),
            x.min(e),
            x.round(),
            x.log2(),
            (e * R::splat(0.25) - R::splat(16.0)).exp2(),
            R::select(x.le(e), x, e),
            R::select(
                R::or(x.eq(e), R::not(x.is_finite())),
                R::splat(1.0),
                R::splat(2.0),
            ),
            R::select(R::and(x.gt(R::splat(0.5)), e.gt(R::splat(8.0))), -x, e),
            v.x + v.y * R::splat(3.0),
            v.clamp01().z,
            x.frexp().0 + x.frexp().1,
            R::exp2_int(e.min(R::splat(100.0)).round() - R::splat(60.0)),
            x.pow_uniform(60.0),
            x.pow_uniform(7.0),
            x.pow_uniform(2.5),
        ]
    }

    /// Lanes of `xs` and `es` through [`every_operation`], scalar and with `L`, and
    /// the lanes' `any`/`all` against the scalar's.
    fn compare_lanes<L: Lanes>(xs: &[f32], es: &[f32], run: impl Fn(&[f32], &[f32]) -> Vec<f32>) {
        for (xs, es) in xs.chunks_exact(L::N).zip(es.chunks_exact(L::N)) {
            let simd = run(xs, es);
            for k in 0..L::N {
                let scalar = every_operation(xs[k], es[k]);
                for (op, want) in scalar.iter().enumerate() {
                    let got = simd[op * L::N + k];
                    assert_eq!(
                        got.to_bits(),
                        want.to_bits(),
                        "op {op}: x {:e} e {:e}: lanes {got:e}, scalar {want:e}",
                        xs[k],
                        es[k]
                    );
                }
            }
        }
    }

    /// Random inputs with the special values mixed in: NaN, signed zeros, infinities,
    /// subnormals, negatives, halves (for rounding) and equal pairs.
    fn special_inputs(n: usize) -> (Vec<f32>, Vec<f32>) {
        let special = [
            f32::NAN,
            -f32::NAN,
            0.0,
            -0.0,
            f32::INFINITY,
            f32::NEG_INFINITY,
            1e-40,
            -1e-40,
            f32::MIN_POSITIVE,
            -1.5,
            0.5,
            2.5,
            1.0,
            f32::MAX,
        ];
        let mut rng = crate::test_rng::XorShift32(0x9e37_79b9);
        let mut next = move || rng.next();
        let mut pick = |scale: f32| {
            let r = next();
            if r % 5 == 0 {
                special[(r >> 8) as usize % special.len()]
            } else {
                (next() as f32 / u32::MAX as f32) * scale
            }
        };
        let xs: Vec<f32> = (0..n).map(|_| pick(1.5)).collect();
        let es: Vec<f32> = (0..n)
            .map(|i| if i % 7 == 0 { xs[i] } else { pick(128.0) })
            .collect();
        (xs, es)
    }

    #[cfg(target_arch = "x86_64")]
    #[test]
    fn avx2_lanes_give_the_scalar_bits_on_every_operation() {
        use avx2::F32x8;
        if !avx2::available() {
            return;
        }
        #[target_feature(enable = "avx2,fma")]
        fn run(xs: &[f32], es: &[f32]) -> Vec<f32> {
            let r = every_operation(F32x8::load_lanes(xs), F32x8::load_lanes(es));
            let mut out = vec![0.0; r.len() * 8];
            for (v, o) in r.iter().zip(out.chunks_exact_mut(8)) {
                v.store_lanes(o);
            }
            out
        }
        let (xs, es) = special_inputs(8 * 4000);
        // SAFETY: AVX2 was detected above.
        compare_lanes::<F32x8>(&xs, &es, |x, e| unsafe { run(x, e) });
    }

    /// The portable lanes of 8 and of 16 through every operation, and their masks'
    /// all/any and RGBA packing, against the scalar reference: on every CPU.
    #[test]
    fn portable_lanes_give_the_scalar_bits() {
        fn check<const N: usize>() {
            let (xs, es) = special_inputs(N * 4000);
            compare_lanes::<Portable<N>>(&xs, &es, |xs, es| {
                let r = every_operation(Portable::<N>::load_lanes(xs), Portable::load_lanes(es));
                let mut out = vec![0.0; r.len() * N];
                for (v, o) in r.iter().zip(out.chunks_exact_mut(N)) {
                    v.store_lanes(o);
                }
                out
            });
            for xs in [
                [0.25f32; N],
                [0.75; N],
                std::array::from_fn(|i| i as f32 / (N - 1) as f32),
            ] {
                let x = Portable(xs);
                let m = x.gt(Portable::splat(0.5));
                assert_eq!(Portable::all(m), xs.iter().all(|&x| x > 0.5));
                assert_eq!(Portable::any(m), xs.iter().any(|&x| x > 0.5));
                let q = (x * Portable::splat(255.0)).round();
                let mut px = [0u32; N];
                Portable::pack_rgba8(
                    q,
                    q * Portable::splat(0.5),
                    Portable::splat(7.0),
                    q,
                    &mut px,
                );
                for (x, p) in xs.iter().zip(px) {
                    let q = (x * 255.0).round_ties_even();
                    let want = u32::from_le_bytes([q as u8, (q * 0.5) as u8, 7, q as u8]);
                    assert_eq!(p, want, "x {x}");
                }
            }
        }
        check::<8>();
        check::<16>();
    }

    #[cfg(target_arch = "x86_64")]
    #[test]
    fn avx512_lanes_give_the_scalar_bits_needs_avx512() {
        use avx512::F32x16;
        if !isa_or_skip(
            avx512::available(),
            "AVX-512",
            "avx512_lanes_give_the_scalar_bits",
        ) {
            return;
        }
        #[target_feature(enable = "avx512f")]
        fn run(xs: &[f32], es: &[f32]) -> Vec<f32> {
            let r = every_operation(F32x16::load_lanes(xs), F32x16::load_lanes(es));
            let mut out = vec![0.0; r.len() * 16];
            for (v, o) in r.iter().zip(out.chunks_exact_mut(16)) {
                v.store_lanes(o);
            }
            out
        }
        let (xs, es) = special_inputs(16 * 4000);
        // SAFETY: AVX-512F was detected above.
        compare_lanes::<F32x16>(&xs, &es, |x, e| unsafe { run(x, e) });

        // the masks' all/any and the RGBA packing
        #[target_feature(enable = "avx512f")]
        fn masks(xs: &[f32; 16]) -> (bool, bool, [u32; 16]) {
            let x = F32x16::load(xs);
            let m = x.gt(F32x16::splat(0.5));
            let q = (x * F32x16::splat(255.0)).round();
            let mut out = [0u32; 16];
            F32x16::pack_rgba8(q, q * F32x16::splat(0.5), F32x16::splat(7.0), q, &mut out);
            (F32x16::all(m), F32x16::any(m), out)
        }
        for xs in [
            [0.25f32; 16],
            [0.75; 16],
            std::array::from_fn(|i| i as f32 / 15.0),
        ] {
            // SAFETY: AVX-512F was detected above.
            let (all, any, px) = unsafe { masks(&xs) };
            assert_eq!(all, xs.iter().all(|&x| x > 0.5));
            assert_eq!(any, xs.iter().any(|&x| x > 0.5));
            for (x, p) in xs.iter().zip(px) {
                let q = (x * 255.0).round_ties_even();
                let want = u32::from_le_bytes([q as u8, (q * 0.5) as u8, 7, q as u8]);
                assert_eq!(p, want);
            }
        }
    }

    /// The sixteen-lane scatter writes what the pixel-at-a-time loop writes: whole
    /// registers and short ones, pixels repeated within a register (the later lane
    /// stays) and at the buffer's last pixel. A seeded loop.
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn scattered_pixels_are_the_ones_written_one_at_a_time_needs_avx512() {
        if !isa_or_skip(
            avx512::available(),
            "AVX-512",
            "scattered_pixels_are_the_ones_written_one_at_a_time",
        ) {
            return;
        }
        #[target_feature(enable = "avx512f")]
        /// # Safety
        /// the CPU must support AVX-512F (checked by the test before the call).
        unsafe fn wide(words: &[u32; 16], at: &[u32], color: &mut [u8]) {
            <avx512::F32x16 as Lanes>::write_pixels(words, at, color)
        }
        let mut rng = crate::test_rng::XorShift64(0x853c_49e6_748f_ea9b);
        let pixels = 37usize;
        for trial in 0..5000 {
            let words: [u32; 16] = std::array::from_fn(|_| rng.next() as u32);
            let at: [u32; 16] = std::array::from_fn(|k| match (trial + k) % 5 {
                0 => (pixels - 1) as u32,
                _ => (rng.next() % [4, pixels as u64][trial % 2]) as u32,
            });
            let len = [16, 16, 16, 7, 1][trial % 5];
            let mut want = vec![0u8; pixels * 4];
            for (&at, w) in at[..len].iter().zip(&words) {
                let at = at as usize * 4;
                want[at..at + 4].copy_from_slice(&w.to_le_bytes());
            }
            let mut got = vec![0u8; pixels * 4];
            // SAFETY: AVX-512F checked above.
            unsafe { wide(&words, &at[..len], &mut got) };
            assert_eq!(got, want, "trial {trial}");
        }
    }
}

//! The illumination model: OpenGL 2.1 fixed-function lighting (section 2.14.1), as
//! pure functions of a material, the lights, a position and a normal.
//!
//! Nothing here knows about pixels, vertices or rasters: the renderer calls
//! [`shade`] at vertices (Gouraud, flat) or at fragments (Phong).
//!
//! # Conventions
//!
//! Everything is in **eye space** (the camera at the origin looking down -z, as after
//! gluLookAt). Direction vectors point *away from the surface*: `to_light` from the
//! surface point towards the light, `to_eye` towards the viewer, `normal` out of the
//! front face. All of them are unit length unless a name says otherwise. Colors are
//! linear RGBA in [0, 1] per channel.
//!
//! The equation, per channel, for a point P with unit normal n:
//!
//! ```text
//! color = emission + ambient_m * ambient_scene
//!       + sum_i att_i * spot_i * ( ambient_m * ambient_i
//!                                + max(n.L_i, 0) * diffuse_m * diffuse_i
//!                                + f_i * max(n.h_i, 0)^shininess * specular_m * specular_i )
//! ```
//!
//! with `f_i = 1` where `n.L_i > 0`, else 0, and `x^0 = 1`.

use crate::lanes::{Power, Real, V3};
use glam::{Vec3, Vec4, Vec4Swizzles};

/// An RGBA color, linear, each channel nominally in [0, 1].
pub type Rgba = Vec4;

/// Surface reflectance as glMaterial defines it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    /// GL_AMBIENT: reflectance for ambient light, `ka` in the lecture.
    pub ambient: Rgba,
    /// GL_DIFFUSE: Lambertian reflectance `kd`; its alpha is the fragment's alpha.
    pub diffuse: Rgba,
    /// GL_SPECULAR: specular reflectance `ks`.
    pub specular: Rgba,
    /// GL_EMISSION: light the surface emits itself.
    pub emission: Rgba,
    /// GL_SHININESS: the specular exponent `alpha`, in [0, 128].
    pub shininess: f32,
}

impl Default for Material {
    /// OpenGL's default material.
    fn default() -> Self {
        Material {
            ambient: Vec4::new(0.2, 0.2, 0.2, 1.0),
            diffuse: Vec4::new(0.8, 0.8, 0.8, 1.0),
            specular: Vec4::new(0.0, 0.0, 0.0, 1.0),
            emission: Vec4::new(0.0, 0.0, 0.0, 1.0),
            shininess: 0.0,
        }
    }
}

impl Material {
    /// This material under `glColorMaterial(GL_FRONT_AND_BACK,
    /// GL_AMBIENT_AND_DIFFUSE)` with GL_COLOR_MATERIAL enabled: the current (vertex)
    /// color replaces the ambient and the diffuse reflectance, alpha included (the
    /// fragment's alpha is the diffuse alpha, so the color's). The caller builds it
    /// per vertex or fragment and shades with it; the equation is unchanged.
    pub fn with_color(&self, color: Rgba) -> Material {
        Material {
            ambient: color,
            diffuse: color,
            ..*self
        }
    }

    /// The lecture's rule that reflected light should not exceed the incident light:
    /// returns, for each RGB channel where `ka + kd + ks > 1`, the channel index and
    /// the sum.
    pub fn energy_excess(&self) -> Vec<(usize, f32)> {
        let sum = self.ambient.xyz() + self.diffuse.xyz() + self.specular.xyz();
        (0..3)
            .filter(|&c| sum[c] > 1.0 + 1e-6)
            .map(|c| (c, sum[c]))
            .collect()
    }
}

/// A light source as glLight defines it, in world space. The renderer transforms it
/// into eye space with the view matrix ([`EyeLight::from_world`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Light {
    /// GL_POSITION: homogeneous; `w = 0` is a directional light shining from direction
    /// `xyz` (towards the light), `w != 0` a positional light at `xyz / w`.
    pub position: Vec4,
    /// GL_AMBIENT
    pub ambient: Rgba,
    /// GL_DIFFUSE
    pub diffuse: Rgba,
    /// GL_SPECULAR
    pub specular: Rgba,
    /// GL_SPOT_DIRECTION: the axis of the spot cone, pointing away from the light.
    pub spot_direction: Vec3,
    /// GL_SPOT_EXPONENT, in [0, 128].
    pub spot_exponent: f32,
    /// GL_SPOT_CUTOFF in degrees: in [0, 90], or 180 for no spot cone.
    pub spot_cutoff: f32,
    /// GL_CONSTANT_, _LINEAR_ and _QUADRATIC_ATTENUATION: `[kc, kl, kq]`.
    pub attenuation: [f32; 3],
}

impl Default for Light {
    /// GL_LIGHT1..7's defaults: a black directional light from +z.
    fn default() -> Self {
        Light {
            position: Vec4::new(0.0, 0.0, 1.0, 0.0),
            ambient: Vec4::new(0.0, 0.0, 0.0, 1.0),
            diffuse: Vec4::new(0.0, 0.0, 0.0, 1.0),
            specular: Vec4::new(0.0, 0.0, 0.0, 1.0),
            spot_direction: Vec3::new(0.0, 0.0, -1.0),
            spot_exponent: 0.0,
            spot_cutoff: 180.0,
            attenuation: [1.0, 0.0, 0.0],
        }
    }
}

impl Light {
    /// A white directional light shining from `direction` (towards the light).
    pub fn directional(direction: Vec3, color: Vec3) -> Light {
        Light {
            position: direction.extend(0.0),
            diffuse: color.extend(1.0),
            specular: color.extend(1.0),
            ..Light::default()
        }
    }

    /// A point light at `position`.
    pub fn point(position: Vec3, color: Vec3) -> Light {
        Light {
            position: position.extend(1.0),
            diffuse: color.extend(1.0),
            specular: color.extend(1.0),
            ..Light::default()
        }
    }

    /// True for a directional light (GL_POSITION w = 0).
    pub fn is_directional(&self) -> bool {
        self.position.w == 0.0
    }

    /// True when the light has a spot cone (cutoff other than 180).
    pub fn is_spot(&self) -> bool {
        self.spot_cutoff != 180.0
    }
}

/// GL_LIGHT_MODEL state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightModel {
    /// GL_LIGHT_MODEL_AMBIENT: the scene's ambient light.
    pub ambient: Rgba,
    /// GL_LIGHT_MODEL_LOCAL_VIEWER: the view vector is `normalize(-P)` rather than +z.
    pub local_viewer: bool,
    /// GL_LIGHT_MODEL_TWO_SIDE: back faces are lit with the back material and -n.
    pub two_side: bool,
    /// GL_SEPARATE_SPECULAR_COLOR: specular is a secondary color, clamped on its own.
    pub separate_specular: bool,
}

impl Default for LightModel {
    /// OpenGL's defaults.
    fn default() -> Self {
        LightModel {
            ambient: Vec4::new(0.2, 0.2, 0.2, 1.0),
            local_viewer: false,
            two_side: false,
            separate_specular: false,
        }
    }
}

/// Which specular lobe to use.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Specular {
    /// Blinn 1977: `max(n.h, 0)^shininess` with `h = normalize(L + v)`: what OpenGL does.
    #[default]
    BlinnPhong,
    /// Phong 1975: `max(r.v, 0)^shininess` with `r = 2(n.L)n - L`, the lecture's form.
    Phong,
}

/// A light prepared for shading: in eye space, with the spot axis normalized and the
/// cosine of the cutoff precomputed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EyeLight {
    /// Eye-space homogeneous position (w = 0: directional).
    pub position: Vec4,
    /// Unit direction towards a directional light (unused for positional lights).
    pub direction: Vec3,
    pub ambient: Vec3,
    pub diffuse: Vec3,
    pub specular: Vec3,
    /// Unit eye-space spot axis.
    pub spot_direction: Vec3,
    pub spot_exponent: f32,
    /// `spot_exponent` prepared for [`Real::pow_by`].
    pub spot_power: Power,
    /// `None` for no cone (cutoff 180), else cos(cutoff).
    pub spot_cos_cutoff: Option<f32>,
    pub attenuation: [f32; 3],
}

impl EyeLight {
    /// Transforms a world-space light into eye space: the position by the whole view
    /// matrix and the spot direction by its upper-left 3x3 (what glLightfv does with
    /// the view matrix current).
    pub fn from_world(light: &Light, view: &glam::Mat4) -> EyeLight {
        let position = *view * light.position;
        let spot = glam::Mat3::from_mat4(*view) * light.spot_direction;
        let positional = position.w != 0.0;
        let position = if positional {
            // GL keeps the homogeneous position; dividing by w here is equivalent for
            // lighting (only xyz/w is used).
            (position.xyz() / position.w).extend(1.0)
        } else {
            position
        };
        EyeLight {
            position,
            direction: position.xyz().normalize_or_zero(),
            ambient: light.ambient.xyz(),
            diffuse: light.diffuse.xyz(),
            specular: light.specular.xyz(),
            spot_direction: spot.normalize_or_zero(),
            spot_exponent: light.spot_exponent,
            spot_power: Power::new(light.spot_exponent),
            spot_cos_cutoff: light
                .is_spot()
                .then(|| (light.spot_cutoff as f64).to_radians().cos() as f32),
            attenuation: light.attenuation,
        }
    }

    /// True for a positional (point or spot) light.
    pub fn is_positional(&self) -> bool {
        self.position.w != 0.0
    }
}

/// Everything [`shade`] needs besides the surface point: the eye-space lights and the
/// light model.
#[derive(Clone, Debug, PartialEq)]
pub struct Lighting {
    pub scene_ambient: Vec3,
    pub lights: Vec<EyeLight>,
    pub local_viewer: bool,
    pub separate_specular: bool,
    pub specular: Specular,
}

impl Lighting {
    /// Prepares world-space lights for shading under the given view matrix.
    pub fn new(
        model: &LightModel,
        lights: &[Light],
        view: &glam::Mat4,
        specular: Specular,
    ) -> Self {
        Lighting {
            scene_ambient: model.ambient.xyz(),
            lights: lights
                .iter()
                .map(|l| EyeLight::from_world(l, view))
                .collect(),
            local_viewer: model.local_viewer,
            separate_specular: model.separate_specular,
            specular,
        }
    }
}

/// The result of the lighting equation at one point, already clamped to [0, 1].
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Shade {
    /// Primary color (rgb) and alpha: emission, ambient, diffuse, and the specular
    /// term too unless separate specular is on.
    pub primary: Vec4,
    /// Secondary color: the specular terms under separate specular, else zero.
    pub secondary: Vec3,
}

impl Shade {
    /// The final fragment color: `clamp(primary + secondary)`, alpha from primary.
    pub fn color(&self) -> Vec4 {
        (self.primary.xyz() + self.secondary)
            .clamp(Vec3::ZERO, Vec3::ONE)
            .extend(self.primary.w)
    }

    /// Linear interpolation helper used by clipping and Gouraud interpolation.
    pub fn weighted(a: &Shade, wa: f32, b: &Shade, wb: f32, c: &Shade, wc: f32) -> Shade {
        Shade {
            primary: a.primary * wa + b.primary * wb + c.primary * wc,
            secondary: a.secondary * wa + b.secondary * wb + c.secondary * wc,
        }
    }
}

/// Direction from the surface to the viewer: `normalize(-pos_eye)` for a local viewer,
/// else the constant +z of GL's infinite viewer.
pub fn to_eye(pos_eye: Vec3, local_viewer: bool) -> Vec3 {
    if local_viewer {
        (-pos_eye).normalize_or_zero()
    } else {
        Vec3::Z
    }
}

/// Mirror reflection of `s` (pointing away from the surface) about the unit normal
/// `n`: `r = 2(s.n)n - s`.
pub fn reflect(s: Vec3, n: Vec3) -> Vec3 {
    2.0 * s.dot(n) * n - s
}

/// Blinn's half vector `normalize(L + v)`.
pub fn half_vector(to_light: Vec3, to_eye: Vec3) -> Vec3 {
    (to_light + to_eye).normalize_or_zero()
}

/// Attenuation `1 / (kc + kl d + kq d^2)` for a light at distance `d`.
pub fn attenuation(k: [f32; 3], distance: f32) -> f32 {
    1.0 / (k[0] + k[1] * distance + k[2] * distance * distance)
}

/// The spot factor: 1 without a cone; otherwise `max(c, 0)^exponent` where
/// `c = (-L).axis > cos(cutoff)`, else 0.
pub fn spot_factor(to_light: Vec3, axis: Vec3, cos_cutoff: Option<f32>, exponent: f32) -> f32 {
    match cos_cutoff {
        None => 1.0,
        Some(cos_cutoff) => {
            let c = (-to_light).dot(axis);
            if c > cos_cutoff {
                power(c.max(0.0), exponent)
            } else {
                0.0
            }
        }
    }
}

/// `x^e` for `x >= 0`, with OpenGL's convention `0^0 = 1`. It is
/// [`Real::pow_uniform`] (repeated squaring for an integral `e`, else `exp2(e log2
/// x)` with polynomial log2 and exp2, about 1e-6 relative), not `powf`, so that the
/// SIMD paths give the same bits.
pub fn power(x: f32, e: f32) -> f32 {
    Real::pow_uniform(x.max(0.0), e)
}

/// Lambert's cosine factor `max(n.L, 0)`.
pub fn lambert(normal: Vec3, to_light: Vec3) -> f32 {
    normal.dot(to_light).max(0.0)
}

/// The specular factor of one light (without colors): zero where `n.L <= 0`.
pub fn specular_factor(
    model: Specular,
    normal: Vec3,
    to_light: Vec3,
    to_eye: Vec3,
    shininess: f32,
) -> f32 {
    let n_dot_l = normal.dot(to_light);
    if n_dot_l <= 0.0 {
        return 0.0;
    }
    let cosine = match model {
        Specular::BlinnPhong => normal.dot(half_vector(to_light, to_eye)),
        Specular::Phong => reflect(to_light, normal).dot(to_eye),
    };
    power(cosine.max(0.0), shininess)
}

/// The whole lighting equation at eye-space point `pos_eye` with unit normal `normal`
/// (already negated for a back face lit two-sided), for `material`.
///
/// A zero normal (a degenerate input) leaves only emission and ambient terms.
pub fn shade(material: &Material, lighting: &Lighting, pos_eye: Vec3, normal: Vec3) -> Shade {
    // `f32::mul_add` is a call to the C library's `fmaf` unless compiled for FMA
    // (a third slower on the scalar path): compiled for it where the CPU has it
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("fma") {
        #[target_feature(enable = "fma")]
        unsafe fn shade_fma(m: &Material, l: &Lighting, p: Vec3, n: Vec3) -> Shade {
            shade_scalar(m, l, p, n)
        }
        // SAFETY: FMA was just detected.
        return unsafe { shade_fma(material, lighting, pos_eye, normal) };
    }
    shade_scalar(material, lighting, pos_eye, normal)
}

/// [`shade`], with [`shade_lanes`] on one lane.
#[inline(always)]
fn shade_scalar(material: &Material, lighting: &Lighting, pos_eye: Vec3, normal: Vec3) -> Shade {
    shade_lanes::<f32>(material, lighting, V3::splat(pos_eye), V3::splat(normal)).into()
}

impl From<ShadeLanes<f32>> for Shade {
    fn from(s: ShadeLanes<f32>) -> Shade {
        Shade {
            primary: s.primary.to_vec3().extend(s.alpha),
            secondary: s.secondary.to_vec3(),
        }
    }
}

/// The lighting equation at a fragment of a Phong-shaded triangle: [`shade`] of
/// the unit normal and viewer direction of [`unit_normal_and_view`] (so `normal`,
/// the interpolated one, need not be of unit length), the normal negated for a
/// back-lit fragment (`back`, whose material the caller passes).
pub fn shade_fragment(
    material: &Material,
    lighting: &Lighting,
    pos_eye: Vec3,
    normal: Vec3,
    back: bool,
) -> Shade {
    #[inline(always)]
    fn scalar(m: &Material, l: &Lighting, p: Vec3, n: Vec3, back: bool) -> Shade {
        let (n, v) = unit_normal_and_view(V3::<f32>::splat(n), V3::splat(p), l.local_viewer);
        let n = if back { n.neg() } else { n };
        let terms = MaterialTerms::new(m, l);
        terms
            .end(terms.lights(V3::splat(p), n, v, terms.sums()))
            .into()
    }
    // (compiled for FMA where the CPU has it, as `shade`)
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("fma") {
        #[target_feature(enable = "fma")]
        unsafe fn fma(m: &Material, l: &Lighting, p: Vec3, n: Vec3, back: bool) -> Shade {
            scalar(m, l, p, n, back)
        }
        // SAFETY: FMA was just detected.
        return unsafe { fma(material, lighting, pos_eye, normal, back) };
    }
    scalar(material, lighting, pos_eye, normal, back)
}

/// [`shade`]'s result for a group of lanes: clamped primary and secondary colors.
#[derive(Clone, Copy, Debug)]
pub struct ShadeLanes<R> {
    pub primary: V3<R>,
    pub secondary: V3<R>,
    pub alpha: f32,
}

/// The lighting equation for several points at once (one per lane of `R`); with
/// `R = f32` it is [`shade`]. Every lane follows the same operations as the scalar
/// code, so the SIMD instantiations give the same bits.
///
/// It is [`MaterialTerms::start`], [`MaterialTerms::light_with`] for each light and
/// [`MaterialTerms::end`]: a caller with many lanes can also run each light over
/// all of them before the next (the sums between lights are f32 either way, so the
/// bits are the same).
#[inline(always)]
pub fn shade_lanes<R: Real>(
    material: &Material,
    lighting: &Lighting,
    pos_eye: V3<R>,
    normal: V3<R>,
) -> ShadeLanes<R> {
    let terms = MaterialTerms::new(material, lighting);
    let (v, sums) = terms.start(pos_eye);
    terms.end(terms.lights(pos_eye, normal, v, sums))
}

/// The unit normal and the unit vector to the viewer at a fragment, from its
/// interpolated normal (of any length) and eye-space position, for
/// [`shade_fragment`]: each normalized as [`V3::normalize_or_zero`] does, but for a
/// local viewer both from one division, where both lengths are in
/// `(2^-63, 2^63]` (at every point but degenerate ones, which go the other way):
/// `r = 1 / (|n| |p|)`, then `1/|n| = r |p|` and `1/|p| = r |n|`. Every such
/// product and quotient is a normal number, so nothing needs the zero case's
/// selects. An infinite viewer's direction is `+z`.
#[inline(always)]
pub fn unit_normal_and_view<R: Real>(
    normal: V3<R>,
    pos_eye: V3<R>,
    local_viewer: bool,
) -> (V3<R>, V3<R>) {
    if !local_viewer {
        return (normal.normalize_or_zero(), V3::splat(Vec3::Z));
    }
    let to_eye = pos_eye.neg();
    let (ln, lp) = (normal.length(), to_eye.length());
    // (functions, not closures, marked to be inlined: a closure left out of line
    // is not compiled for the SIMD caller's target features)
    #[inline(always)]
    fn inside<R: Real>(x: R) -> R::Mask {
        // (2^-63, 2^63] (NaN is not in range)
        R::and(
            x.gt(R::splat(2f32.powi(-63))),
            x.le(R::splat(2f32.powi(63))),
        )
    }
    #[inline(always)]
    fn shared<R: Real>(normal: V3<R>, to_eye: V3<R>, ln: R, lp: R) -> (V3<R>, V3<R>) {
        let r = R::splat(1.0) / (ln * lp);
        (normal.scale(r * lp), to_eye.scale(r * ln))
    }
    let in_range = R::and(inside(ln), inside(lp));
    if R::all(in_range) {
        return shared(normal, to_eye, ln, lp);
    }
    // (the lanes out of range take the divisions one at a time)
    let (n, v) = shared(normal, to_eye, ln, lp);
    let (n_alone, v_alone) = (normal.normalize_or_zero(), to_eye.normalize_or_zero());
    (
        V3::select(in_range, n, n_alone),
        V3::select(in_range, v, v_alone),
    )
}

/// What one light's terms take from it and the material, the same for every lane
/// ([`MaterialTerms::light_terms`]): the light's colors times the material's,
/// `1 / kc`, and the light's [`LightShape`].
#[derive(Clone, Copy, Debug)]
pub struct LightTerms {
    pub ambient: Vec3,
    pub diffuse: Vec3,
    pub specular: Vec3,
    pub inv_kc: f32,
    pub shape: LightShape,
}

/// Which of [`MaterialTerms::incidence`]'s branches a light takes
/// ([`LightShape::of`]). Where a loop over many lanes is compiled once for a shape
/// that is a constant there (as [`LightShape::ATTENUATED`]), the branches fold away
/// and only that shape's operations are left (the job llvmpipe's JIT does for each
/// light state); the same shape read at run time takes the same operations, so the
/// bits are the same either way.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LightShape {
    /// Positional (w != 0), else directional.
    pub positional: bool,
    /// A positional light with a linear or quadratic attenuation term.
    pub attenuated: bool,
    /// A spot cone (cutoff below 180).
    pub spot: bool,
    /// A directional light's direction is not zero (so `L.L` is 1).
    pub unit: bool,
}

impl LightShape {
    /// A directional light without a spot cone.
    pub const DIRECTIONAL: LightShape = LightShape {
        positional: false,
        attenuated: false,
        spot: false,
        unit: true,
    };
    /// A point light with constant attenuation only.
    pub const POSITIONAL: LightShape = LightShape {
        positional: true,
        attenuated: false,
        spot: false,
        unit: true,
    };
    /// A point light with linear or quadratic attenuation.
    pub const ATTENUATED: LightShape = LightShape {
        positional: true,
        attenuated: true,
        spot: false,
        unit: true,
    };

    pub fn of(light: &EyeLight) -> LightShape {
        let positional = light.is_positional();
        let k = light.attenuation;
        LightShape {
            positional,
            attenuated: positional && !(k[1] == 0.0 && k[2] == 0.0),
            spot: light.spot_cos_cutoff.is_some(),
            // (a positional light's L is zero only at the light, lane by lane)
            unit: positional || light.direction != Vec3::ZERO,
        }
    }
}

/// What a light's terms take of the unit vectors at a point
/// ([`MaterialTerms::incidence`]): `n.L`, and for Blinn-Phong `n.H` and `H.H` with
/// `H = L + v`, for Phong `r.v` (and 0).
#[derive(Clone, Copy, Debug)]
pub struct Cosines<R> {
    pub n_dot_l: R,
    pub a: R,
    pub b: R,
}

/// What every light's terms take of the viewer at a point
/// ([`MaterialTerms::incidence`]): the unit direction to it `v` (zero at the eye),
/// `n.v` for the unit normal, and `v.v`.
#[derive(Clone, Copy, Debug)]
pub struct ViewTerms<R> {
    pub v: V3<R>,
    pub n_dot_v: R,
    pub v_dot_v: R,
}

impl<R: Real> ViewTerms<R> {
    #[inline(always)]
    pub fn new(normal: V3<R>, v: V3<R>) -> ViewTerms<R> {
        ViewTerms {
            v,
            n_dot_v: normal.dot_fused(v),
            v_dot_v: v.dot_fused(v),
        }
    }
}

/// The running sums of the lighting equation: primary and secondary colors.
#[derive(Clone, Copy, Debug)]
pub struct Sums<R> {
    pub primary: V3<R>,
    pub secondary: V3<R>,
}

/// What the lighting equation takes from a material and the light model once for
/// every lane and light.
#[derive(Clone, Copy, Debug)]
pub struct MaterialTerms<'a> {
    material: &'a Material,
    lighting: &'a Lighting,
    exponent: SpecularExponent,
    /// The lighting's specular model and separate-specular switch, copied so
    /// that [`MaterialTerms::common`] can make them constants.
    specular: Specular,
    separate_specular: bool,
}

/// The specular exponent the lighting equation raises its cosine to, worked out
/// once for a material's shininess ([`SpecularExponent::new`]; its [`Power`] takes
/// a call of the C library's `exp2`, which a caller shading many batches of one
/// material keeps instead of redoing).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpecularExponent {
    /// An odd integral shininess (Blinn-Phong raises the cosine, not its square).
    odd: bool,
    power: Power,
}

impl SpecularExponent {
    pub fn new(shininess: f32, specular: Specular) -> SpecularExponent {
        let odd = shininess.fract() == 0.0 && shininess % 2.0 == 1.0;
        // the Blinn-Phong lobe raises cos^2 (see `add_light`)
        let power = match specular {
            Specular::BlinnPhong if !odd => Power::new(0.5 * shininess),
            _ => Power::new(shininess),
        };
        SpecularExponent { odd, power }
    }
}

/// The specular lobe of the lighting equation: the factor that multiplies a
/// light's specular color times the material's ([`MaterialTerms::lights_with`]).
/// GL's is [`GlLobe`]; a surface model beyond GL (an anisotropic highlight) gives
/// its own, and every other term stays the equation's.
pub trait Lobe<R: Real> {
    /// The factor for `light` at `pos_eye`, with the light's [`Cosines`] and the
    /// unit direction `v` to the viewer (GL's: +z for an infinite viewer).
    fn factor(
        &self,
        terms: &MaterialTerms<'_>,
        c: &Cosines<R>,
        light: &EyeLight,
        pos_eye: V3<R>,
        v: V3<R>,
    ) -> R;
}

/// GL's specular lobe, [`MaterialTerms::gl_factor`].
#[derive(Clone, Copy, Debug)]
pub struct GlLobe;

impl<R: Real> Lobe<R> for GlLobe {
    #[inline(always)]
    fn factor(
        &self,
        terms: &MaterialTerms<'_>,
        c: &Cosines<R>,
        _: &EyeLight,
        _: V3<R>,
        _: V3<R>,
    ) -> R {
        terms.gl_factor(c)
    }
}

impl<'a> MaterialTerms<'a> {
    #[inline(always)]
    pub fn new(material: &'a Material, lighting: &'a Lighting) -> MaterialTerms<'a> {
        let exponent = SpecularExponent::new(material.shininess, lighting.specular);
        MaterialTerms::with_exponent(material, lighting, exponent)
    }

    /// [`MaterialTerms::new`] with the material's exponent already worked out
    /// (`exponent` must be [`SpecularExponent::new`] of its shininess and the
    /// lighting's specular model).
    #[inline(always)]
    pub fn with_exponent(
        material: &'a Material,
        lighting: &'a Lighting,
        exponent: SpecularExponent,
    ) -> MaterialTerms<'a> {
        MaterialTerms {
            material,
            lighting,
            exponent,
            specular: lighting.specular,
            separate_specular: lighting.separate_specular,
        }
    }

    /// These terms rebuilt with their model a constant where it is the common one:
    /// Blinn-Phong with an exponent raised by squaring (not odd) and no separate
    /// specular color. Where a loop over lanes is compiled around the copy
    /// (inlined), only that model's operations are left in it (as
    /// [`LightShape`] does for the lights); `None` for any other model. The same
    /// model, so the same bits.
    #[inline(always)]
    pub fn common(&self) -> Option<MaterialTerms<'a>> {
        match (self.specular, self.exponent, self.separate_specular) {
            (
                Specular::BlinnPhong,
                SpecularExponent {
                    odd: false,
                    power: Power::Squares { n, floor },
                },
                false,
            ) => Some(MaterialTerms {
                exponent: SpecularExponent {
                    odd: false,
                    power: Power::Squares { n, floor },
                },
                specular: Specular::BlinnPhong,
                separate_specular: false,
                ..*self
            }),
            _ => None,
        }
    }

    /// Whether the specular terms go to the secondary color
    /// ([`LightModel`]'s separate specular).
    #[inline(always)]
    pub fn separate_specular(&self) -> bool {
        self.separate_specular
    }

    /// The direction to the viewer, and the sums before any light
    /// ([`MaterialTerms::sums`]).
    #[inline(always)]
    pub fn start<R: Real>(&self, pos_eye: V3<R>) -> (V3<R>, Sums<R>) {
        let v = if self.lighting.local_viewer {
            pos_eye.neg().normalize_or_zero()
        } else {
            V3::splat(Vec3::Z)
        };
        (v, self.sums())
    }

    /// The sums before any light: emission plus the scene's ambient light on the
    /// material.
    #[inline(always)]
    pub fn sums<R: Real>(&self) -> Sums<R> {
        let (material, lighting) = (self.material, self.lighting);
        let ambient_m = V3::<R>::splat(material.ambient.xyz());
        let primary = V3::<R>::splat(material.emission.xyz())
            .add(ambient_m.mul(V3::splat(lighting.scene_ambient)));
        let secondary = V3::splat(Vec3::ZERO);
        Sums { primary, secondary }
    }

    /// What `light`'s terms take from it and the material.
    #[inline(always)]
    pub fn light_terms(&self, light: &EyeLight) -> LightTerms {
        let m = self.material;
        LightTerms {
            ambient: m.ambient.xyz() * light.ambient,
            diffuse: m.diffuse.xyz() * light.diffuse,
            specular: m.specular.xyz() * light.specular,
            inv_kc: 1.0 / light.attenuation[0],
            shape: LightShape::of(light),
        }
    }

    /// The sums with every light's terms added, one light after the other
    /// ([`MaterialTerms::light_with`]), at `pos_eye` with unit `normal` and viewer
    /// direction `v` (from [`MaterialTerms::start`]).
    #[inline(always)]
    pub fn lights<R: Real>(
        &self,
        pos_eye: V3<R>,
        normal: V3<R>,
        v: V3<R>,
        sums: Sums<R>,
    ) -> Sums<R> {
        self.lights_with(pos_eye, normal, v, sums, &GlLobe)
    }

    /// [`MaterialTerms::lights`] with the specular factor of `lobe` in place of
    /// GL's: every other term (emission, ambient, diffuse, attenuation, spot,
    /// separate specular, clamping) is this equation's.
    #[inline(always)]
    pub fn lights_with<R: Real, L: Lobe<R>>(
        &self,
        pos_eye: V3<R>,
        normal: V3<R>,
        v: V3<R>,
        sums: Sums<R>,
        lobe: &L,
    ) -> Sums<R> {
        let view = ViewTerms::new(normal, v);
        // (a loop, not a fold: its closure would be compiled without the SIMD
        // caller's target features)
        let mut sums = sums;
        for light in &self.lighting.lights {
            sums = self.light_with(
                &self.light_terms(light),
                light,
                pos_eye,
                normal,
                &view,
                sums,
                lobe,
            );
        }
        sums
    }

    /// The sums with `light`'s terms added, at `pos_eye` with unit `normal` and the
    /// viewer's [`ViewTerms`], its specular factor `lobe`'s; `light_terms` is
    /// [`MaterialTerms::light_terms`] of the light. It is
    /// [`MaterialTerms::incidence`] then (where the light reaches some lane)
    /// [`MaterialTerms::add_terms`].
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub fn light_with<R: Real, L: Lobe<R>>(
        &self,
        light_terms: &LightTerms,
        light: &EyeLight,
        pos_eye: V3<R>,
        normal: V3<R>,
        view: &ViewTerms<R>,
        sums: Sums<R>,
        lobe: &L,
    ) -> Sums<R> {
        let (c, k) = self.incidence(light_terms, light, pos_eye, normal, view);
        if !R::any(R::not(k.eq(R::splat(0.0)))) {
            return sums;
        }
        let f = lobe.factor(self, &c, light, pos_eye, view.v);
        self.add_terms(light_terms, c.n_dot_l, f, k, sums)
    }

    /// What `light`'s terms take of the geometry at `pos_eye` with unit `normal`
    /// and the viewer's [`ViewTerms`]: the [`Cosines`], and the light's
    /// attenuation times its spot factor.
    ///
    /// The unit vector to the light, `L = d / |d|` for `d` from the point to a
    /// positional light (zero at the light itself), is never formed: its products
    /// are those of `d` over `|d|`, `n.L = (n.d) / |d|` and `L.v = (d.v) / |d|`,
    /// worked out while the square root and the division run. Then Blinn-Phong's
    /// `H = L + v` gives `n.H = n.L + n.v` and `H.H = L.L + 2 L.v + v.v` with `L.L`
    /// 1 (0 where there is no `L`), and Phong's `r = 2 (n.L) n - L` gives
    /// `r.v = 2 (n.L)(n.v) - L.v`. The attenuation's `kc + kl d + kq d^2` is
    /// summed as `kl d + (kq d^2 + kc)`, the part without `d` before the root.
    ///
    /// Its branches follow `light_terms.shape`, which must be
    /// [`LightShape::of`] the light (as [`MaterialTerms::light_terms`] gives it).
    #[inline(always)]
    pub fn incidence<R: Real>(
        &self,
        light_terms: &LightTerms,
        light: &EyeLight,
        pos_eye: V3<R>,
        normal: V3<R>,
        view: &ViewTerms<R>,
    ) -> (Cosines<R>, R) {
        let (zero, one) = (R::splat(0.0), R::splat(1.0));
        let shape = light_terms.shape;
        // n.L, L.v, L.L, the spot axis' -L.s, and the attenuation
        let (n_dot_l, l_dot_v, l_dot_l, spot_cos, att) = if shape.positional {
            let d = V3::<R>::splat(light.position.xyz()).sub(pos_eye);
            let d2 = d.dot_fused(d);
            let (n_dot_d, d_dot_v) = (normal.dot_fused(d), d.dot_fused(view.v));
            let dist = d2.sqrt();
            let far = dist.gt(zero);
            let k = light.attenuation;
            let (inv_dist, att) = if !shape.attenuated {
                (one / dist, R::splat(light_terms.inv_kc))
            } else {
                // 1/d and 1/(kc + kl d + kq d^2) from one division:
                // r = 1/(d q), then 1/d = r q and 1/q = r d
                let q = R::splat(k[1]).mul_add(dist, R::splat(k[2]).mul_add(d2, R::splat(k[0])));
                let r = one / (dist * q);
                (
                    r * q,
                    R::select(far, r * dist, R::splat(light_terms.inv_kc)),
                )
            };
            let over = |x: R| R::select(far, x * inv_dist, zero);
            let spot_cos = match shape.spot {
                false => zero,
                true => over(-d.dot_fused(V3::splat(light.spot_direction))),
            };
            (
                over(n_dot_d),
                over(d_dot_v),
                R::select(far, one, zero),
                spot_cos,
                att,
            )
        } else {
            let l = V3::<R>::splat(light.direction);
            let spot_cos = match shape.spot {
                false => zero,
                true => -l.dot_fused(V3::splat(light.spot_direction)),
            };
            let unit = if shape.unit { 1.0 } else { 0.0 };
            (
                normal.dot_fused(l),
                l.dot_fused(view.v),
                R::splat(unit),
                spot_cos,
                one,
            )
        };
        let spot = match light.spot_cos_cutoff.filter(|_| shape.spot) {
            None => one,
            Some(cos_cutoff) => {
                let inside = spot_cos.gt(R::splat(cos_cutoff));
                let f = spot_cos.max(zero).pow_by(&light.spot_power);
                R::select(inside, f, zero)
            }
        };
        let c = match self.specular {
            // (n.h)^s with h = H/|H| is ((n.H)^2 / H.H)^(s/2) (with n.H > 0): no
            // square root, one division
            Specular::BlinnPhong => Cosines {
                n_dot_l,
                a: n_dot_l + view.n_dot_v,
                b: l_dot_v.mul_add(R::splat(2.0), l_dot_l + view.v_dot_v),
            },
            Specular::Phong => Cosines {
                n_dot_l,
                a: (n_dot_l * R::splat(2.0)).mul_add(view.n_dot_v, -l_dot_v),
                b: zero,
            },
        };
        (c, att * spot)
    }

    /// The sums with the terms of a light (`light_terms`) added, of its cosines `c`
    /// and attenuation times spot factor `k` ([`MaterialTerms::incidence`]).
    #[inline(always)]
    pub fn add_light<R: Real>(
        &self,
        light_terms: &LightTerms,
        c: Cosines<R>,
        k: R,
        sums: Sums<R>,
    ) -> Sums<R> {
        self.add_terms(light_terms, c.n_dot_l, self.gl_factor(&c), k, sums)
    }

    /// GL's specular factor of a light from its [`Cosines`]: Blinn-Phong's
    /// `max(n.h, 0)^shininess` or Phong's `max(r.v, 0)^shininess` (not yet zeroed
    /// where `n.L <= 0`: [`MaterialTerms::add_terms`] does that for every lobe).
    #[inline(always)]
    pub fn gl_factor<R: Real>(&self, c: &Cosines<R>) -> R {
        let zero = R::splat(0.0);
        match self.specular {
            Specular::BlinnPhong => {
                let (n_dot_h, h_dot_h) = (c.a, c.b);
                let up = R::and(n_dot_h.gt(zero), h_dot_h.gt(zero));
                let cos2 = R::select(up, n_dot_h * n_dot_h / h_dot_h, zero);
                if self.exponent.odd {
                    // an odd integral exponent: s/2 is not, so back to the cosine
                    cos2.sqrt().pow_by(&self.exponent.power)
                } else {
                    cos2.pow_by(&self.exponent.power)
                }
            }
            Specular::Phong => c.a.max(zero).pow_by(&self.exponent.power),
        }
    }

    /// The sums with the terms of a light (`light_terms`) added: its ambient
    /// term, its diffuse term of `n_dot_l`, and its specular term of the lobe's
    /// factor `f` (zero where `n.L <= 0`), each times `k`, its attenuation times
    /// spot factor; the specular term goes to the secondary color with
    /// [`LightModel`]'s separate specular.
    #[inline(always)]
    pub fn add_terms<R: Real>(
        &self,
        light_terms: &LightTerms,
        n_dot_l: R,
        f: R,
        k: R,
        sums: Sums<R>,
    ) -> Sums<R> {
        let Sums {
            mut primary,
            mut secondary,
        } = sums;
        let zero = R::splat(0.0);
        let lit = R::not(k.eq(zero));
        let ambient = V3::<R>::splat(light_terms.ambient);
        let diffuse = V3::<R>::splat(light_terms.diffuse);
        let specular = V3::<R>::splat(light_terms.specular);
        let f = R::select(n_dot_l.gt(zero), f, zero);
        // primary + ambient k + diffuse (n.L) k, fused; a light without an
        // ambient color (GL's default) adds no ambient term, so none is summed
        let ambient_sum = if light_terms.ambient == Vec3::ZERO {
            primary
        } else {
            ambient.mul_add(k, primary)
        };
        let ad = diffuse.mul_add(n_dot_l.max(zero) * k, ambient_sum);
        let fk = f * k;
        // (where every lane is lit the selects would take every lane of the sum)
        let all = R::all(lit);
        let keep_unlit = |sum: V3<R>, old: V3<R>| if all { sum } else { V3::select(lit, sum, old) };
        if self.separate_specular {
            primary = keep_unlit(ad, primary);
            secondary = keep_unlit(specular.mul_add(fk, secondary), secondary);
        } else {
            primary = keep_unlit(specular.mul_add(fk, ad), primary);
        }
        Sums { primary, secondary }
    }

    /// The sums clamped, with the material's alpha.
    #[inline(always)]
    pub fn end<R: Real>(&self, sums: Sums<R>) -> ShadeLanes<R> {
        ShadeLanes {
            primary: sums.primary.clamp01(),
            secondary: sums.secondary.clamp01(),
            alpha: self.material.diffuse.w.clamp(0.0, 1.0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Mat4;

    fn white_dir(dir: Vec3) -> Light {
        Light::directional(dir, Vec3::ONE)
    }

    fn lighting(lights: &[Light], model: LightModel) -> Lighting {
        Lighting::new(&model, lights, &Mat4::IDENTITY, Specular::BlinnPhong)
    }

    fn close(a: Vec3, b: Vec3) -> bool {
        (a - b).abs().max_element() < 1e-6
    }

    fn matte(diffuse: Vec3) -> Material {
        Material {
            ambient: Vec4::new(0.0, 0.0, 0.0, 1.0),
            diffuse: diffuse.extend(1.0),
            specular: Vec4::new(0.0, 0.0, 0.0, 1.0),
            emission: Vec4::new(0.0, 0.0, 0.0, 1.0),
            shininess: 0.0,
        }
    }

    const NO_AMBIENT: LightModel = LightModel {
        ambient: Vec4::new(0.0, 0.0, 0.0, 1.0),
        local_viewer: false,
        two_side: false,
        separate_specular: false,
    };

    /// `MaterialTerms::incidence` never forms the unit vector to the light: its
    /// cosines against the textbook vectors, `L = d / |d|`, `H = L + v` and
    /// `r = 2 (n.L) n - L`, for positional lights (some at the point itself) with and
    /// without attenuation, directional ones (one with no direction) and spots,
    /// viewers at a distance and at the eye. A seeded loop; within a few 1e-6.
    #[test]
    fn incidence_cosines_are_the_vector_ones() {
        let mut rng = crate::test_rng::XorShift64(0x2545_f491_4f6c_dd1d);
        let material = Material::default();
        for trial in 0..4000 {
            let (n, p) = (rng.unit_vector(), rng.unit_vector() * 3.0);
            let v = if trial % 7 == 0 {
                Vec3::ZERO
            } else {
                rng.unit_vector()
            };
            let position = match trial % 5 {
                0 => (rng.unit_vector() * 2.0).extend(0.0),
                1 if trial % 10 == 1 => Vec4::ZERO,
                2 => p.extend(1.0),
                _ => (p + rng.unit_vector() * (0.1 + 4.0 * rng.unit())).extend(1.0),
            };
            let light = Light {
                position,
                spot_cutoff: if trial % 3 == 0 { 40.0 } else { 180.0 },
                spot_exponent: 2.0,
                spot_direction: rng.unit_vector(),
                // (both attenuated and constant ones: `LightShape::attenuated`)
                attenuation: [1.0, 0.5 * (trial % 2) as f32, 0.25 * (trial / 2 % 2) as f32],
                ..Light::default()
            };
            for specular in [Specular::BlinnPhong, Specular::Phong] {
                let lighting = Lighting::new(
                    &LightModel::default(),
                    &[light],
                    &glam::Mat4::IDENTITY,
                    specular,
                );
                let eye = lighting.lights[0];
                let terms = MaterialTerms::new(&material, &lighting);
                let lt = terms.light_terms(&eye);
                let view = ViewTerms::new(V3::<f32>::splat(n), V3::splat(v));
                let (c, k) = terms.incidence(&lt, &eye, V3::splat(p), V3::splat(n), &view);
                let l = if eye.is_positional() {
                    (eye.position.xyz() - p).normalize_or_zero()
                } else {
                    eye.direction
                };
                let (a, b) = match specular {
                    Specular::BlinnPhong => (n.dot(l + v), (l + v).length_squared()),
                    Specular::Phong => (reflect(l, n).dot(v), 0.0),
                };
                let close = |x: f32, y: f32| (x - y).abs() <= 4e-6 * (1.0 + y.abs());
                let what = format!("trial {trial} {specular:?}: {c:?} against {a} {b}");
                assert!(close(c.n_dot_l, n.dot(l)), "{what}");
                assert!(close(c.a, a) && close(c.b, b), "{what}");
                let spot = spot_factor(l, eye.spot_direction, eye.spot_cos_cutoff, 2.0);
                let d = (eye.position.xyz() - p).length();
                let att = match eye.is_positional() {
                    true => {
                        let k = light.attenuation;
                        1.0 / (1.0 + k[1] * d + k[2] * d * d)
                    }
                    false => 1.0,
                };
                // (a spot's edge may fall either way of a rounding)
                let edge = eye
                    .spot_cos_cutoff
                    .is_some_and(|cut| ((-l).dot(eye.spot_direction) - cut).abs() < 1e-5);
                assert!(
                    edge || close(k, att * spot),
                    "{what}: k {k} against {}",
                    att * spot
                );
            }
        }
    }

    /// The shared division of `unit_normal_and_view` against normalizing each
    /// vector alone: within a few units in the last place in range, the same bits
    /// out of it (zero, tiny, huge and non-finite lengths), `+z` for an infinite
    /// viewer. A seeded loop over lengths from 2^-80 to 2^80.
    #[test]
    fn the_fragment_normal_and_view_share_a_division_only_in_range() {
        let mut rng = crate::test_rng::XorShift64(0x9e37_79b9_7f4a_7c15);
        let vector = |rng: &mut crate::test_rng::XorShift64| {
            let v = Vec3::new(rng.unit(), rng.unit(), rng.unit()) - 0.5;
            let scale = 2f32.powi((rng.next() % 161) as i32 - 80);
            match rng.next() % 16 {
                0 => Vec3::ZERO,
                1 => Vec3::new(f32::NAN, 0.0, 1.0),
                2 => Vec3::new(f32::INFINITY, 0.0, 0.0),
                _ => v * scale,
            }
        };
        let ulps = |a: f32, b: f32| (a.to_bits() as i64 - b.to_bits() as i64).abs();
        for _ in 0..20_000 {
            let (n, p) = (vector(&mut rng), vector(&mut rng));
            let (un, uv) = unit_normal_and_view(V3::<f32>::splat(n), V3::splat(p), true);
            let (un, uv) = (un.to_vec3(), uv.to_vec3());
            let (alone_n, alone_v) = (
                V3::<f32>::splat(n).normalize_or_zero(),
                V3::<f32>::splat(-p).normalize_or_zero(),
            );
            let (alone_n, alone_v) = (alone_n.to_vec3(), alone_v.to_vec3());
            let inside = |v: Vec3| {
                let l = v.length();
                l > 2f32.powi(-63) && l <= 2f32.powi(63)
            };
            if inside(n) && inside(p) {
                for (a, b) in [(un, alone_n), (uv, alone_v)] {
                    for c in 0..3 {
                        assert!(
                            ulps(a[c], b[c]) <= 4 || (a[c] - b[c]).abs() < 1e-6,
                            "{n} {p}: {a} {b}"
                        );
                    }
                }
            } else {
                for (a, b) in [(un, alone_n), (uv, alone_v)] {
                    assert_eq!(
                        a.to_array().map(f32::to_bits),
                        b.to_array().map(f32::to_bits),
                        "{n} {p}"
                    );
                }
            }
            let (far_n, far_v) = unit_normal_and_view(V3::<f32>::splat(n), V3::splat(p), false);
            assert_eq!(
                [far_n.x, far_n.y, far_n.z].map(f32::to_bits),
                alone_n.to_array().map(f32::to_bits)
            );
            assert_eq!((far_v.x, far_v.y, far_v.z), (0.0, 0.0, 1.0));
        }
    }

    #[test]
    fn emission_and_scene_ambient_without_lights() {
        let m = Material {
            emission: Vec4::new(0.1, 0.2, 0.3, 1.0),
            ambient: Vec4::new(0.5, 0.5, 1.0, 1.0),
            ..Material::default()
        };
        let model = LightModel {
            ambient: Vec4::new(0.2, 0.4, 0.6, 1.0),
            ..LightModel::default()
        };
        let s = shade(&m, &lighting(&[], model), Vec3::ZERO, Vec3::Z);
        assert!(close(s.primary.xyz(), Vec3::new(0.2, 0.4, 0.9)));
        assert_eq!(s.secondary, Vec3::ZERO);
    }

    #[test]
    fn lambert_diffuse_follows_the_cosine_and_clamps_at_zero() {
        let m = matte(Vec3::new(0.8, 0.4, 0.2));
        let l = lighting(&[white_dir(Vec3::new(0.0, 1.0, 1.0))], NO_AMBIENT);
        let s = shade(&m, &l, Vec3::ZERO, Vec3::Z);
        let c = std::f32::consts::FRAC_1_SQRT_2;
        assert!(close(s.primary.xyz(), Vec3::new(0.8, 0.4, 0.2) * c));
        let behind = shade(&m, &l, Vec3::ZERO, -Vec3::Z);
        assert_eq!(behind.primary.xyz(), Vec3::ZERO);
    }

    #[test]
    fn blinn_specular_peaks_on_the_half_vector() {
        let m = Material {
            specular: Vec4::ONE,
            shininess: 20.0,
            ..matte(Vec3::ZERO)
        };
        // light from +z, viewer +z: h = +z
        let l = lighting(&[white_dir(Vec3::Z)], NO_AMBIENT);
        let s = shade(&m, &l, Vec3::ZERO, Vec3::Z);
        assert!(close(s.primary.xyz(), Vec3::ONE));
        // a tilted normal: (n.h)^20
        let n = Vec3::new(0.0, 0.3f32.sin(), 0.3f32.cos());
        let s = shade(&m, &l, Vec3::ZERO, n);
        let expect = 0.3f32.cos().powf(20.0);
        assert!((s.primary.x - expect).abs() < 1e-6);
    }

    #[test]
    fn phong_specular_uses_the_reflected_vector() {
        let to_light = Vec3::new(0.0, 0.6, 0.8);
        let to_eye = Vec3::new(0.0, -0.6, 0.8);
        // the mirror direction of to_light about +z is exactly to_eye
        assert!(close(reflect(to_light, Vec3::Z), to_eye));
        let f = specular_factor(Specular::Phong, Vec3::Z, to_light, to_eye, 50.0);
        assert!((f - 1.0).abs() < 1e-5);
        let f_blinn = specular_factor(Specular::BlinnPhong, Vec3::Z, to_light, to_eye, 50.0);
        assert!((f_blinn - 1.0).abs() < 1e-5);
        let off = Vec3::new(0.0, 0.0, 1.0);
        let rv: f32 = 0.8;
        let f = specular_factor(Specular::Phong, Vec3::Z, to_light, off, 10.0);
        assert!((f - rv.powf(10.0)).abs() < 1e-6);
    }

    #[test]
    fn no_specular_where_the_light_is_behind_even_with_shininess_zero() {
        let to_light = Vec3::new(0.0, 0.0, -1.0);
        assert_eq!(
            specular_factor(Specular::BlinnPhong, Vec3::Z, to_light, Vec3::Z, 0.0),
            0.0
        );
        // shininess 0 gives 1 wherever n.L > 0, even when n.h would be 0
        let grazing = Vec3::new(1.0, 0.0, 1e-3).normalize();
        assert_eq!(
            specular_factor(Specular::BlinnPhong, Vec3::Z, grazing, -Vec3::X, 0.0),
            1.0
        );
    }

    #[test]
    fn attenuation_applies_to_ambient_diffuse_and_specular() {
        let light = Light {
            position: Vec4::new(0.0, 0.0, 2.0, 1.0),
            ambient: Vec4::new(1.0, 0.0, 0.0, 1.0),
            diffuse: Vec4::new(0.0, 1.0, 0.0, 1.0),
            specular: Vec4::new(0.0, 0.0, 1.0, 1.0),
            attenuation: [1.0, 0.5, 0.25],
            ..Light::default()
        };
        let m = Material {
            ambient: Vec4::ONE,
            diffuse: Vec4::ONE,
            specular: Vec4::ONE,
            emission: Vec4::new(0.0, 0.0, 0.0, 1.0),
            shininess: 1.0,
        };
        let s = shade(&m, &lighting(&[light], NO_AMBIENT), Vec3::ZERO, Vec3::Z);
        let att = 1.0 / (1.0 + 0.5 * 2.0 + 0.25 * 4.0);
        assert!(close(s.primary.xyz(), Vec3::splat(att)));
    }

    #[test]
    fn directional_lights_are_not_attenuated() {
        let light = Light {
            attenuation: [4.0, 1.0, 1.0],
            ..white_dir(Vec3::Z)
        };
        let s = shade(
            &matte(Vec3::ONE),
            &lighting(&[light], NO_AMBIENT),
            Vec3::ZERO,
            Vec3::Z,
        );
        assert!(close(s.primary.xyz(), Vec3::ONE));
    }

    #[test]
    fn spot_cone_is_strict_and_exponent_sharpens() {
        let axis = Vec3::new(0.0, 0.0, -1.0);
        let cos30 = 30f32.to_radians().cos();
        // on the axis
        assert_eq!(spot_factor(Vec3::Z, axis, Some(cos30), 8.0), 1.0);
        // 20 degrees off: cos^8
        let d = Vec3::new(20f32.to_radians().sin(), 0.0, 20f32.to_radians().cos());
        let f = spot_factor(d, axis, Some(cos30), 8.0);
        assert!((f - 20f32.to_radians().cos().powf(8.0)).abs() < 1e-6);
        // 40 degrees off: outside
        let d = Vec3::new(40f32.to_radians().sin(), 0.0, 40f32.to_radians().cos());
        assert_eq!(spot_factor(d, axis, Some(cos30), 8.0), 0.0);
        // exactly on the boundary is outside (strict)
        assert_eq!(spot_factor(Vec3::Z, axis, Some(1.0), 0.0), 0.0);
        // no cone
        assert_eq!(spot_factor(-Vec3::Z, axis, None, 8.0), 1.0);
    }

    #[test]
    fn local_viewer_changes_the_half_vector() {
        let m = Material {
            specular: Vec4::ONE,
            shininess: 64.0,
            ..matte(Vec3::ZERO)
        };
        let light = white_dir(Vec3::new(1.0, 0.0, 1.0));
        let p = Vec3::new(3.0, 0.0, -1.0);
        let far = shade(&m, &lighting(&[light], NO_AMBIENT), p, Vec3::Z);
        let local = LightModel {
            local_viewer: true,
            ..NO_AMBIENT
        };
        let near = shade(&m, &lighting(&[light], local), p, Vec3::Z);
        assert!(near.primary.x > far.primary.x * 10.0, "{near:?} {far:?}");
    }

    #[test]
    fn separate_specular_clamps_primary_and_secondary_apart() {
        let m = Material {
            diffuse: Vec4::new(2.0, 2.0, 2.0, 1.0),
            specular: Vec4::new(0.5, 0.5, 0.5, 1.0),
            shininess: 0.0,
            ..matte(Vec3::ZERO)
        };
        let light = white_dir(Vec3::Z);
        let model = LightModel {
            separate_specular: true,
            ..NO_AMBIENT
        };
        let s = shade(&m, &lighting(&[light], model), Vec3::ZERO, Vec3::Z);
        assert_eq!(s.primary.xyz(), Vec3::ONE);
        assert_eq!(s.secondary, Vec3::splat(0.5));
        assert_eq!(s.color().xyz(), Vec3::ONE);
    }

    #[test]
    fn alpha_is_the_diffuse_alpha() {
        let mut m = Material::default();
        m.diffuse.w = 0.25;
        let s = shade(
            &m,
            &lighting(&[], LightModel::default()),
            Vec3::ZERO,
            Vec3::Z,
        );
        assert_eq!(s.color().w, 0.25);
    }

    #[test]
    fn lights_go_to_eye_space_through_the_view_matrix() {
        let view = Mat4::from_translation(Vec3::new(0.0, 0.0, -5.0))
            * Mat4::from_rotation_y(std::f32::consts::FRAC_PI_2);
        let light = Light {
            spot_direction: Vec3::new(0.0, 0.0, -2.0),
            spot_cutoff: 45.0,
            ..Light::point(Vec3::new(1.0, 0.0, 0.0), Vec3::ONE)
        };
        let e = EyeLight::from_world(&light, &view);
        assert!(close(e.position.xyz(), Vec3::new(0.0, 0.0, -6.0)));
        assert!(close(e.spot_direction, Vec3::new(-1.0, 0.0, 0.0)));
        assert!((e.spot_cos_cutoff.unwrap() - std::f32::consts::FRAC_1_SQRT_2).abs() < 1e-6);
    }

    #[test]
    fn energy_excess_reports_channels_over_one() {
        let m = Material {
            ambient: Vec4::new(0.2, 0.2, 0.2, 1.0),
            diffuse: Vec4::new(0.8, 0.5, 0.1, 1.0),
            specular: Vec4::new(0.5, 0.3, 0.1, 1.0),
            ..Material::default()
        };
        let e = m.energy_excess();
        assert_eq!(e.len(), 1);
        assert_eq!(e[0].0, 0);
        assert!((e[0].1 - 1.5).abs() < 1e-6);
    }

    #[test]
    fn a_zero_normal_leaves_ambient_and_emission() {
        let m = Material {
            specular: Vec4::ONE,
            shininess: 0.0,
            ..Material::default()
        };
        let s = shade(
            &m,
            &lighting(&[white_dir(Vec3::Z)], LightModel::default()),
            Vec3::ZERO,
            Vec3::ZERO,
        );
        assert!(close(s.primary.xyz(), Vec3::splat(0.04)));
    }
}

//! The ranges of OpenGL's fixed-function state that polyshade accepts, written once.
//!
//! The conformance case parser ([`crate::case`]), the scene file parser
//! ([`crate::scene_file`]) and the command line all check the values they read here,
//! so a value one front end takes, the others take too. Each check returns a
//! [`GlRangeError`] that says what is wrong with the value and names the GL parameter
//! ([`GlRangeError::parameter`]); the front end adds where the value was written (a
//! file, line and column and field path, a JSON field path, an option).
//!
//! The ranges are OpenGL's (glLight, glMaterial, glLightModel, gluPerspective,
//! glOrtho, gluLookAt) where OpenGL has one; where GL accepts a value that gives no
//! image (a zero attenuation, a zero spot axis, a field of view of 180°) polyshade
//! refuses it, and colors are in [0, 1] (polyshade's inputs are colors, not HDR
//! weights).

use crate::lighting::Light;
use glam::{DVec3, Vec4};

/// GL_MAX_LIGHTS: the number of lights OpenGL guarantees, and polyshade's limit.
pub const MAX_LIGHTS: usize = 8;

/// The names of the attenuation factors, in `[kc, kl, kq]` order.
pub const ATTENUATION_NAMES: [&str; 3] = ["constant", "linear", "quadratic"];

/// The names of a color's channels, in RGBA order.
pub const CHANNEL_NAMES: [&str; 4] = ["red", "green", "blue", "alpha"];

/// What kind of light a front end asks for. OpenGL itself encodes it in the light's
/// state, and [`Light`] keeps that encoding ([`LightKind::of`] reads it back): a
/// directional light has GL_POSITION w = 0, a spot light a GL_SPOT_CUTOFF other than
/// 180 (a "spot" with cutoff 180 is a point light).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LightKind {
    Directional,
    Point,
    Spot,
}

impl LightKind {
    /// Every kind, with the name scene files and the command line write it by.
    pub const ALL: [LightKind; 3] = [LightKind::Directional, LightKind::Point, LightKind::Spot];

    /// `directional`, `point` or `spot`.
    pub fn name(self) -> &'static str {
        match self {
            LightKind::Directional => "directional",
            LightKind::Point => "point",
            LightKind::Spot => "spot",
        }
    }

    /// The kind named `name` ([`LightKind::name`]), if any.
    pub fn from_name(name: &str) -> Option<LightKind> {
        LightKind::ALL.into_iter().find(|k| k.name() == name)
    }

    /// The kind of a light's GL state.
    pub fn of(light: &Light) -> LightKind {
        if light.position.w == 0.0 {
            LightKind::Directional
        } else if light.spot_cutoff != 180.0 {
            LightKind::Spot
        } else {
            LightKind::Point
        }
    }

    /// True for point and spot lights (GL_POSITION w != 0).
    pub fn is_positional(self) -> bool {
        self != LightKind::Directional
    }
}

/// A value outside the range OpenGL (or polyshade) allows. `Display` is the problem
/// alone ("must be in [0, 128], got 129"): the front end prefixes the place and field.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum GlRangeError {
    #[error("must be in [0, 90] or exactly 180, got {0}")]
    SpotCutoff(f64),
    #[error("must be in [0, 128], got {0}")]
    SpotExponent(f64),
    #[error("must be in [0, 128], got {0}")]
    Shininess(f64),
    /// `index` is 0 (constant), 1 (linear) or 2 (quadratic).
    #[error("{} attenuation must be >= 0, got {value}", ATTENUATION_NAMES[*index])]
    NegativeAttenuation { index: usize, value: f64 },
    #[error("the attenuation factors must not be all zero")]
    ZeroAttenuation,
    /// A color with other than 3 or 4 channels.
    #[error("a color has 3 (RGB) or 4 (RGBA) channels, got {0}")]
    ColorLength(usize),
    /// `index` is 0 (red) to 3 (alpha).
    #[error("channel {index} ({}) must be in [0, 1], got {value}", CHANNEL_NAMES[*index])]
    ColorChannel { index: usize, value: f64 },
    /// A light's GL_POSITION w other than 0 or 1.
    #[error("w must be 0 (directional) or 1 (positional), got {0}")]
    PositionW(f64),
    /// A directional light's direction or a spot axis of zero length.
    #[error("must not be the zero vector")]
    ZeroDirection,
    #[error("at most {MAX_LIGHTS} lights (GL_MAX_LIGHTS), got {0}")]
    TooManyLights(usize),
    #[error("must be in (0, 180) degrees, got {0}")]
    Fovy(f64),
    #[error("must be > 0 for a perspective camera, got {0}")]
    Near(f64),
    #[error("must be greater than near ({near}), got {far}")]
    Far { near: f64, far: f64 },
    /// glOrtho with left = right, bottom = top or near = far.
    #[error("{0} must differ")]
    OrthoEmpty(&'static str),
    #[error("eye and center must differ")]
    EyeIsCenter,
    #[error("up must not be the zero vector nor parallel to the view direction (center - eye)")]
    UpParallel,
}

impl GlRangeError {
    /// The GL parameter the value is for, e.g. `GL_SPOT_CUTOFF`.
    pub fn parameter(&self) -> &'static str {
        use GlRangeError::*;
        match self {
            SpotCutoff(_) => "GL_SPOT_CUTOFF",
            SpotExponent(_) => "GL_SPOT_EXPONENT",
            Shininess(_) => "GL_SHININESS",
            NegativeAttenuation { .. } | ZeroAttenuation => "GL_*_ATTENUATION",
            ColorLength(_) | ColorChannel { .. } => "a color",
            PositionW(_) => "GL_POSITION",
            ZeroDirection => "GL_POSITION or GL_SPOT_DIRECTION",
            TooManyLights(_) => "GL_MAX_LIGHTS",
            Fovy(_) | Near(_) | Far { .. } => "gluPerspective",
            OrthoEmpty(_) => "glOrtho",
            EyeIsCenter | UpParallel => "gluLookAt",
        }
    }
}

/// GL_SPOT_CUTOFF in degrees: [0, 90], or exactly 180 (no cone).
pub fn spot_cutoff(deg: f64) -> Result<f32, GlRangeError> {
    if (0.0..=90.0).contains(&deg) || deg == 180.0 {
        Ok(deg as f32)
    } else {
        Err(GlRangeError::SpotCutoff(deg))
    }
}

/// GL_SPOT_EXPONENT: [0, 128].
pub fn spot_exponent(e: f64) -> Result<f32, GlRangeError> {
    if (0.0..=128.0).contains(&e) {
        Ok(e as f32)
    } else {
        Err(GlRangeError::SpotExponent(e))
    }
}

/// GL_SHININESS: [0, 128].
pub fn shininess(s: f64) -> Result<f32, GlRangeError> {
    if (0.0..=128.0).contains(&s) {
        Ok(s as f32)
    } else {
        Err(GlRangeError::Shininess(s))
    }
}

/// GL_CONSTANT_, _LINEAR_ and _QUADRATIC_ATTENUATION: each >= 0 (GL's rule) and not
/// all zero (polyshade's: the light would be infinitely bright).
pub fn attenuation(k: [f64; 3]) -> Result<[f32; 3], GlRangeError> {
    if let Some((index, &value)) = k.iter().enumerate().find(|(_, x)| x.is_nan() || **x < 0.0) {
        return Err(GlRangeError::NegativeAttenuation { index, value });
    }
    if k == [0.0; 3] {
        return Err(GlRangeError::ZeroAttenuation);
    }
    Ok(k.map(|x| x as f32))
}

/// One channel of a color: [0, 1]. `index` names the channel in the error.
pub fn color_channel(index: usize, value: f64) -> Result<f32, GlRangeError> {
    if (0.0..=1.0).contains(&value) {
        Ok(value as f32)
    } else {
        Err(GlRangeError::ColorChannel { index, value })
    }
}

/// An RGB or RGBA color, each channel in [0, 1]; alpha 1 when omitted.
pub fn color(channels: &[f64]) -> Result<Vec4, GlRangeError> {
    if channels.len() != 3 && channels.len() != 4 {
        return Err(GlRangeError::ColorLength(channels.len()));
    }
    let mut c = Vec4::ONE;
    for (i, &v) in channels.iter().enumerate() {
        c[i] = color_channel(i, v)?;
    }
    Ok(c)
}

/// GL_POSITION's w: 0 (directional) or 1 (positional).
pub fn position_w(w: f64) -> Result<f32, GlRangeError> {
    if w == 0.0 || w == 1.0 {
        Ok(w as f32)
    } else {
        Err(GlRangeError::PositionW(w))
    }
}

/// A directional light's direction or a spot axis: not zero.
pub fn direction(d: DVec3) -> Result<DVec3, GlRangeError> {
    if d == DVec3::ZERO {
        Err(GlRangeError::ZeroDirection)
    } else {
        Ok(d)
    }
}

/// The number of lights: at most [`MAX_LIGHTS`].
pub fn light_count(n: usize) -> Result<(), GlRangeError> {
    if n <= MAX_LIGHTS {
        Ok(())
    } else {
        Err(GlRangeError::TooManyLights(n))
    }
}

/// gluPerspective's fovy in degrees: (0, 180).
pub fn fovy(deg: f64) -> Result<f64, GlRangeError> {
    if deg > 0.0 && deg < 180.0 {
        Ok(deg)
    } else {
        Err(GlRangeError::Fovy(deg))
    }
}

/// gluPerspective's near plane: > 0.
pub fn perspective_near(near: f64) -> Result<f64, GlRangeError> {
    if near > 0.0 {
        Ok(near)
    } else {
        Err(GlRangeError::Near(near))
    }
}

/// gluPerspective's far plane: beyond `near`.
pub fn perspective_far(near: f64, far: f64) -> Result<f64, GlRangeError> {
    if far > near {
        Ok(far)
    } else {
        Err(GlRangeError::Far { near, far })
    }
}

/// glOrtho's box `[l, r, b, t, n, f]`: each pair must differ.
pub fn ortho(v: [f64; 6]) -> Result<[f64; 6], GlRangeError> {
    for (k, pair) in ["left and right", "bottom and top", "near and far"]
        .into_iter()
        .enumerate()
    {
        if v[2 * k] == v[2 * k + 1] {
            return Err(GlRangeError::OrthoEmpty(pair));
        }
    }
    Ok(v)
}

/// gluLookAt: the eye must differ from the center, and up must not be zero nor
/// parallel to the view direction.
pub fn look_at(eye: DVec3, center: DVec3, up: DVec3) -> Result<(), GlRangeError> {
    let forward = center - eye;
    if forward == DVec3::ZERO {
        return Err(GlRangeError::EyeIsCenter);
    }
    if up == DVec3::ZERO || forward.normalize().cross(up.normalize()).length() < 1e-9 {
        return Err(GlRangeError::UpParallel);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spot_cutoff_is_0_to_90_or_exactly_180() {
        for ok in [0.0, 22.5, 90.0, 180.0] {
            assert_eq!(spot_cutoff(ok), Ok(ok as f32));
        }
        for bad in [-0.5, 90.5, 120.0, 179.9, 180.1, f64::NAN] {
            assert!(spot_cutoff(bad).is_err(), "{bad}");
        }
        assert_eq!(
            spot_cutoff(120.0).unwrap_err().to_string(),
            "must be in [0, 90] or exactly 180, got 120"
        );
        assert_eq!(
            spot_cutoff(120.0).unwrap_err().parameter(),
            "GL_SPOT_CUTOFF"
        );
    }

    #[test]
    fn exponents_and_shininess_are_0_to_128() {
        assert_eq!(spot_exponent(128.0), Ok(128.0));
        assert_eq!(shininess(0.0), Ok(0.0));
        assert!(spot_exponent(128.5).is_err());
        assert!(shininess(-1.0).is_err());
        assert!(shininess(f64::NAN).is_err());
    }

    #[test]
    fn attenuation_is_non_negative_and_not_all_zero() {
        assert_eq!(attenuation([1.0, 0.0, 0.5]), Ok([1.0, 0.0, 0.5]));
        assert_eq!(
            attenuation([1.0, -2.0, 0.0]),
            Err(GlRangeError::NegativeAttenuation {
                index: 1,
                value: -2.0
            })
        );
        assert_eq!(
            attenuation([1.0, -2.0, 0.0]).unwrap_err().to_string(),
            "linear attenuation must be >= 0, got -2"
        );
        assert_eq!(attenuation([0.0; 3]), Err(GlRangeError::ZeroAttenuation));
        assert!(attenuation([f64::NAN, 1.0, 0.0]).is_err());
    }

    #[test]
    fn colors_have_3_or_4_channels_in_0_to_1() {
        assert_eq!(color(&[0.5, 0.25, 0.0]), Ok(Vec4::new(0.5, 0.25, 0.0, 1.0)));
        assert_eq!(color(&[0.0, 0.0, 0.0, 0.0]), Ok(Vec4::ZERO));
        assert_eq!(color(&[1.0, 1.0]), Err(GlRangeError::ColorLength(2)));
        assert_eq!(
            color(&[0.0, 2.0, 0.0]).unwrap_err().to_string(),
            "channel 1 (green) must be in [0, 1], got 2"
        );
    }

    #[test]
    fn camera_ranges() {
        assert!(fovy(179.5).is_ok());
        assert!(fovy(180.0).is_err());
        assert!(fovy(0.0).is_err());
        assert!(perspective_near(0.0).is_err());
        assert!(perspective_far(1.0, 1.0).is_err());
        assert!(perspective_far(1.0, 2.0).is_ok());
        assert_eq!(
            ortho([-1.0, 1.0, 2.0, 2.0, 0.0, 1.0]),
            Err(GlRangeError::OrthoEmpty("bottom and top"))
        );
        assert!(look_at(DVec3::ZERO, DVec3::ZERO, DVec3::Y).is_err());
        assert!(look_at(DVec3::Z, DVec3::ZERO, DVec3::Z).is_err());
        assert!(look_at(DVec3::Z, DVec3::ZERO, DVec3::ZERO).is_err());
        assert!(look_at(DVec3::Z, DVec3::ZERO, DVec3::Y).is_ok());
    }

    #[test]
    fn lights_positions_and_counts() {
        assert!(position_w(0.0).is_ok() && position_w(1.0).is_ok());
        assert!(position_w(0.5).is_err());
        assert!(direction(DVec3::ZERO).is_err());
        assert!(light_count(MAX_LIGHTS).is_ok());
        assert!(light_count(MAX_LIGHTS + 1).is_err());
    }

    #[test]
    fn a_light_kind_is_read_from_its_gl_state_and_named_once() {
        use glam::Vec3;
        assert_eq!(
            LightKind::of(&Light::directional(Vec3::Z, Vec3::ONE)),
            LightKind::Directional
        );
        let point = Light::point(Vec3::Z, Vec3::ONE);
        assert_eq!(LightKind::of(&point), LightKind::Point);
        let spot = Light {
            spot_cutoff: 30.0,
            ..point
        };
        assert_eq!(LightKind::of(&spot), LightKind::Spot);
        for k in LightKind::ALL {
            assert_eq!(LightKind::from_name(k.name()), Some(k));
        }
        assert_eq!(LightKind::from_name("laser"), None);
    }
}

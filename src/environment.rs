//! The environment: what a reflected or refracted ray sees once it leaves the scene,
//! as a pure function of a **world-space** direction (the environment is infinitely
//! far away, so the point the ray starts from does not matter).
//!
//! Three kinds ([`EnvMap`]): a procedural sky-and-ground gradient, the same sky over
//! an infinite checkered ground plane, and an equirectangular (latitude-longitude)
//! image. Colors are linear RGB in [0, 1], like every other color in polyshade (an
//! image's 8-bit values are divided by 255, with no sRGB decoding, as OpenGL's
//! fixed-function pipeline does with textures).
//!
//! Nothing here reads files: the front end loads the PNG (with
//! [`crate::io::envmap`]) and hands over an [`Image`].
//!
//! World space is y-up: the horizon is the plane `y = 0` of directions; "elevation"
//! is `asin(d.y)` for a unit direction `d`.

use crate::image::Image;
use glam::Vec3;
use std::f32::consts::PI;
use std::sync::Arc;

/// What reflected and refracted rays see, and whether it is also drawn behind the
/// objects.
#[derive(Clone, Debug, PartialEq)]
pub struct Environment {
    pub map: EnvMap,
    /// Draw the environment as the background (each pixel the map in the direction
    /// of its view ray) instead of the clear color.
    pub background: bool,
}

/// A map from world-space directions to colors.
#[derive(Clone, Debug, PartialEq)]
pub enum EnvMap {
    /// Above the horizon `sky_horizon + (sky_zenith - sky_horizon) * d.y` (linear in
    /// the sine of the elevation); below it, uniformly `ground`.
    Gradient {
        sky_zenith: Vec3,
        sky_horizon: Vec3,
        ground: Vec3,
    },
    /// The gradient's sky over an infinite checkerboard one unit below the viewer:
    /// a downward direction `d` meets it at `(x, z) = (d.x, d.z) / -d.y`, and the
    /// square there, `square` units on a side, is `ground[(floor(x / square) +
    /// floor(z / square)) mod 2]`. Towards the horizon the squares shrink below a
    /// pixel, so the checker fades to the mean of the two colors between 11.5
    /// degrees below the horizon (`-d.y = 0.2`) and the horizon (smoothstep).
    Checker {
        sky_zenith: Vec3,
        sky_horizon: Vec3,
        ground: [Vec3; 2],
        square: f32,
    },
    /// An equirectangular image: column `u = 0.5 + atan2(d.x, -d.z) / (2 pi)` (so
    /// the world's -z, OpenGL's default view direction, is the image's center and +x
    /// is to its right), row `v = acos(d.y) / pi` (the top row is the zenith),
    /// bilinearly filtered, wrapping around horizontally.
    Equirect(Arc<Image>),
}

/// The sky's color straight up in the default gradient and checker.
pub const DEFAULT_SKY_ZENITH: Vec3 = Vec3::new(0.18, 0.36, 0.75);
/// The sky's color at the horizon in the default gradient and checker.
pub const DEFAULT_SKY_HORIZON: Vec3 = Vec3::new(0.85, 0.9, 0.95);
/// The default gradient's ground.
pub const DEFAULT_GROUND: Vec3 = Vec3::new(0.3, 0.27, 0.22);
/// The default checker's two squares.
pub const DEFAULT_CHECKER: [Vec3; 2] = [Vec3::splat(0.15), Vec3::splat(0.85)];

/// `smoothstep(0, 1, x)` after clamping.
fn smooth(x: f32) -> f32 {
    let x = x.clamp(0.0, 1.0);
    x * x * (3.0 - 2.0 * x)
}

impl EnvMap {
    /// A sky-blue gradient over a brown-grey ground (the command line's
    /// `--environment gradient`).
    pub fn default_gradient() -> EnvMap {
        EnvMap::Gradient {
            sky_zenith: DEFAULT_SKY_ZENITH,
            sky_horizon: DEFAULT_SKY_HORIZON,
            ground: DEFAULT_GROUND,
        }
    }

    /// The default gradient's sky over a dark and light grey checkerboard (the
    /// command line's `--environment checker`).
    pub fn default_checker() -> EnvMap {
        EnvMap::Checker {
            sky_zenith: DEFAULT_SKY_ZENITH,
            sky_horizon: DEFAULT_SKY_HORIZON,
            ground: DEFAULT_CHECKER,
            square: 1.0,
        }
    }

    /// One color in every direction.
    pub fn uniform(c: Vec3) -> EnvMap {
        EnvMap::Gradient {
            sky_zenith: c,
            sky_horizon: c,
            ground: c,
        }
    }

    /// The color seen along the world-space direction `dir_world` (any length; the
    /// zero vector and NaN give the horizon's color, or black for an image).
    pub fn lookup(&self, dir_world: Vec3) -> Vec3 {
        let d = dir_world.normalize_or_zero();
        match self {
            EnvMap::Gradient {
                sky_zenith,
                sky_horizon,
                ground,
            } => {
                if d.y >= 0.0 || d == Vec3::ZERO {
                    sky(*sky_zenith, *sky_horizon, d.y)
                } else {
                    *ground
                }
            }
            EnvMap::Checker {
                sky_zenith,
                sky_horizon,
                ground,
                square,
            } => {
                if d.y >= 0.0 || d == Vec3::ZERO {
                    return sky(*sky_zenith, *sky_horizon, d.y);
                }
                let k = 1.0 / (-d.y * square.max(f32::MIN_POSITIVE));
                let (x, z) = ((d.x * k).floor(), (d.z * k).floor());
                let parity = ((x + z).rem_euclid(2.0) >= 1.0) as usize;
                let mean = (ground[0] + ground[1]) * 0.5;
                mean.lerp(ground[parity], smooth(-d.y / 0.2))
            }
            EnvMap::Equirect(img) => {
                if d == Vec3::ZERO || img.width == 0 || img.height == 0 {
                    return Vec3::ZERO;
                }
                let u = 0.5 + d.x.atan2(-d.z) / (2.0 * PI);
                let v = d.y.clamp(-1.0, 1.0).acos() / PI;
                bilinear(img, u, v)
            }
        }
    }
}

impl Environment {
    /// The color seen along the world-space direction `dir_world`
    /// ([`EnvMap::lookup`]).
    pub fn lookup(&self, dir_world: Vec3) -> Vec3 {
        self.map.lookup(dir_world)
    }
}

fn sky(zenith: Vec3, horizon: Vec3, y: f32) -> Vec3 {
    horizon.lerp(zenith, y.clamp(0.0, 1.0))
}

/// Bilinear filtering at texture coordinates `(u, v)` in [0, 1], texel centers at
/// half-integers; wraps in u, clamps in v.
fn bilinear(img: &Image, u: f32, v: f32) -> Vec3 {
    let (w, h) = (img.width as i64, img.height as i64);
    let x = u * w as f32 - 0.5;
    let y = (v * h as f32 - 0.5).clamp(0.0, (h - 1) as f32);
    let (x0, y0) = (x.floor(), y.floor());
    let (fx, fy) = (x - x0, y - y0);
    let texel = |xi: i64, yi: i64| {
        let xi = xi.rem_euclid(w) as u32;
        let yi = yi.clamp(0, h - 1) as u32;
        let p = img.pixel(xi, yi);
        Vec3::new(p[0] as f32, p[1] as f32, p[2] as f32) / 255.0
    };
    let (x0, y0) = (x0 as i64, y0 as i64);
    let top = texel(x0, y0).lerp(texel(x0 + 1, y0), fx);
    let bottom = texel(x0, y0 + 1).lerp(texel(x0 + 1, y0 + 1), fx);
    top.lerp(bottom, fy)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: Vec3, b: Vec3) -> bool {
        (a - b).abs().max_element() < 1e-5
    }

    #[test]
    fn gradient_is_horizon_to_zenith_above_and_ground_below() {
        let (z, h, g) = (
            Vec3::new(0.0, 0.0, 1.0),
            Vec3::ONE,
            Vec3::new(0.5, 0.25, 0.0),
        );
        let m = EnvMap::Gradient {
            sky_zenith: z,
            sky_horizon: h,
            ground: g,
        };
        assert!(close(m.lookup(Vec3::Y * 3.0), z));
        assert!(close(m.lookup(Vec3::X), h));
        assert!(close(
            m.lookup(Vec3::new(0.0, 0.5, 0.75f32.sqrt())),
            h.lerp(z, 0.5)
        ));
        assert!(close(m.lookup(-Vec3::Y), g));
        assert!(close(m.lookup(Vec3::new(1.0, -0.01, 0.0)), g));
        assert!(close(m.lookup(Vec3::ZERO), h));
        assert!(close(
            EnvMap::uniform(g).lookup(Vec3::new(0.3, -0.2, 0.1)),
            g
        ));
    }

    #[test]
    fn checker_alternates_on_the_ground_plane_and_fades_at_the_horizon() {
        let (a, b) = (Vec3::ZERO, Vec3::ONE);
        let m = EnvMap::Checker {
            sky_zenith: Vec3::Z,
            sky_horizon: Vec3::X,
            ground: [a, b],
            square: 1.0,
        };
        // straight down, just to either side of x = 0: (x, z) = (+-0.5, 0.5)
        let down = |x: f32, z: f32| Vec3::new(x, -1.0, z);
        assert!(close(m.lookup(down(0.5, 0.5)), a));
        assert!(close(m.lookup(down(-0.5, 0.5)), b));
        assert!(close(m.lookup(down(1.5, 0.5)), b));
        assert!(close(m.lookup(down(1.5, 1.5)), a));
        // the square scales the pattern
        let big = EnvMap::Checker {
            sky_zenith: Vec3::Z,
            sky_horizon: Vec3::X,
            ground: [a, b],
            square: 4.0,
        };
        assert!(close(big.lookup(down(1.5, 0.5)), a));
        // nearly horizontal: the mean
        assert!(close(
            m.lookup(Vec3::new(1.0, -1e-4, 0.3)),
            Vec3::splat(0.5)
        ));
        // the sky above
        assert!(close(m.lookup(Vec3::Y), Vec3::Z));
    }

    #[test]
    fn equirect_maps_directions_to_the_documented_texels() {
        // 4 x 2: the top row red, green, blue, white; the bottom row black.
        let mut img = Image::filled(4, 2, [0, 0, 0, 255]);
        let top = [
            [255, 0, 0, 255],
            [0, 255, 0, 255],
            [0, 0, 255, 255],
            [255; 4],
        ];
        for (x, c) in top.iter().enumerate() {
            img.set_pixel(x as u32, 0, *c);
        }
        let m = EnvMap::Equirect(Arc::new(img));
        // straight down: the bottom row
        assert!(close(m.lookup(-Vec3::Y), Vec3::ZERO));
        // texel centers of the top row are at u = 1/8, 3/8, 5/8, 7/8, v = 1/4:
        // elevation 45 degrees; u = 5/8 is azimuth 45 degrees from -z towards +x
        let at = |u: f32| {
            let phi = (u - 0.5) * 2.0 * PI;
            let e = 45f32.to_radians();
            Vec3::new(phi.sin() * e.cos(), e.sin(), -phi.cos() * e.cos())
        };
        assert!(close(m.lookup(at(5.0 / 8.0)), Vec3::Z));
        assert!(close(m.lookup(at(3.0 / 8.0)), Vec3::Y));
        assert!(close(m.lookup(at(7.0 / 8.0)), Vec3::ONE));
        // wraps: u = 1/8 is red, and between 7/8 and 9/8 = 1/8 it blends white and red
        assert!(close(m.lookup(at(1.0 / 8.0)), Vec3::X));
        assert!(close(m.lookup(at(1.0)), Vec3::new(1.0, 0.5, 0.5)));
    }
}

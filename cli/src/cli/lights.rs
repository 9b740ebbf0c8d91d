//! `--light`: a glLight from the command line, with every parameter a scene file can
//! give, and positions in world space, in eye space (they follow the camera) or in
//! units of the scene's bounding sphere (so one light fits every mesh).
//!
//! Syntax: `KIND:GEOMETRY[:R,G,B][:key=value]...` where KIND:GEOMETRY is
//! `dir:X,Y,Z` (towards the light), `point:X,Y,Z` or `spot:X,Y,Z:DX,DY,DZ:CUTOFF`
//! (cutoff in [0, 90] or 180); the color sets GL_DIFFUSE and GL_SPECULAR (default
//! white); the keys are `att=C,L,Q`, `exp=E` (spot exponent, 0..128, default 10 for a
//! spot), `ambient=R,G,B`, `specular=R,G,B` (`diffuse=R,G,B` alone) and
//! `space=world|eye|sphere`. A position written `@X,Y,Z` is in sphere space.

use super::args::{numbers, parse_color, parse_vec3};
use glam::{DMat4, DVec3, DVec4, Vec3, Vec4};
use polyshade::gl_state::{self, LightKind};
use polyshade::Light;

/// Where a `--light`'s coordinates live.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Space {
    /// World coordinates, as a scene file's.
    World,
    /// Eye coordinates: the camera at the origin looking down -z, +y up.
    Eye,
    /// In bounding radii from the bounding sphere's center, along the world axes;
    /// attenuation distances in bounding radii too.
    Sphere,
}

/// A parsed `--light`: the glLight as written and the space its geometry is in.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct LightSpec {
    pub light: Light,
    pub space: Space,
}

impl LightSpec {
    /// The light in world space, for a camera whose view matrix is `view` and a
    /// scene whose bounding sphere is `(center, radius)`.
    pub fn resolve(&self, view: DMat4, center: DVec3, radius: f64) -> Light {
        let mut l = self.light;
        match self.space {
            Space::World => {}
            Space::Eye => {
                let to_world = view.inverse();
                let p = to_world * l.position.as_dvec4();
                l.position = p.as_vec4();
                let d = to_world * DVec4::from((l.spot_direction.as_dvec3(), 0.0));
                l.spot_direction = d.truncate().as_vec3();
            }
            Space::Sphere => {
                let r = radius.max(f64::MIN_POSITIVE);
                if !l.is_directional() {
                    let p = l.position.truncate().as_dvec3() / l.position.w as f64;
                    l.position = (center + p * r).as_vec3().extend(1.0);
                }
                let a = l.attenuation;
                l.attenuation = [
                    a[0],
                    (a[1] as f64 / r) as f32,
                    (a[2] as f64 / (r * r)) as f32,
                ];
            }
        }
        l
    }
}

const SYNTAX: &str = "expected dir:X,Y,Z, point:X,Y,Z or spot:X,Y,Z:DX,DY,DZ:CUTOFF, then [:R,G,B] and [:key=value] with keys att, exp, ambient, specular, space";

/// Parses a `--light` (see the module documentation).
pub fn parse_light(s: &str) -> Result<LightSpec, String> {
    let bad = |why: &str| format!("'{s}': {why}");
    let parts: Vec<&str> = s.split(':').collect();
    // `dir` is short for `directional`
    let kind = match parts.first().copied() {
        Some("dir") => Some(LightKind::Directional),
        Some(name) => LightKind::from_name(name),
        None => None,
    };
    let Some(kind) = kind else {
        return Err(bad(SYNTAX));
    };
    let geometry = if kind == LightKind::Spot { 3 } else { 1 };
    if parts.len() < 1 + geometry {
        return Err(bad(SYNTAX));
    }
    let mut space = Space::World;
    let mut position = parts[1];
    if let Some(rest) = position.strip_prefix('@') {
        space = Space::Sphere;
        position = rest;
    }
    let p = parse_vec3(position).map_err(|e| bad(&e))?;
    // the library's GL ranges, named as this syntax names the field
    let gl = |field: &str, e: gl_state::GlRangeError| bad(&format!("{field}: {e}"));
    let mut light = match kind {
        LightKind::Directional => {
            gl_state::direction(p.as_dvec3()).map_err(|e| gl("the direction", e))?;
            Light::directional(p, Vec3::ONE)
        }
        LightKind::Point => Light::point(p, Vec3::ONE),
        LightKind::Spot => {
            let d = parse_vec3(parts[2]).map_err(|e| bad(&e))?;
            gl_state::direction(d.as_dvec3()).map_err(|e| gl("the spot direction", e))?;
            let cutoff: f64 = parts[3]
                .parse()
                .map_err(|_| bad("the spot cutoff must be a number"))?;
            let cutoff = gl_state::spot_cutoff(cutoff).map_err(|e| gl("the spot cutoff", e))?;
            Light {
                spot_direction: d,
                spot_cutoff: cutoff,
                spot_exponent: if cutoff == 180.0 { 0.0 } else { 10.0 },
                ..Light::point(p, Vec3::ONE)
            }
        }
    };
    let mut color_seen = false;
    for field in &parts[1 + geometry..] {
        match field.split_once('=') {
            None => {
                if color_seen {
                    return Err(bad("one color only; name the others (ambient=, specular=)"));
                }
                color_seen = true;
                let c = parse_color(field).map_err(|e| bad(&e))?.truncate();
                light.diffuse = c.extend(1.0);
                light.specular = c.extend(1.0);
            }
            Some((key, value)) => match key.trim() {
                "att" | "attenuation" => {
                    let a = numbers(value, &[3]).map_err(|e| bad(&e))?;
                    light.attenuation = gl_state::attenuation([a[0], a[1], a[2]].map(f64::from))
                        .map_err(|e| gl("att", e))?;
                }
                "exp" | "exponent" => {
                    let e: f64 = value
                        .parse()
                        .map_err(|_| bad("the spot exponent must be a number"))?;
                    light.spot_exponent =
                        gl_state::spot_exponent(e).map_err(|e| gl("the spot exponent", e))?;
                }
                "ambient" => light.ambient = rgb(value).map_err(|e| bad(&e))?,
                "specular" => light.specular = rgb(value).map_err(|e| bad(&e))?,
                "diffuse" => light.diffuse = rgb(value).map_err(|e| bad(&e))?,
                "space" => {
                    space = match value.trim() {
                        "world" => Space::World,
                        "eye" | "camera" => Space::Eye,
                        "sphere" | "bounds" => Space::Sphere,
                        _ => return Err(bad("space must be world, eye or sphere")),
                    }
                }
                other => {
                    return Err(bad(&format!(
                        "unknown key '{other}' (known: att, exp, ambient, specular, diffuse, space)"
                    )))
                }
            },
        }
    }
    if space == Space::Sphere && parts[1].starts_with('@') && kind == LightKind::Directional {
        return Err(bad(
            "a direction has no position: @ applies to point and spot lights",
        ));
    }
    Ok(LightSpec { light, space })
}

fn rgb(s: &str) -> Result<Vec4, String> {
    Ok(parse_color(s)?.truncate().extend(1.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_old_forms_still_parse() {
        let l = parse_light("spot:0,2,0:0,-1,0:30:1,0,0").unwrap();
        assert_eq!(l.space, Space::World);
        assert_eq!(l.light.spot_cutoff, 30.0);
        assert_eq!(l.light.spot_exponent, 10.0);
        assert_eq!(l.light.diffuse, Vec4::new(1.0, 0.0, 0.0, 1.0));
        let d = parse_light("dir:1,1,1:0.5,0.5,0.5").unwrap().light;
        assert!(d.is_directional());
        assert_eq!(d.specular, Vec4::new(0.5, 0.5, 0.5, 1.0));
        assert!(parse_light("dir:0,0,0").is_err());
        assert!(parse_light("laser:1,2,3").is_err());
        assert!(parse_light("spot:0,2,0:0,-1,0:120").is_err());
    }

    #[test]
    fn keys_give_every_gl_light_parameter() {
        let l = parse_light("spot:0,2,0:0,-1,0:180:1,1,1:att=1,0.1,0.01:exp=5:ambient=0.1,0.2,0.3")
            .unwrap()
            .light;
        assert_eq!(l.spot_cutoff, 180.0);
        assert!(!l.is_spot());
        assert_eq!(l.spot_exponent, 5.0);
        assert_eq!(l.attenuation, [1.0, 0.1, 0.01]);
        assert_eq!(l.ambient, Vec4::new(0.1, 0.2, 0.3, 1.0));
        assert!(parse_light("point:0,0,0:att=0,0,0").is_err());
        assert!(parse_light("point:0,0,0:exp=200").is_err());
        assert!(parse_light("point:0,0,0:glow=1").is_err());
        assert!(parse_light("point:0,0,0:1,1,1:1,1,1").is_err());
    }

    #[test]
    fn sphere_space_scales_position_and_attenuation_with_the_radius() {
        let spec = parse_light("point:@2,0,0:att=1,1,1").unwrap();
        assert_eq!(spec.space, Space::Sphere);
        let l = spec.resolve(DMat4::IDENTITY, DVec3::new(10.0, 0.0, 0.0), 0.5);
        assert_eq!(l.position, Vec4::new(11.0, 0.0, 0.0, 1.0));
        assert_eq!(l.attenuation, [1.0, 2.0, 4.0]);
        assert!(parse_light("dir:@1,1,1").is_err());
    }

    #[test]
    fn eye_space_follows_the_camera() {
        // a camera at (0, 0, 5) looking at the origin: eye -z is world -z, eye origin
        // is the camera position
        let view = DMat4::look_at_rh(DVec3::new(0.0, 0.0, 5.0), DVec3::ZERO, DVec3::Y);
        let head = parse_light("point:0,0,0:space=eye").unwrap();
        let p = head.resolve(view, DVec3::ZERO, 1.0).position;
        assert!((p - Vec4::new(0.0, 0.0, 5.0, 1.0)).length() < 1e-5, "{p}");
        // rotate the camera to look from +x: an eye-space direction +z is world +x
        let view = DMat4::look_at_rh(DVec3::new(5.0, 0.0, 0.0), DVec3::ZERO, DVec3::Y);
        let d = parse_light("dir:0,0,1:space=eye").unwrap();
        let p = d.resolve(view, DVec3::ZERO, 1.0).position;
        assert!((p - Vec4::new(1.0, 0.0, 0.0, 0.0)).length() < 1e-5, "{p}");
    }
}

//! Sensible defaults for a bare mesh: a camera framed on its bounding sphere from a
//! three-quarter view, a key and a fill light placed relative to that camera, and a
//! neutral material.

use crate::lighting::{Light, LightModel, Material, Specular};
use crate::mesh::Mesh;
use crate::scene::{look_at, Camera, Cull, Object, Projection, Scene, Shading};
use glam::{DVec3, DVec4, Vec3, Vec4};
use std::sync::Arc;

/// Where the camera looks from, in degrees and multiples of the framing distance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Orbit {
    /// Rotation about +y from the +z axis towards +x.
    pub azimuth_deg: f64,
    /// Angle above the horizontal plane.
    pub elevation_deg: f64,
    /// Distance from the center; `None` frames the bounding sphere to fill the view.
    pub distance: Option<f64>,
}

impl Default for Orbit {
    fn default() -> Self {
        Orbit {
            azimuth_deg: 35.0,
            elevation_deg: 25.0,
            distance: None,
        }
    }
}

/// The default material of a bare mesh: a light clay with a soft highlight
/// (ka + kd + ks = 1 per channel, the lecture's energy rule).
pub fn default_material() -> Material {
    Material {
        ambient: Vec4::new(0.16, 0.15, 0.14, 1.0),
        diffuse: Vec4::new(0.62, 0.58, 0.52, 1.0),
        specular: Vec4::new(0.22, 0.22, 0.22, 1.0),
        emission: Vec4::new(0.0, 0.0, 0.0, 1.0),
        shininess: 40.0,
    }
}

/// The bounding sphere (center, radius) of the finite vertices of several meshes under
/// their model matrices: the center of the bounding box and the farthest vertex.
pub fn bounding_sphere(objects: &[Object]) -> Option<(DVec3, f64)> {
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    let world = |o: &Object, p: Vec3| (o.model * p.as_dvec3().extend(1.0)).truncate();
    // the finite positions that some triangle uses, each once (a vertex is the
    // corner of about six triangles)
    let used = |o: &Object| {
        let mut used = vec![false; o.mesh.positions.len()];
        for &i in o.mesh.triangles.iter().flatten() {
            if let Some(u) = used.get_mut(i as usize) {
                *u = true;
            }
        }
        used
    };
    let used: Vec<Vec<bool>> = objects.iter().map(used).collect();
    let points = || {
        objects.iter().zip(&used).flat_map(|(o, used)| {
            o.mesh
                .positions
                .iter()
                .zip(used)
                .filter(|(p, u)| **u && p.is_finite())
                .map(move |(p, _)| world(o, *p))
        })
    };
    for w in points() {
        lo = lo.min(w);
        hi = hi.max(w);
    }
    if !lo.is_finite() || !hi.is_finite() {
        return None;
    }
    let center = (lo + hi) * 0.5;
    let mut radius: f64 = 0.0;
    for w in points() {
        radius = radius.max((w - center).length());
    }
    let radius = if radius > 0.0 && radius.is_finite() {
        radius
    } else {
        1.0
    };
    Some((center, radius))
}

/// A camera that sees the sphere (center, radius) whole from `orbit`, with a vertical
/// field of view `fovy_deg`, for an image of the given aspect (width / height).
pub fn orbit_camera(
    center: DVec3,
    radius: f64,
    orbit: &Orbit,
    fovy_deg: f64,
    aspect: f64,
) -> Camera {
    let (az, el) = (
        orbit.azimuth_deg.to_radians(),
        orbit.elevation_deg.to_radians(),
    );
    let dir = DVec3::new(el.cos() * az.sin(), el.sin(), el.cos() * az.cos());
    // the half-angle that limits: vertical, or horizontal for a tall image
    let half_v = (fovy_deg.to_radians() / 2.0).clamp(1e-3, 1.55);
    let half_h = (half_v.tan() * aspect.min(1.0)).atan();
    let fit = radius / half_v.min(half_h).sin() * 1.05;
    let distance = orbit.distance.unwrap_or(fit).max(1e-9);
    let eye = center + dir * distance;
    // keep up = +y unless looking straight down or up
    let up = if dir.cross(DVec3::Y).length() < 1e-6 {
        DVec3::Z
    } else {
        DVec3::Y
    };
    let near = (distance - radius * 1.5).max(distance * 1e-3);
    let far = distance + radius * 1.5;
    Camera {
        eye,
        center,
        up,
        projection: Projection::Perspective {
            fovy_deg,
            near,
            far,
        },
    }
}

/// The world-space unit direction of the eye-space direction (x, y, z) of `camera`
/// (eye space: the camera at the origin looking down -z, +y up).
pub fn eye_direction_to_world(camera: &Camera, x: f64, y: f64, z: f64) -> Vec3 {
    let to_world = look_at(camera.eye, camera.center, camera.up).inverse();
    (to_world * DVec4::new(x, y, z, 0.0))
        .truncate()
        .normalize()
        .as_vec3()
}

/// Default lights for a camera: a warm key light from the upper left behind the
/// viewer, a cool, dimmer fill from the right, both directional, given in world space.
pub fn default_lights(camera: &Camera) -> Vec<Light> {
    let dir = |x, y, z| eye_direction_to_world(camera, x, y, z);
    vec![
        Light {
            ambient: Vec4::new(0.0, 0.0, 0.0, 1.0),
            ..Light::directional(dir(-0.6, 0.8, 0.7), Vec3::new(1.0, 0.96, 0.9))
        },
        Light {
            specular: Vec4::new(0.15, 0.15, 0.2, 1.0),
            ..Light::directional(dir(0.9, -0.1, 0.4), Vec3::new(0.32, 0.36, 0.45))
        },
    ]
}

/// A whole scene for meshes with no scene description: each part with its own
/// material or the default, the camera framed from `orbit`, default lights.
pub fn framed_scene(
    parts: Vec<(Arc<Mesh>, Option<Material>)>,
    width: u32,
    height: u32,
    shading: Shading,
    orbit: &Orbit,
    fovy_deg: f64,
) -> Scene {
    let objects: Vec<Object> = parts
        .into_iter()
        .map(|(mesh, material)| Object {
            cull: Cull::None,
            ..Object::new(mesh, material.unwrap_or_else(default_material), shading)
        })
        .collect();
    let (center, radius) = bounding_sphere(&objects).unwrap_or((DVec3::ZERO, 1.0));
    let camera = orbit_camera(
        center,
        radius,
        orbit,
        fovy_deg,
        width as f64 / height.max(1) as f64,
    );
    let lights = default_lights(&camera);
    Scene {
        width,
        height,
        clear_color: Vec4::new(0.0, 0.0, 0.0, 0.0),
        camera,
        light_model: LightModel {
            ambient: Vec4::new(0.25, 0.25, 0.28, 1.0),
            ..LightModel::default()
        },
        lights,
        specular: Specular::BlinnPhong,
        objects,
        environment: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_framed_sphere_projects_inside_the_view() {
        let mesh = Mesh {
            positions: vec![
                Vec3::new(10.0, 0.0, 0.0),
                Vec3::new(12.0, 0.0, 0.0),
                Vec3::new(10.0, 2.0, 0.0),
            ],
            triangles: vec![[0, 1, 2]],
            ..Default::default()
        };
        let s = framed_scene(
            vec![(Arc::new(mesh), None)],
            200,
            100,
            Shading::Phong,
            &Orbit::default(),
            40.0,
        );
        let (c, r) = bounding_sphere(&s.objects).unwrap();
        assert!((c - DVec3::new(11.0, 1.0, 0.0)).length() < 1e-9);
        assert!((r - 2f64.sqrt()).abs() < 1e-6);
        let vp = s.projection_matrix() * s.camera.view();
        for p in [c + DVec3::X * r, c - DVec3::Y * r, c + DVec3::Z * r] {
            let q = vp * p.extend(1.0);
            assert!(
                (q.x / q.w).abs() <= 1.0 && (q.y / q.w).abs() <= 1.0 && (q.z / q.w).abs() <= 1.0
            );
        }
        assert_eq!(s.lights.len(), 2);
        assert!(default_material().energy_excess().is_empty());
    }
}

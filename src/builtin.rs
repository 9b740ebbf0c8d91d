//! The built-in demo scene: what `polyshade` renders when it is given nothing to
//! render, made only of the crate's own procedural meshes ([`crate::generate`]).
//!
//! It is laid out to show the illumination model term by term:
//!
//! - **A row of five spheres, dull to shiny** (front): one red-orange pigment, with
//!   the specular reflectance rising 0.1 → 0.5 and the shininess exponent 2 → 8 → 24
//!   → 64 → 128, the diffuse (and ambient) reflectance falling so that every sphere
//!   keeps `ka + kd + ks <= 1`. Left to right the highlight goes from a broad sheen
//!   to a small sharp spot: the effect of the exponent in `(n.h)^alpha`.
//! - **A gold torus** (back left, tilted towards the camera): its outer side is
//!   convex and its inner side saddle-shaped, so one smooth mesh shows the full range
//!   of `n.L` from fully lit to unlit and highlights stretched along the tube.
//! - **A faceted icosphere** (back right, one subdivision, 80 faces) drawn with flat
//!   shading: each face has a single normal, hence a single color, which makes the
//!   dependence of diffuse and specular light on the normal visible face by face.
//! - **A ground plane** (a 32 x 32 grid, Phong-shaded so the spot light's pool has a
//!   sharp edge) under everything.
//!
//! Three colored lights, each of a different kind:
//!
//! - a **warm key** directional light from the upper left (no attenuation, parallel
//!   rays: the same `L` everywhere);
//! - a **cool fill** point light at the right, with constant, linear and quadratic
//!   attenuation, so its contribution fades across the row of spheres;
//! - a **magenta spot** light from above, aimed at the ground between the back
//!   objects, with a 22° cutoff and exponent 10: a pool with a soft falloff inside a
//!   hard edge.
//!
//! The light model has a dim bluish scene ambient, a local viewer (highlights move
//! with the view direction, as a real eye sees them) and separate specular color (the
//! highlights stay the lights' color on saturated surfaces). Smooth objects are Phong
//! shaded with Blinn-Phong specular, which is OpenGL's lobe, evaluated per fragment.
//! The background is a dark slate, opaque.
//!
//! The camera looks at the arrangement from the front right and above (a three-quarter
//! view). Its vertical field of view widens for narrow viewports so that every object
//! stays in view whatever the aspect ratio (the unit tests check that every object's
//! bounding sphere lies inside the view frustum for a range of image sizes).

use crate::generate::{generate, Generator};
use crate::lighting::{Light, LightModel, Material, Specular};
use crate::mesh::Mesh;
use crate::scene::{model_matrix, Camera, Object, Projection, Scene, Shading, Transform};
use glam::{DVec3, Vec3, Vec4};
use std::sync::Arc;

/// Where the camera is and what it looks at.
const EYE: DVec3 = DVec3::new(4.6, 4.4, 9.0);
const CENTER: DVec3 = DVec3::new(-0.25, 0.6, -0.2);
/// The vertical field of view for viewports at least as wide as [`MIN_ASPECT`].
const FOVY_DEG: f64 = 34.0;
/// Narrower viewports get a wider vertical field of view, so that the horizontal one
/// is never less than that of a `MIN_ASPECT` viewport with [`FOVY_DEG`].
const MIN_ASPECT: f64 = 4.0 / 3.0;
const NEAR: f64 = 1.0;
const FAR: f64 = 40.0;

/// The radius of the spheres of the front row and where the row is.
const SPHERE_RADIUS: f64 = 0.62;
const SPHERE_SPACING: f64 = 1.55;
const ROW_Z: f64 = 1.3;
/// Half the side of the square ground.
const GROUND_HALF: f64 = 10.0;

/// The built-in scene for an image of `width` x `height` pixels (both at least 1).
pub fn builtin_scene(width: u32, height: u32) -> Scene {
    let width = width.max(1);
    let height = height.max(1);
    let aspect = width as f64 / height as f64;
    Scene {
        width,
        height,
        clear_color: Vec4::new(0.08, 0.09, 0.11, 1.0),
        camera: Camera {
            eye: EYE,
            center: CENTER,
            up: DVec3::Y,
            projection: Projection::Perspective {
                fovy_deg: fovy_for_aspect(aspect),
                near: NEAR,
                far: FAR,
            },
        },
        light_model: LightModel {
            ambient: Vec4::new(0.10, 0.11, 0.14, 1.0),
            local_viewer: true,
            two_side: false,
            separate_specular: true,
        },
        lights: lights(),
        specular: Specular::BlinnPhong,
        objects: objects(),
        environment: None,
    }
}

/// The vertical field of view: [`FOVY_DEG`], widened for viewports narrower than
/// [`MIN_ASPECT`] to keep the horizontal field of view (capped at 170 degrees).
fn fovy_for_aspect(aspect: f64) -> f64 {
    if aspect >= MIN_ASPECT {
        return FOVY_DEG;
    }
    let half = (FOVY_DEG.to_radians() / 2.0).tan() * MIN_ASPECT / aspect;
    (2.0 * half.atan()).to_degrees().min(170.0)
}

fn lights() -> Vec<Light> {
    let key = Light::directional(Vec3::new(-0.55, 1.0, 0.65), Vec3::new(0.85, 0.74, 0.58));
    let fill = Light {
        attenuation: [1.0, 0.06, 0.015],
        ..Light::point(Vec3::new(5.0, 2.2, 3.5), Vec3::new(0.30, 0.45, 0.80))
    };
    let spot_pos = Vec3::new(0.3, 6.5, 0.8);
    let spot_target = Vec3::new(0.0, 0.0, -1.4);
    let spot = Light {
        spot_direction: spot_target - spot_pos,
        spot_cutoff: 22.0,
        spot_exponent: 10.0,
        ..Light::point(spot_pos, Vec3::new(0.85, 0.30, 0.70))
    };
    vec![key, fill, spot]
}

/// A material with opaque colors and no emission.
fn material(ambient: Vec3, diffuse: Vec3, specular: Vec3, shininess: f32) -> Material {
    Material {
        ambient: ambient.extend(1.0),
        diffuse: diffuse.extend(1.0),
        specular: specular.extend(1.0),
        emission: Vec4::new(0.0, 0.0, 0.0, 1.0),
        shininess,
    }
}

fn mesh(g: Generator) -> Arc<Mesh> {
    Arc::new(generate(&g).expect("the built-in generators are valid"))
}

fn place(mesh: &Arc<Mesh>, material: Material, shading: Shading, t: &[Transform]) -> Object {
    Object {
        model: model_matrix(t),
        ..Object::new(mesh.clone(), material, shading)
    }
}

fn objects() -> Vec<Object> {
    let mut objects = Vec::new();

    // The ground: [-GROUND_HALF, GROUND_HALF]^2 at y = 0.
    let ground = mesh(Generator::PlaneGrid { n: 32 });
    objects.push(place(
        &ground,
        material(
            Vec3::splat(0.12),
            Vec3::new(0.42, 0.42, 0.40),
            Vec3::splat(0.12),
            16.0,
        ),
        Shading::Phong,
        &[Transform::Scale(DVec3::new(GROUND_HALF, 1.0, GROUND_HALF))],
    ));

    // Five spheres resting on the ground, dull to shiny.
    let sphere = mesh(Generator::UvSphere {
        slices: 96,
        stacks: 48,
        faceted: false,
    });
    let pigment = Vec3::new(0.90, 0.28, 0.16);
    let shininess = [2.0, 8.0, 24.0, 64.0, 128.0];
    for (k, &alpha) in shininess.iter().enumerate() {
        let ks = 0.1 + 0.1 * k as f32;
        // ka + kd + ks = pigment * (1 - ks) * 0.98 + ks <= 1 per channel
        let body = pigment * (1.0 - ks);
        let m = material(body * 0.20, body * 0.78, Vec3::splat(ks), alpha);
        let x = (k as f64 - 2.0) * SPHERE_SPACING;
        objects.push(place(
            &sphere,
            m,
            Shading::Phong,
            &[
                Transform::Translate(DVec3::new(x, SPHERE_RADIUS, ROW_Z)),
                Transform::Scale(DVec3::splat(SPHERE_RADIUS)),
            ],
        ));
    }

    // A gold torus standing tilted, back left.
    let torus = mesh(Generator::Torus {
        major_radius: 0.8,
        minor_radius: 0.3,
        major_segments: 96,
        minor_segments: 48,
        faceted: false,
    });
    objects.push(place(
        &torus,
        material(
            Vec3::new(0.07, 0.055, 0.02),
            Vec3::new(0.55, 0.42, 0.14),
            Vec3::new(0.36, 0.32, 0.22),
            48.0,
        ),
        Shading::Phong,
        &[
            Transform::Translate(DVec3::new(-1.9, 1.12, -1.6)),
            Transform::Rotate {
                angle_deg: 25.0,
                axis: DVec3::Y,
            },
            Transform::Rotate {
                angle_deg: 62.0,
                axis: DVec3::X,
            },
        ],
    ));

    // A faceted icosphere, flat shaded, back right.
    let gem = mesh(Generator::Icosphere {
        subdivisions: 1,
        faceted: true,
    });
    objects.push(place(
        &gem,
        material(
            Vec3::new(0.03, 0.06, 0.08),
            Vec3::new(0.14, 0.44, 0.62),
            Vec3::splat(0.28),
            40.0,
        ),
        Shading::Flat,
        &[
            Transform::Translate(DVec3::new(2.0, 0.95, -1.6)),
            Transform::Rotate {
                angle_deg: 20.0,
                axis: DVec3::new(1.0, 0.0, 1.0),
            },
            Transform::Scale(DVec3::splat(0.95)),
        ],
    ));

    objects
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec4;

    const SIZES: [(u32, u32); 7] = [
        (800, 600),
        (1920, 1080),
        (640, 480),
        (512, 512),
        (600, 800),
        (1080, 1920),
        (2400, 800),
    ];

    /// The world-space bounding sphere of an object: the center of its bounding box
    /// and the largest distance from it to a transformed vertex.
    fn bounding_sphere(o: &Object) -> (DVec3, f64) {
        let (lo, hi) = o.mesh.bounds().unwrap();
        let c = o.model.transform_point3(((lo + hi) / 2.0).as_dvec3());
        let r = o
            .mesh
            .positions
            .iter()
            .map(|p| (o.model.transform_point3(p.as_dvec3()) - c).length())
            .fold(0.0, f64::max);
        (c, r)
    }

    #[test]
    fn the_scene_is_valid() {
        let s = builtin_scene(800, 600);
        assert_eq!((s.width, s.height), (800, 600));
        assert_eq!(s.clear_color.w, 1.0);
        assert_eq!(s.specular, Specular::BlinnPhong);
        assert!(!s.lights.is_empty() && s.lights.len() <= 8);
        for (i, l) in s.lights.iter().enumerate() {
            assert!(
                (0.0..=90.0).contains(&l.spot_cutoff) || l.spot_cutoff == 180.0,
                "light {i}"
            );
            assert!((0.0..=128.0).contains(&l.spot_exponent), "light {i}");
            assert!(l.position.w == 0.0 || l.position.w == 1.0, "light {i}");
            assert!(l.spot_direction.length() > 0.0, "light {i}");
            assert!(l.attenuation.iter().all(|&k| k >= 0.0), "light {i}");
            assert!(l.attenuation.iter().any(|&k| k > 0.0), "light {i}");
            for c in [l.ambient, l.diffuse, l.specular] {
                assert!(
                    c.cmpge(Vec4::ZERO).all() && c.cmple(Vec4::ONE).all(),
                    "light {i}"
                );
            }
        }
        let mut triangles = 0;
        for (i, o) in s.objects.iter().enumerate() {
            o.mesh.validate().unwrap();
            assert!(o.mesh.has_normals(), "object {i}");
            triangles += o.mesh.triangle_count();
            for m in [o.material, o.back_material] {
                assert!((0.0..=128.0).contains(&m.shininess), "object {i}");
                assert_eq!(m.energy_excess(), vec![], "object {i}: {m:?}");
                assert_eq!(m.diffuse.w, 1.0, "object {i}");
                for c in [m.ambient, m.diffuse, m.specular, m.emission] {
                    assert!(c.cmpge(Vec4::ZERO).all() && c.cmple(Vec4::ONE).all());
                }
            }
            assert!(o.model.is_finite(), "object {i}");
        }
        assert!(triangles <= 100_000, "{triangles} triangles");
    }

    #[test]
    fn it_shows_the_illumination_model_off() {
        let s = builtin_scene(800, 600);
        // one light of each kind
        assert!(s.lights.iter().any(|l| l.is_directional()));
        assert!(s
            .lights
            .iter()
            .any(|l| !l.is_directional() && !l.is_spot() && l.attenuation[1..] != [0.0, 0.0]));
        assert!(s.lights.iter().any(|l| l.is_spot()));
        // the sphere row: shininess and specular rising, all else alike
        let row: Vec<_> = s
            .objects
            .iter()
            .filter(|o| Arc::ptr_eq(&o.mesh, &s.objects[1].mesh))
            .collect();
        assert_eq!(row.len(), 5);
        for w in row.windows(2) {
            assert!(w[1].material.shininess > w[0].material.shininess);
            assert!(w[1].material.specular.x > w[0].material.specular.x);
        }
        assert_eq!(row[0].material.shininess, 2.0);
        assert_eq!(row[4].material.shininess, 128.0);
        // and a flat-shaded faceted solid
        assert!(s.objects.iter().any(|o| o.shading == Shading::Flat));
    }

    /// Signed distances of an eye-space point from the six planes of the view
    /// frustum (positive inside).
    fn frustum_distances(p: DVec3, fovy_deg: f64, aspect: f64, near: f64, far: f64) -> [f64; 6] {
        let ty = (fovy_deg.to_radians() / 2.0).tan();
        let tx = ty * aspect;
        let (nx, ny) = ((1.0 + tx * tx).sqrt(), (1.0 + ty * ty).sqrt());
        [
            (p.x - tx * p.z) / nx,  // left
            (-p.x - tx * p.z) / nx, // right
            (p.y - ty * p.z) / ny,  // bottom
            (-p.y - ty * p.z) / ny, // top
            -p.z - near,
            far + p.z,
        ]
    }

    #[test]
    fn every_object_above_the_ground_is_in_view() {
        for (w, h) in SIZES {
            let s = builtin_scene(w, h);
            let view = s.camera.view();
            let Projection::Perspective {
                fovy_deg,
                near,
                far,
            } = s.camera.projection
            else {
                panic!("perspective expected");
            };
            let aspect = w as f64 / h as f64;
            for (i, o) in s.objects.iter().enumerate().skip(1) {
                let (c, r) = bounding_sphere(o);
                let e = view.transform_point3(c);
                let d = frustum_distances(e, fovy_deg, aspect, near, far);
                // inside, with a margin of 5% of the radius
                assert!(
                    d.iter().all(|&d| d >= 1.05 * r),
                    "{w}x{h} object {i}: {d:?} r {r}"
                );
            }
            // the projection in use agrees: the centers land inside the NDC square
            let pv = s.projection_matrix() * view;
            for o in &s.objects[1..] {
                let c = pv * bounding_sphere(o).0.extend(1.0);
                let ndc = c.truncate() / c.w;
                assert!(ndc.abs().max_element() < 1.0, "{w}x{h}: {ndc}");
            }
            // the ground's near part is in view and it fills the bottom of the image
            let bottom_center = DVec4::new(0.0, -1.0, -1.0, 1.0);
            let clip_to_world = pv.inverse();
            let near_pt = clip_to_world * bottom_center;
            let far_pt = clip_to_world * DVec4::new(0.0, -1.0, 1.0, 1.0);
            let (a, b) = (near_pt.truncate() / near_pt.w, far_pt.truncate() / far_pt.w);
            // the ray through the bottom middle of the image goes down to the ground
            assert!(b.y < 0.0 && a.y > 0.0, "{w}x{h}: {a} {b}");
            let t = a.y / (a.y - b.y);
            let hit = a + (b - a) * t;
            assert!(
                hit.x.abs() < GROUND_HALF && hit.z.abs() < GROUND_HALF,
                "{w}x{h}: {hit}"
            );
        }
    }

    #[test]
    fn the_arrangement_fills_the_view() {
        // the outermost objects reach well towards the sides of a 4:3 image
        let s = builtin_scene(800, 600);
        let pv = s.projection_matrix() * s.camera.view();
        let xs: Vec<f64> = s.objects[1..]
            .iter()
            .map(|o| {
                let c = pv * bounding_sphere(o).0.extend(1.0);
                c.x / c.w
            })
            .collect();
        let (lo, hi) = xs
            .iter()
            .fold((1.0f64, -1.0f64), |(a, b), &x| (a.min(x), b.max(x)));
        assert!(lo < -0.5 && hi > 0.5, "{xs:?}");
    }

    #[test]
    fn objects_rest_on_the_ground_without_overlapping() {
        let s = builtin_scene(800, 600);
        let spheres: Vec<_> = s.objects[1..].iter().map(bounding_sphere).collect();
        for (i, o) in s.objects.iter().enumerate().skip(1) {
            let lowest = o
                .mesh
                .positions
                .iter()
                .map(|p| o.model.transform_point3(p.as_dvec3()).y)
                .fold(f64::INFINITY, f64::min);
            assert!(
                (-1e-6..0.2).contains(&lowest),
                "object {i}: lowest point {lowest}"
            );
        }
        for i in 0..spheres.len() {
            for j in i + 1..spheres.len() {
                let (ci, ri) = spheres[i];
                let (cj, rj) = spheres[j];
                assert!(
                    (ci - cj).length() > ri + rj,
                    "objects {} and {}",
                    i + 1,
                    j + 1
                );
            }
        }
    }

    #[test]
    fn the_lights_reach_what_the_camera_sees() {
        let s = builtin_scene(800, 600);
        let to_camera = (s.camera.eye - s.camera.center).normalize();
        let pv = s.projection_matrix() * s.camera.view();
        for (i, l) in s.lights.iter().enumerate() {
            let lp = l.position.truncate().as_dvec3();
            if l.is_directional() {
                // lights the sides facing the camera
                assert!(lp.normalize().dot(to_camera) > 0.3, "light {i}");
                continue;
            }
            // positional lights are outside every object, above the ground
            assert!(lp.y > 0.5, "light {i}");
            for o in &s.objects[1..] {
                let (c, r) = bounding_sphere(o);
                assert!((lp - c).length() > r + 0.5, "light {i}");
            }
            if l.is_spot() {
                // the axis meets the ground inside the view, and the objects near it are
                // partly inside the cone
                let axis = l.spot_direction.as_dvec3().normalize();
                assert!(axis.y < 0.0);
                let hit = lp + axis * (-lp.y / axis.y);
                let q = pv * hit.extend(1.0);
                let ndc = q.truncate() / q.w;
                assert!(ndc.x.abs() < 0.8 && ndc.y.abs() < 0.8, "light {i}: {ndc}");
                let cos_cut = (l.spot_cutoff as f64).to_radians().cos();
                let lit = s.objects[1..]
                    .iter()
                    .filter(|o| {
                        let (c, r) = bounding_sphere(o);
                        let d = c - lp;
                        let off_axis = d.normalize().dot(axis).acos() - (r / d.length()).asin();
                        off_axis.cos() > cos_cut
                    })
                    .count();
                assert!(lit >= 2, "light {i} lights {lit} objects");
            }
        }
    }

    #[test]
    fn narrow_viewports_widen_the_field_of_view() {
        assert_eq!(fovy_for_aspect(16.0 / 9.0), FOVY_DEG);
        assert_eq!(fovy_for_aspect(MIN_ASPECT), FOVY_DEG);
        assert!(fovy_for_aspect(1.0) > FOVY_DEG);
        assert!(fovy_for_aspect(1e-4) <= 170.0);
        // degenerate sizes do not panic
        let s = builtin_scene(0, 0);
        assert_eq!((s.width, s.height), (1, 1));
    }
}

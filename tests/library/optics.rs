//! The optics beyond OpenGL, rendered: environment reflection, anisotropic
//! highlights, tangents from texture coordinates, and that scenes without them are
//! unchanged.

use glam::{DMat4, DVec3, Vec2, Vec3, Vec4};
use polyshade::environment::{EnvMap, Environment};
use polyshade::generate::{generate, Generator};
use polyshade::lighting::{Light, LightModel, Material, Specular};
use polyshade::render::{render, RenderError};
use polyshade::scene::{
    rotate, Anisotropy, Camera, Object, Projection, Scene, Shading, SurfaceOptics, TangentSource,
};
use polyshade::{Image, Mesh};
use std::sync::Arc;

fn sphere() -> Arc<Mesh> {
    Arc::new(
        generate(&Generator::UvSphere {
            slices: 32,
            stacks: 16,
            faceted: false,
        })
        .unwrap(),
    )
}

/// The square [-1, 1]^2 in the plane z = 0 facing +z (the plane grid rotated).
fn facing_plane(n: u32) -> (Arc<Mesh>, DMat4) {
    let mesh = generate(&Generator::PlaneGrid { n }).unwrap();
    (Arc::new(mesh), rotate(90.0, DVec3::X))
}

fn scene(objects: Vec<Object>, lights: Vec<Light>) -> Scene {
    Scene {
        width: 96,
        height: 96,
        clear_color: Vec4::new(0.0, 0.0, 0.0, 1.0),
        camera: Camera {
            eye: DVec3::new(0.0, 0.0, 4.0),
            center: DVec3::ZERO,
            up: DVec3::Y,
            projection: Projection::Perspective {
                fovy_deg: 40.0,
                near: 1.0,
                far: 10.0,
            },
        },
        light_model: LightModel::default(),
        lights,
        specular: Specular::BlinnPhong,
        objects,
        environment: None,
    }
}

/// The pixels that differ from the clear color (black).
fn covered(img: &Image) -> Vec<(u32, u32, [u8; 4])> {
    let mut out = Vec::new();
    for y in 0..img.height {
        for x in 0..img.width {
            let p = img.pixel(x, y);
            if p != [0, 0, 0, 255] {
                out.push((x, y, p));
            }
        }
    }
    out
}

#[test]
fn a_perfect_mirror_in_a_uniform_environment_is_that_color() {
    let c = Vec3::new(0.2, 0.6, 0.4);
    let expect: [u8; 4] = [51, 153, 102, 255];
    for shading in [
        Shading::Phong,
        Shading::Gouraud,
        Shading::Flat,
        Shading::FlatProvoking,
    ] {
        let mut o = Object::new(
            sphere(),
            polyshade::materials::preset("gold").unwrap(),
            shading,
        );
        o.optics = Some(SurfaceOptics {
            reflectivity: 1.0,
            ..SurfaceOptics::default()
        });
        let mut s = scene(vec![o], vec![Light::directional(Vec3::Z, Vec3::ONE)]);
        s.environment = Some(Environment {
            map: EnvMap::uniform(c),
            background: false,
        });
        let img = render(&s).unwrap().image;
        let px = covered(&img);
        assert!(px.len() > 1000, "{shading:?}: {} pixels", px.len());
        for (x, y, p) in px {
            for k in 0..4 {
                assert!(
                    (p[k] as i32 - expect[k] as i32).abs() <= 1,
                    "{shading:?} ({x}, {y}): {p:?}"
                );
            }
        }
        // ... and so is glass, whatever the Fresnel weights
        let mut s2 = s.clone();
        s2.objects[0].optics = Some(SurfaceOptics {
            reflectivity: 1.0,
            ior: Some(1.5),
            ..SurfaceOptics::default()
        });
        for (_, _, p) in covered(&render(&s2).unwrap().image) {
            assert!((p[1] as i32 - 153).abs() <= 1, "{shading:?}: {p:?}");
        }
    }
}

#[test]
fn the_environment_background_fills_the_uncovered_pixels() {
    let mut s = scene(Vec::new(), Vec::new());
    s.environment = Some(Environment {
        map: EnvMap::Gradient {
            sky_zenith: Vec3::Z,
            sky_horizon: Vec3::Z,
            ground: Vec3::X,
        },
        background: true,
    });
    let img = render(&s).unwrap().image;
    // the camera looks along the horizon: sky in the top half, ground below
    assert_eq!(img.pixel(48, 10), [0, 0, 255, 255]);
    assert_eq!(img.pixel(48, 85), [255, 0, 0, 255]);
}

#[test]
fn an_environment_without_optics_or_background_changes_nothing() {
    let o = Object::new(
        sphere(),
        polyshade::materials::preset("ruby").unwrap(),
        Shading::Phong,
    );
    let plain = scene(vec![o], vec![Light::directional(Vec3::ONE, Vec3::ONE)]);
    let mut with_env = plain.clone();
    with_env.environment = Some(Environment {
        map: EnvMap::default_checker(),
        background: false,
    });
    assert_eq!(
        render(&plain).unwrap().image,
        render(&with_env).unwrap().image
    );
    // optics with no effect at all (reflectivity 0, no anisotropy) change nothing either
    let mut inert = plain.clone();
    inert.objects[0].optics = Some(SurfaceOptics::default());
    assert_eq!(render(&plain).unwrap().image, render(&inert).unwrap().image);
}

/// The extent (max - min + 1) in x and y of the pixels whose red channel is at least
/// `level`.
fn bright_extent(img: &Image, level: u8) -> (u32, u32) {
    let (mut x0, mut x1, mut y0, mut y1) = (u32::MAX, 0, u32::MAX, 0);
    for y in 0..img.height {
        for x in 0..img.width {
            if img.pixel(x, y)[0] >= level {
                x0 = x0.min(x);
                x1 = x1.max(x);
                y0 = y0.min(y);
                y1 = y1.max(y);
            }
        }
    }
    assert!(x0 <= x1, "no bright pixel");
    (x1 - x0 + 1, y1 - y0 + 1)
}

fn brushed_plate(tangent: TangentSource, mesh: Option<Arc<Mesh>>) -> Scene {
    let (plane, model) = facing_plane(64);
    let material = Material {
        ambient: Vec4::new(0.0, 0.0, 0.0, 1.0),
        diffuse: Vec4::new(0.0, 0.0, 0.0, 1.0),
        specular: Vec4::ONE,
        ..Material::default()
    };
    let mut o = Object::new(mesh.unwrap_or(plane), material, Shading::Phong);
    o.model = model;
    o.optics = Some(SurfaceOptics {
        anisotropy: Some(Anisotropy {
            alpha_t: 0.05,
            alpha_b: 0.3,
            tangent,
        }),
        ..SurfaceOptics::default()
    });
    let mut s = scene(
        vec![o],
        vec![Light::point(Vec3::new(0.0, 0.0, 4.0), Vec3::ONE)],
    );
    s.light_model.local_viewer = true;
    s.light_model.ambient = Vec4::new(0.0, 0.0, 0.0, 1.0);
    s
}

#[test]
fn an_anisotropic_highlight_stretches_across_the_tangent() {
    // Object x stays world x under the rotation about x; object z becomes world -y.
    let along_x = render(&brushed_plate(TangentSource::Direction(DVec3::X), None))
        .unwrap()
        .image;
    let (wx, hy) = bright_extent(&along_x, 128);
    assert!(hy > 2 * wx, "tangent x: {wx} wide, {hy} high");
    let along_y = render(&brushed_plate(TangentSource::Direction(DVec3::Z), None))
        .unwrap()
        .image;
    let (wx2, hy2) = bright_extent(&along_y, 128);
    assert!(wx2 > 2 * hy2, "tangent y: {wx2} wide, {hy2} high");
    // isotropic Ward (equal roughness) is round
    let mut round = brushed_plate(TangentSource::Direction(DVec3::X), None);
    if let Some(a) = round.objects[0]
        .optics
        .as_mut()
        .and_then(|o| o.anisotropy.as_mut())
    {
        a.alpha_b = a.alpha_t;
    }
    let (w, h) = bright_extent(&render(&round).unwrap().image, 128);
    assert!(w.abs_diff(h) <= 2 && w < 20, "{w} x {h}");
}

#[test]
fn texture_coordinate_tangents_follow_u() {
    // The plane with u along object z (world -y): like tangent = z above.
    let (plane, _) = facing_plane(64);
    let mut mesh = (*plane).clone();
    mesh.texcoords = mesh.positions.iter().map(|p| Vec2::new(p.z, p.x)).collect();
    let s = brushed_plate(TangentSource::FromTexcoords, Some(Arc::new(mesh)));
    let (w, h) = bright_extent(&render(&s).unwrap().image, 128);
    assert!(w > 2 * h, "{w} wide, {h} high");
    // without texture coordinates it is an error, not a silent guess
    let bare = brushed_plate(TangentSource::FromTexcoords, None);
    assert!(matches!(
        render(&bare),
        Err(RenderError::InvalidMesh { object: 0, .. })
    ));
}

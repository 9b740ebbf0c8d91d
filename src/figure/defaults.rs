//! The figures' own scene when no input is given: a uv sphere framed as a bare mesh
//! is (three-quarter view), a blue plastic, and a white key light with a dim fill
//! that adds no highlight, so each figure shows one highlight and a visible ambient
//! term.

use crate::autoframe::{framed_scene, Orbit};
use crate::generate::{generate, GenerateError, Generator};
use crate::lighting::{Light, Material};
use crate::scene::{Scene, Shading};
use glam::{Vec3, Vec4};
use std::sync::Arc;

/// The figures' material: blue plastic, a white highlight, s = 20.
pub fn material() -> Material {
    Material {
        ambient: Vec4::new(0.10, 0.15, 0.30, 1.0),
        diffuse: Vec4::new(0.15, 0.35, 0.70, 1.0),
        specular: Vec4::new(0.60, 0.60, 0.60, 1.0),
        emission: Vec4::new(0.0, 0.0, 0.0, 1.0),
        shininess: 20.0,
    }
}

/// The figures' lights for `scene`'s camera: a white key light from the upper left
/// in front, and a dim cool fill from the right without specular color.
pub fn lights(scene: &Scene) -> Vec<Light> {
    let dir = |x, y, z| crate::autoframe::eye_direction_to_world(&scene.camera, x, y, z);
    vec![
        Light::directional(dir(-0.5, 0.55, 0.75), Vec3::ONE),
        Light {
            specular: Vec4::new(0.0, 0.0, 0.0, 1.0),
            ..Light::directional(dir(0.9, -0.25, 0.35), Vec3::new(0.22, 0.24, 0.30))
        },
    ]
}

/// Gives a framed scene the figures' material, lights and a white global ambient
/// light (so the ambient term shows as ka).
pub fn apply(scene: &mut Scene) {
    scene.lights = lights(scene);
    scene.light_model.ambient = Vec4::ONE;
    for o in &mut scene.objects {
        o.material = material();
        o.back_material = o.material;
    }
}

/// A smooth uv sphere of `slices` x `stacks`.
pub fn uv_sphere(slices: u32, stacks: u32) -> Result<crate::Mesh, GenerateError> {
    generate(&Generator::UvSphere {
        slices,
        stacks,
        faceted: false,
    })
}

/// The default scene of a figure: a uv sphere of `slices` x `stacks`, `width` x
/// `height`, framed from `orbit`, with [`apply`]'s material and lights, under
/// `shading`.
pub fn sphere_scene(
    slices: u32,
    stacks: u32,
    width: u32,
    height: u32,
    orbit: &Orbit,
    fovy_deg: f64,
) -> Result<Scene, GenerateError> {
    Ok(scene_of(
        uv_sphere(slices, stacks)?,
        width,
        height,
        orbit,
        fovy_deg,
    ))
}

/// The default scene of a figure around any `mesh`: framed from `orbit`, with
/// [`apply`]'s material and lights, Phong shading.
pub fn scene_of(mesh: crate::Mesh, width: u32, height: u32, orbit: &Orbit, fovy_deg: f64) -> Scene {
    let mut scene = framed_scene(
        vec![(Arc::new(mesh), None)],
        width,
        height,
        Shading::Phong,
        orbit,
        fovy_deg,
    );
    apply(&mut scene);
    scene
}

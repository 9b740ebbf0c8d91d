//! Micro-benchmarks of the hot kernels: triangle setup, coverage, shading a tile,
//! and whole frames of small scenes. `cargo bench`; timing lives here and in
//! BENCHMARKS.md, never in a test.

use criterion::{criterion_group, criterion_main, Criterion};
use glam::{Mat4, Vec3, Vec4};
use polyshade::lighting::{shade, Light, LightModel, Lighting, Material, Specular};
use polyshade::render::raster::{scan, setup, WindowVertex};
use polyshade::render::{render_with, RenderOptions};
use std::hint::black_box;

fn triangle_setup(c: &mut Criterion) {
    let tri = [
        WindowVertex::new(10.3, 20.7, 0.5, 1.0, 64),
        WindowVertex::new(50.1, 22.9, 0.4, 0.9, 64),
        WindowVertex::new(31.4, 60.2, 0.6, 1.1, 64),
    ];
    c.bench_function("setup one triangle", |b| {
        b.iter(|| setup(black_box(&tri), 64))
    });
}

fn coverage(c: &mut Criterion) {
    let tri = [
        WindowVertex::new(0.3, 0.7, 0.5, 1.0, 64),
        WindowVertex::new(63.1, 2.9, 0.4, 0.9, 64),
        WindowVertex::new(31.4, 63.2, 0.6, 1.1, 64),
    ];
    let s = setup(&tri, 64).unwrap();
    c.bench_function("scan a 64x64 triangle (~2000 pixels)", |b| {
        b.iter(|| {
            let mut n = 0u32;
            scan(black_box(&s), [0, 0, 64, 64], |f| n += f.depth & 1);
            n
        })
    });
}

/// A thousand random triangles of one to three pixels in a 64x64 square, set up.
fn tiny_setups() -> Vec<polyshade::render::raster::Setup> {
    let mut seed = 12345u32;
    let mut next = || {
        seed ^= seed << 13;
        seed ^= seed >> 17;
        seed ^= seed << 5;
        seed as f32 / u32::MAX as f32
    };
    let tris: Vec<_> = (0..1000)
        .filter_map(|_| {
            let (x, y) = (next() * 60.0 + 2.0, next() * 60.0 + 2.0);
            let mut v = || WindowVertex::new(x + next() * 2.5, y + next() * 2.5, next(), 1.0, 64);
            setup(&[v(), v(), v()], 64)
        })
        .collect();
    tris
}

/// The 1M-triangle sphere's case: a thousand triangles of one to three pixels with
/// a depth test, as the raster stage runs them (per triangle cost dominates).
fn tiny_triangles(c: &mut Criterion) {
    use polyshade::render::raster::scan_tested;
    let tris = tiny_setups();
    let mut depth = vec![u32::MAX; 64 * 64];
    c.bench_function(
        "scan 1000 tiny triangles (1-3 pixels) with a depth test",
        |b| {
            b.iter(|| {
                depth.fill(u32::MAX);
                let mut n = 0u32;
                for s in &tris {
                    scan_tested(
                        black_box(s),
                        [0, 0, 64, 64],
                        |x, y, z| {
                            let d = &mut depth[(y * 64 + x) as usize];
                            let pass = z < *d;
                            if pass {
                                *d = z;
                            }
                            pass
                        },
                        |f| n += f.depth & 1,
                    );
                }
                n
            })
        },
    );
}

/// The same thousand triangles as a scene drawn by the renderer, flat shaded on one
/// thread, scalar and SIMD (the kernels are the crate's own; this is what reaches
/// them through the public API): a 64x64 frame of about a thousand tiny triangles.
fn tiny_triangles_frame(c: &mut Criterion) {
    let mut seed = 12345u32;
    let mut next = || {
        seed ^= seed << 13;
        seed ^= seed >> 17;
        seed ^= seed << 5;
        seed as f32 / u32::MAX as f32
    };
    let mut positions = Vec::new();
    let mut triangles = Vec::new();
    for _ in 0..1000 {
        let (x, y) = (next() * 1.8 - 0.9, next() * 1.8 - 0.9);
        let base = positions.len() as u32;
        for _ in 0..3 {
            positions.push(Vec3::new(
                x + next() * 0.08,
                y + next() * 0.08,
                -next() * 0.5,
            ));
        }
        triangles.push([base, base + 1, base + 2]);
    }
    let mut mesh = polyshade::Mesh {
        positions,
        triangles,
        ..polyshade::Mesh::default()
    };
    mesh.compute_normals(polyshade::mesh::NormalWeighting::Uniform);
    let scene = tile_scene(mesh, polyshade::Shading::Flat, Vec::new());
    for (name, scalar_only) in [("SIMD", false), ("scalar", true)] {
        let opts = RenderOptions {
            threads: Some(1),
            scalar_only,
            max_lanes: None,
        };
        c.bench_function(
            &format!("draw 1000 tiny triangles (1-3 pixels), 64x64 frame, flat, {name}"),
            |b| b.iter(|| render_with(black_box(&scene), &opts).unwrap()),
        );
    }
}

/// A 64x64 frame of `mesh` under an orthographic camera looking down -z at the
/// square [-1, 1]^2.
fn tile_scene(
    mesh: polyshade::Mesh,
    shading: polyshade::Shading,
    lights: Vec<Light>,
) -> polyshade::Scene {
    let material = Material {
        specular: Vec4::new(0.5, 0.5, 0.5, 1.0),
        shininess: 40.0,
        ..Material::default()
    };
    polyshade::Scene {
        width: 64,
        height: 64,
        clear_color: Vec4::ZERO,
        camera: polyshade::Camera {
            eye: glam::DVec3::new(0.0, 0.0, 1.0),
            center: glam::DVec3::ZERO,
            up: glam::DVec3::Y,
            projection: polyshade::Projection::Ortho {
                left: -1.0,
                right: 1.0,
                bottom: -1.0,
                top: 1.0,
                near: 0.1,
                far: 10.0,
            },
        },
        light_model: LightModel {
            local_viewer: true,
            ..LightModel::default()
        },
        lights,
        specular: Specular::BlinnPhong,
        objects: vec![polyshade::Object::new(
            std::sync::Arc::new(mesh),
            material,
            shading,
        )],
        environment: None,
    }
}

fn shading_a_tile(c: &mut Criterion) {
    let material = Material {
        specular: Vec4::new(0.5, 0.5, 0.5, 1.0),
        shininess: 40.0,
        ..Material::default()
    };
    let lights: Vec<Light> = (0..4)
        .map(|i| Light {
            attenuation: [1.0, 0.1, 0.01],
            ..Light::point(Vec3::new(i as f32 - 1.5, 2.0, 1.0), Vec3::splat(0.6))
        })
        .collect();
    let model = LightModel {
        local_viewer: true,
        ..LightModel::default()
    };
    let lighting = Lighting::new(&model, &lights, &Mat4::IDENTITY, Specular::BlinnPhong);
    c.bench_function("shade a 64x64 tile, 4 point lights, scalar", |b| {
        b.iter(|| {
            let mut acc = 0.0f32;
            for y in 0..64 {
                for x in 0..64 {
                    let p = Vec3::new(x as f32 / 32.0 - 1.0, y as f32 / 32.0 - 1.0, -3.0);
                    acc += shade(&material, &lighting, p, Vec3::Z).primary.x;
                }
            }
            acc
        })
    });
    // the same tile as a frame: a Phong quad covering it, through the fragment
    // stage's SIMD batches and the scalar reference
    let quad = polyshade::Mesh {
        positions: vec![
            Vec3::new(-1.0, -1.0, -3.0),
            Vec3::new(1.0, -1.0, -3.0),
            Vec3::new(1.0, 1.0, -3.0),
            Vec3::new(-1.0, 1.0, -3.0),
        ],
        normals: vec![Vec3::Z; 4],
        triangles: vec![[0, 1, 2], [0, 2, 3]],
        ..polyshade::Mesh::default()
    };
    let scene = tile_scene(quad, polyshade::Shading::Phong, lights);
    for (name, scalar_only) in [("SIMD", false), ("scalar", true)] {
        let opts = RenderOptions {
            threads: Some(1),
            scalar_only,
            max_lanes: None,
        };
        c.bench_function(
            &format!("render a 64x64 Phong tile, 4 point lights, {name}"),
            |b| b.iter(|| render_with(black_box(&scene), &opts).unwrap()),
        );
    }
}

fn frames(c: &mut Criterion) {
    let scene = polyshade::builtin::builtin_scene(320, 180);
    for (name, scalar_only) in [("SIMD", false), ("scalar", true)] {
        let opts = RenderOptions {
            threads: Some(1),
            scalar_only,
            max_lanes: None,
        };
        c.bench_function(&format!("built-in scene 320x180, 1 thread, {name}"), |b| {
            b.iter(|| render_with(black_box(&scene), &opts).unwrap())
        });
    }
}

criterion_group!(
    benches,
    triangle_setup,
    coverage,
    tiny_triangles,
    tiny_triangles_frame,
    shading_a_tile,
    frames
);
criterion_main!(benches);

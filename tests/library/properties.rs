//! Seeded property loops for the identities the pipeline must keep.

use glam::{DVec3, Vec3, Vec4};
use polyshade::lighting::{shade, Light, LightModel, Lighting, Material, Specular};
use polyshade::render::raster::{scan, setup, WindowVertex};
use polyshade::render::render;
use polyshade::scene::{Camera, Object, Projection, Scene, Shading};
use polyshade::Mesh;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use std::path::Path;
use std::sync::Arc;

fn rng(seed: u64) -> Pcg64 {
    Pcg64::seed_from_u64(seed)
}

fn rand_unit(r: &mut Pcg64) -> Vec3 {
    loop {
        let v = Vec3::new(
            r.gen_range(-1.0..1.0),
            r.gen_range(-1.0..1.0),
            r.gen_range(-1.0..1.0),
        );
        if v.length() > 0.1 && v.length() <= 1.0 {
            return v.normalize();
        }
    }
}

fn rand_color(r: &mut Pcg64, hi: f32) -> Vec4 {
    Vec4::new(
        r.gen_range(0.0..hi),
        r.gen_range(0.0..hi),
        r.gen_range(0.0..hi),
        1.0,
    )
}

fn scene_with(
    mesh: Mesh,
    material: Material,
    lights: Vec<Light>,
    model: LightModel,
    shading: Shading,
) -> Scene {
    Scene {
        width: 64,
        height: 48,
        clear_color: Vec4::new(0.0, 0.0, 0.0, 0.0),
        camera: Camera {
            eye: DVec3::new(0.0, 0.0, 3.0),
            center: DVec3::ZERO,
            up: DVec3::Y,
            projection: Projection::Perspective {
                fovy_deg: 50.0,
                near: 0.5,
                far: 10.0,
            },
        },
        light_model: model,
        lights,
        specular: Specular::BlinnPhong,
        objects: vec![Object::new(Arc::new(mesh), material, shading)],
        environment: None,
    }
}

/// A random planar triangle in front of the camera, its vertex normals the face normal.
fn planar_triangle(r: &mut Pcg64) -> Mesh {
    loop {
        let p: Vec<Vec3> = (0..3)
            .map(|_| {
                Vec3::new(
                    r.gen_range(-1.2..1.2),
                    r.gen_range(-0.9..0.9),
                    r.gen_range(-1.0..1.0),
                )
            })
            .collect();
        let Some(n) = polyshade::mesh::face_normal(p[0], p[1], p[2]) else {
            continue;
        };
        if (p[1] - p[0]).cross(p[2] - p[0]).length() < 0.2 {
            continue;
        }
        return Mesh {
            positions: p,
            normals: vec![n; 3],
            texcoords: vec![],
            colors: vec![],
            triangles: vec![[0, 1, 2]],
        };
    }
}

#[test]
fn flat_gouraud_and_phong_agree_on_a_planar_triangle_under_a_directional_light() {
    let mut r = rng(2);
    for trial in 0..40 {
        let mesh = planar_triangle(&mut r);
        let material = Material {
            ambient: rand_color(&mut r, 0.3),
            diffuse: rand_color(&mut r, 0.7),
            specular: rand_color(&mut r, 0.5),
            emission: Vec4::new(0.0, 0.0, 0.0, 1.0),
            shininess: r.gen_range(0.0..128.0),
        };
        let light = Light {
            position: rand_unit(&mut r).extend(0.0),
            diffuse: rand_color(&mut r, 1.0),
            specular: rand_color(&mut r, 1.0),
            ..Light::default()
        };
        let model = LightModel {
            two_side: true,
            ..LightModel::default()
        };
        let images: Vec<_> = [
            Shading::Flat,
            Shading::FlatProvoking,
            Shading::Gouraud,
            Shading::Phong,
        ]
        .iter()
        .map(|&s| {
            render(&scene_with(mesh.clone(), material, vec![light], model, s))
                .unwrap()
                .image
        })
        .collect();
        for (k, img) in images.iter().enumerate().skip(1) {
            let mut worst = 0;
            let mut differing = 0;
            for (a, b) in images[0].data.chunks(4).zip(img.data.chunks(4)) {
                assert_eq!(a[3], b[3], "trial {trial}: coverage differs for mode {k}");
                let d = (0..3).map(|c| a[c].abs_diff(b[c])).max().unwrap();
                worst = worst.max(d);
                differing += (d > 0) as usize;
            }
            // Interpolating equal values in f32 may move a channel across a rounding
            // boundary; never by more than one level, and rarely.
            assert!(worst <= 1, "trial {trial} mode {k}: max diff {worst}");
            assert!(
                differing * 200 <= images[0].data.len() / 4,
                "trial {trial} mode {k}: {differing} pixels differ"
            );
        }
    }
}

#[test]
fn pixels_inside_a_triangle_fan_are_covered_exactly_once() {
    let mut r = rng(7);
    let (w, h) = (40u32, 32u32);
    for trial in 0..300 {
        // a convex polygon around a random center, cut into a fan of triangles
        let c = (r.gen_range(5.0..35.0f32), r.gen_range(5.0..27.0f32));
        // angles in order with gaps under 180 degrees, so the fan does not fold over
        let n = r.gen_range(4..9);
        let step = std::f32::consts::TAU / n as f32;
        let angles: Vec<f32> = (0..n)
            .map(|i| (i as f32 + r.gen_range(0.0..0.5)) * step)
            .collect();
        // snap some vertices to pixel centers and edges to provoke ties
        let pick = |r: &mut Pcg64, v: f32| match r.gen_range(0..3) {
            0 => (v * 2.0).round() / 2.0,
            1 => v.floor() + 0.5,
            _ => v,
        };
        let ring: Vec<(f32, f32)> = angles
            .iter()
            .map(|a| {
                let rad = r.gen_range(3.0..20.0f32);
                (
                    pick(&mut r, c.0 + rad * a.cos()),
                    pick(&mut r, c.1 + rad * a.sin()),
                )
            })
            .collect();
        let center = (pick(&mut r, c.0), pick(&mut r, c.1));
        let mut count = vec![0u32; (w * h) as usize];
        for i in 0..n {
            let a = ring[i];
            let b = ring[(i + 1) % n];
            let tri = [center, a, b].map(|(x, y)| WindowVertex::new(x, y, 0.5, 1.0, h));
            if let Some(s) = setup(&tri, h) {
                scan(&s, [0, 0, w, h], |f| count[(f.y * w + f.x) as usize] += 1);
            }
        }
        // The fan's triangles do not overlap (the angles are sorted around the
        // center, though the ring need not be convex), so no pixel may be drawn twice.
        assert!(
            count.iter().all(|&k| k <= 1),
            "trial {trial}: a pixel was covered twice"
        );
        // And the pixels along each shared spoke are covered by one of its two sides.
        for i in 0..n {
            let (a, b) = (center, ring[i]);
            let (prev, next) = (ring[(i + n - 1) % n], ring[(i + 1) % n]);
            let side = |p: (f32, f32)| (b.0 - a.0) * (p.1 - a.1) - (b.1 - a.1) * (p.0 - a.0);
            if side(prev) * side(next) >= 0.0 {
                continue; // the two neighbours are not on opposite sides: no shared interior edge
            }
            for y in 0..h {
                for x in 0..w {
                    let p = (x as f32 + 0.5, y as f32 + 0.5);
                    let t = ((p.0 - a.0) * (b.0 - a.0) + (p.1 - a.1) * (b.1 - a.1))
                        / ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2));
                    if side(p) == 0.0 && t > 0.0 && t < 1.0 {
                        assert_eq!(
                            count[(y * w + x) as usize],
                            1,
                            "trial {trial}: pixel ({x}, {y}) on a shared edge"
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn two_lights_light_as_the_sum_of_each() {
    let mut r = rng(11);
    let no_ambient = LightModel {
        ambient: Vec4::new(0.0, 0.0, 0.0, 1.0),
        local_viewer: true,
        ..LightModel::default()
    };
    let random_light = |r: &mut Pcg64| Light {
        position: if r.gen_bool(0.5) {
            rand_unit(r).extend(0.0)
        } else {
            (rand_unit(r) * 3.0).extend(1.0)
        },
        ambient: rand_color(r, 0.1),
        diffuse: rand_color(r, 0.4),
        specular: rand_color(r, 0.4),
        spot_direction: rand_unit(r),
        spot_exponent: r.gen_range(0.0..20.0),
        spot_cutoff: if r.gen_bool(0.5) {
            180.0
        } else {
            r.gen_range(20.0..90.0)
        },
        attenuation: [1.0, r.gen_range(0.0..0.3), r.gen_range(0.0..0.1)],
    };
    let material = Material {
        ambient: Vec4::new(0.2, 0.2, 0.2, 1.0),
        diffuse: Vec4::new(0.5, 0.4, 0.3, 1.0),
        specular: Vec4::new(0.3, 0.3, 0.3, 1.0),
        emission: Vec4::new(0.0, 0.0, 0.0, 1.0),
        shininess: 20.0,
    };
    // In the lighting model: exact up to rounding.
    for _ in 0..2000 {
        let (a, b) = (random_light(&mut r), random_light(&mut r));
        let p = rand_unit(&mut r) * 0.5;
        let n = rand_unit(&mut r);
        let lit = |ls: &[Light]| {
            let l = Lighting::new(&no_ambient, ls, &glam::Mat4::IDENTITY, Specular::BlinnPhong);
            shade(&material, &l, p, n).primary
        };
        let both = lit(&[a, b]);
        let sum = lit(&[a]) + lit(&[b]);
        assert!(
            (both - sum).truncate().abs().max_element() < 1e-5,
            "{both} vs {sum}"
        );
    }
    // In rendered images: within one level (each image is rounded on its own).
    let mut sphere = polyshade::mesh::Mesh::default();
    let (stacks, slices) = (12, 24);
    for i in 0..=stacks {
        for j in 0..slices {
            let phi = std::f32::consts::PI * i as f32 / stacks as f32;
            let th = std::f32::consts::TAU * j as f32 / slices as f32;
            let p = Vec3::new(phi.sin() * th.sin(), phi.cos(), phi.sin() * th.cos());
            sphere.positions.push(p);
            sphere.normals.push(p);
        }
    }
    for i in 0..stacks {
        for j in 0..slices {
            let a = i * slices + j;
            let b = (i + 1) * slices + j;
            let c = (i + 1) * slices + (j + 1) % slices;
            let d = i * slices + (j + 1) % slices;
            sphere.triangles.push([a, b, c]);
            sphere.triangles.push([a, c, d]);
        }
    }
    for _ in 0..6 {
        let (a, b) = (random_light(&mut r), random_light(&mut r));
        let img = |ls: Vec<Light>| {
            render(&scene_with(
                sphere.clone(),
                material,
                ls,
                no_ambient,
                Shading::Phong,
            ))
            .unwrap()
            .image
        };
        let (ia, ib, iab) = (img(vec![a]), img(vec![b]), img(vec![a, b]));
        for k in 0..iab.data.len() {
            if k % 4 == 3 {
                continue;
            }
            let sum = ia.data[k] as i32 + ib.data[k] as i32;
            assert!(
                (iab.data[k] as i32 - sum).abs() <= 1,
                "byte {k}: {} vs {} + {}",
                iab.data[k],
                ia.data[k],
                ib.data[k]
            );
        }
    }
}

/// The SIMD fragment path and the scalar reference give the same bytes, at every
/// thread count, on scenes that use every lighting feature.
#[test]
fn simd_and_threads_give_the_scalar_bytes() {
    use polyshade::render::{render_with, RenderOptions};
    let mut r = rng(23);
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/conformance/cases");
    let mut scenes = Vec::new();
    for name in [
        "eight_lights_mixed",
        "spot_phong",
        "twoside_box_phong",
        "grid_shiny_local_phong",
        "three_lights_separate_specular",
        "torus_point_atten_local",
        "sphere_dir_flat",
        "sphere_dir_gouraud",
        "twoside_box_gouraud",
        "near_plane_clip",
        "cull_back_box_320x240",
    ] {
        let (case, mesh) =
            polyshade::case::load_case_file(&dir.join(format!("{name}.json"))).unwrap();
        scenes.push(case.scene(Arc::new(mesh)));
    }
    scenes.push(polyshade::builtin::builtin_scene(320, 200));
    // the GL-flat faceted sphere with Flat (face normal at the centroid) shading too
    let mut flat = scenes[6].clone();
    flat.objects[0].shading = polyshade::Shading::Flat;
    scenes.push(flat);
    // and the two-sided box in both flat modes (back faces lit with the back material)
    for shading in [polyshade::Shading::FlatProvoking, polyshade::Shading::Flat] {
        let mut s = scenes[8].clone();
        s.objects[0].shading = shading;
        scenes.push(s);
    }
    // and random shading modes and specular models on one case
    for _ in 0..4 {
        let mut s = scenes[0].clone();
        s.specular = if r.gen_bool(0.5) {
            Specular::Phong
        } else {
            Specular::BlinnPhong
        };
        s.light_model.local_viewer = r.gen_bool(0.5);
        s.objects[0].material.shininess = r.gen_range(0.0..128.0);
        scenes.push(s);
    }
    // vertex colors under GL_COLOR_MATERIAL (the scalar path, whatever the options
    // say): the colored cases, each in every shading mode, and a colored object
    // beside a plain one (SIMD for that one, the scalar path for the colored one)
    let colored_at = scenes.len();
    for name in [
        "color_material_sphere_gouraud",
        "color_material_twoside_box_gouraud",
        "color_material_sphere_flat",
    ] {
        let (case, mesh) =
            polyshade::case::load_case_file(&dir.join(format!("{name}.json"))).unwrap();
        let scene = case.scene(Arc::new(mesh));
        for shading in [
            polyshade::Shading::Phong,
            polyshade::Shading::Flat,
            polyshade::Shading::FlatProvoking,
            polyshade::Shading::Gouraud,
        ] {
            let mut s = scene.clone();
            s.objects[0].shading = shading;
            scenes.push(s);
        }
    }
    let mut both = scenes[0].clone();
    both.objects.push(scenes[colored_at].objects[0].clone());
    scenes.push(both);
    for (i, scene) in scenes.iter().enumerate() {
        let reference = render_with(
            scene,
            &RenderOptions {
                threads: Some(1),
                scalar_only: true,
                max_lanes: None,
            },
        )
        .unwrap()
        .image;
        // the widest SIMD here (AVX-512 where there is one) and AVX2 alone
        for max_lanes in [None, Some(8)] {
            for threads in [1, 2, 3] {
                let fast = render_with(
                    scene,
                    &RenderOptions {
                        threads: Some(threads),
                        scalar_only: false,
                        max_lanes,
                    },
                )
                .unwrap()
                .image;
                assert!(
                    fast.data == reference.data,
                    "scene {i}: {threads} threads, at most {max_lanes:?} lanes, differ from the scalar reference"
                );
            }
        }
    }
}

/// Phong fragments batched across triangles (16 lanes with AVX-512, 8 with AVX2)
/// give the scalar reference's bytes: many triangles of a few pixels each, so one
/// batch holds fragments of several; triangles stacked towards the camera, so one
/// batch holds the same pixel twice (the later must stay); both facings under
/// two-sided lighting with different back materials, so batches switch between
/// materials; triangles behind them far bigger than the image (rows whose edge
/// values outgrow the SIMD rows' i32, taken in f64); and one to four
/// lights of every kind.
#[test]
fn phong_batches_across_triangles_give_the_scalar_bytes() {
    use polyshade::render::{render_with, RenderOptions};
    #[cfg(target_arch = "x86_64")]
    if !std::arch::is_x86_feature_detected!("avx512f") {
        // (written past the harness's capture, so that `cargo test` shows it)
        use std::io::Write;
        assert!(
            std::env::var_os("POLYSHADE_REQUIRE_AVX512").is_none_or(|v| v != "1"),
            "AVX-512 not on this CPU and POLYSHADE_REQUIRE_AVX512=1"
        );
        let _ = writeln!(
            std::io::stderr(),
            "AVX-512 not on this CPU: phong_batches_across_triangles checked the 8-lane \
             batches only (POLYSHADE_REQUIRE_AVX512=1 makes it fail)"
        );
    }
    let mut r = rng(31);
    let random_light = |r: &mut Pcg64| Light {
        position: if r.gen_bool(0.3) {
            rand_unit(r).extend(0.0)
        } else {
            (rand_unit(r) * r.gen_range(0.5..3.0)).extend(1.0)
        },
        ambient: rand_color(r, 0.2),
        diffuse: rand_color(r, 0.8),
        specular: rand_color(r, 1.0),
        spot_direction: rand_unit(r),
        spot_exponent: r.gen_range(0.0..30.0),
        spot_cutoff: if r.gen_bool(0.6) {
            180.0
        } else {
            r.gen_range(20.0..90.0)
        },
        attenuation: [
            r.gen_range(0.2..1.0),
            r.gen_range(0.0..0.5),
            r.gen_range(0.0..0.5),
        ],
    };
    let random_material = |r: &mut Pcg64| Material {
        ambient: rand_color(r, 0.3),
        diffuse: rand_color(r, 0.9),
        specular: rand_color(r, 1.0),
        emission: rand_color(r, 0.1),
        shininess: if r.gen_bool(0.2) {
            0.0
        } else {
            r.gen_range(1.0..128.0)
        },
    };
    let mut checked = 0;
    for trial in 0..24 {
        let mut mesh = Mesh::default();
        let add = |mesh: &mut Mesh, p: [Vec3; 3], n: [Vec3; 3]| {
            let base = mesh.positions.len() as u32;
            mesh.positions.extend(p);
            mesh.normals.extend(n);
            mesh.triangles.push([base, base + 1, base + 2]);
        };
        // small triangles (a few pixels of the 64x48 image), either winding
        let size = [0.1, 0.15, 0.25][trial % 3];
        for _ in 0..300 {
            let c = Vec3::new(
                r.gen_range(-1.3..1.3),
                r.gen_range(-1.0..1.0),
                r.gen_range(-1.0..1.0),
            );
            let p = [0; 3].map(|_| c + rand_unit(&mut r) * size);
            let n = [0; 3].map(|_| rand_unit(&mut r));
            add(&mut mesh, p, n);
        }
        // stacks: one small triangle drawn again and again, each copy nearer, with
        // other normals, so each copy's fragments pass the depth test over the last
        for _ in 0..12 {
            let c = Vec3::new(r.gen_range(-1.0..1.0), r.gen_range(-0.8..0.8), 0.0);
            let p = [0; 3].map(|_| c + rand_unit(&mut r) * 0.12);
            for k in 0..4 {
                let lift = Vec3::new(0.0, 0.0, 0.05 * k as f32);
                let n = [0; 3].map(|_| rand_unit(&mut r));
                add(&mut mesh, p.map(|q| q + lift), n);
            }
        }
        // and behind them, triangles far bigger than the image (their edge functions
        // outgrow i32, so their rows go a pixel at a time) and some as big as it
        let big = [60.0, 3.0][trial % 2];
        for k in 0..2 {
            let c = Vec3::new(0.0, 0.0, -1.5 - 0.2 * k as f32);
            let p = [0; 3].map(|_| c + rand_unit(&mut r) * big);
            let n = [0; 3].map(|_| rand_unit(&mut r));
            add(&mut mesh, p, n);
        }
        let lights = (0..1 + trial % 4).map(|_| random_light(&mut r)).collect();
        let model = LightModel {
            ambient: rand_color(&mut r, 0.3),
            local_viewer: r.gen_bool(0.5),
            two_side: trial % 4 != 3,
            separate_specular: r.gen_bool(0.3),
        };
        let mut scene = scene_with(mesh, random_material(&mut r), lights, model, Shading::Phong);
        scene.objects[0].back_material = random_material(&mut r);
        scene.specular = if r.gen_bool(0.3) {
            Specular::Phong
        } else {
            Specular::BlinnPhong
        };
        let options = |scalar_only, max_lanes| RenderOptions {
            threads: Some(1),
            scalar_only,
            max_lanes,
        };
        let reference = render_with(&scene, &options(true, None)).unwrap();
        assert!(
            reference.stats.pixels_shaded > 200,
            "trial {trial}: too few fragments"
        );
        for max_lanes in [None, Some(16), Some(8)] {
            let fast = render_with(&scene, &options(false, max_lanes)).unwrap();
            assert_eq!(fast.stats, reference.stats, "trial {trial}");
            assert!(
                fast.image.data == reference.image.data,
                "trial {trial}: at most {max_lanes:?} lanes differ from the scalar reference"
            );
        }
        checked += 1;
    }
    assert_eq!(checked, 24);
}

/// A renderer reused across frames of different scenes and sizes gives the images
/// of fresh renders (nothing left over from the last frame).
#[test]
fn a_reused_renderer_gives_fresh_images() {
    use polyshade::render::{render_with, RenderOptions, Renderer};
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/conformance/cases");
    let load = |name: &str| {
        let (case, mesh) =
            polyshade::case::load_case_file(&dir.join(format!("{name}.json"))).unwrap();
        case.scene(Arc::new(mesh))
    };
    let scenes = [
        load("sphere_dir_gouraud"),
        load("cull_back_box_320x240"),
        load("near_plane_clip"),
        polyshade::builtin::builtin_scene(200, 120),
        load("sphere_dir_gouraud"),
    ];
    let opts = RenderOptions::default();
    let mut renderer = Renderer::new();
    for (i, scene) in scenes.iter().enumerate() {
        let stats = renderer.render(scene, &opts).unwrap();
        let fresh = render_with(scene, &opts).unwrap();
        assert_eq!(stats, fresh.stats, "scene {i}");
        assert!(
            renderer.pixels().unwrap() == fresh.image.data.as_slice(),
            "scene {i}"
        );
    }
}

/// Tiny flat and Gouraud slivers whose tip is in the frame, near an edge, and
/// whose third vertex is far outside it (inside the guard band, so not clipped):
/// their boxes of pixel centers in the frame are a few pixels, their extents
/// thousands. The SIMD paths give the scalar reference's bytes and counts.
#[test]
fn slivers_from_far_outside_the_frame_give_the_scalar_bytes() {
    use polyshade::render::{render_with, RenderOptions};
    let mut r = rng(41);
    for trial in 0..16 {
        let mut mesh = Mesh::default();
        // the frame's edges at z = 0 (the camera is 3 units away, 50 degrees high)
        let (half_h, half_w) = {
            let h = 3.0 * (25.0f32).to_radians().tan();
            (h, h * 64.0 / 48.0)
        };
        for _ in 0..400 {
            // which edge, and a tip just inside it
            let side = r.gen_range(0..4);
            let along = r.gen_range(-1.0..1.0f32);
            let inset = r.gen_range(0.0..0.25f32);
            let far = r.gen_range(2.0..250.0f32);
            let (tip, out) = match side {
                0 => (
                    Vec3::new(-half_w + inset, along * half_h, 0.0),
                    Vec3::new(-far, 0.0, 0.0),
                ),
                1 => (
                    Vec3::new(half_w - inset, along * half_h, 0.0),
                    Vec3::new(far, 0.0, 0.0),
                ),
                2 => (
                    Vec3::new(along * half_w, -half_h + inset, 0.0),
                    Vec3::new(0.0, -far, 0.0),
                ),
                _ => (
                    Vec3::new(along * half_w, half_h - inset, 0.0),
                    Vec3::new(0.0, far, 0.0),
                ),
            };
            let jitter = |r: &mut Pcg64| {
                Vec3::new(
                    r.gen_range(-0.1..0.1),
                    r.gen_range(-0.1..0.1),
                    r.gen_range(-0.5..0.5),
                )
            };
            let p = [
                tip + jitter(&mut r),
                tip + jitter(&mut r),
                tip + out + jitter(&mut r) * 20.0,
            ];
            let base = mesh.positions.len() as u32;
            mesh.positions.extend(p);
            mesh.normals.extend([0; 3].map(|_| rand_unit(&mut r)));
            mesh.triangles.push([base, base + 1, base + 2]);
        }
        let shading = [Shading::Gouraud, Shading::FlatProvoking][trial % 2];
        let model = LightModel {
            ambient: rand_color(&mut r, 0.3),
            local_viewer: false,
            two_side: trial % 4 < 2,
            separate_specular: false,
        };
        let light = Light {
            position: Vec4::new(0.3, 0.5, 1.0, 0.0),
            ..Light::default()
        };
        let scene = scene_with(mesh, Material::default(), vec![light], model, shading);
        let options = |scalar_only| RenderOptions {
            threads: Some(1),
            scalar_only,
            max_lanes: None,
        };
        let reference = render_with(&scene, &options(true)).unwrap();
        assert!(
            reference.stats.pixels_shaded > 100,
            "trial {trial}: too few fragments"
        );
        let fast = render_with(&scene, &options(false)).unwrap();
        assert_eq!(fast.stats, reference.stats, "trial {trial}");
        assert!(
            fast.image.data == reference.image.data,
            "trial {trial}: the SIMD paths differ"
        );
    }
}

/// Render options for `threads` worker threads, on the scalar reference path or
/// the widest SIMD one.
fn threads_and_path(threads: usize, scalar_only: bool) -> polyshade::render::RenderOptions {
    polyshade::render::RenderOptions {
        threads: Some(threads),
        scalar_only,
        max_lanes: None,
    }
}

/// The frame is cleared once, before the first object (each band by the raster
/// stage, or in a pass of its own for a scene without objects): a second object
/// leaves the first one's pixels, and a scene without objects is all clear color,
/// for clear colors of one repeated byte (a memset) and of four different ones.
#[test]
fn the_clear_happens_once_before_the_first_object() {
    use polyshade::render::render_with;
    let triangle = |x: f32| Mesh {
        positions: vec![
            Vec3::new(x - 0.5, -0.5, 0.0),
            Vec3::new(x + 0.5, -0.5, 0.0),
            Vec3::new(x, 0.5, 0.0),
        ],
        normals: vec![Vec3::Z; 3],
        texcoords: vec![],
        colors: vec![],
        triangles: vec![[0, 1, 2]],
    };
    let light = Light {
        position: Vec4::new(0.0, 0.0, 1.0, 0.0),
        ..Light::default()
    };
    for clear in [Vec4::ZERO, Vec4::new(0.2, 0.4, 0.6, 1.0)] {
        let one = |x: f32| {
            let mut s = scene_with(
                triangle(x),
                Material::default(),
                vec![light],
                LightModel::default(),
                Shading::Gouraud,
            );
            s.clear_color = clear;
            s
        };
        let (left, right) = (one(-0.7), one(0.7));
        let mut both = left.clone();
        both.objects.push(right.objects[0].clone());
        let mut none = left.clone();
        none.objects.clear();
        let rgba = polyshade::render::to_rgba8(clear);
        for threads in [1, 2] {
            for scalar_only in [true, false] {
                let options = threads_and_path(threads, scalar_only);
                let img = |s: &Scene| render_with(s, &options).unwrap().image;
                let (l, r, b) = (img(&left), img(&right), img(&both));
                let mut drawn = 0;
                for px in 0..b.data.len() / 4 {
                    let at = px * 4..px * 4 + 4;
                    // the left triangle's pixel where it drew, else the right one's
                    let want = match &l.data[at.clone()] {
                        l if l != rgba => l,
                        _ => &r.data[at.clone()],
                    };
                    drawn += (want != rgba) as usize;
                    assert_eq!(&b.data[at], want, "pixel {px}, {threads} threads");
                }
                assert!(drawn > 100, "both triangles drawn");
                let empty = img(&none);
                assert!(empty.data.chunks(4).all(|p| p == rgba), "no objects: clear");
            }
        }
    }
}

/// A scene of one object draws each band against a depth buffer of the band's own
/// (kept in cache); a scene of several, against the frame's. Both test the same
/// depths: a torus (which hides parts of itself) with nothing culled, and with a
/// second object that draws nothing, gives the one-object scene's bytes, in every
/// shading, at one and two threads, on the scalar and SIMD paths, and through a
/// renderer reused between the two kinds of scene.
#[test]
fn band_depth_buffers_test_as_the_frames_depth_does() {
    use polyshade::render::{render_with, Renderer};
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/conformance/cases");
    let (case, mesh) =
        polyshade::case::load_case_file(&dir.join("torus_point_atten_local.json")).unwrap();
    let mut one = case.scene(Arc::new(mesh));
    one.objects[0].cull = polyshade::Cull::None;
    // a triangle of no area: nothing drawn
    let nothing = Mesh {
        positions: vec![Vec3::ZERO; 3],
        normals: vec![Vec3::Z; 3],
        texcoords: vec![],
        colors: vec![],
        triangles: vec![[0, 1, 2]],
    };
    let mut renderer = Renderer::new();
    for shading in [Shading::Flat, Shading::Gouraud, Shading::Phong] {
        one.objects[0].shading = shading;
        let mut two = one.clone();
        let mut empty = one.objects[0].clone();
        empty.mesh = Arc::new(nothing.clone());
        two.objects.push(empty);
        for threads in [1, 2] {
            for scalar_only in [true, false] {
                let options = threads_and_path(threads, scalar_only);
                let (a, b) = (
                    render_with(&one, &options).unwrap(),
                    render_with(&two, &options).unwrap(),
                );
                let what = format!("{shading:?}, {threads} threads, scalar {scalar_only}");
                assert!(a.stats.pixels_shaded > 1000, "{what}: drawn");
                assert_eq!(a.stats.pixels_shaded, b.stats.pixels_shaded, "{what}");
                assert!(a.image.data == b.image.data, "{what}: images differ");
                for scene in [&two, &one, &two] {
                    renderer.render(scene, &options).unwrap();
                    assert!(
                        renderer.pixels().unwrap() == a.image.data.as_slice(),
                        "{what}"
                    );
                }
            }
        }
    }
}

//! Vertex colors end to end: a vertex-colored cube written as OBJ, loaded, and
//! rendered with its colors (GL_COLOR_MATERIAL, GL_AMBIENT_AND_DIFFUSE) in every
//! shading mode, through the library and through the command line.

use glam::{DVec3, Vec4};
use polyshade::lighting::{Light, LightModel, Material, Specular};
use polyshade::render::render;
use polyshade::scene::{Camera, Object, Projection, Scene, Shading};
use polyshade::{Image, Mesh};
use std::path::PathBuf;
use std::process::Command;
use std::sync::Arc;

/// The faces of the cube [-1, 1]^3 facing +z, +x and +y (the ones the camera
/// sees), as (corners counter-clockwise from outside, color).
const FACES: [([[f32; 3]; 4], [f32; 3]); 3] = [
    (
        [[-1., -1., 1.], [1., -1., 1.], [1., 1., 1.], [-1., 1., 1.]],
        [1.0, 0.2, 0.2],
    ),
    (
        [[1., -1., 1.], [1., -1., -1.], [1., 1., -1.], [1., 1., 1.]],
        [0.2, 1.0, 0.2],
    ),
    (
        [[-1., 1., 1.], [1., 1., 1.], [1., 1., -1.], [-1., 1., -1.]],
        [0.2, 0.2, 1.0],
    ),
];

/// An OBJ of the three faces, each with its own four `v x y z r g b` (so every
/// corner of a face has the face's color) and its normal.
fn cube_obj() -> String {
    let mut s = String::from("# a vertex-colored cube (three faces)\n");
    let normals = ["0 0 1", "1 0 0", "0 1 0"];
    for (k, (corners, c)) in FACES.iter().enumerate() {
        for p in corners {
            s += &format!("v {} {} {} {} {} {}\n", p[0], p[1], p[2], c[0], c[1], c[2]);
        }
        s += &format!("vn {}\n", normals[k]);
        let b = 4 * k + 1;
        let n = k + 1;
        s += &format!("f {b}//{n} {}//{n} {}//{n} {}//{n}\n", b + 1, b + 2, b + 3);
    }
    s
}

/// Writes the cube into a directory of its own (the tests run in parallel).
fn write_cube() -> PathBuf {
    static NEXT: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let n = NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let dir = std::env::temp_dir().join(format!(
        "polyshade-vertex-colors-{}-{n}",
        std::process::id()
    ));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("cube.obj");
    std::fs::write(&path, cube_obj()).unwrap();
    path
}

fn load_cube() -> Mesh {
    let model = polyshade::io::load_model(&write_cube()).unwrap();
    assert!(model.warnings.is_empty(), "{:?}", model.warnings);
    assert_eq!(model.parts.len(), 1);
    model.parts.into_iter().next().unwrap().mesh
}

/// The cube seen from (3, 3, 4) with `lights`; the material's own ambient and
/// diffuse are grey, so any color in the picture comes from the vertices.
fn scene(mesh: Mesh, shading: Shading, lights: Vec<Light>, ambient: f32) -> Scene {
    let material = Material {
        ambient: Vec4::new(0.5, 0.5, 0.5, 1.0),
        diffuse: Vec4::new(0.5, 0.5, 0.5, 1.0),
        specular: Vec4::new(0.0, 0.0, 0.0, 1.0),
        ..Material::default()
    };
    Scene {
        width: 96,
        height: 96,
        clear_color: Vec4::ZERO,
        camera: Camera {
            eye: DVec3::new(3.0, 3.0, 4.0),
            center: DVec3::ZERO,
            up: DVec3::Y,
            projection: Projection::Perspective {
                fovy_deg: 45.0,
                near: 1.0,
                far: 20.0,
            },
        },
        light_model: LightModel {
            ambient: Vec4::new(ambient, ambient, ambient, 1.0),
            ..LightModel::default()
        },
        lights,
        specular: Specular::BlinnPhong,
        objects: vec![Object::new(Arc::new(mesh), material, shading)],
        environment: None,
    }
}

/// The pixel (image rows top first) where each face's center lands.
fn face_pixels(s: &Scene) -> Vec<(u32, u32)> {
    let vp = s.projection_matrix() * s.camera.view();
    FACES
        .iter()
        .map(|(corners, _)| {
            let c = corners.iter().fold(DVec3::ZERO, |a, p| {
                a + DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64)
            }) / 4.0;
            let clip = vp * c.extend(1.0);
            let ndc = clip.truncate() / clip.w;
            let x = (ndc.x + 1.0) * 0.5 * s.width as f64;
            let y = (1.0 - ndc.y) * 0.5 * s.height as f64;
            (x as u32, y as u32)
        })
        .collect()
}

fn pixel(img: &Image, (x, y): (u32, u32)) -> [u8; 4] {
    let at = ((y * img.width + x) * 4) as usize;
    img.data[at..at + 4].try_into().unwrap()
}

const EVERY_SHADING: [Shading; 4] = [
    Shading::Flat,
    Shading::FlatProvoking,
    Shading::Gouraud,
    Shading::Phong,
];

#[test]
fn the_obj_loader_gives_every_vertex_its_color() {
    let mesh = load_cube();
    assert!(mesh.has_colors());
    assert_eq!(mesh.positions.len(), 12);
    for (i, c) in mesh.colors.iter().enumerate() {
        let want = FACES[i / 4].1;
        assert_eq!(c.truncate().to_array(), want, "vertex {i}");
        assert_eq!(c.w, 1.0);
    }
}

#[test]
fn under_ambient_light_alone_each_face_is_its_vertex_color_in_every_shading_mode() {
    // no lights, scene ambient 1: color = ambient_m * 1 = the vertex color exactly
    for shading in EVERY_SHADING {
        let s = scene(load_cube(), shading, vec![], 1.0);
        let img = render(&s).unwrap().image;
        for (k, at) in face_pixels(&s).into_iter().enumerate() {
            let want = FACES[k].1.map(|c| (c * 255.0).round() as u8);
            assert_eq!(
                pixel(&img, at),
                [want[0], want[1], want[2], 255],
                "{shading:?} face {k}"
            );
        }
    }
}

#[test]
fn lit_faces_keep_their_hue_and_color_material_off_gives_the_grey_material() {
    let light = Light::directional(glam::Vec3::new(0.6, 0.7, 0.8), glam::Vec3::ONE);
    for shading in EVERY_SHADING {
        let s = scene(load_cube(), shading, vec![light], 0.2);
        let img = render(&s).unwrap().image;
        for (k, at) in face_pixels(&s).into_iter().enumerate() {
            let p = pixel(&img, at);
            // the face's own channel is the brightest by far
            let own = p[k];
            for c in 0..3 {
                if c != k {
                    assert!(own > p[c] + 60, "{shading:?} face {k}: {p:?}");
                }
            }
        }
        let mut off = s.clone();
        off.objects[0].color_material = false;
        let img = render(&off).unwrap().image;
        for at in face_pixels(&off) {
            let p = pixel(&img, at);
            assert!(
                p[0] == p[1] && p[1] == p[2] && p[0] > 0,
                "{shading:?}: {p:?}"
            );
        }
    }
}

#[test]
fn flat_takes_the_mean_and_gl_flat_the_provoking_vertex_color() {
    // one triangle of three colors under ambient light alone
    let mesh = Mesh {
        positions: vec![
            glam::Vec3::new(-1.0, -1.0, 1.0),
            glam::Vec3::new(1.0, -1.0, 1.0),
            glam::Vec3::new(0.0, 1.0, 1.0),
        ],
        colors: vec![
            Vec4::new(0.6, 0.0, 0.0, 1.0),
            Vec4::new(0.0, 0.6, 0.0, 1.0),
            Vec4::new(0.0, 0.0, 0.6, 1.0),
        ],
        triangles: vec![[0, 1, 2]],
        ..Mesh::default()
    };
    let mut s = scene(mesh, Shading::Flat, vec![], 1.0);
    s.camera.eye = DVec3::new(0.0, 0.0, 4.0);
    let center = (48, 52);
    let img = render(&s).unwrap().image;
    assert_eq!(pixel(&img, center), [51, 51, 51, 255]);
    s.objects[0].shading = Shading::FlatProvoking;
    let img = render(&s).unwrap().image;
    assert_eq!(pixel(&img, center), [0, 0, 153, 255]);
}

#[test]
fn the_command_line_uses_vertex_colors_unless_told_not_to() {
    let obj = write_cube();
    let dir = obj.parent().unwrap();
    let run = |extra: &[&str], out: &str| -> Image {
        let out = dir.join(out);
        let status = Command::new(env!("CARGO_BIN_EXE_polyshade"))
            .arg("render")
            .arg(&obj)
            .arg("-o")
            .arg(&out)
            .args(["--size", "96x96", "--shading", "gouraud"])
            .args(extra)
            .output()
            .unwrap();
        assert!(status.status.success(), "{status:?}");
        Image::from_png(&std::fs::read(&out).unwrap()).unwrap()
    };
    let colored = run(&[], "colored.png");
    let plain = run(&["--no-vertex-colors"], "plain.png");
    let (mut red, mut grey) = (0, 0);
    for (c, p) in colored.data.chunks(4).zip(plain.data.chunks(4)) {
        if c[3] == 255 && c[0] > c[1] + 60 && c[0] > c[2] + 60 {
            red += 1;
        }
        if p[3] == 255 && p[0].abs_diff(p[1]) > 30 {
            grey += 1;
        }
    }
    // the red +z face shows, and the default material shows no such color
    assert!(red > 200, "{red} red pixels");
    assert_eq!(grey, 0, "the default material is not that colorful");
}

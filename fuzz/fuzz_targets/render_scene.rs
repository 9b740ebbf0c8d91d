//! The render fuzz target's scene decoder and check, shared with the library's
//! seeded differential test (`tests/library/differential.rs` includes this file).
//!
//! [`scene`] decodes random small scenes from the bytes: up to 64x64 pixels, a few
//! triangles (coordinates small, or raw f32 bits: NaN, infinities, huge and
//! subnormal values), up to three lights, a material, a transform and a camera, all
//! within the ranges the front ends accept. [`check`] renders one with the scalar
//! reference and with every SIMD width this CPU has, on one and on two threads, and
//! requires the same bytes from all of them.
use glam::{DMat4, DVec3, Vec3, Vec4};
use polyshade::render::{render_supersampled, RenderOptions};
use polyshade::scene::{Camera, Cull, Object, Projection, Scene, Shading};
use polyshade::{Light, LightModel, Material, Mesh, Specular};
use std::sync::Arc;

struct Bytes<'a>(&'a [u8]);

impl Bytes<'_> {
    fn u8(&mut self) -> u8 {
        match self.0.split_first() {
            Some((&b, rest)) => {
                self.0 = rest;
                b
            }
            None => 0,
        }
    }
    fn unit(&mut self) -> f32 {
        self.u8() as f32 / 255.0
    }
    /// A coordinate: usually small, sometimes any f32 bit pattern.
    fn coord(&mut self) -> f32 {
        if self.u8().is_multiple_of(8) {
            f32::from_le_bytes([self.u8(), self.u8(), self.u8(), self.u8()])
        } else {
            (self.u8() as i8) as f32 / 16.0
        }
    }
    fn small(&mut self) -> f64 {
        (self.u8() as i8) as f64 / 16.0
    }
    fn vec3(&mut self) -> Vec3 {
        Vec3::new(self.coord(), self.coord(), self.coord())
    }
    fn dvec3(&mut self) -> DVec3 {
        DVec3::new(self.small(), self.small(), self.small())
    }
    fn color(&mut self) -> Vec4 {
        Vec4::new(self.unit(), self.unit(), self.unit(), self.unit())
    }
}

fn material(b: &mut Bytes) -> Material {
    Material {
        ambient: b.color(),
        diffuse: b.color(),
        specular: b.color(),
        emission: b.color(),
        shininess: b.u8() as f32 / 2.0,
    }
}

fn light(b: &mut Bytes) -> Light {
    let w = (b.u8() % 2) as f32;
    let p = b.dvec3().as_vec3();
    let mut dir = b.dvec3().as_vec3();
    if dir == Vec3::ZERO {
        dir = Vec3::NEG_Z;
    }
    let cutoff = match b.u8() {
        c if c < 128 => 180.0,
        c => (c % 91) as f32,
    };
    let mut attenuation = [b.unit() * 2.0, b.unit(), b.unit()];
    if attenuation == [0.0; 3] {
        attenuation[0] = 1.0;
    }
    Light {
        position: Vec4::new(p.x, p.y, p.z, w),
        ambient: b.color(),
        diffuse: b.color(),
        specular: b.color(),
        spot_direction: dir,
        spot_exponent: b.u8() as f32 / 2.0,
        spot_cutoff: cutoff,
        attenuation,
    }
}

fn camera(b: &mut Bytes) -> Camera {
    let eye = b.dvec3() * 2.0;
    let mut center = b.dvec3();
    if (center - eye).length() < 1e-3 {
        center = eye + DVec3::NEG_Z;
    }
    let mut up = b.dvec3();
    if (center - eye)
        .normalize()
        .cross(up.normalize_or_zero())
        .length()
        < 1e-3
    {
        up = (center - eye).any_orthonormal_vector();
    }
    let near = 0.01 + b.u8() as f64 / 32.0;
    let far = near + 0.01 + b.u8() as f64 / 4.0;
    let projection = if b.u8().is_multiple_of(4) {
        let (l, r) = (-1.0 - b.unit() as f64 * 4.0, 1.0 + b.unit() as f64 * 4.0);
        let (bo, t) = (-1.0 - b.unit() as f64 * 4.0, 1.0 + b.unit() as f64 * 4.0);
        Projection::Ortho {
            left: l,
            right: r,
            bottom: bo,
            top: t,
            near: near - 2.0,
            far,
        }
    } else {
        Projection::Perspective {
            fovy_deg: 1.0 + (b.u8() as f64 / 255.0) * 178.0,
            near,
            far,
        }
    };
    Camera {
        eye,
        center,
        up,
        projection,
    }
}

fn mesh(b: &mut Bytes) -> Mesh {
    let n = 3 + (b.u8() % 10) as usize;
    let positions: Vec<Vec3> = (0..n).map(|_| b.vec3()).collect();
    let normals = if b.u8().is_multiple_of(2) {
        (0..n).map(|_| b.vec3()).collect()
    } else {
        Vec::new()
    };
    let t = 1 + (b.u8() % 16) as usize;
    let triangles = (0..t)
        .map(|_| {
            [
                (b.u8() as usize % n) as u32,
                (b.u8() as usize % n) as u32,
                (b.u8() as usize % n) as u32,
            ]
        })
        .collect();
    Mesh {
        positions,
        normals,
        texcoords: Vec::new(),
        colors: Vec::new(),
        triangles,
    }
}

/// The scene the bytes give, and its supersampling factor.
pub fn scene(data: &[u8]) -> (Scene, u32) {
    let mut b = Bytes(data);
    let width = 1 + (b.u8() % 64) as u32;
    let height = 1 + (b.u8() % 64) as u32;
    let aa = 1 + (b.u8() % 2) as u32;
    let flags = b.u8();
    let camera = camera(&mut b);
    let lights = (0..b.u8() % 4).map(|_| light(&mut b)).collect();
    let objects = (0..1 + b.u8() % 2)
        .map(|_| {
            let shading = [
                Shading::Flat,
                Shading::FlatProvoking,
                Shading::Gouraud,
                Shading::Phong,
            ][(b.u8() % 4) as usize];
            let mut o = Object::new(Arc::new(mesh(&mut b)), material(&mut b), shading);
            o.back_material = material(&mut b);
            o.cull = [Cull::None, Cull::Back, Cull::Front][(b.u8() % 3) as usize];
            o.normalize = b.u8().is_multiple_of(2);
            let s = b.dvec3();
            let s = DVec3::new(
                if s.x == 0.0 { 1.0 } else { s.x },
                if s.y == 0.0 { 1.0 } else { s.y },
                if s.z == 0.0 { 1.0 } else { s.z },
            );
            let axis = b.dvec3();
            let angle = b.u8() as f64 * 360.0 / 256.0;
            let rotation = if axis == DVec3::ZERO {
                DMat4::IDENTITY
            } else {
                DMat4::from_axis_angle(axis.normalize(), angle.to_radians())
            };
            o.model = DMat4::from_translation(b.dvec3()) * rotation * DMat4::from_scale(s);
            o
        })
        .collect();
    let scene = Scene {
        width,
        height,
        clear_color: b.color(),
        camera,
        light_model: LightModel {
            ambient: b.color(),
            local_viewer: flags & 1 != 0,
            two_side: flags & 2 != 0,
            separate_specular: flags & 4 != 0,
        },
        lights,
        specular: if flags & 8 != 0 {
            Specular::Phong
        } else {
            Specular::BlinnPhong
        },
        objects,
        environment: None,
    };
    (scene, aa)
}

/// Renders the scene of `data` with the scalar reference, then with SIMD held to 8
/// lanes and with the widest SIMD here, on one and two threads: every image must
/// have the scene's size and the reference's bytes.
pub fn check(data: &[u8]) {
    let (scene, aa) = scene(data);
    let render = |scalar_only: bool, max_lanes: Option<usize>, threads: usize| {
        let r = render_supersampled(
            &scene,
            aa,
            &RenderOptions {
                threads: Some(threads),
                scalar_only,
                max_lanes,
            },
        )
        .expect("a valid small scene must render");
        assert_eq!(
            (r.image.width, r.image.height, r.image.data.len()),
            (
                scene.width,
                scene.height,
                (scene.width * scene.height * 4) as usize
            )
        );
        r.image.data
    };
    let want = render(true, None, 1);
    for (max_lanes, threads) in [(Some(8), 1), (None, 1), (None, 2)] {
        let got = render(false, max_lanes, threads);
        if got != want {
            let at = got.iter().zip(&want).position(|(a, b)| a != b).unwrap_or(0);
            panic!(
                "SIMD (max_lanes {max_lanes:?}, {threads} threads) differs from the scalar \
                 reference at byte {at} (pixel {}): {:?} vs {:?}",
                at / 4,
                &got[at / 4 * 4..at / 4 * 4 + 4],
                &want[at / 4 * 4..at / 4 * 4 + 4]
            );
        }
    }
}

//! What the renderer draws: a camera, lights, a light model and objects (a mesh with
//! a transform, materials and a shading mode). Every front end (case JSON, scene
//! TOML, a bare mesh on the command line, the built-in scene) resolves its input into
//! a [`Scene`], so the renderer only renders.
//!
//! Matrices follow OpenGL: column vectors, column-major storage, right-handed eye
//! space looking down -z. They are built in f64 (as GLU's double entry points take
//! them) and rounded to f32 once, when the renderer uses them.

pub use crate::environment::{EnvMap, Environment};
use crate::lighting::{Light, LightModel, Material, Rgba, Specular};
use crate::mesh::Mesh;
use glam::{DMat4, DVec3, DVec4, Vec3};
use std::sync::Arc;

/// The largest image side the library accepts (and the case format allows).
pub const MAX_IMAGE_SIDE: u32 = 16384;

/// A projection as GLU / GL define it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Projection {
    /// gluPerspective(fovy_deg, width / height, near, far).
    Perspective { fovy_deg: f64, near: f64, far: f64 },
    /// glOrtho(left, right, bottom, top, near, far).
    Ortho {
        left: f64,
        right: f64,
        bottom: f64,
        top: f64,
        near: f64,
        far: f64,
    },
}

impl Projection {
    /// The projection matrix for a viewport of the given aspect ratio (width / height).
    pub fn matrix(&self, aspect: f64) -> DMat4 {
        match *self {
            Projection::Perspective {
                fovy_deg,
                near,
                far,
            } => perspective(fovy_deg, aspect, near, far),
            Projection::Ortho {
                left,
                right,
                bottom,
                top,
                near,
                far,
            } => ortho(left, right, bottom, top, near, far),
        }
    }
}

/// A camera: gluLookAt(eye, center, up) and a projection.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    pub eye: DVec3,
    pub center: DVec3,
    pub up: DVec3,
    pub projection: Projection,
}

impl Camera {
    /// The view matrix, gluLookAt.
    pub fn view(&self) -> DMat4 {
        look_at(self.eye, self.center, self.up)
    }
}

/// gluPerspective.
pub fn perspective(fovy_deg: f64, aspect: f64, near: f64, far: f64) -> DMat4 {
    let f = 1.0 / (fovy_deg.to_radians() / 2.0).tan();
    DMat4::from_cols(
        DVec4::new(f / aspect, 0.0, 0.0, 0.0),
        DVec4::new(0.0, f, 0.0, 0.0),
        DVec4::new(0.0, 0.0, (far + near) / (near - far), -1.0),
        DVec4::new(0.0, 0.0, 2.0 * far * near / (near - far), 0.0),
    )
}

/// glOrtho.
pub fn ortho(l: f64, r: f64, b: f64, t: f64, n: f64, f: f64) -> DMat4 {
    DMat4::from_cols(
        DVec4::new(2.0 / (r - l), 0.0, 0.0, 0.0),
        DVec4::new(0.0, 2.0 / (t - b), 0.0, 0.0),
        DVec4::new(0.0, 0.0, -2.0 / (f - n), 0.0),
        DVec4::new(
            -(r + l) / (r - l),
            -(t + b) / (t - b),
            -(f + n) / (f - n),
            1.0,
        ),
    )
}

/// gluLookAt.
pub fn look_at(eye: DVec3, center: DVec3, up: DVec3) -> DMat4 {
    let f = (center - eye).normalize();
    let s = f.cross(up).normalize();
    let u = s.cross(f);
    let rot = DMat4::from_cols(
        DVec4::new(s.x, u.x, -f.x, 0.0),
        DVec4::new(s.y, u.y, -f.y, 0.0),
        DVec4::new(s.z, u.z, -f.z, 0.0),
        DVec4::W,
    );
    rot * DMat4::from_translation(-eye)
}

/// glRotate(angle_deg, x, y, z): the axis is normalized.
pub fn rotate(angle_deg: f64, axis: DVec3) -> DMat4 {
    let a = axis.normalize();
    let (x, y, z) = (a.x, a.y, a.z);
    let (s, c) = angle_deg.to_radians().sin_cos();
    let k = 1.0 - c;
    DMat4::from_cols(
        DVec4::new(x * x * k + c, y * x * k + z * s, x * z * k - y * s, 0.0),
        DVec4::new(x * y * k - z * s, y * y * k + c, y * z * k + x * s, 0.0),
        DVec4::new(x * z * k + y * s, y * z * k - x * s, z * z * k + c, 0.0),
        DVec4::W,
    )
}

/// One modelling transform, as the GL call of the same name.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Transform {
    /// glRotate(angle_deg, axis)
    Rotate { angle_deg: f64, axis: DVec3 },
    /// glScale
    Scale(DVec3),
    /// glTranslate
    Translate(DVec3),
}

impl Transform {
    pub fn matrix(&self) -> DMat4 {
        match *self {
            Transform::Rotate { angle_deg, axis } => rotate(angle_deg, axis),
            Transform::Scale(s) => DMat4::from_scale(s),
            Transform::Translate(t) => DMat4::from_translation(t),
        }
    }
}

/// The model matrix of a list of transforms applied as successive GL calls: each
/// post-multiplies, so the last one acts on the vertices first.
pub fn model_matrix(transforms: &[Transform]) -> DMat4 {
    transforms
        .iter()
        .fold(DMat4::IDENTITY, |m, t| m * t.matrix())
}

/// How a polygon's interior gets its color.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Shading {
    /// One color per polygon, lit with the face normal at the face's centroid.
    Flat,
    /// OpenGL's GL_FLAT: the polygon takes the color lit at its provoking (last) vertex
    /// with that vertex's normal.
    FlatProvoking,
    /// Lighting at the vertices, colors interpolated (GL_SMOOTH).
    #[default]
    Gouraud,
    /// Eye-space position and normal interpolated, the normal renormalized, lighting
    /// per pixel.
    Phong,
}

/// Which faces are discarded (glCullFace); front faces are counter-clockwise.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Cull {
    #[default]
    None,
    Back,
    Front,
}

/// One mesh placed in the scene.
#[derive(Clone, Debug)]
pub struct Object {
    pub mesh: Arc<Mesh>,
    /// Object to world.
    pub model: DMat4,
    pub material: Material,
    /// The material of back faces under two-sided lighting.
    pub back_material: Material,
    pub shading: Shading,
    /// GL_NORMALIZE: renormalize transformed normals (per vertex).
    pub normalize: bool,
    pub cull: Cull,
    /// Environment reflection, refraction and anisotropic highlights (beyond
    /// OpenGL); `None` renders exactly as OpenGL's fixed-function pipeline.
    pub optics: Option<SurfaceOptics>,
    /// GL_COLOR_MATERIAL with `glColorMaterial(GL_FRONT_AND_BACK,
    /// GL_AMBIENT_AND_DIFFUSE)`: where the mesh has vertex colors, each replaces the
    /// ambient and diffuse colors of both materials at its vertex
    /// ([`Material::with_color`]). Without vertex colors it changes nothing.
    pub color_material: bool,
}

impl Object {
    /// The vertex colors that drive the materials ([`Object::color_material`] and
    /// one color per vertex), else `None`.
    pub fn vertex_colors(&self) -> Option<&[glam::Vec4]> {
        (self.color_material && self.mesh.has_colors()).then_some(&self.mesh.colors[..])
    }
}

impl Object {
    /// A mesh with the identity transform, one material on both sides, normalized
    /// normals, no culling, its vertex colors (if any) driving the material.
    pub fn new(mesh: Arc<Mesh>, material: Material, shading: Shading) -> Object {
        Object {
            mesh,
            model: DMat4::IDENTITY,
            material,
            back_material: material,
            shading,
            normalize: true,
            cull: Cull::None,
            optics: None,
            color_material: true,
        }
    }
}

/// How the Fresnel reflectance of a dielectric is computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum FresnelMode {
    /// The full Fresnel equations for unpolarized light
    /// ([`crate::optics::fresnel_dielectric`]).
    #[default]
    Exact,
    /// Schlick's approximation ([`crate::optics::fresnel_schlick`]).
    Schlick,
}

/// Where the tangent of an anisotropic surface comes from. The tangent `t` is the
/// direction of the "brushing" (the grooves run along `t`); `alpha_t` is the
/// roughness along it and `alpha_b` across it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TangentSource {
    /// `dP/du` of the mesh's texture coordinates (per vertex, averaged over the
    /// faces around it, interpolated across triangles); the mesh must have them.
    FromTexcoords,
    /// An object-space direction, projected into the tangent plane per pixel:
    /// `t = normalize(d - (d.n) n)` (a cylinder brushed along its axis, say).
    Direction(DVec3),
    /// Grooves in circles about the object's y axis, as on a spun (lathe-brushed)
    /// disc: `t = normalize(y x (p - o))`, the circumferential direction at the point
    /// `p`, `o` the object's origin. The highlight stretches radially.
    Radial,
}

/// Ward's anisotropic specular lobe in place of Blinn-Phong (see
/// [`crate::render::surface`] for the scaling).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Anisotropy {
    /// Roughness (RMS slope) along the tangent, in (0, 1].
    pub alpha_t: f32,
    /// Roughness across the tangent (along the bitangent), in (0, 1].
    pub alpha_b: f32,
    pub tangent: TangentSource,
}

/// Optical extras of a surface, beyond glMaterial: a mirror-reflection weight, a
/// refractive index (Fresnel-weighted reflection and refraction of the environment)
/// and anisotropic highlights. The model and its formulas are documented in
/// [`crate::render::surface`] and `docs/optics.md`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfaceOptics {
    /// `w` in [0, 1]: the final color is `(1 - w) * local + w * E`, with `local` the
    /// OpenGL lighting and `E` what the environment contributes.
    pub reflectivity: f32,
    /// The refractive index of the object's inside (the outside is air, 1). `None`: a
    /// plain mirror, `E` is the environment in the mirror direction.
    pub ior: Option<f32>,
    pub fresnel: FresnelMode,
    /// The color of light refracted through the object (1 = clear glass).
    pub tint: Vec3,
    pub anisotropy: Option<Anisotropy>,
}

impl Default for SurfaceOptics {
    /// No effect: reflectivity 0, no ior, clear tint, no anisotropy.
    fn default() -> Self {
        SurfaceOptics {
            reflectivity: 0.0,
            ior: None,
            fresnel: FresnelMode::Exact,
            tint: Vec3::ONE,
            anisotropy: None,
        }
    }
}

/// Everything needed to render one image.
#[derive(Clone, Debug)]
pub struct Scene {
    pub width: u32,
    pub height: u32,
    /// glClearColor.
    pub clear_color: Rgba,
    pub camera: Camera,
    pub light_model: LightModel,
    /// World-space lights; any number.
    pub lights: Vec<Light>,
    pub specular: Specular,
    /// Drawn in order into one depth buffer.
    pub objects: Vec<Object>,
    /// What reflected and refracted rays see (and, optionally, the background);
    /// `None`: nothing beyond OpenGL (objects with optics then reflect the clear
    /// color).
    pub environment: Option<Environment>,
}

impl Scene {
    /// The projection matrix for this scene's viewport.
    pub fn projection_matrix(&self) -> DMat4 {
        self.camera
            .projection
            .matrix(self.width as f64 / self.height as f64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn look_at_puts_the_eye_at_the_origin_looking_down_minus_z() {
        let v = look_at(DVec3::new(0.0, 0.0, 4.0), DVec3::ZERO, DVec3::Y);
        let p = v * DVec4::new(0.0, 0.0, 0.0, 1.0);
        assert!((p - DVec4::new(0.0, 0.0, -4.0, 1.0)).length() < 1e-12);
        let v = look_at(DVec3::new(3.0, 0.0, 0.0), DVec3::ZERO, DVec3::Y);
        let p = v * DVec4::new(0.0, 0.0, 1.0, 1.0);
        // +z in the world is to the right of a camera on +x looking at the origin... no:
        // looking down -x, +z is to the left (s = f x up = (-1,0,0) x (0,1,0) = (0,0,-1)).
        assert!(
            (p - DVec4::new(-1.0, 0.0, -3.0, 1.0)).length() < 1e-12,
            "{p}"
        );
    }

    #[test]
    fn perspective_maps_near_and_far_to_minus_one_and_one() {
        let p = perspective(60.0, 1.5, 0.5, 10.0);
        let n = p * DVec4::new(0.0, 0.0, -0.5, 1.0);
        let f = p * DVec4::new(0.0, 0.0, -10.0, 1.0);
        assert!((n.z / n.w + 1.0).abs() < 1e-12);
        assert!((f.z / f.w - 1.0).abs() < 1e-12);
    }

    #[test]
    fn ortho_maps_the_box_to_the_unit_cube() {
        let o = ortho(-2.0, 2.0, -1.0, 3.0, 1.0, 5.0);
        let a = o * DVec4::new(-2.0, -1.0, -1.0, 1.0);
        let b = o * DVec4::new(2.0, 3.0, -5.0, 1.0);
        assert!((a - DVec4::new(-1.0, -1.0, -1.0, 1.0)).length() < 1e-12);
        assert!((b - DVec4::new(1.0, 1.0, 1.0, 1.0)).length() < 1e-12);
    }

    #[test]
    fn rotate_matches_gl_rotate_about_z() {
        let r = rotate(90.0, DVec3::new(0.0, 0.0, 2.0));
        let p = r * DVec4::new(1.0, 0.0, 0.0, 1.0);
        assert!((p - DVec4::new(0.0, 1.0, 0.0, 1.0)).length() < 1e-12);
    }

    #[test]
    fn model_transforms_apply_last_first() {
        let m = model_matrix(&[
            Transform::Translate(DVec3::new(1.0, 0.0, 0.0)),
            Transform::Scale(DVec3::splat(2.0)),
        ]);
        // scale first, then translate
        let p = m * DVec4::new(1.0, 0.0, 0.0, 1.0);
        assert!((p - DVec4::new(3.0, 0.0, 0.0, 1.0)).length() < 1e-12);
    }
}

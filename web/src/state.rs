//! The page's state (every control, and what the URL's hash holds) and the scene
//! file it stands for.
//!
//! The page never renders its controls directly: it writes them as a scene file
//! ([`scene_toml`]) and renders that text, the same text the export button saves, so
//! `polyshade render scene.toml` draws the same picture by construction. A state
//! read from JSON takes a default for every field it lacks, so an old link still
//! opens.

use glam::DVec3;
use polyshade::autoframe::{self, Orbit};
use polyshade::scene::{look_at, Camera, Projection};
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;

/// Everything the page's controls set.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct State {
    /// What is drawn.
    pub mesh: MeshChoice,
    /// `flat`, `flat_gl`, `gouraud` or `phong` (the scene format's names).
    pub shading: String,
    /// `blinn` or `phong`.
    pub specular: String,
    /// Each term of the lighting equation on or off (off: the material's color for
    /// it is zero).
    pub terms: Terms,
    /// For the built-in scene and mesh files: keep their own materials instead of
    /// [`State::material`].
    pub scene_materials: bool,
    pub material: MaterialState,
    /// GL_LIGHT0.. (at most [`MAX_LIGHTS`]; disabled ones are left out).
    pub lights: Vec<LightState>,
    pub light_model: LightModelState,
    pub camera: CameraState,
    /// The clear color (opaque).
    pub background: [f64; 3],
    /// The image size in pixels.
    pub size: [u32; 2],
    /// The split view: `none`, `shading` or `specular` (the right picture's
    /// shading or specular model is [`State::split_b`]); not part of the scene.
    pub split: String,
    pub split_b: String,
}

/// OpenGL's GL_MAX_LIGHTS (at least 8).
pub const MAX_LIGHTS: usize = 8;

/// A generated shape, the built-in scene, or the mesh file the page was given.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct MeshChoice {
    /// `shape`, `builtin` or `file`.
    pub kind: String,
    /// A generator name of `polyshade::generate`.
    pub shape: String,
    /// The shape's tessellation: slices and stacks (uv_sphere), major and minor
    /// segments (torus), subdivisions (icosphere), divisions (cube, open_box), n
    /// (plane_grid); the second number is used by the first two only.
    pub tessellation: [u32; 2],
    /// One normal per face (uv_sphere, torus, icosphere).
    pub faceted: bool,
    /// The mesh file's name (its bytes are not part of the state).
    pub file: String,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Terms {
    pub emission: bool,
    pub ambient: bool,
    pub diffuse: bool,
    pub specular: bool,
}

/// glMaterial's front (and back) values, RGB (alpha 1: the page's image is opaque).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct MaterialState {
    /// The preset the colors were taken from, if any (for the menu only).
    pub preset: String,
    pub ambient: [f64; 3],
    pub diffuse: [f64; 3],
    pub specular: [f64; 3],
    pub emission: [f64; 3],
    pub shininess: f64,
}

/// One glLight.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct LightState {
    pub enabled: bool,
    /// `directional`, `point` or `spot`.
    pub kind: String,
    /// Where `position` and `spot_direction` are given: `eye` (they move with the
    /// camera: `[0, 0, 1]` is a headlight), `sphere` (in bounding radii from the
    /// center of what is drawn, along the world axes; attenuation distances in radii
    /// too) or `world`.
    pub space: String,
    /// The position (point, spot) or the direction towards the light (directional).
    pub position: [f64; 3],
    pub ambient: [f64; 3],
    pub diffuse: [f64; 3],
    pub specular: [f64; 3],
    /// Constant, linear, quadratic.
    pub attenuation: [f64; 3],
    pub spot_direction: [f64; 3],
    pub spot_cutoff: f64,
    pub spot_exponent: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct LightModelState {
    pub ambient: [f64; 3],
    pub local_viewer: bool,
    pub two_side: bool,
    pub separate_specular: bool,
}

/// An orbit about the center of what is drawn.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct CameraState {
    pub azimuth: f64,
    pub elevation: f64,
    /// The distance as a multiple of the one that fits the bounding sphere in view.
    pub zoom: f64,
    /// gluPerspective's vertical field of view, degrees.
    pub fovy: f64,
}

impl Default for State {
    fn default() -> State {
        State {
            mesh: MeshChoice::default(),
            shading: "phong".into(),
            specular: "blinn".into(),
            terms: Terms::default(),
            scene_materials: true,
            material: MaterialState::default(),
            lights: vec![
                LightState {
                    position: [-0.6, 0.8, 0.7],
                    diffuse: [1.0, 0.96, 0.9],
                    specular: [1.0, 0.96, 0.9],
                    ..LightState::default()
                },
                LightState {
                    kind: "point".into(),
                    position: [2.5, -0.5, 1.5],
                    diffuse: [0.3, 0.36, 0.5],
                    specular: [0.3, 0.36, 0.5],
                    attenuation: [1.0, 0.1, 0.0],
                    ..LightState::default()
                },
            ],
            light_model: LightModelState::default(),
            camera: CameraState::default(),
            background: [0.08, 0.09, 0.11],
            size: [640, 480],
            split: "none".into(),
            split_b: "gouraud".into(),
        }
    }
}

impl Default for MeshChoice {
    fn default() -> MeshChoice {
        MeshChoice {
            kind: "shape".into(),
            shape: "torus".into(),
            tessellation: [48, 24],
            faceted: false,
            file: String::new(),
        }
    }
}

impl Default for Terms {
    fn default() -> Terms {
        Terms {
            emission: true,
            ambient: true,
            diffuse: true,
            specular: true,
        }
    }
}

impl Default for MaterialState {
    fn default() -> MaterialState {
        let m = polyshade::materials::preset("gold").unwrap_or_default();
        MaterialState::of("gold", &m)
    }
}

impl MaterialState {
    /// The page's form of a material (alphas dropped).
    pub fn of(preset: &str, m: &polyshade::Material) -> MaterialState {
        let rgb = |c: glam::Vec4| [c.x as f64, c.y as f64, c.z as f64];
        MaterialState {
            preset: preset.into(),
            ambient: rgb(m.ambient),
            diffuse: rgb(m.diffuse),
            specular: rgb(m.specular),
            emission: rgb(m.emission),
            shininess: m.shininess as f64,
        }
    }
}

impl Default for LightState {
    fn default() -> LightState {
        LightState {
            enabled: true,
            kind: "directional".into(),
            space: "eye".into(),
            position: [0.0, 0.0, 1.0],
            ambient: [0.0; 3],
            diffuse: [1.0; 3],
            specular: [1.0; 3],
            attenuation: [1.0, 0.0, 0.0],
            spot_direction: [0.0, 0.0, -1.0],
            spot_cutoff: 30.0,
            spot_exponent: 10.0,
        }
    }
}

impl Default for LightModelState {
    fn default() -> LightModelState {
        LightModelState {
            ambient: [0.2, 0.2, 0.2],
            local_viewer: false,
            two_side: true,
            separate_specular: false,
        }
    }
}

impl Default for CameraState {
    fn default() -> CameraState {
        CameraState {
            azimuth: 35.0,
            elevation: 25.0,
            zoom: 1.0,
            fovy: 35.0,
        }
    }
}

/// The extent of what is drawn: the center and radius of its bounding sphere.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Extent {
    pub center: DVec3,
    pub radius: f64,
}

/// One object of the built-in scene as a scene file writes it.
pub struct BuiltinObject {
    pub generate: &'static str,
    pub transform: &'static str,
    pub shading: &'static str,
}

/// The built-in scene's objects (`polyshade::builtin`), in its order: the scene
/// file form of its generators and transforms (a test checks that they resolve to
/// the same meshes and model matrices).
pub const BUILTIN_OBJECTS: [BuiltinObject; 8] = {
    const SPHERE: &str = "{ uv_sphere = { slices = 96, stacks = 48 } }";
    const fn sphere(transform: &'static str) -> BuiltinObject {
        BuiltinObject {
            generate: SPHERE,
            transform,
            shading: "phong",
        }
    }
    [
        BuiltinObject {
            generate: "{ plane_grid = { n = 32 } }",
            transform: "[{ scale = [10, 1, 10] }]",
            shading: "phong",
        },
        sphere("[{ translate = [-3.1, 0.62, 1.3] }, { scale = 0.62 }]"),
        sphere("[{ translate = [-1.55, 0.62, 1.3] }, { scale = 0.62 }]"),
        sphere("[{ translate = [0, 0.62, 1.3] }, { scale = 0.62 }]"),
        sphere("[{ translate = [1.55, 0.62, 1.3] }, { scale = 0.62 }]"),
        sphere("[{ translate = [3.1, 0.62, 1.3] }, { scale = 0.62 }]"),
        BuiltinObject {
            generate: "{ torus = { major_radius = 0.8, minor_radius = 0.3, major_segments = 96, minor_segments = 48 } }",
            transform: "[{ translate = [-1.9, 1.12, -1.6] }, { rotate = [25, 0, 1, 0] }, { rotate = [62, 1, 0, 0] }]",
            shading: "phong",
        },
        BuiltinObject {
            generate: "{ icosphere = { subdivisions = 1, faceted = true } }",
            transform: "[{ translate = [2, 0.95, -1.6] }, { rotate = [20, 1, 0, 1] }, { scale = 0.95 }]",
            shading: "flat",
        },
    ]
};

/// The state of the page showing the built-in scene: its lights, light model,
/// materials and background, seen from about where its own camera stands.
pub fn builtin_state(base: &State) -> State {
    let scene = polyshade::builtin::builtin_scene(base.size[0], base.size[1]);
    let rgb = |c: glam::Vec4| [c.x as f64, c.y as f64, c.z as f64];
    let v3 = |c: glam::Vec3| [c.x as f64, c.y as f64, c.z as f64];
    let lights = scene
        .lights
        .iter()
        .map(|l| LightState {
            enabled: true,
            kind: match (l.position.w == 0.0, l.spot_cutoff < 180.0) {
                (true, _) => "directional",
                (false, false) => "point",
                (false, true) => "spot",
            }
            .into(),
            space: "world".into(),
            position: v3(l.position.truncate()),
            ambient: rgb(l.ambient),
            diffuse: rgb(l.diffuse),
            specular: rgb(l.specular),
            attenuation: l.attenuation.map(|a| a as f64),
            spot_direction: v3(l.spot_direction),
            spot_cutoff: if l.spot_cutoff < 180.0 {
                l.spot_cutoff as f64
            } else {
                30.0
            },
            spot_exponent: l.spot_exponent as f64,
        })
        .collect();
    let view = scene.camera.eye - scene.camera.center;
    let horizontal = (view.x * view.x + view.z * view.z).sqrt();
    State {
        mesh: MeshChoice {
            kind: "builtin".into(),
            ..base.mesh.clone()
        },
        scene_materials: true,
        lights,
        light_model: LightModelState {
            ambient: rgb(scene.light_model.ambient),
            local_viewer: scene.light_model.local_viewer,
            two_side: scene.light_model.two_side,
            separate_specular: scene.light_model.separate_specular,
        },
        camera: CameraState {
            azimuth: view.x.atan2(view.z).to_degrees().round(),
            elevation: view.y.atan2(horizontal).to_degrees().round(),
            zoom: 0.8,
            fovy: 34.0,
        },
        background: rgb(scene.clear_color),
        ..base.clone()
    }
}

/// The camera the state's orbit gives for `extent`.
pub fn camera(state: &State, extent: Extent) -> Camera {
    let [w, h] = state.size;
    let aspect = w.max(1) as f64 / h.max(1) as f64;
    let orbit = Orbit {
        azimuth_deg: state.camera.azimuth,
        elevation_deg: state.camera.elevation.clamp(-89.0, 89.0),
        distance: None,
    };
    let fovy = state.camera.fovy.clamp(1.0, 170.0);
    let fit = autoframe::orbit_camera(extent.center, extent.radius, &orbit, fovy, aspect);
    let distance = (fit.eye - fit.center).length() * state.camera.zoom.clamp(0.05, 20.0);
    let mut c = autoframe::orbit_camera(
        extent.center,
        extent.radius,
        &Orbit {
            distance: Some(distance),
            ..orbit
        },
        fovy,
        aspect,
    );
    // a camera inside the sphere keeps a near plane in front of it
    if let Projection::Perspective { near, far, .. } = &mut c.projection {
        *near = (distance - extent.radius * 1.5).max(extent.radius * 1e-3);
        *far = (*far).max(*near * 2.0);
    }
    c
}

/// The scene-file text of a value: Rust's shortest form that reads back as it is.
fn num(v: f64) -> String {
    let v = if v.is_finite() { v } else { 0.0 };
    // -0 reads as 0 anyway; say 0
    let v = if v == 0.0 { 0.0 } else { v };
    format!("{v}")
}

fn vec3(v: [f64; 3]) -> String {
    format!("[{}, {}, {}]", num(v[0]), num(v[1]), num(v[2]))
}

fn dvec3(v: DVec3) -> String {
    vec3(v.to_array())
}

fn clamp01(c: [f64; 3]) -> [f64; 3] {
    c.map(|v| {
        if v.is_finite() {
            v.clamp(0.0, 1.0)
        } else {
            0.0
        }
    })
}

fn color(c: [f64; 3]) -> String {
    vec3(clamp01(c))
}

/// The `generate = ...` table of a shape choice.
pub fn generate_spec(mesh: &MeshChoice) -> String {
    let [a, b] = mesh.tessellation;
    let faceted = if mesh.faceted { ", faceted = true" } else { "" };
    match mesh.shape.as_str() {
        "uv_sphere" => format!(
            "{{ uv_sphere = {{ slices = {}, stacks = {}{faceted} }} }}",
            a.clamp(3, 512),
            b.clamp(2, 256)
        ),
        "icosphere" => format!(
            "{{ icosphere = {{ subdivisions = {}{faceted} }} }}",
            a.min(7)
        ),
        "cube" => format!("{{ cube = {{ divisions = {} }} }}", a.clamp(1, 256)),
        "open_box" => format!("{{ open_box = {{ divisions = {} }} }}", a.clamp(1, 256)),
        "plane_grid" => format!("{{ plane_grid = {{ n = {} }} }}", a.clamp(1, 512)),
        _ => format!(
            "{{ torus = {{ major_radius = 1, minor_radius = 0.4, major_segments = {}, minor_segments = {}{faceted} }} }}",
            a.clamp(3, 1024),
            b.clamp(3, 512)
        ),
    }
}

fn shading_name(s: &str) -> &'static str {
    match s {
        "flat" => "flat",
        "flat_gl" | "flat-gl" => "flat_gl",
        "gouraud" => "gouraud",
        _ => "phong",
    }
}

/// A material table, with the terms that are off zeroed.
fn material_table(m: &MaterialState, terms: &Terms) -> String {
    let on = |c: [f64; 3], t: bool| if t { color(c) } else { vec3([0.0; 3]) };
    format!(
        "{{ ambient = {}, diffuse = {}, specular = {}, emission = {}, shininess = {} }}",
        on(m.ambient, terms.ambient),
        on(m.diffuse, terms.diffuse),
        on(m.specular, terms.specular),
        on(m.emission, terms.emission),
        num(m.shininess.clamp(0.0, 128.0)),
    )
}

/// Where a light's position or direction is in the world.
fn light_to_world(l: &LightState, camera: &Camera, extent: Extent) -> (DVec3, DVec3, [f64; 3]) {
    let p = DVec3::from_array(l.position);
    let d = DVec3::from_array(l.spot_direction);
    let point = l.kind != "directional";
    let [kc, kl, kq] = l
        .attenuation
        .map(|a| if a.is_finite() { a.max(0.0) } else { 0.0 });
    match l.space.as_str() {
        "eye" => {
            let to_world = look_at(camera.eye, camera.center, camera.up).inverse();
            let w = if point { 1.0 } else { 0.0 };
            let pos = (to_world * p.extend(w)).truncate();
            let dir = (to_world * d.extend(0.0)).truncate();
            (pos, dir, [kc, kl, kq])
        }
        "sphere" => {
            let r = extent.radius;
            let pos = if point { extent.center + p * r } else { p };
            (pos, d, [kc, kl / r, kq / (r * r)])
        }
        _ => (p, d, [kc, kl, kq]),
    }
}

/// The scene file of the state. `extent` is the bounding sphere of what is drawn;
/// `file_materials` tells whether the mesh file has its own materials.
pub fn scene_toml(state: &State, extent: Extent) -> String {
    let camera = camera(state, extent);
    let mut t = String::new();
    let [w, h] = state.size;
    let _ = writeln!(
        t,
        "# The polyshade playground's state. `polyshade render THIS.toml -o out.png`\n\
         # draws the page's picture (2x2 supersampled, as the page at rest)."
    );
    let _ = writeln!(
        t,
        "\n[image]\nsize = [{}, {}]\nbackground = {}",
        w.clamp(1, 4096),
        h.clamp(1, 4096),
        {
            let [r, g, b] = clamp01(state.background);
            format!("[{}, {}, {}, 1]", num(r), num(g), num(b))
        }
    );
    let (near, far, fovy) = match camera.projection {
        Projection::Perspective {
            fovy_deg,
            near,
            far,
        } => (near, far, fovy_deg),
        Projection::Ortho { near, far, .. } => (near, far, 45.0),
    };
    let _ = writeln!(
        t,
        "\n[camera]\neye = {}\ncenter = {}\nup = {}\nfovy = {}\nnear = {}\nfar = {}",
        dvec3(camera.eye),
        dvec3(camera.center),
        dvec3(camera.up),
        num(fovy),
        num(near),
        num(far)
    );
    let lm = &state.light_model;
    let _ = writeln!(
        t,
        "\n[light_model]\nambient = {}\nlocal_viewer = {}\ntwo_side = {}\nseparate_specular = {}\nspecular = \"{}\"",
        color(lm.ambient),
        lm.local_viewer,
        lm.two_side,
        lm.separate_specular,
        if state.specular == "phong" { "phong" } else { "blinn" }
    );
    for l in state.lights.iter().filter(|l| l.enabled).take(MAX_LIGHTS) {
        let (pos, dir, att) = light_to_world(l, &camera, extent);
        let kind = match l.kind.as_str() {
            "point" => "point",
            "spot" => "spot",
            _ => "directional",
        };
        let _ = writeln!(t, "\n[[lights]]\ntype = \"{kind}\"");
        if kind == "directional" {
            let pos = if pos.length() > 0.0 && pos.is_finite() {
                pos
            } else {
                DVec3::Z
            };
            let _ = writeln!(t, "direction = {}", dvec3(pos));
        } else {
            let _ = writeln!(t, "position = {}", dvec3(pos));
            let att = if att.iter().all(|&a| a == 0.0) {
                [1.0, 0.0, 0.0]
            } else {
                att
            };
            let _ = writeln!(t, "attenuation = {}", vec3(att));
        }
        let _ = writeln!(
            t,
            "ambient = {}\ndiffuse = {}\nspecular = {}",
            color(l.ambient),
            color(l.diffuse),
            color(l.specular)
        );
        if kind == "spot" {
            let dir = if dir.length() > 0.0 && dir.is_finite() {
                dir
            } else {
                -DVec3::Z
            };
            let _ = writeln!(
                t,
                "spot_direction = {}\nspot_cutoff = {}\nspot_exponent = {}",
                dvec3(dir),
                num(l.spot_cutoff.clamp(0.0, 90.0)),
                num(l.spot_exponent.clamp(0.0, 128.0))
            );
        }
    }
    let shading = shading_name(&state.shading);
    let page_material = material_table(&state.material, &state.terms);
    match state.mesh.kind.as_str() {
        "builtin" => {
            let scene = polyshade::builtin::builtin_scene(w.max(1), h.max(1));
            for (o, b) in scene.objects.iter().zip(BUILTIN_OBJECTS.iter()) {
                let material = if state.scene_materials {
                    material_table(&MaterialState::of("", &o.material), &state.terms)
                } else {
                    page_material.clone()
                };
                // the faceted solid stays flat, as the scene shows it, unless the
                // page asks for flat shading of another kind
                let shading = if b.shading == "flat" && shading == "phong" {
                    "flat"
                } else {
                    shading
                };
                let _ = writeln!(
                    t,
                    "\n[[objects]]\ngenerate = {}\nmaterial = {material}\nshading = \"{shading}\"\ntransform = {}",
                    b.generate, b.transform
                );
            }
        }
        "file" => {
            let _ = writeln!(t, "\n[[objects]]\nmesh = {}", toml_string(&state.mesh.file));
            if !state.scene_materials {
                let _ = writeln!(t, "material = {page_material}");
            }
            let _ = writeln!(t, "shading = \"{shading}\"");
        }
        _ => {
            let _ = writeln!(
                t,
                "\n[[objects]]\ngenerate = {}\nmaterial = {page_material}\nshading = \"{shading}\"",
                generate_spec(&state.mesh)
            );
        }
    }
    t
}

/// A TOML basic string.
fn toml_string(s: &str) -> String {
    let mut out = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if (c as u32) < 0x20 || c == '\u{7f}' => {
                let _ = write!(out, "\\u{:04X}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

//! What the window shows, as data: the scene at the window's size with the user's
//! changes (camera, shading, specular model, material, lights, light model) and the
//! display toggles (terms, overlays, split screen, HUD). Keys and drags change it;
//! [`ViewState::frame_scene`] is the scene one frame renders. No window here, so every
//! key is unit-tested.

use glam::{DMat3, DVec3, Vec4};
use polyshade::autoframe;
use polyshade::scene::{Camera, Projection, Scene, Shading};
use polyshade::{Material, Specular};

/// The four terms of the lighting equation, each on or off.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Terms {
    pub emission: bool,
    pub ambient: bool,
    pub diffuse: bool,
    pub specular: bool,
}

impl Terms {
    pub const ALL: Terms = Terms {
        emission: true,
        ambient: true,
        diffuse: true,
        specular: true,
    };

    /// `m` with the terms that are off zeroed (RGB; the diffuse alpha, the
    /// fragment's alpha, is kept).
    pub fn apply(&self, m: &Material) -> Material {
        let zero = |on: bool, c: Vec4| if on { c } else { Vec4::new(0.0, 0.0, 0.0, c.w) };
        Material {
            emission: zero(self.emission, m.emission),
            ambient: zero(self.ambient, m.ambient),
            diffuse: zero(self.diffuse, m.diffuse),
            specular: zero(self.specular, m.specular),
            shininess: m.shininess,
        }
    }
}

/// What a key asks the window to do besides redrawing.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Action {
    /// Nothing changed.
    None,
    /// The state changed: draw again.
    Redraw,
    /// Save a PNG of what is shown.
    Save,
    /// Print the state as a scene file and as OpenGL calls.
    Print,
    /// Close the window (exit status 0).
    Quit,
}

/// The shading modes in key order (`1` to `4`).
pub const SHADINGS: [Shading; 4] = [
    Shading::Flat,
    Shading::FlatProvoking,
    Shading::Gouraud,
    Shading::Phong,
];

pub fn shading_name(s: Shading) -> &'static str {
    match s {
        Shading::Flat => "flat",
        Shading::FlatProvoking => "flat-gl",
        Shading::Gouraud => "gouraud",
        Shading::Phong => "phong",
    }
}

/// Radians of orbit per pixel dragged.
const ORBIT_PER_PIXEL: f64 = 0.01;

pub struct ViewState {
    /// The scene at the window's size, with the user's changes (terms aside).
    pub scene: Scene,
    /// The camera of the first frame (`r`).
    pub initial_camera: Camera,
    /// The bounding sphere the camera orbits.
    pub sphere: (DVec3, f64),
    /// The point the camera orbits (the sphere's center, moved by panning).
    pub pivot: DVec3,
    initial_pivot: DVec3,
    pub terms: Terms,
    /// The light `-`, `=` and shift-drag act on.
    pub light: usize,
    /// The material preset `m` / `M` chose, if any.
    pub preset: Option<usize>,
    pub wireframe: bool,
    pub normals: bool,
    /// Split screen: the left half in `split_modes[0]`, the right in `[1]`.
    pub split: bool,
    pub split_modes: [Shading; 2],
    pub hud: bool,
    pub help: bool,
}

impl ViewState {
    pub fn new(scene: Scene, hud: bool) -> ViewState {
        let sphere = autoframe::bounding_sphere(&scene.objects).unwrap_or((DVec3::ZERO, 1.0));
        ViewState {
            initial_camera: scene.camera,
            sphere,
            pivot: sphere.0,
            initial_pivot: sphere.0,
            scene,
            terms: Terms::ALL,
            light: 0,
            preset: None,
            wireframe: false,
            normals: false,
            split: false,
            split_modes: [Shading::Gouraud, Shading::Phong],
            hud,
            help: false,
        }
    }

    /// The shading every object has, or `None` when they differ.
    pub fn shading(&self) -> Option<Shading> {
        let first = self.scene.objects.first()?.shading;
        self.scene
            .objects
            .iter()
            .all(|o| o.shading == first)
            .then_some(first)
    }

    /// The scene one frame renders: the state's, with the terms that are off zeroed
    /// and, for a half of the split screen, every object in `shading`.
    pub fn frame_scene(&self, shading: Option<Shading>) -> Scene {
        let mut s = self.scene.clone();
        for o in &mut s.objects {
            o.material = self.terms.apply(&o.material);
            o.back_material = self.terms.apply(&o.back_material);
            if let Some(sh) = shading {
                o.shading = sh;
            }
        }
        s
    }

    /// Applies a key (the text it types: `"3"`, `"M"`, `"?"`).
    pub fn key(&mut self, key: &str) -> Action {
        let redraw = Action::Redraw;
        match key {
            "1" | "2" | "3" | "4" => {
                let s = SHADINGS[key.as_bytes()[0] as usize - b'1' as usize];
                for o in &mut self.scene.objects {
                    o.shading = s;
                }
                redraw
            }
            "b" => {
                self.scene.specular = match self.scene.specular {
                    Specular::BlinnPhong => Specular::Phong,
                    Specular::Phong => Specular::BlinnPhong,
                };
                redraw
            }
            "e" => flip(&mut self.terms.emission),
            "a" => flip(&mut self.terms.ambient),
            "d" => flip(&mut self.terms.diffuse),
            "s" => flip(&mut self.terms.specular),
            "[" => self.shininess(-8.0),
            "]" => self.shininess(8.0),
            "-" => self.intensity(1.0 / 1.1),
            "=" | "+" => self.intensity(1.1),
            "l" => {
                if self.scene.lights.is_empty() {
                    return Action::None;
                }
                self.light = (self.light + 1) % self.scene.lights.len();
                redraw
            }
            "m" => self.next_preset(1),
            "M" => self.next_preset(-1),
            "t" => flip(&mut self.scene.light_model.two_side),
            "v" => flip(&mut self.scene.light_model.local_viewer),
            "c" => flip(&mut self.scene.light_model.separate_specular),
            "w" => flip(&mut self.wireframe),
            "n" => flip(&mut self.normals),
            "x" => flip(&mut self.split),
            "," => {
                self.split_modes[0] = next_shading(self.split_modes[0]);
                self.split = true;
                redraw
            }
            "." => {
                self.split_modes[1] = next_shading(self.split_modes[1]);
                self.split = true;
                redraw
            }
            "h" => flip(&mut self.hud),
            "?" => flip(&mut self.help),
            "r" => {
                self.scene.camera = self.initial_camera;
                self.pivot = self.initial_pivot;
                redraw
            }
            "f" => {
                self.frame();
                redraw
            }
            "p" => Action::Save,
            "g" => Action::Print,
            "q" => Action::Quit,
            _ => Action::None,
        }
    }

    fn shininess(&mut self, by: f32) -> Action {
        for o in &mut self.scene.objects {
            for m in [&mut o.material, &mut o.back_material] {
                m.shininess = (m.shininess + by).clamp(0.0, 128.0);
            }
        }
        Action::Redraw
    }

    /// Scales the selected light's diffuse and specular colors (each channel kept
    /// in [0, 1], as glLight's colors are in a scene file).
    fn intensity(&mut self, by: f32) -> Action {
        let Some(l) = self.scene.lights.get_mut(self.light) else {
            return Action::None;
        };
        for c in [&mut l.diffuse, &mut l.specular] {
            let rgb = (c.truncate() * by).clamp(glam::Vec3::ZERO, glam::Vec3::ONE);
            *c = rgb.extend(c.w);
        }
        Action::Redraw
    }

    fn next_preset(&mut self, step: isize) -> Action {
        let names = polyshade::materials::preset_names();
        let n = names.len() as isize;
        let next = match self.preset {
            Some(i) => (i as isize + step).rem_euclid(n),
            None if step > 0 => 0,
            None => n - 1,
        } as usize;
        let Some(m) = polyshade::materials::preset(names[next]) else {
            return Action::None;
        };
        self.preset = Some(next);
        for o in &mut self.scene.objects {
            o.material = m;
            o.back_material = m;
            // the window has no alpha: opaque, as `render` on an opaque background
            o.material.diffuse.w = 1.0;
            o.back_material.diffuse.w = 1.0;
        }
        Action::Redraw
    }

    /// The preset's name, if `m` chose one.
    pub fn preset_name(&self) -> Option<&'static str> {
        self.preset
            .and_then(|i| polyshade::materials::preset_names().get(i).copied())
    }

    /// The camera's forward, right and up unit vectors.
    fn basis(&self) -> (DVec3, DVec3, DVec3) {
        let c = &self.scene.camera;
        let f = (c.center - c.eye).normalize_or(DVec3::NEG_Z);
        let r = f.cross(c.up).normalize_or(DVec3::X);
        (f, r, r.cross(f))
    }

    /// Left drag: the camera orbits the pivot, `dx` about the up axis, `dy` about
    /// the camera's right axis (stopping short of the poles).
    pub fn orbit(&mut self, dx: f64, dy: f64) {
        let up = self.scene.camera.up.normalize_or(DVec3::Y);
        let (_, right, _) = self.basis();
        let yaw = DMat3::from_axis_angle(up, -dx * ORBIT_PER_PIXEL);
        let mut pitch = DMat3::from_axis_angle(right, -dy * ORBIT_PER_PIXEL);
        let c = self.scene.camera;
        let f = pitch * (c.center - c.eye);
        if f.normalize_or_zero().dot(up).abs() > 0.995 {
            pitch = DMat3::IDENTITY;
        }
        let m = yaw * pitch;
        let p = self.pivot;
        self.scene.camera.eye = p + m * (c.eye - p);
        self.scene.camera.center = p + m * (c.center - p);
        self.refit_depth();
    }

    /// Right or middle drag: the camera and the pivot move in the view plane, the
    /// point under the pivot following the cursor.
    pub fn pan(&mut self, dx: f64, dy: f64) {
        let (_, right, up) = self.basis();
        let c = self.scene.camera;
        let h = self.scene.height.max(1) as f64;
        let per_pixel = match c.projection {
            Projection::Perspective { fovy_deg, .. } => {
                2.0 * (self.pivot - c.eye).length() * (fovy_deg.to_radians() / 2.0).tan() / h
            }
            Projection::Ortho { bottom, top, .. } => (top - bottom).abs() / h,
        };
        let d = (-right * dx + up * dy) * per_pixel;
        self.scene.camera.eye += d;
        self.scene.camera.center += d;
        self.pivot += d;
        self.refit_depth();
    }

    /// The wheel: `steps` up moves the camera 10% closer per step.
    pub fn zoom(&mut self, steps: f64) {
        let k = 0.9f64.powf(steps.clamp(-20.0, 20.0));
        let c = &mut self.scene.camera;
        match &mut c.projection {
            Projection::Perspective { .. } => {
                let to_eye = c.eye - c.center;
                if (to_eye * k).length() > self.sphere.1 * 1e-3 {
                    c.eye = c.center + to_eye * k;
                }
            }
            Projection::Ortho {
                left,
                right,
                bottom,
                top,
                ..
            } => {
                *left *= k;
                *right *= k;
                *bottom *= k;
                *top *= k;
            }
        }
        self.refit_depth();
    }

    /// `f`: the camera looks at the bounding sphere from where it is, at the
    /// distance that fits it in the view.
    pub fn frame(&mut self) {
        let (center, radius) = self.sphere;
        let c = self.scene.camera;
        let dir = (c.eye - c.center).normalize_or(DVec3::Z);
        let aspect = self.scene.width as f64 / self.scene.height.max(1) as f64;
        if let Projection::Perspective { fovy_deg, .. } = c.projection {
            let half_v = (fovy_deg.to_radians() / 2.0).clamp(1e-3, 1.55);
            let half_h = (half_v.tan() * aspect.min(1.0)).atan();
            let fit = radius / half_v.min(half_h).sin() * 1.05;
            self.scene.camera.eye = center + dir * fit;
        } else {
            self.scene.camera.eye = center + dir * (c.eye - c.center).length();
        }
        self.scene.camera.center = center;
        self.pivot = center;
        self.refit_depth();
    }

    /// Near and far just around the bounding sphere, as a framed mesh's are, once the
    /// camera has moved (a perspective camera).
    fn refit_depth(&mut self) {
        let (center, radius) = self.sphere;
        let c = &mut self.scene.camera;
        if let Projection::Perspective { fovy_deg, .. } = c.projection {
            let d = (center - c.eye).length();
            c.projection = Projection::Perspective {
                fovy_deg,
                near: (d - radius * 1.5).max(d.max(radius) * 1e-3),
                far: d + radius * 1.5,
            };
        }
    }

    /// Shift-drag: the selected light turns about the pivot as the camera would
    /// (a directional light's direction, a point or spot light's position and axis).
    pub fn move_light(&mut self, dx: f64, dy: f64) {
        let up = self.scene.camera.up.normalize_or(DVec3::Y);
        let (_, right, _) = self.basis();
        let m = DMat3::from_axis_angle(up, dx * ORBIT_PER_PIXEL)
            * DMat3::from_axis_angle(right, dy * ORBIT_PER_PIXEL);
        let pivot = self.pivot;
        let Some(l) = self.scene.lights.get_mut(self.light) else {
            return;
        };
        let p = l.position.truncate().as_dvec3();
        if l.position.w == 0.0 {
            let d = m * p;
            l.position = d.as_vec3().extend(0.0);
        } else {
            let w = l.position.w as f64;
            let world = p / w;
            let moved = pivot + m * (world - pivot);
            l.position = (moved * w).as_vec3().extend(l.position.w);
        }
        l.spot_direction = (m * l.spot_direction.as_dvec3()).as_vec3();
    }

    /// Where the selected light is drawn: a point light at its position, a
    /// directional one on the line from the pivot towards it, beyond the sphere.
    pub fn light_marker(&self, index: usize) -> Option<DVec3> {
        let l = self.scene.lights.get(index)?;
        let p = l.position.truncate().as_dvec3();
        if l.position.w == 0.0 {
            Some(self.pivot + p.normalize_or_zero() * self.sphere.1 * 1.3)
        } else {
            Some(p / l.position.w as f64)
        }
    }
}

fn flip(b: &mut bool) -> Action {
    *b = !*b;
    Action::Redraw
}

fn next_shading(s: Shading) -> Shading {
    let i = SHADINGS.iter().position(|&x| x == s).unwrap_or(0);
    SHADINGS[(i + 1) % SHADINGS.len()]
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Arc;

    fn state() -> ViewState {
        let mesh = polyshade::generate::generate(&polyshade::generate::Generator::UvSphere {
            slices: 8,
            stacks: 4,
            faceted: false,
        })
        .unwrap();
        let scene = autoframe::framed_scene(
            vec![(Arc::new(mesh), None)],
            64,
            48,
            Shading::Phong,
            &autoframe::Orbit::default(),
            35.0,
        );
        ViewState::new(scene, false)
    }

    #[test]
    fn model_keys_change_the_scene_they_name() {
        let mut s = state();
        assert_eq!(s.key("3"), Action::Redraw);
        assert_eq!(s.shading(), Some(Shading::Gouraud));
        s.key("2");
        assert_eq!(s.shading(), Some(Shading::FlatProvoking));
        s.key("b");
        assert_eq!(s.scene.specular, Specular::Phong);
        s.key("b");
        assert_eq!(s.scene.specular, Specular::BlinnPhong);
        let before = s.scene.objects[0].material.shininess;
        s.key("]");
        assert_eq!(s.scene.objects[0].material.shininess, before + 8.0);
        let two = s.scene.light_model.two_side;
        s.key("t");
        assert_eq!(s.scene.light_model.two_side, !two);
        s.key("v");
        assert!(s.scene.light_model.local_viewer);
        s.key("c");
        assert!(s.scene.light_model.separate_specular);
        assert_eq!(s.key("q"), Action::Quit);
        assert_eq!(s.key("g"), Action::Print);
        assert_eq!(s.key("p"), Action::Save);
        assert_eq!(s.key("Z"), Action::None);
    }

    #[test]
    fn terms_off_zero_the_material_rgb_only() {
        let mut s = state();
        s.key("s");
        s.key("e");
        let f = s.frame_scene(None);
        let m = f.objects[0].material;
        assert_eq!(m.specular.truncate(), glam::Vec3::ZERO);
        assert_eq!(m.diffuse, s.scene.objects[0].material.diffuse);
        s.key("d");
        let f = s.frame_scene(Some(Shading::Flat));
        assert_eq!(f.objects[0].material.diffuse.w, 1.0);
        assert_eq!(f.objects[0].material.diffuse.x, 0.0);
        assert_eq!(f.objects[0].shading, Shading::Flat);
        // the state itself keeps the material
        assert!(s.scene.objects[0].material.specular.x > 0.0);
    }

    #[test]
    fn presets_cycle_both_ways_and_intensity_stays_in_range() {
        let mut s = state();
        s.key("m");
        assert_eq!(
            s.preset_name(),
            Some(polyshade::materials::preset_names()[0])
        );
        s.key("M");
        assert_eq!(
            s.preset_name(),
            polyshade::materials::preset_names().last().copied()
        );
        for _ in 0..50 {
            s.key("=");
        }
        assert!(s.scene.lights[0].diffuse.max_element() <= 1.0);
        s.key("l");
        assert_eq!(s.light, 1);
        s.key("l");
        assert_eq!(s.light, 0);
    }

    #[test]
    fn orbit_keeps_the_distance_and_reset_restores_the_camera() {
        let mut s = state();
        let d0 = (s.scene.camera.eye - s.pivot).length();
        s.orbit(40.0, 25.0);
        assert_ne!(s.scene.camera, s.initial_camera);
        assert!(((s.scene.camera.eye - s.pivot).length() - d0).abs() < 1e-9 * d0);
        s.pan(10.0, 0.0);
        s.zoom(2.0);
        s.key("r");
        assert_eq!(s.scene.camera, s.initial_camera);
        s.zoom(-3.0);
        s.key("f");
        let d = (s.scene.camera.eye - s.sphere.0).length();
        assert!((d - d0).abs() < 1e-6 * d0, "{d} {d0}");
    }

    #[test]
    fn a_light_drag_turns_the_selected_light_only() {
        let mut s = state();
        let before = s.scene.lights.clone();
        s.key("l");
        s.move_light(30.0, 0.0);
        assert_eq!(s.scene.lights[0], before[0]);
        assert_ne!(s.scene.lights[1].position, before[1].position);
        let len = |v: Vec4| v.truncate().length();
        assert!((len(s.scene.lights[1].position) - len(before[1].position)).abs() < 1e-5);
        assert!(s.light_marker(1).is_some());
        assert!(s.light_marker(5).is_none());
    }

    #[test]
    fn split_keys_choose_each_half() {
        let mut s = state();
        s.key(".");
        assert!(s.split);
        assert_eq!(s.split_modes[1], Shading::Flat);
        s.key(",");
        assert_eq!(s.split_modes[0], Shading::Phong);
    }
}

//! The `g` key: the state shown as a scene file that `polyshade render` reads
//! (`docs/scene-format.md`) and as the OpenGL 1.x calls that set the same state.
//! Numbers are written in Rust's shortest round-trip form, so the file reads back
//! to the same values.

use glam::{DMat4, Vec4};
use polyshade::generate::Generator;
use polyshade::scene::{Cull, FresnelMode, Object, Projection, Scene, Shading, TangentSource};
use polyshade::{Light, Material, Specular};
use std::fmt::Write;
use std::path::PathBuf;

/// Where an object's mesh comes from, as a scene file can say it.
#[derive(Clone, Debug, PartialEq)]
pub enum Source {
    /// `mesh = "path"` (absolute).
    Mesh(PathBuf),
    /// `generate = { ... }`, already written as a TOML inline table.
    Generate(String),
    /// Not expressible (the built-in scene's meshes): the object is left out.
    Unknown,
}

/// A generator as the scene format's inline table.
pub fn generator_toml(g: &Generator) -> String {
    match *g {
        Generator::UvSphere {
            slices,
            stacks,
            faceted,
        } => format!(
            "{{ uv_sphere = {{ slices = {slices}, stacks = {stacks}, faceted = {faceted} }} }}"
        ),
        Generator::Torus {
            major_radius,
            minor_radius,
            major_segments,
            minor_segments,
            faceted,
        } => format!(
            "{{ torus = {{ major_radius = {major_radius:?}, minor_radius = {minor_radius:?}, major_segments = {major_segments}, minor_segments = {minor_segments}, faceted = {faceted} }} }}"
        ),
        Generator::Cube { divisions } => format!("{{ cube = {{ divisions = {divisions} }} }}"),
        Generator::OpenBox { divisions } => {
            format!("{{ open_box = {{ divisions = {divisions} }} }}")
        }
        Generator::PlaneGrid { n } => format!("{{ plane_grid = {{ n = {n} }} }}"),
        Generator::Icosphere {
            subdivisions,
            faceted,
        } => format!(
            "{{ icosphere = {{ subdivisions = {subdivisions}, faceted = {faceted} }} }}"
        ),
    }
}

/// A scene file's `generate` value (JSON) back as a TOML inline table.
pub fn json_toml(v: &serde_json::Value) -> String {
    match v {
        serde_json::Value::Object(map) => {
            let fields: Vec<String> = map
                .iter()
                .map(|(k, v)| format!("{k} = {}", json_toml(v)))
                .collect();
            format!("{{ {} }}", fields.join(", "))
        }
        serde_json::Value::Array(a) => {
            let items: Vec<String> = a.iter().map(json_toml).collect();
            format!("[{}]", items.join(", "))
        }
        serde_json::Value::String(s) => toml_string(s),
        other => other.to_string(),
    }
}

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

fn v3(v: [f64; 3]) -> String {
    format!("[{:?}, {:?}, {:?}]", v[0], v[1], v[2])
}

fn c4(c: Vec4) -> String {
    format!("[{:?}, {:?}, {:?}, {:?}]", c.x, c.y, c.z, c.w)
}

fn material_toml(m: &Material) -> String {
    format!(
        "{{ ambient = {}, diffuse = {}, specular = {}, emission = {}, shininess = {:?} }}",
        c4(m.ambient),
        c4(m.diffuse),
        c4(m.specular),
        c4(m.emission),
        m.shininess
    )
}

fn shading_toml(s: Shading) -> &'static str {
    match s {
        Shading::Flat => "flat",
        Shading::FlatProvoking => "flat_gl",
        Shading::Gouraud => "gouraud",
        Shading::Phong => "phong",
    }
}

/// The model matrix as glTranslate, glRotate, glScale; `None` where it is not one
/// (a shear).
fn transform_toml(m: &DMat4) -> Option<String> {
    if *m == DMat4::IDENTITY {
        return Some(String::new());
    }
    let (scale, rotation, translation) = m.to_scale_rotation_translation();
    let back = DMat4::from_scale_rotation_translation(scale, rotation, translation);
    if !back.abs_diff_eq(
        *m,
        1e-9 * m.to_cols_array().iter().fold(1.0f64, |a, b| a.max(b.abs())),
    ) {
        return None;
    }
    let (axis, angle) = rotation.to_axis_angle();
    Some(format!(
        "transform = [{{ translate = {} }}, {{ rotate = [{:?}, {:?}, {:?}, {:?}] }}, {{ scale = {} }}]\n",
        v3(translation.to_array()),
        angle.to_degrees(),
        axis.x,
        axis.y,
        axis.z,
        v3(scale.to_array())
    ))
}

fn light_toml(out: &mut String, l: &Light) {
    out.push_str("\n[[lights]]\n");
    let p = l.position;
    if p.w == 0.0 {
        out.push_str("type = \"directional\"\n");
        let _ = writeln!(out, "direction = [{:?}, {:?}, {:?}]", p.x, p.y, p.z);
    } else {
        let q = p.truncate() / p.w;
        let spot = l.spot_cutoff != 180.0;
        let _ = writeln!(out, "type = \"{}\"", if spot { "spot" } else { "point" });
        let _ = writeln!(out, "position = [{:?}, {:?}, {:?}]", q.x, q.y, q.z);
        let [kc, kl, kq] = l.attenuation;
        let _ = writeln!(out, "attenuation = [{kc:?}, {kl:?}, {kq:?}]");
        if spot {
            let d = l.spot_direction;
            let _ = writeln!(out, "spot_direction = [{:?}, {:?}, {:?}]", d.x, d.y, d.z);
            let _ = writeln!(out, "spot_exponent = {:?}", l.spot_exponent);
            let _ = writeln!(out, "spot_cutoff = {:?}", l.spot_cutoff);
        }
    }
    let _ = writeln!(out, "ambient = {}", c4(l.ambient));
    let _ = writeln!(out, "diffuse = {}", c4(l.diffuse));
    let _ = writeln!(out, "specular = {}", c4(l.specular));
}

fn object_toml(out: &mut String, o: &Object, source: &Source, index: usize) {
    let src = match source {
        Source::Mesh(p) => format!("mesh = {}", toml_string(&p.to_string_lossy())),
        Source::Generate(g) => format!("generate = {g}"),
        Source::Unknown => {
            let _ = writeln!(
                out,
                "\n# object {index}: its mesh has no scene-file source (built in), left out"
            );
            return;
        }
    };
    out.push_str("\n[[objects]]\n");
    out.push_str(&src);
    out.push('\n');
    let _ = writeln!(out, "material = {}", material_toml(&o.material));
    if o.back_material != o.material {
        let _ = writeln!(out, "back_material = {}", material_toml(&o.back_material));
    }
    let _ = writeln!(out, "shading = \"{}\"", shading_toml(o.shading));
    let cull = match o.cull {
        Cull::None => "none",
        Cull::Back => "back",
        Cull::Front => "front",
    };
    let _ = writeln!(out, "cull = \"{cull}\"");
    let _ = writeln!(out, "normalize = {}", o.normalize);
    let _ = writeln!(out, "color_material = {}", o.color_material);
    match transform_toml(&o.model) {
        Some(t) => out.push_str(&t),
        None => out.push_str("# the model matrix is not translate/rotate/scale: left out\n"),
    }
    if let Some(op) = &o.optics {
        let _ = writeln!(out, "reflectivity = {:?}", op.reflectivity);
        if let Some(n) = op.ior {
            let _ = writeln!(out, "ior = {n:?}");
            let f = match op.fresnel {
                FresnelMode::Exact => "exact",
                FresnelMode::Schlick => "schlick",
            };
            let _ = writeln!(out, "fresnel = \"{f}\"");
            let _ = writeln!(out, "tint = {}", c4(op.tint.extend(1.0)));
        }
        if let Some(a) = &op.anisotropy {
            let tangent = match a.tangent {
                TangentSource::FromTexcoords => "\"texcoords\"".to_string(),
                TangentSource::Radial => "\"radial\"".to_string(),
                TangentSource::Direction(d) => v3(d.to_array()),
            };
            let _ = writeln!(
                out,
                "anisotropy = {{ alpha_t = {:?}, alpha_b = {:?}, tangent = {tangent} }}",
                a.alpha_t, a.alpha_b
            );
        }
    }
}

/// The scene as a scene file; `sources[i]` is where object `i`'s mesh comes from.
pub fn scene_toml(scene: &Scene, sources: &[Source]) -> String {
    let mut out =
        String::from("# polyshade view: the state shown, as a scene file for `polyshade render`\n");
    let _ = write!(
        out,
        "\n[image]\nsize = [{}, {}]\nbackground = {}\n",
        scene.width,
        scene.height,
        c4(scene.clear_color)
    );
    let c = &scene.camera;
    let _ = write!(
        out,
        "\n[camera]\neye = {}\ncenter = {}\nup = {}\n",
        v3(c.eye.to_array()),
        v3(c.center.to_array()),
        v3(c.up.to_array())
    );
    match c.projection {
        Projection::Perspective {
            fovy_deg,
            near,
            far,
        } => {
            let _ = write!(out, "fovy = {fovy_deg:?}\nnear = {near:?}\nfar = {far:?}\n");
        }
        Projection::Ortho {
            left,
            right,
            bottom,
            top,
            near,
            far,
        } => {
            let _ = write!(
                out,
                "ortho = [{left:?}, {right:?}, {bottom:?}, {top:?}]\nnear = {near:?}\nfar = {far:?}\n"
            );
        }
    }
    let lm = &scene.light_model;
    let spec = match scene.specular {
        Specular::BlinnPhong => "blinn",
        Specular::Phong => "phong",
    };
    let _ = write!(
        out,
        "\n[light_model]\nambient = {}\nlocal_viewer = {}\ntwo_side = {}\nseparate_specular = {}\nspecular = \"{spec}\"\n",
        c4(lm.ambient),
        lm.local_viewer,
        lm.two_side,
        lm.separate_specular
    );
    for l in &scene.lights {
        light_toml(&mut out, l);
    }
    for (i, o) in scene.objects.iter().enumerate() {
        object_toml(&mut out, o, sources.get(i).unwrap_or(&Source::Unknown), i);
    }
    if scene.environment.is_some() {
        out.push_str(
            "\n# the environment (beyond OpenGL) is not written here: add [environment]\n",
        );
    }
    out
}

fn cf(x: f32) -> String {
    format!("{x:?}f")
}

fn cv(c: Vec4) -> String {
    format!(
        "(GLfloat[]){{{}, {}, {}, {}}}",
        cf(c.x),
        cf(c.y),
        cf(c.z),
        cf(c.w)
    )
}

fn gl_bool(b: bool) -> &'static str {
    if b {
        "GL_TRUE"
    } else {
        "GL_FALSE"
    }
}

fn gl_material(out: &mut String, face: &str, m: &Material) {
    for (name, c) in [
        ("GL_AMBIENT", m.ambient),
        ("GL_DIFFUSE", m.diffuse),
        ("GL_SPECULAR", m.specular),
        ("GL_EMISSION", m.emission),
    ] {
        let _ = writeln!(out, "glMaterialfv({face}, {name}, {});", cv(c));
    }
    let _ = writeln!(
        out,
        "glMaterialf({face}, GL_SHININESS, {});",
        cf(m.shininess)
    );
}

/// The state as OpenGL 1.x calls (C), in the order a program makes them: the
/// projection, the view (so the lights' positions are in world space, as the
/// scene's are), the light model, the lights, then each object's state.
pub fn gl_calls(scene: &Scene) -> String {
    let mut out = String::from("/* polyshade view: the state shown, as OpenGL 1.x calls */\n");
    let bg = scene.clear_color;
    let _ = writeln!(
        out,
        "glClearColor({}, {}, {}, {});",
        cf(bg.x),
        cf(bg.y),
        cf(bg.z),
        cf(bg.w)
    );
    out.push_str("glEnable(GL_DEPTH_TEST);\nglMatrixMode(GL_PROJECTION);\nglLoadIdentity();\n");
    let c = &scene.camera;
    match c.projection {
        Projection::Perspective {
            fovy_deg,
            near,
            far,
        } => {
            let _ = writeln!(
                out,
                "gluPerspective({fovy_deg:?}, {}.0 / {}.0, {near:?}, {far:?});",
                scene.width, scene.height
            );
        }
        Projection::Ortho {
            left,
            right,
            bottom,
            top,
            near,
            far,
        } => {
            let _ = writeln!(
                out,
                "glOrtho({left:?}, {right:?}, {bottom:?}, {top:?}, {near:?}, {far:?});"
            );
        }
    }
    out.push_str("glMatrixMode(GL_MODELVIEW);\nglLoadIdentity();\n");
    let _ = writeln!(
        out,
        "gluLookAt({:?}, {:?}, {:?},  {:?}, {:?}, {:?},  {:?}, {:?}, {:?});",
        c.eye.x, c.eye.y, c.eye.z, c.center.x, c.center.y, c.center.z, c.up.x, c.up.y, c.up.z
    );
    let lm = &scene.light_model;
    out.push_str("glEnable(GL_LIGHTING);\n");
    let _ = writeln!(
        out,
        "glLightModelfv(GL_LIGHT_MODEL_AMBIENT, {});",
        cv(lm.ambient)
    );
    let _ = writeln!(
        out,
        "glLightModeli(GL_LIGHT_MODEL_LOCAL_VIEWER, {});",
        gl_bool(lm.local_viewer)
    );
    let _ = writeln!(
        out,
        "glLightModeli(GL_LIGHT_MODEL_TWO_SIDE, {});",
        gl_bool(lm.two_side)
    );
    let _ = writeln!(
        out,
        "glLightModeli(GL_LIGHT_MODEL_COLOR_CONTROL, {});",
        if lm.separate_specular {
            "GL_SEPARATE_SPECULAR_COLOR"
        } else {
            "GL_SINGLE_COLOR"
        }
    );
    if scene.specular == Specular::Phong {
        out.push_str(
            "/* the specular lobe is Phong's (r.v)^s: fixed-function GL has only Blinn's (n.h)^s */\n",
        );
    }
    for (i, l) in scene.lights.iter().enumerate() {
        if i >= 8 {
            let _ = writeln!(
                out,
                "/* light {i}: past GL_MAX_LIGHTS' minimum of 8 (GL_LIGHT0 + {i} where the implementation has it) */"
            );
        }
        let n = format!("GL_LIGHT{i}");
        let _ = writeln!(out, "glEnable({n});");
        let _ = writeln!(out, "glLightfv({n}, GL_POSITION, {});", cv(l.position));
        let _ = writeln!(out, "glLightfv({n}, GL_AMBIENT, {});", cv(l.ambient));
        let _ = writeln!(out, "glLightfv({n}, GL_DIFFUSE, {});", cv(l.diffuse));
        let _ = writeln!(out, "glLightfv({n}, GL_SPECULAR, {});", cv(l.specular));
        if l.position.w != 0.0 {
            let [kc, kl, kq] = l.attenuation;
            let _ = writeln!(out, "glLightf({n}, GL_CONSTANT_ATTENUATION, {});", cf(kc));
            let _ = writeln!(out, "glLightf({n}, GL_LINEAR_ATTENUATION, {});", cf(kl));
            let _ = writeln!(out, "glLightf({n}, GL_QUADRATIC_ATTENUATION, {});", cf(kq));
        }
        if l.spot_cutoff != 180.0 {
            let _ = writeln!(
                out,
                "glLightfv({n}, GL_SPOT_DIRECTION, {});",
                cv(l.spot_direction.extend(0.0)).replacen(", 0.0f}", "}", 1)
            );
            let _ = writeln!(
                out,
                "glLightf({n}, GL_SPOT_EXPONENT, {});",
                cf(l.spot_exponent)
            );
            let _ = writeln!(out, "glLightf({n}, GL_SPOT_CUTOFF, {});", cf(l.spot_cutoff));
        }
    }
    for (i, o) in scene.objects.iter().enumerate() {
        let _ = writeln!(out, "/* object {i} */");
        let shade = match o.shading {
            Shading::FlatProvoking => "glShadeModel(GL_FLAT);\n",
            Shading::Gouraud => "glShadeModel(GL_SMOOTH);\n",
            Shading::Flat => "glShadeModel(GL_FLAT); /* polyshade's flat lights the face normal at the centroid; GL_FLAT lights the provoking vertex */\n",
            Shading::Phong => "glShadeModel(GL_SMOOTH); /* Phong shading (lit per pixel) is beyond fixed-function GL, which interpolates colors */\n",
        };
        out.push_str(shade);
        if o.back_material != o.material && lm.two_side {
            gl_material(&mut out, "GL_FRONT", &o.material);
            gl_material(&mut out, "GL_BACK", &o.back_material);
        } else {
            gl_material(&mut out, "GL_FRONT_AND_BACK", &o.material);
        }
        out.push_str(if o.normalize {
            "glEnable(GL_NORMALIZE);\n"
        } else {
            "glDisable(GL_NORMALIZE);\n"
        });
        match o.cull {
            Cull::None => out.push_str("glDisable(GL_CULL_FACE);\n"),
            Cull::Back => out.push_str("glEnable(GL_CULL_FACE);\nglCullFace(GL_BACK);\n"),
            Cull::Front => out.push_str("glEnable(GL_CULL_FACE);\nglCullFace(GL_FRONT);\n"),
        }
        if o.vertex_colors().is_some() {
            out.push_str("glColorMaterial(GL_FRONT_AND_BACK, GL_AMBIENT_AND_DIFFUSE);\nglEnable(GL_COLOR_MATERIAL);\n");
        }
        if o.model != DMat4::IDENTITY {
            let m: Vec<String> = o
                .model
                .to_cols_array()
                .iter()
                .map(|x| format!("{x:?}"))
                .collect();
            let _ = writeln!(
                out,
                "glPushMatrix();\nglMultMatrixd((GLdouble[]){{{}}});\n/* ... draw object {i} ... */\nglPopMatrix();",
                m.join(", ")
            );
        } else {
            let _ = writeln!(out, "/* ... draw object {i} ... */");
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use polyshade::autoframe;
    use std::sync::Arc;

    fn scene() -> (Scene, Generator) {
        let g = Generator::Torus {
            major_radius: 1.0,
            minor_radius: 0.3,
            major_segments: 12,
            minor_segments: 8,
            faceted: false,
        };
        let mesh = polyshade::generate::generate(&g).unwrap();
        let mut scene = autoframe::framed_scene(
            vec![(Arc::new(mesh), None)],
            64,
            48,
            Shading::Gouraud,
            &autoframe::Orbit::default(),
            35.0,
        );
        scene.clear_color = Vec4::new(0.1, 0.2, 0.3, 1.0);
        scene.specular = Specular::Phong;
        scene.light_model.two_side = true;
        scene.lights.push(Light {
            spot_cutoff: 30.0,
            spot_exponent: 4.0,
            attenuation: [1.0, 0.1, 0.0],
            ..Light::point(glam::Vec3::new(0.0, 3.0, 1.0), glam::Vec3::ONE)
        });
        (scene, g)
    }

    #[test]
    fn the_scene_file_reads_back_to_the_same_state() {
        let (scene, g) = scene();
        let text = scene_toml(&scene, &[Source::Generate(generator_toml(&g))]);
        let desc = polyshade::scene_file::parse(&text, "state.toml")
            .unwrap_or_else(|e| panic!("{e}\n{text}"));
        let back = desc
            .resolve(|source, _| -> Result<_, String> {
                let polyshade::scene_file::MeshSource::Generate(spec) = source else {
                    return Err("a file".into());
                };
                let g2 = Generator::from_json(spec, "generate").map_err(|e| e.to_string())?;
                assert_eq!(g2, g);
                let m = polyshade::generate::generate(&g2).map_err(|e| e.to_string())?;
                Ok(vec![(Arc::new(m), None)])
            })
            .unwrap();
        assert_eq!((back.width, back.height), (scene.width, scene.height));
        assert_eq!(back.clear_color, scene.clear_color);
        assert_eq!(back.camera, scene.camera);
        assert_eq!(back.lights, scene.lights);
        assert_eq!(back.light_model, scene.light_model);
        assert_eq!(back.specular, scene.specular);
        let (a, b) = (&back.objects[0], &scene.objects[0]);
        assert_eq!(a.material, b.material);
        assert_eq!(a.shading, b.shading);
        assert_eq!(a.model, b.model);
        assert_eq!(a.normalize, b.normalize);
    }

    #[test]
    fn an_object_without_a_source_is_left_out_with_a_comment() {
        let (scene, _) = scene();
        let text = scene_toml(&scene, &[Source::Unknown]);
        assert!(text.contains("left out"));
        assert!(!text.contains("[[objects]]"));
        assert!(polyshade::scene_file::parse(&text, "s.toml").is_ok());
    }

    #[test]
    fn a_translate_rotate_scale_matrix_is_written_as_gl_calls_order() {
        let m = DMat4::from_translation(glam::DVec3::new(1.0, 2.0, 3.0))
            * DMat4::from_axis_angle(glam::DVec3::Y, 0.5)
            * DMat4::from_scale(glam::DVec3::new(2.0, 2.0, 2.0));
        let t = transform_toml(&m).unwrap();
        assert!(
            t.starts_with("transform = [{ translate = [1.0, 2.0, 3.0] }"),
            "{t}"
        );
        assert!(transform_toml(&DMat4::IDENTITY).unwrap().is_empty());
    }

    #[test]
    fn the_gl_calls_name_the_state() {
        let (scene, _) = scene();
        let c = gl_calls(&scene);
        for want in [
            "gluPerspective(",
            "gluLookAt(",
            "glLightModelfv(GL_LIGHT_MODEL_AMBIENT, (GLfloat[]){0.25f",
            "glLightModeli(GL_LIGHT_MODEL_TWO_SIDE, GL_TRUE);",
            "glEnable(GL_LIGHT2);",
            "glLightf(GL_LIGHT2, GL_SPOT_CUTOFF, 30.0f);",
            "glShadeModel(GL_SMOOTH);",
            "glMaterialfv(GL_FRONT_AND_BACK, GL_DIFFUSE,",
            "Phong's (r.v)^s",
        ] {
            assert!(c.contains(want), "{want} missing in\n{c}");
        }
    }
}

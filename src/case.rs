//! The conformance case format: a scene as a neutral JSON form of OpenGL state
//! (defined in `tests/data/conformance/README.md`), validated strictly and resolved
//! into a [`Scene`].
//!
//! Parsing ([`parse_case`]) is pure: it takes the JSON text. Reading the mesh a case
//! names is the loader's job ([`load_case_mesh`] takes the file's text from the
//! caller, see `io` for the file system side).

use crate::generate::{self, Generator};
use crate::gl_state;
use crate::lighting::{Light, LightModel, Material, Specular};
use crate::mesh::Mesh;
use crate::scene::{Camera, Cull, Object, Projection, Scene, Shading, Transform};
use glam::{DVec3, Vec4};
use serde_json::{Map, Value};
use std::sync::Arc;

/// The largest image side a case may ask for.
pub const CASE_MAX_SIDE: u32 = 4096;

/// A case that is not valid: the message names the field (`case.lights[1].spot_cutoff`)
/// or, for JSON syntax, the line and column.
#[derive(Debug, thiserror::Error, PartialEq, Eq)]
#[error("{file}: {message}")]
pub struct CaseError {
    pub file: String,
    pub message: String,
}

/// Where the case's mesh comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum CaseMesh {
    /// A path relative to the suite root (the parent of the case file's directory).
    File(String),
    /// A procedural mesh.
    Generate(Generator),
}

/// A validated case. Everything but the mesh is already resolved.
#[derive(Clone, Debug)]
pub struct Case {
    pub name: String,
    pub mesh: CaseMesh,
    /// The scene with an empty object list; [`Case::scene`] adds the mesh.
    pub scene: Scene,
    /// The one object's state, without its mesh.
    pub shading: Shading,
    pub normalize: bool,
    pub cull: Cull,
    pub model: glam::DMat4,
    pub material: Material,
    pub back_material: Material,
    /// GL_COLOR_MATERIAL with `glColorMaterial(GL_FRONT_AND_BACK,
    /// GL_AMBIENT_AND_DIFFUSE)`: the mesh's vertex colors (`v x y z r g b`) drive
    /// both materials' ambient and diffuse. Optional in the file, default false
    /// (GL's default); true needs a mesh with colors.
    pub color_material: bool,
}

impl Case {
    /// The scene to render, with `mesh` as its one object.
    pub fn scene(&self, mesh: Arc<Mesh>) -> Scene {
        let mut scene = self.scene.clone();
        scene.objects = vec![Object {
            mesh,
            model: self.model,
            material: self.material,
            back_material: self.back_material,
            shading: self.shading,
            normalize: self.normalize,
            cull: self.cull,
            optics: None,
            color_material: self.color_material,
        }];
        scene
    }
}

type R<T> = Result<T, String>;

fn fields(v: &Value, at: &str, required: &[&str], optional: &[&str]) -> R<Map<String, Value>> {
    let obj = v
        .as_object()
        .ok_or_else(|| format!("{at}: expected an object, got {}", short(v)))?;
    for k in obj.keys() {
        if !required.contains(&k.as_str()) && !optional.contains(&k.as_str()) {
            let allowed: Vec<&str> = required.iter().chain(optional).copied().collect();
            return Err(format!(
                "{at}: unknown field '{k}' (allowed: {})",
                allowed.join(", ")
            ));
        }
    }
    for k in required {
        if !obj.contains_key(*k) {
            return Err(format!("{at}: missing field '{k}'"));
        }
    }
    Ok(obj.clone())
}

fn short(v: &Value) -> String {
    let s = v.to_string();
    if s.len() > 60 {
        format!(
            "{}...",
            &s[..s.char_indices().nth(57).map_or(s.len(), |(i, _)| i)]
        )
    } else {
        s
    }
}

fn number(v: &Value, at: &str) -> R<f64> {
    match v.as_f64() {
        Some(x) if x.is_finite() && !v.is_boolean() => Ok(x),
        _ => Err(format!("{at}: expected a number, got {}", short(v))),
    }
}

fn vector<const N: usize>(v: &Value, at: &str) -> R<[f64; N]> {
    let arr = v
        .as_array()
        .filter(|a| a.len() == N)
        .ok_or_else(|| format!("{at}: expected a list of {N} numbers, got {}", short(v)))?;
    let mut out = [0.0; N];
    for (i, x) in arr.iter().enumerate() {
        out[i] = number(x, at)
            .map_err(|_| format!("{at}: expected a list of {N} numbers, got {}", short(v)))?;
    }
    Ok(out)
}

fn color(v: &Value, at: &str) -> R<Vec4> {
    let c = vector::<4>(v, at)?;
    gl_state::color(&c).map_err(|e| format!("{at}: {e}"))
}

fn boolean(v: &Value, at: &str) -> R<bool> {
    v.as_bool()
        .ok_or_else(|| format!("{at}: expected true or false, got {}", short(v)))
}

fn dvec3(a: [f64; 3]) -> DVec3 {
    DVec3::from_array(a)
}

fn material(v: &Value, at: &str) -> R<Material> {
    let m = fields(
        v,
        at,
        &["ambient", "diffuse", "specular", "emission", "shininess"],
        &[],
    )?;
    let mat = Material {
        ambient: color(&m["ambient"], &format!("{at}.ambient"))?,
        diffuse: color(&m["diffuse"], &format!("{at}.diffuse"))?,
        specular: color(&m["specular"], &format!("{at}.specular"))?,
        emission: color(&m["emission"], &format!("{at}.emission"))?,
        shininess: gl(
            gl_state::shininess(number(&m["shininess"], &format!("{at}.shininess"))?),
            &format!("{at}.shininess"),
        )?,
    };
    if mat.diffuse.w != 1.0 {
        return Err(format!(
            "{at}.diffuse: alpha must be 1 (the alpha channel is the coverage mask)"
        ));
    }
    Ok(mat)
}

fn light(v: &Value, at: &str) -> R<Light> {
    let l = fields(
        v,
        at,
        &[
            "position",
            "ambient",
            "diffuse",
            "specular",
            "spot_direction",
            "spot_exponent",
            "spot_cutoff",
            "attenuation",
        ],
        &[],
    )?;
    let f = |k: &str| format!("{at}.{k}");
    let pos = vector::<4>(&l["position"], &f("position"))?;
    let w = gl(gl_state::position_w(pos[3]), &f("position"))?;
    if w == 0.0 {
        gl(
            gl_state::direction(dvec3([pos[0], pos[1], pos[2]])),
            &f("position"),
        )?;
    }
    let sd = vector::<3>(&l["spot_direction"], &f("spot_direction"))?;
    gl(gl_state::direction(dvec3(sd)), &f("spot_direction"))?;
    let cutoff = number(&l["spot_cutoff"], &f("spot_cutoff"))?;
    let spot_cutoff = gl(gl_state::spot_cutoff(cutoff), &f("spot_cutoff"))?;
    let exponent = number(&l["spot_exponent"], &f("spot_exponent"))?;
    let spot_exponent = gl(gl_state::spot_exponent(exponent), &f("spot_exponent"))?;
    let att = vector::<3>(&l["attenuation"], &f("attenuation"))?;
    let attenuation = gl(gl_state::attenuation(att), &f("attenuation"))?;
    Ok(Light {
        position: Vec4::new(pos[0] as f32, pos[1] as f32, pos[2] as f32, w),
        ambient: color(&l["ambient"], &f("ambient"))?,
        diffuse: color(&l["diffuse"], &f("diffuse"))?,
        specular: color(&l["specular"], &f("specular"))?,
        spot_direction: dvec3(sd).as_vec3(),
        spot_exponent,
        spot_cutoff,
        attenuation,
    })
}

/// A value checked by [`gl_state`], its error prefixed with the field path `at`.
fn gl<T>(checked: Result<T, gl_state::GlRangeError>, at: &str) -> R<T> {
    checked.map_err(|e| format!("{at}: {e}"))
}

fn choice<'a>(v: &Value, at: &str, choices: &[&'a str]) -> R<&'a str> {
    let s = v.as_str().unwrap_or("");
    choices
        .iter()
        .find(|c| **c == s)
        .copied()
        .ok_or_else(|| format!("{at}: expected one of {choices:?}, got {}", short(v)))
}

/// Parses and validates a case. `file` names it in errors.
pub fn parse_case(text: &str, file: &str) -> Result<Case, CaseError> {
    let err = |message: String| CaseError {
        file: file.to_string(),
        message,
    };
    let value: Value = serde_json::from_str(text).map_err(|e| {
        err(format!(
            "line {} column {}: invalid JSON: {}",
            e.line(),
            e.column(),
            e
        ))
    })?;
    validate(&value).map_err(err)
}

fn validate(c: &Value) -> R<Case> {
    let top = fields(
        c,
        "case",
        &[
            "name",
            "size",
            "clear_color",
            "mesh",
            "projection",
            "view",
            "model",
            "shading",
            "normalize",
            "cull",
            "light_model",
            "material",
            "lights",
        ],
        &["back_material", "color_material"],
    )?;
    let name = top["name"].as_str().unwrap_or("");
    if name.is_empty()
        || !name
            .chars()
            .all(|ch| ch.is_ascii_alphanumeric() || "_-.".contains(ch))
    {
        return Err(format!(
            "case.name: expected a non-empty string of letters, digits, '_', '-', '.', got {}",
            short(&top["name"])
        ));
    }
    let size = top["size"]
        .as_array()
        .filter(|a| a.len() == 2)
        .and_then(|a| {
            let w = a[0].as_u64()?;
            let h = a[1].as_u64()?;
            ((1..=CASE_MAX_SIDE as u64).contains(&w) && (1..=CASE_MAX_SIDE as u64).contains(&h))
                .then_some((w as u32, h as u32))
        })
        .ok_or_else(|| {
            format!(
                "case.size: expected [W, H] with integers in 1..{CASE_MAX_SIDE}, got {}",
                short(&top["size"])
            )
        })?;
    let clear_color = color(&top["clear_color"], "case.clear_color")?;
    if clear_color.w != 0.0 {
        return Err(
            "case.clear_color: alpha must be 0 (the alpha channel is the coverage mask)".into(),
        );
    }
    let mesh = match &top["mesh"] {
        Value::String(p) => {
            if p.is_empty() || p.starts_with('/') || p.starts_with('\\') || p.contains(':') {
                return Err(format!(
                    "case.mesh: must be a relative path (relative to the suite root), got {p:?}"
                ));
            }
            CaseMesh::File(p.clone())
        }
        v @ Value::Object(_) => {
            let m = fields(v, "case.mesh", &["generate"], &[])?;
            CaseMesh::Generate(
                Generator::from_json(&m["generate"], "case.mesh.generate")
                    .map_err(|e| e.to_string())?,
            )
        }
        v => {
            return Err(format!(
                "case.mesh: expected a path string or {{\"generate\": {{...}}}}, got {}",
                short(v)
            ))
        }
    };

    let projection = {
        let p = top["projection"].as_object().filter(|p| p.len() == 1);
        match p.and_then(|p| p.iter().next()) {
            Some((k, v)) if k == "perspective" => {
                let at = "case.projection.perspective";
                let q = fields(v, at, &["fovy_deg", "near", "far"], &[])?;
                let fovy = gl(
                    gl_state::fovy(number(&q["fovy_deg"], &format!("{at}.fovy_deg"))?),
                    &format!("{at}.fovy_deg"),
                )?;
                let near = gl(
                    gl_state::perspective_near(number(&q["near"], &format!("{at}.near"))?),
                    &format!("{at}.near"),
                )?;
                let far = gl(
                    gl_state::perspective_far(near, number(&q["far"], &format!("{at}.far"))?),
                    &format!("{at}.far"),
                )?;
                Projection::Perspective {
                    fovy_deg: fovy,
                    near,
                    far,
                }
            }
            Some((k, v)) if k == "ortho" => {
                let o = gl(
                    gl_state::ortho(vector::<6>(v, "case.projection.ortho")?),
                    "case.projection.ortho",
                )?;
                Projection::Ortho {
                    left: o[0],
                    right: o[1],
                    bottom: o[2],
                    top: o[3],
                    near: o[4],
                    far: o[5],
                }
            }
            _ => {
                return Err(format!(
                    "case.projection: expected exactly one of {{\"perspective\": {{...}}}} or {{\"ortho\": [l, r, b, t, n, f]}}, got {}",
                    short(&top["projection"])
                ))
            }
        }
    };

    let v = fields(&top["view"], "case.view", &["eye", "center", "up"], &[])?;
    let eye = dvec3(vector::<3>(&v["eye"], "case.view.eye")?);
    let center = dvec3(vector::<3>(&v["center"], "case.view.center")?);
    let up = dvec3(vector::<3>(&v["up"], "case.view.up")?);
    gl(gl_state::look_at(eye, center, up), "case.view")?;

    let model_list = top["model"].as_array().ok_or_else(|| {
        format!(
            "case.model: expected a list of transforms, got {}",
            short(&top["model"])
        )
    })?;
    let mut transforms = Vec::with_capacity(model_list.len().min(1024));
    for (i, t) in model_list.iter().enumerate() {
        let at = format!("case.model[{i}]");
        let entry = t.as_object().filter(|o| o.len() == 1);
        let (k, val) = entry.and_then(|o| o.iter().next()).ok_or_else(|| {
            format!("{at}: expected exactly one of {{\"rotate\": [deg, x, y, z]}}, {{\"scale\": [x, y, z]}}, {{\"translate\": [x, y, z]}}, got {}", short(t))
        })?;
        let tr = match k.as_str() {
            "rotate" => {
                let r = vector::<4>(val, &format!("{at}.rotate"))?;
                if r[1..] == [0.0; 3] {
                    return Err(format!("{at}.rotate: the axis must not be zero"));
                }
                Transform::Rotate {
                    angle_deg: r[0],
                    axis: DVec3::new(r[1], r[2], r[3]),
                }
            }
            "scale" => {
                let s = vector::<3>(val, &format!("{at}.scale"))?;
                if s.contains(&0.0) {
                    return Err(format!("{at}.scale: factors must be non-zero"));
                }
                Transform::Scale(dvec3(s))
            }
            "translate" => Transform::Translate(dvec3(vector::<3>(val, &format!("{at}.translate"))?)),
            _ => {
                return Err(format!("{at}: expected exactly one of {{\"rotate\": [deg, x, y, z]}}, {{\"scale\": [x, y, z]}}, {{\"translate\": [x, y, z]}}, got {}", short(t)))
            }
        };
        transforms.push(tr);
    }

    let shading = match choice(
        &top["shading"],
        "case.shading",
        &["flat", "gouraud", "phong"],
    )? {
        // GL_FLAT: the provoking vertex's color
        "flat" => Shading::FlatProvoking,
        "gouraud" => Shading::Gouraud,
        _ => Shading::Phong,
    };
    let normalize = boolean(&top["normalize"], "case.normalize")?;
    let color_material = match top.get("color_material") {
        Some(v) => boolean(v, "case.color_material")?,
        None => false,
    };
    let cull = match choice(&top["cull"], "case.cull", &["none", "back", "front"])? {
        "none" => Cull::None,
        "back" => Cull::Back,
        _ => Cull::Front,
    };
    let lm = fields(
        &top["light_model"],
        "case.light_model",
        &["ambient", "local_viewer", "two_side", "separate_specular"],
        &[],
    )?;
    let light_model = LightModel {
        ambient: color(&lm["ambient"], "case.light_model.ambient")?,
        local_viewer: boolean(&lm["local_viewer"], "case.light_model.local_viewer")?,
        two_side: boolean(&lm["two_side"], "case.light_model.two_side")?,
        separate_specular: boolean(
            &lm["separate_specular"],
            "case.light_model.separate_specular",
        )?,
    };
    let front = material(&top["material"], "case.material")?;
    let back = match top.get("back_material") {
        Some(b) => material(b, "case.back_material")?,
        None => front,
    };
    let lights_json = top["lights"].as_array().ok_or_else(|| {
        format!(
            "case.lights: expected a list of lights, got {}",
            short(&top["lights"])
        )
    })?;
    gl(gl_state::light_count(lights_json.len()), "case.lights")?;
    let lights = lights_json
        .iter()
        .enumerate()
        .map(|(i, l)| light(l, &format!("case.lights[{i}]")))
        .collect::<R<Vec<_>>>()?;

    Ok(Case {
        name: name.to_string(),
        mesh,
        scene: Scene {
            width: size.0,
            height: size.1,
            clear_color,
            camera: Camera {
                eye,
                center,
                up,
                projection,
            },
            light_model,
            lights,
            specular: Specular::BlinnPhong,
            objects: Vec::new(),
            environment: None,
        },
        shading,
        normalize,
        cull,
        model: crate::scene::model_matrix(&transforms),
        material: front,
        back_material: back,
        color_material,
    })
}

/// Reads a case's mesh: the OBJ loader in its strict mode
/// ([`crate::io::obj::parse_strict`]: `v x y z [r g b]`, `vn x y z`,
/// `f a//na b//nb c//nc`, comments; nothing it would have to warn about). Errors
/// name the file and line.
pub fn parse_case_obj(text: &str, file: &str) -> Result<Mesh, CaseError> {
    crate::io::obj::parse_strict(text.as_bytes(), file).map_err(|e| {
        let (file, message) = match e {
            crate::io::LoadError::Syntax {
                file,
                line,
                message,
            } => (format!("{file}:{line}"), message),
            crate::io::LoadError::Invalid { file, message } => (file, message),
            other => (file.to_string(), other.to_string()),
        };
        CaseError { file, message }
    })
}

/// Builds the case's mesh: `read` returns the text of a file named relative to the
/// suite root (the caller decides where that is and does the I/O).
pub fn load_case_mesh(
    case: &Case,
    read: impl FnOnce(&str) -> Result<String, CaseError>,
) -> Result<Mesh, CaseError> {
    let (mesh, file) = match &case.mesh {
        CaseMesh::File(rel) => {
            let text = read(rel)?;
            (parse_case_obj(&text, rel)?, rel.clone())
        }
        CaseMesh::Generate(g) => (
            generate::generate(g).map_err(|e| CaseError {
                file: case.name.clone(),
                message: e.to_string(),
            })?,
            case.name.clone(),
        ),
    };
    if case.color_material && !mesh.has_colors() {
        return Err(CaseError {
            file,
            message:
                "the case has color_material, but its mesh has no vertex colors (v x y z r g b)"
                    .into(),
        });
    }
    Ok(mesh)
}

/// The dimensions of a case's image, for callers that only need them.
pub fn case_size(case: &Case) -> (u32, u32) {
    (case.scene.width, case.scene.height)
}

/// Reads a case file and its mesh from disk. A mesh path is relative to the suite
/// root, the parent of the directory that holds the case file.
pub fn load_case_file(path: &std::path::Path) -> Result<(Case, Mesh), CaseError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| CaseError {
        file: file.clone(),
        message: format!("cannot read: {e}"),
    })?;
    let case = parse_case(&text, &file)?;
    let root = std::fs::canonicalize(path)
        .ok()
        .and_then(|p| p.parent()?.parent().map(|p| p.to_path_buf()))
        .unwrap_or_else(|| std::path::PathBuf::from(".."));
    let mesh = load_case_mesh(&case, |rel| {
        let p = root.join(rel);
        // name the missing file, where its path was written and what it is relative to
        std::fs::read_to_string(&p).map_err(|e| CaseError {
            file: file.clone(),
            message: format!(
                "case.mesh: cannot read mesh {} ('{rel}' relative to the suite root {}, the parent of the case's directory): {e}",
                p.display(),
                root.display()
            ),
        })
    })?;
    Ok((case, mesh))
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    const GOOD: &str = r#"{
  "name": "t", "size": [16, 8], "clear_color": [0, 0, 0, 0],
  "mesh": "meshes/x.obj",
  "projection": {"perspective": {"fovy_deg": 40, "near": 0.5, "far": 20}},
  "view": {"eye": [0, 0, 4], "center": [0, 0, 0], "up": [0, 1, 0]},
  "model": [{"rotate": [30, 1, 0, 0]}],
  "shading": "gouraud", "normalize": true, "cull": "none",
  "light_model": {"ambient": [0.2, 0.2, 0.2, 1], "local_viewer": false, "two_side": false, "separate_specular": false},
  "material": {"ambient": [0.2, 0.2, 0.2, 1], "diffuse": [0.8, 0.1, 0.1, 1], "specular": [1, 1, 1, 1], "emission": [0, 0, 0, 1], "shininess": 32},
  "lights": [{"position": [1, 1, 1, 0], "ambient": [0, 0, 0, 1], "diffuse": [1, 1, 1, 1], "specular": [1, 1, 1, 1], "spot_direction": [0, 0, -1], "spot_exponent": 0, "spot_cutoff": 180, "attenuation": [1, 0, 0]}]
}"#;

    fn with(from: &str, to: &str) -> String {
        assert!(GOOD.contains(from), "{from}");
        GOOD.replacen(from, to, 1)
    }

    fn error_of(text: &str) -> String {
        parse_case(text, "c.json").unwrap_err().to_string()
    }

    #[test]
    fn a_valid_case_parses() {
        let c = parse_case(GOOD, "c.json").unwrap();
        assert_eq!(c.name, "t");
        assert_eq!((c.scene.width, c.scene.height), (16, 8));
        assert_eq!(c.mesh, CaseMesh::File("meshes/x.obj".into()));
        assert_eq!(c.scene.lights.len(), 1);
        assert_eq!(c.shading, Shading::Gouraud);
    }

    #[test]
    fn errors_name_the_field() {
        assert_eq!(
            error_of(&with("\"spot_cutoff\": 180", "\"spot_cutoff\": 120")),
            "c.json: case.lights[0].spot_cutoff: must be in [0, 90] or exactly 180, got 120"
        );
        assert!(error_of(&with("\"shininess\": 32", "\"shininess\": 129"))
            .contains("case.material.shininess: must be in [0, 128]"));
        assert!(error_of(&with(
            "\"cull\": \"none\",",
            "\"cull\": \"none\", \"extra\": 1,"
        ))
        .contains("case: unknown field 'extra'"));
        assert!(
            error_of(&with("\"normalize\": true,", "")).contains("case: missing field 'normalize'")
        );
        assert!(error_of(&with("[16, 8]", "[0, 8]")).contains("case.size"));
        assert!(error_of(&with("[1, 0, 0]}]", "[0, 0, 0]}]")).contains("attenuation"));
        assert!(error_of(&with("\"up\": [0, 1, 0]", "\"up\": [0, 0, 1]")).contains("parallel"));
        assert!(error_of(&with("\"meshes/x.obj\"", "\"/abs.obj\"")).contains("relative"));
    }

    #[test]
    fn json_syntax_errors_give_line_and_column() {
        let e = error_of("{\n \"name\": }");
        assert!(e.starts_with("c.json: line 2 column"), "{e}");
    }

    /// serde_json's default parser read this double an ulp off (the playground's
    /// state did not survive a JSON round trip); cases and states are parsed to the
    /// nearest double, as Python and JavaScript parse them.
    #[test]
    fn json_numbers_parse_to_the_nearest_double() {
        let x: f64 = serde_json::from_str("0.22648000717163086").unwrap();
        assert_eq!(x, 0.22648000717163086);
        assert_eq!(x, f64::from(0.22648f32));
    }

    #[test]
    fn case_obj_reads_the_strict_subset() {
        let m = parse_case_obj(
            "# c\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//1\n",
            "m.obj",
        )
        .unwrap();
        assert_eq!(m.triangles, vec![[0, 1, 2]]);
        assert_eq!(m.normals, vec![Vec3::Z; 3]);
    }

    #[test]
    fn color_material_is_optional_false_by_default_and_reaches_the_scene() {
        assert!(!parse_case(GOOD, "c.json").unwrap().color_material);
        let on = with(
            "\"cull\": \"none\",",
            "\"cull\": \"none\", \"color_material\": true,",
        );
        let c = parse_case(&on, "c.json").unwrap();
        assert!(c.color_material);
        let mesh = parse_case_obj(COLORED_TRIANGLE, "m.obj").unwrap();
        assert!(c.scene(Arc::new(mesh)).objects[0].color_material);
        let bad = with(
            "\"cull\": \"none\",",
            "\"cull\": \"none\", \"color_material\": 1,",
        );
        assert!(
            error_of(&bad).contains("case.color_material"),
            "{}",
            error_of(&bad)
        );
        // color_material needs a mesh with colors
        let e = load_case_mesh(&c, |_| {
            Ok("v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//1\n".into())
        })
        .unwrap_err();
        assert!(e.to_string().contains("no vertex colors"), "{e}");
        assert!(load_case_mesh(&c, |_| Ok(COLORED_TRIANGLE.into())).is_ok());
    }

    const COLORED_TRIANGLE: &str =
        "v 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 0 1 0 0 0 0.5\nvn 0 0 1\nvn 0 1 0\nf 1//1 2//1 3//1\nf 3//2 2//2 1//2\n";

    #[test]
    fn case_obj_colors_follow_their_positions() {
        let m = parse_case_obj(COLORED_TRIANGLE, "m.obj").unwrap();
        // 6 vertices: each position with two normals, each with its position's color
        assert_eq!(m.positions.len(), 6);
        assert_eq!(m.colors.len(), 6);
        for (p, c) in m.positions.iter().zip(&m.colors) {
            let want = match (p.x, p.y) {
                (0.0, 0.0) => glam::Vec4::new(1.0, 0.0, 0.0, 1.0),
                (1.0, _) => glam::Vec4::new(0.0, 1.0, 0.0, 1.0),
                _ => glam::Vec4::new(0.0, 0.0, 0.5, 1.0),
            };
            assert_eq!(*c, want, "{p}");
        }
        let e = parse_case_obj("v 0 0 0 1 0 0\nv 1 0 0\n", "m.obj").unwrap_err();
        assert_eq!(
            e.to_string(),
            "m.obj:2: strict OBJ: either every 'v' has a color (x y z r g b) or none"
        );
        let e = parse_case_obj("v 0 0 0 1 2 0\n", "m.obj").unwrap_err();
        assert!(e.to_string().contains("in [0, 1]"), "{e}");
        let e = parse_case_obj("v 0 0 0 1 0\n", "m.obj").unwrap_err();
        assert!(e.to_string().contains("or 6 (x y z r g b)"), "{e}");
    }

    #[test]
    fn case_obj_errors_name_the_line() {
        let e = parse_case_obj("v 0 0 0\nv 1 x 0\n", "m.obj").unwrap_err();
        assert_eq!(
            e.to_string(),
            "m.obj:2: expected a number in 'v', found 'x'"
        );
        let e = parse_case_obj("v 0 0 0\nv 1 inf 0\n", "m.obj").unwrap_err();
        assert_eq!(e.to_string(), "m.obj:2: strict OBJ: numbers must be finite");
        let e = parse_case_obj("v 0 0 0\nvn 0 0 1\nf 1//1 2//1 0//1\n", "m.obj").unwrap_err();
        assert!(e.to_string().starts_with("m.obj:3:"), "{e}");
        let e = parse_case_obj("v 0 0 0\nvn 0 0 1\nf 1//1 2//1 3//1\n", "m.obj").unwrap_err();
        assert!(e.to_string().contains("refers to vertex 2"), "{e}");
        let e = parse_case_obj("vt 0 0\n", "m.obj").unwrap_err();
        assert!(e.to_string().contains("unsupported statement 'vt'"));
        // what a lenient read would warn about or repair is an error
        for bad in [
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//1 1//1\n",
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1 2 3\n",
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf -3//1 -2//1 -1//1\n",
            "v 0 0 0 1\nv 1 0 0 1\nv 0 1 0 1\nvn 0 0 1\nf 1//1 2//1 3//1\n",
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\ng a\nf 1//1 2//1 3//1\n",
            "v 0 0 0 \\\n\nvn 0 0 1\n",
            "# nothing\n",
        ] {
            assert!(parse_case_obj(bad, "m.obj").is_err(), "{bad:?}");
        }
    }
}

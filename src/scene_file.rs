//! The scene file format (TOML): parsing, validation, and resolution into a [`Scene`].
//!
//! [`parse`] reads a scene file into a validated [`SceneDesc`] without touching the
//! file system; [`SceneDesc::resolve`] then builds the [`Scene`], asking the caller to
//! load each object's mesh (so this module knows neither OBJ nor glTF nor the
//! procedural generators). The format itself, every field with its type, default and
//! range, is documented in `docs/scene-format.md`; the short version:
//!
//! ```toml
//! [image]                         # size = [w, h], background = color
//! [camera]                        # eye, center, up, fovy | ortho, near, far
//! [light_model]                   # ambient, local_viewer, two_side, separate_specular, specular
//! [materials.NAME]                # preset, ambient, diffuse, specular, emission, shininess
//! [[lights]]                      # type, direction | position, colors, spot_*, attenuation
//! [[objects]]                     # mesh | generate, material, back_material, shading, cull,
//!                                 # normalize, color_material, transform; beyond
//!                                 # OpenGL: reflectivity,
//!                                 # ior, fresnel, tint, anisotropy
//! [environment]                   # beyond OpenGL: type, background, sky_*, ground*, square, image
//! ```
//!
//! Omitted fields take OpenGL's defaults where OpenGL has one. Validation is strict:
//! an unknown key, a value of the wrong type or out of range is a [`SceneFileError`]
//! whose `Display` names the file, the line and column, and the field path:
//!
//! ```text
//! scene.toml:14:15: lights[1].spot_cutoff: must be in [0, 90] or exactly 180, got 120
//! ```
//!
//! # The camera
//!
//! `[camera]` is optional. When it is omitted, [`SceneDesc::camera`] is `None`
//! ([`SceneDesc::camera_given`] is false) and [`SceneDesc::resolve`] frames the
//! bounding sphere of the resolved objects with [`frame_bounding_sphere`]; a front end
//! with its own framing checks [`SceneDesc::camera_given`] and replaces
//! `Scene::camera`.

use crate::environment::{EnvMap, Environment};
use crate::gl_state::{self, LightKind};
use crate::image::Image;
use crate::lighting::{Light, LightModel, Material, Rgba, Specular};
use crate::materials;
use crate::mesh::Mesh;
use crate::scene::{
    model_matrix, Anisotropy, Camera, Cull, FresnelMode, Object, Projection, Scene, Shading,
    SurfaceOptics, TangentSource, Transform, MAX_IMAGE_SIDE,
};
use glam::{DVec3, Vec4};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The image size when the file has no `image.size` and the caller sets none.
pub const DEFAULT_SIZE: (u32, u32) = (800, 600);

/// The vertical field of view, in degrees, of a perspective camera that gives no
/// `fovy` (GLU has no default; this is polyshade's).
pub const DEFAULT_FOVY: f64 = 45.0;

/// A position in the scene file, both 1-based; the column counts characters.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct Location {
    pub line: usize,
    pub column: usize,
}

/// Why a scene file was rejected. `Display` is `file:line:column: message` for TOML
/// syntax errors and `file:line:column: field.path: message` for invalid contents.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum SceneFileError {
    /// The text is not valid TOML.
    #[error("{file}:{line}:{column}: {message}")]
    Syntax {
        file: String,
        line: usize,
        column: usize,
        message: String,
    },
    /// Valid TOML that is not a valid scene.
    #[error("{file}:{line}:{column}: {path}: {message}")]
    Invalid {
        file: String,
        line: usize,
        column: usize,
        /// The field, as `lights[1].spot_cutoff` (indices 0-based).
        path: String,
        message: String,
    },
}

impl SceneFileError {
    /// The 1-based line the error refers to.
    pub fn line(&self) -> usize {
        match self {
            SceneFileError::Syntax { line, .. } | SceneFileError::Invalid { line, .. } => *line,
        }
    }

    /// The 1-based column (in characters) the error refers to.
    pub fn column(&self) -> usize {
        match self {
            SceneFileError::Syntax { column, .. } | SceneFileError::Invalid { column, .. } => {
                *column
            }
        }
    }

    /// The field path, for an invalid scene (not for a syntax error).
    pub fn path(&self) -> Option<&str> {
        match self {
            SceneFileError::Syntax { .. } => None,
            SceneFileError::Invalid { path, .. } => Some(path),
        }
    }

    /// The message without the position and path.
    pub fn message(&self) -> &str {
        match self {
            SceneFileError::Syntax { message, .. } | SceneFileError::Invalid { message, .. } => {
                message
            }
        }
    }
}

/// Where an object's mesh comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum MeshSource {
    /// `mesh = "path"`: the path as written, relative to the scene file's directory
    /// unless absolute (see [`MeshSource::path_from`]).
    File(PathBuf),
    /// `generate = { ... }`: the TOML value converted to JSON, e.g.
    /// `{"uv_sphere": {"slices": 32, "stacks": 16}}`, for the generator module to parse.
    Generate(serde_json::Value),
}

impl MeshSource {
    /// For a file source, its path resolved against the directory of `scene_file`
    /// (an absolute path is kept); `None` for a generated mesh.
    pub fn path_from(&self, scene_file: &Path) -> Option<PathBuf> {
        match self {
            MeshSource::File(p) if p.is_absolute() => Some(p.clone()),
            MeshSource::File(p) => Some(
                scene_file
                    .parent()
                    .map(|d| d.join(p))
                    .unwrap_or_else(|| p.clone()),
            ),
            MeshSource::Generate(_) => None,
        }
    }
}

/// One `[[objects]]` entry, validated.
#[derive(Clone, Debug, PartialEq)]
pub struct ObjectDesc {
    pub source: MeshSource,
    /// Where `mesh` or `generate` is written, for the loader's error messages.
    pub source_at: Location,
    /// The explicit front material, if the object names or defines one.
    pub material: Option<Material>,
    /// The explicit back material (two-sided lighting); `None`: same as the front.
    pub back_material: Option<Material>,
    pub shading: Shading,
    pub cull: Cull,
    /// GL_NORMALIZE; OpenGL's default is off.
    pub normalize: bool,
    /// In GL call order: the model matrix is `T0 * T1 * ...`, so the last one acts on
    /// the vertices first.
    pub transforms: Vec<Transform>,
    /// `reflectivity`, `ior`, `fresnel`, `tint`, `anisotropy` (beyond OpenGL); `None`
    /// when the object gives none of them.
    pub optics: Option<SurfaceOptics>,
    /// `color_material`: the mesh's vertex colors (if it has any) drive the
    /// ambient and diffuse colors, GL_COLOR_MATERIAL with GL_FRONT_AND_BACK,
    /// GL_AMBIENT_AND_DIFFUSE. Default true.
    pub color_material: bool,
}

/// The `[environment]` table, validated.
#[derive(Clone, Debug, PartialEq)]
pub enum EnvironmentDesc {
    /// A gradient or a checker: complete.
    Procedural(Environment),
    /// `type = "image"`: an equirectangular PNG for the caller to load
    /// ([`EnvironmentDesc::image_path`], [`EnvironmentDesc::with_image`]).
    Image {
        /// As written: relative to the scene file's directory unless absolute.
        path: PathBuf,
        /// Where `image` is written, for the loader's error messages.
        at: Location,
        background: bool,
    },
}

impl EnvironmentDesc {
    /// The environment, unless it is an image still to be loaded.
    pub fn procedural(&self) -> Option<Environment> {
        match self {
            EnvironmentDesc::Procedural(e) => Some(e.clone()),
            EnvironmentDesc::Image { .. } => None,
        }
    }

    /// For an image environment, its path resolved against the directory of
    /// `scene_file` (an absolute path is kept).
    pub fn image_path(&self, scene_file: &Path) -> Option<PathBuf> {
        match self {
            EnvironmentDesc::Image { path, .. } => {
                MeshSource::File(path.clone()).path_from(scene_file)
            }
            EnvironmentDesc::Procedural(_) => None,
        }
    }

    /// The environment with `image` as its map (for an image environment; a
    /// procedural one is returned as it is).
    pub fn with_image(&self, image: Image) -> Environment {
        match self {
            EnvironmentDesc::Procedural(e) => e.clone(),
            EnvironmentDesc::Image { background, .. } => Environment {
                map: EnvMap::Equirect(Arc::new(image)),
                background: *background,
            },
        }
    }
}

/// A parsed and validated scene file; [`SceneDesc::resolve`] turns it into a [`Scene`].
#[derive(Clone, Debug, PartialEq)]
pub struct SceneDesc {
    /// The file name given to [`parse`], used in messages.
    pub file_name: String,
    /// `image.size`, or `None` when the file gives none (see [`SceneDesc::set_size`]).
    pub size: Option<(u32, u32)>,
    /// `image.background`, glClearColor; default (0, 0, 0, 0).
    pub background: Rgba,
    /// `[camera]`, or `None` when the file has no camera table.
    pub camera: Option<Camera>,
    pub light_model: LightModel,
    pub specular: Specular,
    /// The `[materials]` table, by name.
    pub materials: BTreeMap<String, Material>,
    pub lights: Vec<Light>,
    pub objects: Vec<ObjectDesc>,
    /// `[environment]` (beyond OpenGL). [`SceneDesc::resolve`] puts a procedural one
    /// into the scene; an image one the caller loads (see [`EnvironmentDesc::Image`]).
    pub environment: Option<EnvironmentDesc>,
}

impl SceneDesc {
    /// The image size the file asks for, if any.
    pub fn size(&self) -> Option<(u32, u32)> {
        self.size
    }

    /// Overrides the image size (a command line option, say). Each side must be in
    /// `1..=MAX_IMAGE_SIDE`; returns false and changes nothing otherwise.
    pub fn set_size(&mut self, width: u32, height: u32) -> bool {
        let ok = (1..=MAX_IMAGE_SIDE).contains(&width) && (1..=MAX_IMAGE_SIDE).contains(&height);
        if ok {
            self.size = Some((width, height));
        }
        ok
    }

    /// The camera the file defines, if it has a `[camera]` table.
    pub fn camera(&self) -> Option<&Camera> {
        self.camera.as_ref()
    }

    /// True when the file has a `[camera]` table; otherwise [`SceneDesc::resolve`]
    /// frames the scene with [`frame_bounding_sphere`].
    pub fn camera_given(&self) -> bool {
        self.camera.is_some()
    }

    /// `file:line:column: objects[i].mesh` (or `.generate`), to prefix a loader's
    /// error about object `index`.
    pub fn source_context(&self, index: usize) -> String {
        let o = &self.objects[index];
        let field = match o.source {
            MeshSource::File(_) => "mesh",
            MeshSource::Generate(_) => "generate",
        };
        format!(
            "{}:{}:{}: objects[{index}].{field}",
            self.file_name, o.source_at.line, o.source_at.column
        )
    }

    /// `file:line:column: environment.image`, to prefix the image loader's errors.
    pub fn environment_context(&self) -> String {
        let at = match &self.environment {
            Some(EnvironmentDesc::Image { at, .. }) => *at,
            _ => Location::default(),
        };
        format!(
            "{}:{}:{}: environment.image",
            self.file_name, at.line, at.column
        )
    }

    /// Builds the scene. `load(source, object_index)` returns the parts of one
    /// object's mesh, each with the material its file gives it (MTL, glTF), if any.
    ///
    /// Every part becomes one [`Object`] with the object's transform, shading, culling
    /// and normalization. Its front material is the object's explicit `material` when
    /// there is one, else the part's material, else OpenGL's default material; its back
    /// material is the explicit `back_material`, else the front material.
    ///
    /// The size is [`SceneDesc::size`] or [`DEFAULT_SIZE`]. Without a `[camera]` the
    /// camera frames the objects' bounding sphere ([`frame_bounding_sphere`]).
    pub fn resolve<E>(
        &self,
        mut load: impl FnMut(&MeshSource, usize) -> Result<Vec<(Arc<Mesh>, Option<Material>)>, E>,
    ) -> Result<Scene, E> {
        let (width, height) = self.size.unwrap_or(DEFAULT_SIZE);
        let mut objects = Vec::new();
        for (index, o) in self.objects.iter().enumerate() {
            let model = model_matrix(&o.transforms);
            for (mesh, part_material) in load(&o.source, index)? {
                let material = o.material.or(part_material).unwrap_or_default();
                objects.push(Object {
                    mesh,
                    model,
                    material,
                    back_material: o.back_material.unwrap_or(material),
                    shading: o.shading,
                    normalize: o.normalize,
                    cull: o.cull,
                    optics: o.optics,
                    color_material: o.color_material,
                });
            }
        }
        let camera = self.camera.unwrap_or_else(|| {
            let (center, radius) =
                crate::autoframe::bounding_sphere(&objects).unwrap_or((DVec3::ZERO, 1.0));
            frame_bounding_sphere(center, radius, width as f64 / height as f64)
        });
        Ok(Scene {
            width,
            height,
            clear_color: self.background,
            camera,
            light_model: self.light_model,
            lights: self.lights.clone(),
            specular: self.specular,
            objects,
            environment: self.environment.as_ref().and_then(|e| e.procedural()),
        })
    }
}

/// A camera that sees the whole sphere: on the +z side of `center` looking down -z
/// (OpenGL's default view direction), up +y, a perspective of [`DEFAULT_FOVY`] degrees
/// (narrowed to fit horizontally when `aspect < 1`), near and far just enclosing the
/// sphere. A radius that is zero or not finite is taken as 1.
pub fn frame_bounding_sphere(center: DVec3, radius: f64, aspect: f64) -> Camera {
    let radius = if radius > 0.0 && radius.is_finite() {
        radius
    } else {
        1.0
    };
    let half_v = (DEFAULT_FOVY / 2.0).to_radians();
    let half_h = (aspect.max(1e-6) * half_v.tan()).atan();
    let half = half_v.min(half_h);
    let distance = radius / half.sin();
    let near = ((distance - radius) * 0.99).max(distance * 1e-4);
    let far = distance + radius * 1.01;
    Camera {
        eye: center + DVec3::new(0.0, 0.0, distance),
        center,
        up: DVec3::Y,
        projection: Projection::Perspective {
            fovy_deg: DEFAULT_FOVY,
            near,
            far,
        },
    }
}

/// Parses and validates a scene file. `file_name` is only used in error messages.
pub fn parse(text: &str, file_name: &str) -> Result<SceneDesc, SceneFileError> {
    let cx = Cx {
        text,
        file: file_name,
    };
    let root: tree::Node = toml::from_str(text).map_err(|e| {
        let (line, column) = cx.line_column(e.span().map_or(0, |s| s.start));
        SceneFileError::Syntax {
            file: file_name.to_string(),
            line,
            column,
            message: e.message().trim().replace('\n', ", "),
        }
    })?;
    let root = Field {
        node: &root,
        path: String::new(),
        pos: 0,
    };
    let top = cx.table(
        &root,
        &[
            "image",
            "camera",
            "light_model",
            "materials",
            "lights",
            "objects",
            "environment",
        ],
    )?;

    let mut desc = SceneDesc {
        file_name: file_name.to_string(),
        size: None,
        background: Vec4::ZERO,
        camera: None,
        light_model: LightModel::default(),
        specular: Specular::default(),
        materials: BTreeMap::new(),
        lights: Vec::new(),
        objects: Vec::new(),
        environment: None,
    };

    if let Some(image) = top.get("image") {
        let image = cx.table(&image, &["size", "background"])?;
        if let Some(size) = image.get("size") {
            let items = cx.array(&size, Some(2))?;
            let mut wh = [0u32; 2];
            for (k, item) in items.iter().enumerate() {
                let v = cx.int(item)?;
                let name = ["width", "height"][k];
                if !(1..=MAX_IMAGE_SIDE as i64).contains(&v) {
                    return Err(cx.err(
                        item,
                        format!("{name} must be in 1..={MAX_IMAGE_SIDE}, got {v}"),
                    ));
                }
                wh[k] = v as u32;
            }
            desc.size = Some((wh[0], wh[1]));
        }
        if let Some(bg) = image.get("background") {
            desc.background = cx.color(&bg)?;
        }
    }

    if let Some(camera) = top.get("camera") {
        desc.camera = Some(cx.camera(&camera)?);
    }

    if let Some(lm) = top.get("light_model") {
        let lm = cx.table(
            &lm,
            &[
                "ambient",
                "local_viewer",
                "two_side",
                "separate_specular",
                "specular",
            ],
        )?;
        if let Some(f) = lm.get("ambient") {
            desc.light_model.ambient = cx.color(&f)?;
        }
        if let Some(f) = lm.get("local_viewer") {
            desc.light_model.local_viewer = cx.boolean(&f)?;
        }
        if let Some(f) = lm.get("two_side") {
            desc.light_model.two_side = cx.boolean(&f)?;
        }
        if let Some(f) = lm.get("separate_specular") {
            desc.light_model.separate_specular = cx.boolean(&f)?;
        }
        if let Some(f) = lm.get("specular") {
            desc.specular = cx.choice(
                &f,
                &[("blinn", Specular::BlinnPhong), ("phong", Specular::Phong)],
            )?;
        }
    }

    if let Some(mats) = top.get("materials") {
        let mats = cx.table(&mats, &[])?;
        for (name, f) in mats.all() {
            let m = cx.material_table(&f)?;
            desc.materials.insert(name.to_string(), m);
        }
    }

    if let Some(lights) = top.get("lights") {
        let items = cx.array_of_tables(&lights)?;
        gl_state::light_count(items.len()).map_err(|e| cx.err(&lights, e.to_string()))?;
        for (i, item) in items.iter().enumerate() {
            desc.lights.push(cx.light(item, i)?);
        }
    }

    if let Some(objects) = top.get("objects") {
        for item in cx.array_of_tables(&objects)? {
            let o = cx.object(&item, &desc.materials)?;
            desc.objects.push(o);
        }
    }

    if let Some(env) = top.get("environment") {
        desc.environment = Some(cx.environment(&env)?);
    }
    Ok(desc)
}

/// The parsing context: the text (for positions) and the file name.
struct Cx<'t> {
    text: &'t str,
    file: &'t str,
}

/// A value with its field path and byte position.
#[derive(Clone)]
struct Field<'a> {
    node: &'a tree::Node,
    path: String,
    pos: usize,
}

impl<'a> Field<'a> {
    fn child(&self, node: &'a tree::Node, path: String) -> Field<'a> {
        Field {
            node,
            pos: node.pos().unwrap_or(self.pos),
            path,
        }
    }

    fn key_path(&self, key: &str) -> String {
        if self.path.is_empty() {
            key.to_string()
        } else {
            format!("{}.{key}", self.path)
        }
    }
}

/// A validated table: only known keys.
struct Table<'a> {
    field: Field<'a>,
    entries: &'a [(String, tree::Node)],
}

impl<'a> Table<'a> {
    fn get(&self, key: &str) -> Option<Field<'a>> {
        self.entries
            .iter()
            .find(|(k, _)| k == key)
            .map(|(k, n)| self.field.child(n, self.field.key_path(k)))
    }

    fn all(&self) -> impl Iterator<Item = (&'a str, Field<'a>)> + '_ {
        self.entries
            .iter()
            .map(|(k, n)| (k.as_str(), self.field.child(n, self.field.key_path(k))))
    }

    fn keys(&self) -> impl Iterator<Item = &'a str> + '_ {
        self.entries.iter().map(|(k, _)| k.as_str())
    }
}

const TRANSFORM_KEYS: &[&str] = &["translate", "rotate", "scale"];
const MATERIAL_KEYS: &[&str] = &[
    "preset",
    "ambient",
    "diffuse",
    "specular",
    "emission",
    "shininess",
];

impl Cx<'_> {
    fn line_column(&self, offset: usize) -> (usize, usize) {
        let mut offset = offset.min(self.text.len());
        while !self.text.is_char_boundary(offset) {
            offset -= 1;
        }
        let before = &self.text[..offset];
        let line = before.matches('\n').count() + 1;
        let line_start = before.rfind('\n').map_or(0, |p| p + 1);
        (line, before[line_start..].chars().count() + 1)
    }

    fn err_at(&self, pos: usize, path: &str, message: impl Into<String>) -> SceneFileError {
        let (line, column) = self.line_column(pos);
        SceneFileError::Invalid {
            file: self.file.to_string(),
            line,
            column,
            path: path.to_string(),
            message: message.into(),
        }
    }

    fn err(&self, f: &Field, message: impl Into<String>) -> SceneFileError {
        self.err_at(f.pos, &f.path, message)
    }

    /// The position of `key` whose value is `value`: the key on the value's line (or
    /// inside the value's `[table.header]`), else the value itself.
    fn key_pos(&self, key: &str, value: &Field) -> usize {
        let start = value.pos.min(self.text.len());
        let rest = &self.text[start..];
        if rest.starts_with('[') && value.node.is_table_like() {
            let end = rest.find('\n').unwrap_or(rest.len());
            if let Some(p) = rest[..end].rfind(key) {
                return start + p;
            }
        }
        let line_start = self.text[..start].rfind('\n').map_or(0, |p| p + 1);
        match self.text[line_start..start].rfind(key) {
            Some(p) => line_start + p,
            None => start,
        }
    }

    fn wrong_type(&self, f: &Field, expected: &str) -> SceneFileError {
        self.err(
            f,
            format!("expected {expected}, got {}", f.node.kind.type_name()),
        )
    }

    /// `f` as a table whose keys are all in `allowed` (any key when `allowed` is empty).
    fn table<'a>(&self, f: &Field<'a>, allowed: &[&str]) -> Result<Table<'a>, SceneFileError> {
        let tree::Kind::Table(entries) = &f.node.kind else {
            return Err(self.wrong_type(f, "a table"));
        };
        let table = Table {
            field: f.clone(),
            entries,
        };
        if !allowed.is_empty() {
            for (key, value) in table.all() {
                if !allowed.contains(&key) {
                    return Err(self.err_at(
                        self.key_pos(key, &value),
                        &value.path,
                        format!("unknown key (expected one of: {})", allowed.join(", ")),
                    ));
                }
            }
        }
        Ok(table)
    }

    /// `f` as an array, of exactly `len` elements when given.
    fn array<'a>(
        &self,
        f: &Field<'a>,
        len: Option<usize>,
    ) -> Result<Vec<Field<'a>>, SceneFileError> {
        let tree::Kind::Array(items) = &f.node.kind else {
            return Err(self.wrong_type(f, "an array"));
        };
        if let Some(len) = len {
            if items.len() != len {
                return Err(self.err(f, format!("expected {len} elements, got {}", items.len())));
            }
        }
        Ok(items
            .iter()
            .enumerate()
            .map(|(i, n)| f.child(n, format!("{}[{i}]", f.path)))
            .collect())
    }

    /// `[[name]]` entries (an array of tables, possibly written inline).
    fn array_of_tables<'a>(&self, f: &Field<'a>) -> Result<Vec<Field<'a>>, SceneFileError> {
        if !matches!(f.node.kind, tree::Kind::Array(_)) {
            let name = f.path.clone();
            return Err(self.wrong_type(f, &format!("an array of tables ([[{name}]])")));
        }
        self.array(f, None)
    }

    fn number(&self, f: &Field) -> Result<f64, SceneFileError> {
        match f.node.kind {
            tree::Kind::Int(v) => Ok(v as f64),
            tree::Kind::Float(v) if v.is_finite() => Ok(v),
            tree::Kind::Float(v) => Err(self.err(f, format!("must be finite, got {v}"))),
            _ => Err(self.wrong_type(f, "a number")),
        }
    }

    fn int(&self, f: &Field) -> Result<i64, SceneFileError> {
        match f.node.kind {
            tree::Kind::Int(v) => Ok(v),
            _ => Err(self.wrong_type(f, "an integer")),
        }
    }

    fn boolean(&self, f: &Field) -> Result<bool, SceneFileError> {
        match f.node.kind {
            tree::Kind::Bool(v) => Ok(v),
            _ => Err(self.wrong_type(f, "true or false")),
        }
    }

    fn string<'a>(&self, f: &Field<'a>) -> Result<&'a str, SceneFileError> {
        match &f.node.kind {
            tree::Kind::Str(s) => Ok(s),
            _ => Err(self.wrong_type(f, "a string")),
        }
    }

    fn choice<T: Copy>(&self, f: &Field, options: &[(&str, T)]) -> Result<T, SceneFileError> {
        let s = self.string(f)?;
        options
            .iter()
            .find(|(name, _)| *name == s)
            .map(|&(_, v)| v)
            .ok_or_else(|| {
                let names: Vec<String> = options.iter().map(|(n, _)| format!("\"{n}\"")).collect();
                self.err(
                    f,
                    format!("must be one of {}, got \"{s}\"", names.join(", ")),
                )
            })
    }

    /// `[a, b, ...]` of `len` numbers with their positions.
    fn numbers<'a>(
        &self,
        f: &Field<'a>,
        len: usize,
    ) -> Result<Vec<(f64, Field<'a>)>, SceneFileError> {
        self.array(f, Some(len))?
            .into_iter()
            .map(|item| Ok((self.number(&item)?, item)))
            .collect()
    }

    fn vec3(&self, f: &Field) -> Result<DVec3, SceneFileError> {
        let v = self.numbers(f, 3)?;
        Ok(DVec3::new(v[0].0, v[1].0, v[2].0))
    }

    fn nonzero_vec3(&self, f: &Field) -> Result<DVec3, SceneFileError> {
        let v = self.vec3(f)?;
        if v == DVec3::ZERO {
            return Err(self.err(f, "must not be the zero vector"));
        }
        Ok(v)
    }

    /// An RGB or RGBA color, each channel in [0, 1]; alpha 1 when omitted.
    fn color(&self, f: &Field) -> Result<Vec4, SceneFileError> {
        let items = self.array(f, None)?;
        let mut channels = Vec::with_capacity(items.len());
        for item in &items {
            channels.push(self.number(item)?);
        }
        gl_state::color(&channels).map_err(|e| match e {
            // point at the channel
            gl_state::GlRangeError::ColorChannel { index, .. } => {
                self.err(&items[index], e.to_string())
            }
            _ => self.err(f, e.to_string()),
        })
    }

    /// A directional light's direction or a spot axis ([`gl_state::direction`]).
    fn light_direction(&self, f: &Field) -> Result<glam::Vec3, SceneFileError> {
        let v = self.vec3(f)?;
        gl_state::direction(v)
            .map(|d| d.as_vec3())
            .map_err(|e| self.err(f, e.to_string()))
    }

    /// A number checked by [`gl_state`]: its error is reported at the value.
    fn gl<T>(
        &self,
        f: &Field,
        check: impl FnOnce(f64) -> Result<T, gl_state::GlRangeError>,
    ) -> Result<T, SceneFileError> {
        let v = self.number(f)?;
        check(v).map_err(|e| self.err(f, e.to_string()))
    }

    fn ranged(&self, f: &Field, lo: f64, hi: f64) -> Result<f64, SceneFileError> {
        let v = self.number(f)?;
        if !(lo..=hi).contains(&v) {
            return Err(self.err(f, format!("must be in [{lo}, {hi}], got {v}")));
        }
        Ok(v)
    }

    fn camera(&self, f: &Field) -> Result<Camera, SceneFileError> {
        let t = self.table(f, &["eye", "center", "up", "fovy", "ortho", "near", "far"])?;
        let eye = t.get("eye").map(|f| self.vec3(&f)).transpose()?;
        let center = t.get("center").map(|f| self.vec3(&f)).transpose()?;
        let up = t.get("up").map(|f| self.vec3(&f)).transpose()?;
        // gluLookAt has no defaults; these give OpenGL's initial (identity) view.
        let (eye, center, up) = (
            eye.unwrap_or(DVec3::ZERO),
            center.unwrap_or(DVec3::NEG_Z),
            up.unwrap_or(DVec3::Y),
        );
        let at = |key: &str| t.get(key).unwrap_or_else(|| t.field.clone());
        if let Err(e) = gl_state::look_at(eye, center, up) {
            let key = match e {
                gl_state::GlRangeError::EyeIsCenter => "center",
                _ => "up",
            };
            return Err(self.err_at(at(key).pos, &t.field.key_path(key), e.to_string()));
        }
        let near = match t.get("near") {
            Some(f) => Some((self.number(&f)?, f)),
            None => None,
        };
        let far = match t.get("far") {
            Some(f) => Some((self.number(&f)?, f)),
            None => None,
        };
        let projection = match (t.get("fovy"), t.get("ortho")) {
            (Some(_), Some(ortho)) => {
                return Err(self.err(&ortho, "give either fovy (perspective) or ortho, not both"))
            }
            (fovy, None) => {
                let fovy_deg = match fovy {
                    Some(f) => self.gl(&f, gl_state::fovy)?,
                    None => DEFAULT_FOVY,
                };
                let near_v = match near {
                    Some((_, f)) => self.gl(&f, gl_state::perspective_near)?,
                    None => 0.1,
                };
                let far_v = match far {
                    Some((_, f)) => self.gl(&f, |v| gl_state::perspective_far(near_v, v))?,
                    None if near_v < 100.0 => 100.0,
                    None => {
                        return Err(self.err_at(
                            t.field.pos,
                            &t.field.key_path("far"),
                            format!("must be given when near ({near_v}) is 100 or more"),
                        ))
                    }
                };
                Projection::Perspective {
                    fovy_deg,
                    near: near_v,
                    far: far_v,
                }
            }
            (None, Some(ortho)) => {
                let v = self.numbers(&ortho, 4)?;
                let near_v = near.map_or(-1.0, |(v, _)| v);
                let far_v = far.map_or(1.0, |(v, _)| v);
                let box_ = [v[0].0, v[1].0, v[2].0, v[3].0, near_v, far_v];
                if let Err(e) = gl_state::ortho(box_) {
                    let f = match e {
                        gl_state::GlRangeError::OrthoEmpty("near and far") => {
                            t.get("far").or_else(|| t.get("near")).unwrap_or(ortho)
                        }
                        _ => ortho,
                    };
                    return Err(self.err(&f, e.to_string()));
                }
                Projection::Ortho {
                    left: v[0].0,
                    right: v[1].0,
                    bottom: v[2].0,
                    top: v[3].0,
                    near: near_v,
                    far: far_v,
                }
            }
        };
        Ok(Camera {
            eye,
            center,
            up,
            projection,
        })
    }

    /// A material table: `preset` (the base, default OpenGL's default material), then
    /// the fields that override it.
    fn material_table(&self, f: &Field) -> Result<Material, SceneFileError> {
        let t = self.table(f, MATERIAL_KEYS)?;
        let mut m = match t.get("preset") {
            Some(p) => {
                let name = self.string(&p)?;
                materials::preset(name).ok_or_else(|| {
                    self.err(
                        &p,
                        format!(
                            "unknown preset \"{name}\" (presets: {})",
                            materials::preset_names().join(", ")
                        ),
                    )
                })?
            }
            None => Material::default(),
        };
        if let Some(c) = t.get("ambient") {
            m.ambient = self.color(&c)?;
        }
        if let Some(c) = t.get("diffuse") {
            m.diffuse = self.color(&c)?;
        }
        if let Some(c) = t.get("specular") {
            m.specular = self.color(&c)?;
        }
        if let Some(c) = t.get("emission") {
            m.emission = self.color(&c)?;
        }
        if let Some(s) = t.get("shininess") {
            m.shininess = self.gl(&s, gl_state::shininess)?;
        }
        Ok(m)
    }

    /// `material = "name"` or an inline material table.
    fn material_ref(
        &self,
        f: &Field,
        named: &BTreeMap<String, Material>,
    ) -> Result<Material, SceneFileError> {
        match &f.node.kind {
            tree::Kind::Str(name) => named
                .get(name)
                .copied()
                .or_else(|| materials::preset(name))
                .ok_or_else(|| {
                    self.err(
                        f,
                        format!(
                            "unknown material \"{name}\": not defined under [materials] and not a preset ({})",
                            materials::preset_names().join(", ")
                        ),
                    )
                }),
            tree::Kind::Table(_) => self.material_table(f),
            _ => Err(self.wrong_type(f, "a material name or a material table")),
        }
    }

    fn light(&self, f: &Field, index: usize) -> Result<Light, SceneFileError> {
        let t = self.table(
            f,
            &[
                "type",
                "direction",
                "position",
                "ambient",
                "diffuse",
                "specular",
                "spot_direction",
                "spot_exponent",
                "spot_cutoff",
                "attenuation",
            ],
        )?;
        let ty = match t.get("type") {
            Some(f) => self.choice(&f, &LightKind::ALL.map(|k| (k.name(), k)))?,
            None => LightKind::Directional,
        };
        let misplaced = |key: &str, why: &str| -> Result<(), SceneFileError> {
            match t.get(key) {
                Some(f) => Err(self.err_at(self.key_pos(key, &f), &f.path, why.to_string())),
                None => Ok(()),
            }
        };
        // GL_LIGHT0 is white, GL_LIGHT1..7 black (glLight's defaults); lights[i] is
        // GL_LIGHTi.
        let mut light = Light::default();
        if index == 0 {
            light.diffuse = Vec4::ONE;
            light.specular = Vec4::ONE;
        }
        match ty {
            LightKind::Directional => {
                for key in ["position", "attenuation"] {
                    misplaced(
                        key,
                        "only for point and spot lights (a directional light has direction)",
                    )?;
                }
                for key in ["spot_direction", "spot_exponent", "spot_cutoff"] {
                    misplaced(key, "only for spot lights")?;
                }
                if let Some(d) = t.get("direction") {
                    light.position = self.light_direction(&d)?.extend(0.0);
                }
            }
            LightKind::Point | LightKind::Spot => {
                misplaced(
                    "direction",
                    "only for directional lights (point and spot lights have position)",
                )?;
                if ty == LightKind::Point {
                    for key in ["spot_direction", "spot_exponent", "spot_cutoff"] {
                        misplaced(key, "only for spot lights (type = \"spot\")")?;
                    }
                }
                light.position = match t.get("position") {
                    Some(p) => self.vec3(&p)?.as_vec3().extend(1.0),
                    None => Vec4::new(0.0, 0.0, 1.0, 1.0),
                };
                if let Some(a) = t.get("attenuation") {
                    let v = self.numbers(&a, 3)?;
                    light.attenuation =
                        gl_state::attenuation([v[0].0, v[1].0, v[2].0]).map_err(|e| match e {
                            // point at the factor
                            gl_state::GlRangeError::NegativeAttenuation { index, .. } => {
                                self.err(&v[index].1, e.to_string())
                            }
                            _ => self.err(&a, e.to_string()),
                        })?;
                }
            }
        }
        if ty == LightKind::Spot {
            if let Some(d) = t.get("spot_direction") {
                light.spot_direction = self.light_direction(&d)?;
            }
            if let Some(e) = t.get("spot_exponent") {
                light.spot_exponent = self.gl(&e, gl_state::spot_exponent)?;
            }
            if let Some(c) = t.get("spot_cutoff") {
                light.spot_cutoff = self.gl(&c, gl_state::spot_cutoff)?;
            }
        }
        if let Some(c) = t.get("ambient") {
            light.ambient = self.color(&c)?;
        }
        if let Some(c) = t.get("diffuse") {
            light.diffuse = self.color(&c)?;
        }
        if let Some(c) = t.get("specular") {
            light.specular = self.color(&c)?;
        }
        Ok(light)
    }

    fn object(
        &self,
        f: &Field,
        named: &BTreeMap<String, Material>,
    ) -> Result<ObjectDesc, SceneFileError> {
        let t = self.table(
            f,
            &[
                "mesh",
                "generate",
                "material",
                "back_material",
                "shading",
                "cull",
                "normalize",
                "color_material",
                "transform",
                "reflectivity",
                "ior",
                "fresnel",
                "tint",
                "anisotropy",
            ],
        )?;
        let (source, at) = match (t.get("mesh"), t.get("generate")) {
            (Some(_), Some(g)) => {
                return Err(self.err_at(
                    self.key_pos("generate", &g),
                    &t.field.path,
                    "has both mesh and generate; give one",
                ))
            }
            (None, None) => {
                return Err(self.err(&t.field, "needs a mesh (a file) or generate (a shape)"))
            }
            (Some(m), None) => {
                let path = self.string(&m)?;
                if path.is_empty() {
                    return Err(self.err(&m, "must not be empty"));
                }
                (MeshSource::File(PathBuf::from(path)), m)
            }
            (None, Some(g)) => (MeshSource::Generate(self.json(&g)?), g),
        };
        let (line, column) = self.line_column(self.key_pos(
            match source {
                MeshSource::File(_) => "mesh",
                MeshSource::Generate(_) => "generate",
            },
            &at,
        ));
        let material = t
            .get("material")
            .map(|m| self.material_ref(&m, named))
            .transpose()?;
        let back_material = t
            .get("back_material")
            .map(|m| self.material_ref(&m, named))
            .transpose()?;
        let shading = match t.get("shading") {
            Some(s) => self.choice(
                &s,
                &[
                    ("flat", Shading::Flat),
                    ("flat_gl", Shading::FlatProvoking),
                    ("gouraud", Shading::Gouraud),
                    ("phong", Shading::Phong),
                ],
            )?,
            None => Shading::Gouraud,
        };
        let cull = match t.get("cull") {
            Some(c) => self.choice(
                &c,
                &[
                    ("none", Cull::None),
                    ("back", Cull::Back),
                    ("front", Cull::Front),
                ],
            )?,
            None => Cull::None,
        };
        let normalize = match t.get("normalize") {
            Some(n) => self.boolean(&n)?,
            None => false,
        };
        let color_material = match t.get("color_material") {
            Some(c) => self.boolean(&c)?,
            None => true,
        };
        let mut transforms = Vec::new();
        if let Some(list) = t.get("transform") {
            for item in self.array(&list, None)? {
                transforms.push(self.transform(&item)?);
            }
        }
        Ok(ObjectDesc {
            source,
            source_at: Location { line, column },
            material,
            back_material,
            shading,
            cull,
            normalize,
            transforms,
            optics: self.optics(&t)?,
            color_material,
        })
    }

    /// An object's optical fields (beyond OpenGL).
    fn optics(&self, t: &Table) -> Result<Option<SurfaceOptics>, SceneFileError> {
        let keys = ["reflectivity", "ior", "fresnel", "tint", "anisotropy"];
        if keys.iter().all(|k| t.get(k).is_none()) {
            return Ok(None);
        }
        let mut o = SurfaceOptics::default();
        if let Some(f) = t.get("ior") {
            let v = self.number(&f)?;
            if !(v > 0.0 && v <= 10.0) {
                return Err(self.err(&f, format!("must be in (0, 10], got {v}")));
            }
            o.ior = Some(v as f32);
        }
        for key in ["fresnel", "tint"] {
            if let (Some(f), None) = (t.get(key), o.ior) {
                return Err(self.err_at(
                    self.key_pos(key, &f),
                    &f.path,
                    "only for a refractive object (give ior)",
                ));
            }
        }
        if let Some(f) = t.get("fresnel") {
            o.fresnel = self.choice(
                &f,
                &[
                    ("exact", FresnelMode::Exact),
                    ("schlick", FresnelMode::Schlick),
                ],
            )?;
        }
        if let Some(f) = t.get("tint") {
            o.tint = self.color(&f)?.truncate();
        }
        // a refractive object shows the environment unless told otherwise
        o.reflectivity = match t.get("reflectivity") {
            Some(f) => self.ranged(&f, 0.0, 1.0)? as f32,
            None if o.ior.is_some() => 1.0,
            None => 0.0,
        };
        if let Some(f) = t.get("anisotropy") {
            let a = self.table(&f, &["alpha_t", "alpha_b", "tangent"])?;
            let alpha = |key: &str| -> Result<f32, SceneFileError> {
                let Some(f) = a.get(key) else {
                    return Err(self.err_at(
                        a.field.pos,
                        &a.field.key_path(key),
                        "required (the roughness, in (0, 1])",
                    ));
                };
                let v = self.number(&f)?;
                if !(v > 0.0 && v <= 1.0) {
                    return Err(self.err(&f, format!("must be in (0, 1], got {v}")));
                }
                Ok(v as f32)
            };
            let (alpha_t, alpha_b) = (alpha("alpha_t")?, alpha("alpha_b")?);
            let Some(tf) = a.get("tangent") else {
                return Err(self.err_at(
                    a.field.pos,
                    &a.field.key_path("tangent"),
                    "required: \"texcoords\", \"radial\" or a direction [x, y, z]",
                ));
            };
            let tangent = match tf.node.kind {
                tree::Kind::Array(_) => TangentSource::Direction(self.nonzero_vec3(&tf)?),
                tree::Kind::Str(_) => self.choice(
                    &tf,
                    &[
                        ("texcoords", TangentSource::FromTexcoords),
                        ("radial", TangentSource::Radial),
                    ],
                )?,
                _ => {
                    return Err(
                        self.wrong_type(&tf, "\"texcoords\", \"radial\" or a direction [x, y, z]")
                    )
                }
            };
            o.anisotropy = Some(Anisotropy {
                alpha_t,
                alpha_b,
                tangent,
            });
        }
        Ok(Some(o))
    }

    /// The `[environment]` table (beyond OpenGL).
    fn environment(&self, f: &Field) -> Result<EnvironmentDesc, SceneFileError> {
        const SKY: &[&str] = &["sky_zenith", "sky_horizon"];
        let t = self.table(
            f,
            &[
                "type",
                "background",
                "sky_zenith",
                "sky_horizon",
                "ground",
                "ground_alt",
                "square",
                "image",
            ],
        )?;
        #[derive(Clone, Copy, PartialEq)]
        enum Type {
            Gradient,
            Checker,
            Image,
        }
        let ty = match t.get("type") {
            Some(f) => self.choice(
                &f,
                &[
                    ("gradient", Type::Gradient),
                    ("checker", Type::Checker),
                    ("image", Type::Image),
                ],
            )?,
            None => Type::Gradient,
        };
        let allowed: Vec<&str> = match ty {
            Type::Gradient => [SKY, &["ground"]].concat(),
            Type::Checker => [SKY, &["ground", "ground_alt", "square"]].concat(),
            Type::Image => vec!["image"],
        };
        let name = ["gradient", "checker", "image"][ty as usize];
        for key in t.keys() {
            if !["type", "background"].contains(&key) && !allowed.contains(&key) {
                let v = t.get(key).expect("the key is there");
                return Err(self.err_at(
                    self.key_pos(key, &v),
                    &v.path,
                    format!(
                        "does not apply to type = \"{name}\" (it takes: {})",
                        allowed.join(", ")
                    ),
                ));
            }
        }
        let background = match t.get("background") {
            Some(b) => self.boolean(&b)?,
            None => true,
        };
        let rgb = |key: &str, default: glam::Vec3| -> Result<glam::Vec3, SceneFileError> {
            match t.get(key) {
                Some(c) => Ok(self.color(&c)?.truncate()),
                None => Ok(default),
            }
        };
        use crate::environment::{
            DEFAULT_CHECKER, DEFAULT_GROUND, DEFAULT_SKY_HORIZON, DEFAULT_SKY_ZENITH,
        };
        let map = match ty {
            Type::Image => {
                let Some(img) = t.get("image") else {
                    return Err(self.err_at(
                        t.field.pos,
                        &t.field.key_path("image"),
                        "required for type = \"image\": an equirectangular PNG",
                    ));
                };
                let path = self.string(&img)?;
                if path.is_empty() {
                    return Err(self.err(&img, "must not be empty"));
                }
                let (line, column) = self.line_column(self.key_pos("image", &img));
                return Ok(EnvironmentDesc::Image {
                    path: PathBuf::from(path),
                    at: Location { line, column },
                    background,
                });
            }
            Type::Checker => EnvMap::Checker {
                sky_zenith: rgb("sky_zenith", DEFAULT_SKY_ZENITH)?,
                sky_horizon: rgb("sky_horizon", DEFAULT_SKY_HORIZON)?,
                ground: [
                    rgb("ground", DEFAULT_CHECKER[0])?,
                    rgb("ground_alt", DEFAULT_CHECKER[1])?,
                ],
                square: match t.get("square") {
                    Some(f) => {
                        let v = self.number(&f)?;
                        if v <= 0.0 {
                            return Err(self.err(&f, format!("must be > 0, got {v}")));
                        }
                        v as f32
                    }
                    None => 1.0,
                },
            },
            Type::Gradient => EnvMap::Gradient {
                sky_zenith: rgb("sky_zenith", DEFAULT_SKY_ZENITH)?,
                sky_horizon: rgb("sky_horizon", DEFAULT_SKY_HORIZON)?,
                ground: rgb("ground", DEFAULT_GROUND)?,
            },
        };
        Ok(EnvironmentDesc::Procedural(Environment { map, background }))
    }

    fn transform(&self, f: &Field) -> Result<Transform, SceneFileError> {
        let t = self.table(f, TRANSFORM_KEYS)?;
        let mut keys = t.keys();
        let (Some(key), None) = (keys.next(), keys.next()) else {
            return Err(self.err(
                f,
                "each transform is a table with exactly one of translate, rotate, scale",
            ));
        };
        let v = t.get(key).expect("the key is there");
        Ok(match key {
            "translate" => Transform::Translate(self.vec3(&v)?),
            "rotate" => {
                let n = self.numbers(&v, 4)?;
                let axis = DVec3::new(n[1].0, n[2].0, n[3].0);
                if axis == DVec3::ZERO {
                    return Err(self.err(&v, "the rotation axis must not be zero"));
                }
                Transform::Rotate {
                    angle_deg: n[0].0,
                    axis,
                }
            }
            _ => {
                let s = match v.node.kind {
                    tree::Kind::Int(_) | tree::Kind::Float(_) => DVec3::splat(self.number(&v)?),
                    _ => self.vec3(&v)?,
                };
                if s.cmpeq(DVec3::ZERO).any() {
                    return Err(self.err(&v, "a scale factor of zero is not allowed"));
                }
                Transform::Scale(s)
            }
        })
    }

    /// A TOML value as JSON (for `generate`).
    fn json(&self, f: &Field) -> Result<serde_json::Value, SceneFileError> {
        use serde_json::Value;
        Ok(match &f.node.kind {
            tree::Kind::Str(s) => Value::String(s.clone()),
            tree::Kind::Int(v) => Value::from(*v),
            tree::Kind::Float(v) => serde_json::Number::from_f64(*v)
                .map(Value::Number)
                .ok_or_else(|| self.err(f, format!("must be finite, got {v}")))?,
            tree::Kind::Bool(b) => Value::Bool(*b),
            tree::Kind::Datetime(_) => return Err(self.wrong_type(f, "no date or time")),
            tree::Kind::Array(_) => Value::Array(
                self.array(f, None)?
                    .iter()
                    .map(|item| self.json(item))
                    .collect::<Result<_, _>>()?,
            ),
            tree::Kind::Table(_) => {
                let t = self.table(f, &[])?;
                let mut map = serde_json::Map::new();
                for (k, v) in t.all() {
                    map.insert(k.to_string(), self.json(&v)?);
                }
                Value::Object(map)
            }
        })
    }
}

/// A TOML document as a tree of values with byte spans, read through serde from the
/// `toml` crate's deserializer.
///
/// `toml::Spanned` cannot be used directly: values of implicit tables (`[a.b]` defines
/// `a` without a span) have no span, and `Spanned` then fails to deserialize. [`Node`]
/// asks for a span the same way (the `serde_spanned` protocol) and accepts a value
/// without one.
mod tree {
    use serde::de::{self, Deserialize, Deserializer, MapAccess, SeqAccess, Visitor};
    use std::ops::Range;

    // The private protocol of `serde_spanned` 0.6 (what `toml::Spanned` implements)
    // and of `toml_datetime`.
    const SPANNED: &str = "$__serde_spanned_private_Spanned";
    const START: &str = "$__serde_spanned_private_start";
    const END: &str = "$__serde_spanned_private_end";
    const VALUE: &str = "$__serde_spanned_private_value";
    const DATETIME: &str = "$__toml_private_datetime";

    #[derive(Debug)]
    pub(super) struct Node {
        pub span: Option<Range<usize>>,
        pub kind: Kind,
    }

    #[derive(Debug)]
    pub(super) enum Kind {
        Str(String),
        Int(i64),
        Float(f64),
        Bool(bool),
        Datetime(#[allow(dead_code)] String),
        Array(Vec<Node>),
        Table(Vec<(String, Node)>),
    }

    impl Kind {
        pub fn type_name(&self) -> &'static str {
            match self {
                Kind::Str(_) => "a string",
                Kind::Int(_) => "an integer",
                Kind::Float(_) => "a float",
                Kind::Bool(_) => "a boolean",
                Kind::Datetime(_) => "a date-time",
                Kind::Array(_) => "an array",
                Kind::Table(_) => "a table",
            }
        }
    }

    impl Node {
        /// The start of this value, or of its first child that has a span.
        pub fn pos(&self) -> Option<usize> {
            if let Some(s) = &self.span {
                return Some(s.start);
            }
            match &self.kind {
                Kind::Array(items) => items.iter().find_map(Node::pos),
                Kind::Table(entries) => entries.iter().find_map(|(_, n)| n.pos()),
                _ => None,
            }
        }

        pub fn is_table_like(&self) -> bool {
            matches!(self.kind, Kind::Table(_) | Kind::Array(_))
        }
    }

    impl<'de> Deserialize<'de> for Node {
        fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
            d.deserialize_struct(SPANNED, &[START, END, VALUE], NodeVisitor)
        }
    }

    /// The value inside a span: deserialized without asking for a span again.
    struct Unspanned(Node);

    impl<'de> Deserialize<'de> for Unspanned {
        fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
            d.deserialize_any(NodeVisitor).map(Unspanned)
        }
    }

    struct NodeVisitor;

    fn bare(kind: Kind) -> Node {
        Node { span: None, kind }
    }

    impl<'de> Visitor<'de> for NodeVisitor {
        type Value = Node;

        fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
            f.write_str("a TOML value")
        }

        fn visit_bool<E: de::Error>(self, v: bool) -> Result<Node, E> {
            Ok(bare(Kind::Bool(v)))
        }

        fn visit_i64<E: de::Error>(self, v: i64) -> Result<Node, E> {
            Ok(bare(Kind::Int(v)))
        }

        fn visit_u64<E: de::Error>(self, v: u64) -> Result<Node, E> {
            i64::try_from(v)
                .map(|v| bare(Kind::Int(v)))
                .map_err(|_| E::custom("integer out of range"))
        }

        fn visit_f64<E: de::Error>(self, v: f64) -> Result<Node, E> {
            Ok(bare(Kind::Float(v)))
        }

        fn visit_str<E: de::Error>(self, v: &str) -> Result<Node, E> {
            Ok(bare(Kind::Str(v.to_string())))
        }

        fn visit_string<E: de::Error>(self, v: String) -> Result<Node, E> {
            Ok(bare(Kind::Str(v)))
        }

        fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Node, A::Error> {
            let mut items = Vec::new();
            while let Some(item) = seq.next_element::<Node>()? {
                items.push(item);
            }
            Ok(bare(Kind::Array(items)))
        }

        fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Node, A::Error> {
            let mut entries = Vec::new();
            let mut span: Option<Range<usize>> = None;
            while let Some(key) = map.next_key::<String>()? {
                match key.as_str() {
                    START if entries.is_empty() => {
                        let start: usize = map.next_value()?;
                        span = Some(start..start);
                    }
                    END if span.is_some() => {
                        let end: usize = map.next_value()?;
                        if let Some(s) = span.as_mut() {
                            s.end = end;
                        }
                    }
                    VALUE if span.is_some() => {
                        let Unspanned(node) = map.next_value()?;
                        // Drain anything after the value (there is nothing).
                        while map.next_key::<de::IgnoredAny>()?.is_some() {
                            map.next_value::<de::IgnoredAny>()?;
                        }
                        return Ok(Node {
                            span,
                            kind: node.kind,
                        });
                    }
                    DATETIME if entries.is_empty() => {
                        let text: String = map.next_value()?;
                        return Ok(bare(Kind::Datetime(text)));
                    }
                    _ => {
                        let value: Node = map.next_value()?;
                        entries.push((key, value));
                    }
                }
            }
            Ok(Node {
                span: None,
                kind: Kind::Table(entries),
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::rotate;
    use glam::{DMat4, Vec3};

    const FULL: &str = r#"
[image]
size = [320, 200]
background = [0.1, 0.2, 0.3]

[camera]
eye = [3, 2, 4]
center = [0, 0, 0]
up = [0, 1, 0]
fovy = 40
near = 0.5
far = 50

[light_model]
ambient = [0.1, 0.1, 0.1, 1]
local_viewer = true
two_side = true
separate_specular = true
specular = "phong"

[materials.shiny_red]
preset = "red_plastic"
shininess = 64

[materials.glow]
emission = [0.5, 0.25, 0]

[[lights]]
type = "directional"
direction = [1, 1, 1]

[[lights]]
type = "point"
position = [0, 5, 0]
diffuse = [1, 0.5, 0.25]
attenuation = [1, 0.1, 0.01]

[[lights]]
type = "spot"
position = [0, 0, 5]
spot_direction = [0, 0, -1]
spot_exponent = 8
spot_cutoff = 30
specular = [0.5, 0.5, 0.5, 0.5]

[[objects]]
generate = { uv_sphere = { slices = 32, stacks = 16 } }
material = "shiny_red"
back_material = "gold"
shading = "phong"
cull = "back"
normalize = true
transform = [ { translate = [0, 1, 0] }, { rotate = [30, 0, 1, 0] }, { scale = [1, 2, 1] } ]

[[objects]]
mesh = "meshes/bunny.obj"
material = { diffuse = [0, 1, 0], shininess = 5 }
shading = "flat_gl"
transform = [ { scale = 2 } ]

[[objects]]
generate = { cube = {} }
material = "glow"
shading = "flat"
"#;

    fn parse_ok(text: &str) -> SceneDesc {
        parse(text, "scene.toml").unwrap_or_else(|e| panic!("{e}"))
    }

    fn parse_err(text: &str) -> SceneFileError {
        match parse(text, "scene.toml") {
            Ok(_) => panic!("parsed:\n{text}"),
            Err(e) => e,
        }
    }

    /// Asserts the error's line, path and that its message contains `needle`.
    fn check(text: &str, line: usize, path: &str, needle: &str) {
        let e = parse_err(text);
        assert_eq!(e.path(), Some(path), "{e}");
        assert_eq!(e.line(), line, "{e}");
        assert!(e.message().contains(needle), "{e}");
        let shown = e.to_string();
        assert!(
            shown.starts_with(&format!("scene.toml:{line}:{}: {path}: ", e.column())),
            "{shown}"
        );
    }

    #[test]
    fn color_material_defaults_to_true_and_reaches_the_object() {
        let mesh = || Arc::new(Mesh::default());
        let d = parse_ok("[[objects]]\nmesh = \"a.ply\"\n");
        assert!(d.objects[0].color_material);
        let off = parse_ok("[[objects]]\nmesh = \"a.ply\"\ncolor_material = false\n");
        assert!(!off.objects[0].color_material);
        let scene = off
            .resolve(|_, _| Ok::<_, ()>(vec![(mesh(), None)]))
            .unwrap();
        assert!(!scene.objects[0].color_material);
        let on = d.resolve(|_, _| Ok::<_, ()>(vec![(mesh(), None)])).unwrap();
        assert!(on.objects[0].color_material);
        check(
            "[[objects]]\nmesh = \"a.ply\"\ncolor_material = 1\n",
            3,
            "objects[0].color_material",
            "expected true or false",
        );
    }

    #[test]
    fn a_full_scene_parses_to_the_expected_values() {
        let d = parse_ok(FULL);
        assert_eq!(d.size(), Some((320, 200)));
        assert_eq!(d.background, Vec4::new(0.1, 0.2, 0.3, 1.0));
        let cam = d.camera().unwrap();
        assert_eq!(cam.eye, DVec3::new(3.0, 2.0, 4.0));
        assert_eq!(
            cam.projection,
            Projection::Perspective {
                fovy_deg: 40.0,
                near: 0.5,
                far: 50.0
            }
        );
        assert_eq!(
            d.light_model,
            LightModel {
                ambient: Vec4::new(0.1, 0.1, 0.1, 1.0),
                local_viewer: true,
                two_side: true,
                separate_specular: true,
            }
        );
        assert_eq!(d.specular, Specular::Phong);

        assert_eq!(d.lights.len(), 3);
        assert_eq!(
            d.lights[0],
            Light {
                position: Vec4::new(1.0, 1.0, 1.0, 0.0),
                diffuse: Vec4::ONE,
                specular: Vec4::ONE,
                ..Light::default()
            }
        );
        assert_eq!(
            d.lights[1],
            Light {
                position: Vec4::new(0.0, 5.0, 0.0, 1.0),
                diffuse: Vec4::new(1.0, 0.5, 0.25, 1.0),
                attenuation: [1.0, 0.1, 0.01],
                ..Light::default()
            }
        );
        assert_eq!(
            d.lights[2],
            Light {
                position: Vec4::new(0.0, 0.0, 5.0, 1.0),
                specular: Vec4::splat(0.5),
                spot_direction: Vec3::NEG_Z,
                spot_exponent: 8.0,
                spot_cutoff: 30.0,
                ..Light::default()
            }
        );

        let shiny_red = Material {
            shininess: 64.0,
            ..materials::preset("red_plastic").unwrap()
        };
        assert_eq!(d.materials["shiny_red"], shiny_red);
        let o = &d.objects[0];
        assert_eq!(
            o.source,
            MeshSource::Generate(serde_json::json!({"uv_sphere": {"slices": 32, "stacks": 16}}))
        );
        assert_eq!(
            o.source_at,
            Location {
                line: 47,
                column: 1
            }
        );
        assert_eq!(o.material, Some(shiny_red));
        assert_eq!(o.back_material, materials::preset("gold"));
        assert_eq!(
            (o.shading, o.cull, o.normalize),
            (Shading::Phong, Cull::Back, true)
        );
        assert_eq!(
            o.transforms,
            vec![
                Transform::Translate(DVec3::new(0.0, 1.0, 0.0)),
                Transform::Rotate {
                    angle_deg: 30.0,
                    axis: DVec3::Y
                },
                Transform::Scale(DVec3::new(1.0, 2.0, 1.0)),
            ]
        );

        let o = &d.objects[1];
        assert_eq!(
            o.source,
            MeshSource::File(PathBuf::from("meshes/bunny.obj"))
        );
        assert_eq!(
            o.source.path_from(Path::new("scenes/a.toml")),
            Some(PathBuf::from("scenes/meshes/bunny.obj"))
        );
        assert_eq!(d.source_context(1), "scene.toml:56:1: objects[1].mesh");
        assert_eq!(
            o.material,
            Some(Material {
                diffuse: Vec4::new(0.0, 1.0, 0.0, 1.0),
                shininess: 5.0,
                ..Material::default()
            })
        );
        assert_eq!(o.back_material, None);
        assert_eq!(o.shading, Shading::FlatProvoking);
        assert_eq!(o.transforms, vec![Transform::Scale(DVec3::splat(2.0))]);
        assert_eq!(
            d.objects[2].material.unwrap().emission,
            Vec4::new(0.5, 0.25, 0.0, 1.0)
        );
        assert_eq!(d.objects[2].shading, Shading::Flat);
    }

    fn unit_triangle() -> Arc<Mesh> {
        Arc::new(Mesh {
            positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
            triangles: vec![[0, 1, 2]],
            ..Default::default()
        })
    }

    #[test]
    fn resolve_builds_objects_with_materials_in_order_of_precedence() {
        let d = parse_ok(FULL);
        let part_material = materials::preset("jade");
        let mut calls = Vec::new();
        let scene = d
            .resolve(|source, i| {
                calls.push((source.clone(), i));
                Ok::<_, ()>(vec![
                    (unit_triangle(), part_material),
                    (unit_triangle(), None),
                ])
            })
            .unwrap();
        assert_eq!(calls.len(), 3);
        assert_eq!(calls[1].1, 1);
        assert_eq!((scene.width, scene.height), (320, 200));
        assert_eq!(scene.lights, d.lights);
        assert_eq!(scene.specular, Specular::Phong);
        assert_eq!(scene.objects.len(), 6);
        // Explicit material overrides the part's; the back material is explicit.
        assert_eq!(scene.objects[0].material, d.objects[0].material.unwrap());
        assert_eq!(
            scene.objects[0].back_material,
            materials::preset("gold").unwrap()
        );
        // glTranslate, glRotate, glScale in that order.
        let expected = DMat4::from_translation(DVec3::Y)
            * rotate(30.0, DVec3::Y)
            * DMat4::from_scale(DVec3::new(1.0, 2.0, 1.0));
        assert!(scene.objects[0].model.abs_diff_eq(expected, 1e-12));
        assert_eq!(scene.objects[1].model, scene.objects[0].model);

        // Without an explicit material: the part's, else GL's default, on both sides.
        let mut d = d;
        d.objects[1].material = None;
        let scene = d
            .resolve(|_, _| {
                Ok::<_, ()>(vec![
                    (unit_triangle(), part_material),
                    (unit_triangle(), None),
                ])
            })
            .unwrap();
        assert_eq!(scene.objects[2].material, part_material.unwrap());
        assert_eq!(scene.objects[2].back_material, part_material.unwrap());
        assert_eq!(scene.objects[3].material, Material::default());
        assert_eq!(scene.objects[3].back_material, Material::default());
    }

    #[test]
    fn resolve_passes_loader_errors_through() {
        let d = parse_ok(FULL);
        let r = d.resolve(|_, i| {
            if i == 1 {
                Err(format!("cannot read {i}"))
            } else {
                Ok(vec![])
            }
        });
        assert_eq!(r.unwrap_err(), "cannot read 1");
    }

    #[test]
    fn defaults_are_opengl_defaults() {
        let d = parse_ok(
            "[[lights]]\n[[lights]]\ntype = \"point\"\n[[objects]]\ngenerate = { cube = {} }\n",
        );
        assert_eq!(d.size(), None);
        assert_eq!(d.background, Vec4::ZERO);
        assert!(!d.camera_given());
        assert_eq!(d.light_model, LightModel::default());
        assert_eq!(d.specular, Specular::BlinnPhong);
        // GL_LIGHT0: white; GL_LIGHT1..: black; directional from +z, no spot.
        assert_eq!(
            d.lights[0],
            Light {
                diffuse: Vec4::ONE,
                specular: Vec4::ONE,
                ..Light::default()
            }
        );
        assert_eq!(
            d.lights[1],
            Light {
                position: Vec4::new(0.0, 0.0, 1.0, 1.0),
                ..Light::default()
            }
        );
        let o = &d.objects[0];
        assert_eq!((o.material, o.back_material), (None, None));
        assert_eq!(
            (o.shading, o.cull, o.normalize),
            (Shading::Gouraud, Cull::None, false)
        );
        assert!(o.transforms.is_empty());

        let scene = d
            .resolve(|_, _| Ok::<_, ()>(vec![(unit_triangle(), None)]))
            .unwrap();
        assert_eq!((scene.width, scene.height), DEFAULT_SIZE);
        assert_eq!(scene.objects[0].material, Material::default());

        // A camera table with only a projection keeps OpenGL's initial view.
        let d = parse_ok("[camera]\nfovy = 30\n");
        let cam = d.camera().unwrap();
        assert_eq!(
            (cam.eye, cam.center, cam.up),
            (DVec3::ZERO, DVec3::NEG_Z, DVec3::Y)
        );
        assert_eq!(
            cam.projection,
            Projection::Perspective {
                fovy_deg: 30.0,
                near: 0.1,
                far: 100.0
            }
        );
        let d = parse_ok("[camera]\northo = [-2, 2, -1, 1]\n");
        assert_eq!(
            d.camera().unwrap().projection,
            Projection::Ortho {
                left: -2.0,
                right: 2.0,
                bottom: -1.0,
                top: 1.0,
                near: -1.0,
                far: 1.0
            }
        );
        // An empty file is an empty scene.
        assert!(parse_ok("").objects.is_empty());
    }

    #[test]
    fn a_scene_without_camera_frames_its_bounding_sphere() {
        let d = parse_ok("[image]\nsize = [100, 100]\n[[objects]]\ngenerate = { cube = {} }\ntransform = [{ translate = [10, 0, 0] }]\n");
        let scene = d
            .resolve(|_, _| Ok::<_, ()>(vec![(unit_triangle(), None)]))
            .unwrap();
        let c = scene.camera;
        assert!(
            c.center.abs_diff_eq(DVec3::new(10.5, 0.5, 0.0), 1e-12),
            "{c:?}"
        );
        assert!(c.eye.x == c.center.x && c.eye.y == c.center.y && c.eye.z > 0.0);
        let Projection::Perspective { near, far, .. } = c.projection else {
            panic!()
        };
        let r = 0.5f64.sqrt();
        let d = c.eye.z;
        assert!(
            near > 0.0 && near < d - r && far > d + r,
            "{near} {far} {d}"
        );
    }

    #[test]
    fn set_size_overrides_and_checks_the_range() {
        let mut d = parse_ok("[image]\nsize = [10, 10]\n");
        assert!(d.set_size(64, 48));
        assert_eq!(d.size(), Some((64, 48)));
        assert!(!d.set_size(0, 48));
        assert!(!d.set_size(64, MAX_IMAGE_SIDE + 1));
        assert_eq!(d.size(), Some((64, 48)));
    }

    #[test]
    fn the_error_of_the_example_in_the_brief() {
        let mut text = String::new();
        for _ in 0..8 {
            text.push('\n');
        }
        text.push_str("[[lights]]\n\n[[lights]]\ntype = \"spot\"\nspot_cutoff = 120\n");
        let e = parse_err(&text);
        assert_eq!(
            e.to_string(),
            "scene.toml:13:15: lights[1].spot_cutoff: must be in [0, 90] or exactly 180, got 120"
        );
    }

    #[test]
    fn unknown_keys_name_the_key() {
        check(
            "[image]\nsize = [1, 1]\ncolour = [1, 1, 1]\n",
            3,
            "image.colour",
            "unknown key",
        );
        let e = parse_err("[image]\nsize = [1, 1]\ncolour = [1, 1, 1]\n");
        assert_eq!(e.column(), 1);
        check("[imag]\nsize = [1, 1]\n", 1, "imag", "unknown key");
        check("\n[[light]]\n", 2, "light", "unknown key");
        check(
            "\n\n[materials.x]\nshine = 3\n",
            4,
            "materials.x.shine",
            "unknown key",
        );
        check(
            "[[objects]]\ngenerate = {}\ntransform = [{ translate = [0, 0, 0], spin = 3 }]\n",
            3,
            "objects[0].transform[0].spin",
            "unknown key",
        );
        check(
            "[[objects]]\ngenerate = {}\nmaterial = { diffuse = [1, 1, 1], glossy = 1 }\n",
            3,
            "objects[0].material.glossy",
            "unknown key",
        );
    }

    #[test]
    fn wrong_types() {
        check(
            "[image]\nsize = 800\n",
            2,
            "image.size",
            "expected an array, got an integer",
        );
        check(
            "[image]\nsize = [800.0, 600]\n",
            2,
            "image.size[0]",
            "expected an integer",
        );
        check(
            "\n[light_model]\ntwo_side = 1\n",
            3,
            "light_model.two_side",
            "true or false",
        );
        check(
            "[camera]\neye = [0, 0, \"1\"]\n",
            2,
            "camera.eye[2]",
            "expected a number, got a string",
        );
        check(
            "[camera]\neye = [0, 0]\n",
            2,
            "camera.eye",
            "expected 3 elements, got 2",
        );
        check(
            "image = 3\n",
            1,
            "image",
            "expected a table, got an integer",
        );
        check(
            "[lights]\ntype = \"point\"\n",
            1,
            "lights",
            "array of tables ([[lights]])",
        );
        check(
            "[[objects]]\nmesh = 3\n",
            2,
            "objects[0].mesh",
            "expected a string",
        );
        check(
            "[[objects]]\ngenerate = {}\nmaterial = 3\n",
            3,
            "objects[0].material",
            "a material name",
        );
        check(
            "[[objects]]\ngenerate = { when = 1979-05-27 }\n",
            2,
            "objects[0].generate.when",
            "date",
        );
        check(
            "[light_model]\nspecular = \"gouraud\"\n",
            2,
            "light_model.specular",
            "\"blinn\", \"phong\"",
        );
        check(
            "[[objects]]\ngenerate = {}\nshading = \"smooth\"\n",
            3,
            "objects[0].shading",
            "\"flat_gl\"",
        );
        check(
            "[[objects]]\ngenerate = {}\ncull = \"both\"\n",
            3,
            "objects[0].cull",
            "got \"both\"",
        );
        check(
            "[[lights]]\ntype = \"area\"\n",
            2,
            "lights[0].type",
            "got \"area\"",
        );
        check(
            "[light_model]\nambient = [0.1, 0.1]\n",
            2,
            "light_model.ambient",
            "3 (RGB) or 4 (RGBA)",
        );
        check("[camera]\nfovy = inf\n", 2, "camera.fovy", "finite");
    }

    #[test]
    fn out_of_range_values() {
        let spot = |v: &str| format!("[[lights]]\ntype = \"spot\"\nspot_cutoff = {v}\n");
        check(
            &spot("120"),
            3,
            "lights[0].spot_cutoff",
            "[0, 90] or exactly 180, got 120",
        );
        check(&spot("-1"), 3, "lights[0].spot_cutoff", "got -1");
        check(&spot("90.5"), 3, "lights[0].spot_cutoff", "got 90.5");
        for ok in ["0", "90", "180", "45.5"] {
            parse_ok(&spot(ok));
        }
        check(
            "[[lights]]\ntype = \"spot\"\nspot_exponent = 129\n",
            3,
            "lights[0].spot_exponent",
            "[0, 128], got 129",
        );
        check(
            "[[lights]]\ntype = \"spot\"\nspot_direction = [0, 0, 0]\n",
            3,
            "lights[0].spot_direction",
            "zero vector",
        );
        check(
            "[materials.m]\nshininess = 200\n",
            2,
            "materials.m.shininess",
            "[0, 128], got 200",
        );
        check(
            "[materials.m]\nshininess = -1\n",
            2,
            "materials.m.shininess",
            "got -1",
        );
        check(
            "[[lights]]\ntype = \"point\"\nattenuation = [1, -0.5, 0]\n",
            3,
            "lights[0].attenuation[1]",
            "linear attenuation must be >= 0, got -0.5",
        );
        check(
            "[[lights]]\ntype = \"point\"\nattenuation = [0, 0, 0]\n",
            3,
            "lights[0].attenuation",
            "all zero",
        );
        check(
            "[[lights]]\ndiffuse = [1, 1.5, 1]\n",
            2,
            "lights[0].diffuse[1]",
            "channel 1 (green) must be in [0, 1], got 1.5",
        );
        check(
            "[materials.m]\nemission = [0, 0, 0, -0.1]\n",
            2,
            "materials.m.emission[3]",
            "alpha",
        );
        check(
            "[image]\nbackground = [2, 0, 0]\n",
            2,
            "image.background[0]",
            "got 2",
        );
        check(
            "[image]\nsize = [0, 600]\n",
            2,
            "image.size[0]",
            "width must be in 1..=16384, got 0",
        );
        check(
            "[image]\nsize = [800, 16385]\n",
            2,
            "image.size[1]",
            "height must be in 1..=16384, got 16385",
        );
        parse_ok("[image]\nsize = [16384, 1]\n");
        check(
            "[[lights]]\ndirection = [0, 0, 0]\n",
            2,
            "lights[0].direction",
            "zero vector",
        );
    }

    #[test]
    fn camera_errors() {
        check(
            "[camera]\nfovy = 180\n",
            2,
            "camera.fovy",
            "(0, 180) degrees, got 180",
        );
        check("[camera]\nfovy = 0\n", 2, "camera.fovy", "got 0");
        check(
            "[camera]\nfovy = 40\nnear = 0\n",
            3,
            "camera.near",
            "> 0 for a perspective camera, got 0",
        );
        check("[camera]\nnear = -1\n", 2, "camera.near", "got -1");
        check(
            "[camera]\nnear = 2\nfar = 2\n",
            3,
            "camera.far",
            "greater than near (2), got 2",
        );
        check("[camera]\nnear = 200\n", 1, "camera.far", "must be given");
        check(
            "[camera]\neye = [1, 2, 3]\n\ncenter = [1, 2, 3]\n",
            4,
            "camera.center",
            "eye and center must differ",
        );
        check(
            "[camera]\neye = [0, 0, -1]\n",
            1,
            "camera.center",
            "eye and center must differ",
        );
        check(
            "[camera]\neye = [0, 5, 0]\ncenter = [0, 0, 0]\n",
            1,
            "camera.up",
            "parallel",
        );
        check(
            "[camera]\neye = [0, 5, 0]\ncenter = [0, 0, 0]\nup = [0, -2, 0]\n",
            4,
            "camera.up",
            "parallel",
        );
        check("[camera]\nup = [0, 0, 0]\n", 2, "camera.up", "zero vector");
        check(
            "[camera]\nfovy = 40\northo = [-1, 1, -1, 1]\n",
            3,
            "camera.ortho",
            "not both",
        );
        check(
            "[camera]\northo = [1, 1, -1, 1]\n",
            2,
            "camera.ortho",
            "left and right",
        );
        check(
            "[camera]\northo = [-1, 1, 1, 1]\n",
            2,
            "camera.ortho",
            "bottom and top",
        );
        check(
            "[camera]\northo = [-1, 1, -1, 1]\nnear = 1\n",
            3,
            "camera.near",
            "near and far",
        );
        check(
            "[camera]\northo = [-1, 1, -1, 1]\nfar = -1\n",
            3,
            "camera.far",
            "near and far",
        );
        // Ortho allows near <= 0 and far < near, as glOrtho does.
        parse_ok("[camera]\northo = [-1, 1, -1, 1]\nnear = 5\nfar = -5\n");
    }

    #[test]
    fn transform_errors() {
        let obj = |t: &str| format!("[[objects]]\ngenerate = {{}}\ntransform = [{t}]\n");
        check(
            &obj("{ rotate = [30, 0, 0, 0] }"),
            3,
            "objects[0].transform[0].rotate",
            "axis",
        );
        check(
            &obj("{ rotate = [30, 0, 1] }"),
            3,
            "objects[0].transform[0].rotate",
            "4 elements",
        );
        check(
            &obj("{ scale = [1, 0, 1] }"),
            3,
            "objects[0].transform[0].scale",
            "zero",
        );
        check(
            &obj("{ scale = 0 }"),
            3,
            "objects[0].transform[0].scale",
            "zero",
        );
        check(
            &obj("{}, { translate = [0, 0, 0], scale = 2 }"),
            3,
            "objects[0].transform[0]",
            "exactly one",
        );
        check(
            &obj("{ translate = [0, 0, 0], scale = 2 }"),
            3,
            "objects[0].transform[0]",
            "exactly one",
        );
        check(
            &obj("[1, 2, 3]"),
            3,
            "objects[0].transform[0]",
            "expected a table",
        );
        let d = parse_ok(&obj("{ scale = [-1, 1, 1] }"));
        assert_eq!(
            d.objects[0].transforms,
            vec![Transform::Scale(DVec3::new(-1.0, 1.0, 1.0))]
        );
    }

    #[test]
    fn material_and_source_errors() {
        check(
            "[[objects]]\ngenerate = {}\n\nmaterial = \"red_plastik\"\n",
            4,
            "objects[0].material",
            "unknown material \"red_plastik\"",
        );
        check(
            "[[objects]]\ngenerate = {}\nback_material = \"nope\"\n",
            3,
            "objects[0].back_material",
            "unknown material",
        );
        check(
            "[materials.m]\npreset = \"mithril\"\n",
            2,
            "materials.m.preset",
            "unknown preset",
        );
        check(
            "\n[[objects]]\nmesh = \"a.obj\"\ngenerate = { cube = {} }\n",
            4,
            "objects[0]",
            "both mesh and generate",
        );
        check(
            "\n[[objects]]\nshading = \"flat\"\n",
            2,
            "objects[0]",
            "needs a mesh",
        );
        check("[[objects]]\nmesh = \"\"\n", 2, "objects[0].mesh", "empty");
        // A file material shadows a preset of the same name.
        let d = parse_ok(
            "[materials.gold]\ndiffuse = [1, 1, 0]\n[[objects]]\ngenerate = {}\nmaterial = \"gold\"\n",
        );
        assert_eq!(
            d.objects[0].material.unwrap().diffuse,
            Vec4::new(1.0, 1.0, 0.0, 1.0)
        );
        assert_eq!(
            d.objects[0].material.unwrap().specular,
            Material::default().specular
        );
    }

    #[test]
    fn light_keys_that_do_not_apply_are_errors() {
        check(
            "[[lights]]\nposition = [0, 1, 0]\n",
            2,
            "lights[0].position",
            "only for point and spot lights",
        );
        check(
            "[[lights]]\nattenuation = [1, 0, 0]\n",
            2,
            "lights[0].attenuation",
            "only for point",
        );
        check(
            "[[lights]]\ntype = \"point\"\ndirection = [0, 1, 0]\n",
            3,
            "lights[0].direction",
            "only for directional lights",
        );
        check(
            "[[lights]]\ntype = \"point\"\nspot_cutoff = 30\n",
            3,
            "lights[0].spot_cutoff",
            "only for spot lights",
        );
        check(
            "[[lights]]\nspot_exponent = 3\n",
            2,
            "lights[0].spot_exponent",
            "only for spot",
        );
    }

    #[test]
    fn syntax_errors_carry_file_line_and_column() {
        let e = parse_err("[image]\nsize = [1, 1]\n[camera\neye = [0, 0, 1]\n");
        assert!(matches!(e, SceneFileError::Syntax { .. }), "{e}");
        assert_eq!((e.line(), e.column()), (3, 8), "{e}");
        assert!(e.to_string().starts_with("scene.toml:3:8: "), "{e}");
        assert_eq!(e.path(), None);

        let e = parse_err("[image]\nsize = [1, 1]\nsize = [2, 2]\n");
        assert_eq!(e.line(), 3, "{e}");
        assert!(e.message().contains("duplicate key"), "{e}");

        let e = parse_err("a = \"unterminated\n");
        assert_eq!(e.line(), 1, "{e}");
        assert!(!e.message().contains('\n'));
    }

    #[test]
    fn columns_count_characters() {
        let e = parse_err("[materials.\"é\"]\nshininess = 1\ncolor = 3\n");
        assert_eq!((e.line(), e.column()), (3, 1), "{e}");
        let e = parse_err("[materials]\n\"é\" = { shininess = 200 }\n");
        assert_eq!((e.line(), e.column()), (2, 21), "{e}");
        assert_eq!(e.path(), Some("materials.é.shininess"));
        let e =
            parse_err("[[objects]]\ngenerate = {}\nmaterial = { diffuse = [1, 1, 1], x = 1 }\n");
        assert_eq!(e.column(), 35, "{e}");
    }

    #[test]
    fn optics_fields_and_the_environment() {
        let d = parse_ok(
            r#"
[environment]
type = "checker"
ground = [0, 0, 0]
square = 2

[[objects]]
generate = {}
reflectivity = 0.25

[[objects]]
generate = {}
ior = 1.5
fresnel = "schlick"
tint = [1, 0.5, 0]

[[objects]]
generate = {}
anisotropy = { alpha_t = 0.1, alpha_b = 0.5, tangent = [0, 1, 0] }

[[objects]]
generate = {}
anisotropy = { alpha_t = 0.2, alpha_b = 0.2, tangent = "radial" }
"#,
        );
        let o: Vec<_> = d.objects.iter().map(|o| o.optics.unwrap()).collect();
        assert_eq!(o[0].reflectivity, 0.25);
        assert_eq!(o[0].ior, None);
        // ior alone: the environment at full weight
        assert_eq!((o[1].reflectivity, o[1].ior), (1.0, Some(1.5)));
        assert_eq!(o[1].fresnel, FresnelMode::Schlick);
        assert_eq!(o[1].tint, glam::Vec3::new(1.0, 0.5, 0.0));
        assert_eq!(o[2].reflectivity, 0.0);
        assert_eq!(
            o[2].anisotropy,
            Some(Anisotropy {
                alpha_t: 0.1,
                alpha_b: 0.5,
                tangent: TangentSource::Direction(DVec3::Y),
            })
        );
        assert_eq!(o[3].anisotropy.unwrap().tangent, TangentSource::Radial);
        let Some(EnvironmentDesc::Procedural(env)) = &d.environment else {
            panic!("{:?}", d.environment);
        };
        assert!(env.background);
        let EnvMap::Checker { ground, square, .. } = &env.map else {
            panic!("{env:?}");
        };
        assert_eq!((ground[0], *square), (glam::Vec3::ZERO, 2.0));
        let scene = d
            .resolve(|_, _| Ok::<_, ()>(vec![(unit_triangle(), None)]))
            .unwrap();
        assert_eq!(scene.environment.as_ref(), Some(env));
        assert_eq!(scene.objects[1].optics, Some(o[1]));
        // no optics, no environment: None
        let plain = parse_ok("[[objects]]\ngenerate = {}\n");
        assert_eq!(plain.objects[0].optics, None);
        assert_eq!(plain.environment, None);
        // an image environment is left to the caller
        let d =
            parse_ok("[environment]\ntype = \"image\"\nimage = \"sky.png\"\nbackground = false\n");
        let env = d.environment.as_ref().unwrap();
        assert_eq!(env.procedural(), None);
        assert_eq!(
            env.image_path(Path::new("/scenes/a.toml")),
            Some(PathBuf::from("/scenes/sky.png"))
        );
        assert!(!env.with_image(Image::filled(2, 1, [0; 4])).background);
        assert_eq!(d.environment_context(), "scene.toml:3:1: environment.image");
    }

    #[test]
    fn optics_errors() {
        let obj = |fields: &str| format!("[[objects]]\ngenerate = {{}}\n{fields}\n");
        check(
            &obj("reflectivity = 1.5"),
            3,
            "objects[0].reflectivity",
            "[0, 1]",
        );
        check(&obj("ior = 0"), 3, "objects[0].ior", "(0, 10]");
        check(
            &obj("fresnel = \"exact\""),
            3,
            "objects[0].fresnel",
            "give ior",
        );
        check(&obj("tint = [1, 1, 1]"), 3, "objects[0].tint", "give ior");
        check(
            &obj("ior = 1.5\nfresnel = \"fast\""),
            4,
            "objects[0].fresnel",
            "\"schlick\"",
        );
        check(
            &obj("anisotropy = { alpha_t = 0.1, alpha_b = 0.5 }"),
            3,
            "objects[0].anisotropy.tangent",
            "required",
        );
        check(
            &obj("anisotropy = { alpha_t = 0, alpha_b = 0.5, tangent = \"radial\" }"),
            3,
            "objects[0].anisotropy.alpha_t",
            "(0, 1]",
        );
        check(
            &obj("anisotropy = { alpha_t = 0.1, alpha_b = 0.5, tangent = [0, 0, 0] }"),
            3,
            "objects[0].anisotropy.tangent",
            "zero",
        );
        check(
            &obj("anisotropy = { alpha_t = 0.1, alpha_b = 0.5, tangent = \"up\" }"),
            3,
            "objects[0].anisotropy.tangent",
            "\"texcoords\"",
        );
        check(
            &obj("anisotropy = { alpha_t = 0.1, alpha_b = 0.5, tangent = 1, x = 2 }"),
            3,
            "objects[0].anisotropy.x",
            "unknown key",
        );
        check(
            "[environment]\ntype = \"gradient\"\nsquare = 2\n",
            3,
            "environment.square",
            "does not apply",
        );
        check(
            "[environment]\ntype = \"image\"\n",
            1,
            "environment.image",
            "required",
        );
        check(
            "[environment]\ntype = \"cube\"\n",
            2,
            "environment.type",
            "\"checker\"",
        );
        check(
            "[environment]\ntype = \"checker\"\nsquare = -1\n",
            3,
            "environment.square",
            "> 0",
        );
        check(
            "[environment]\nsky_zenith = [2, 0, 0]\n",
            2,
            "environment.sky_zenith[0]",
            "[0, 1]",
        );
    }

    #[test]
    fn every_example_scene_parses() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/scenes");
        let mut count = 0;
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_some_and(|e| e == "toml") {
                let text = std::fs::read_to_string(&path).unwrap();
                let d = parse(&text, &path.display().to_string()).unwrap_or_else(|e| panic!("{e}"));
                assert!(!d.objects.is_empty(), "{}", path.display());
                for o in &d.objects {
                    assert!(
                        matches!(o.source, MeshSource::Generate(_)),
                        "{}",
                        path.display()
                    );
                }
                count += 1;
            }
        }
        assert!(
            count >= 2,
            "only {count} example scenes in {}",
            dir.display()
        );
    }
}

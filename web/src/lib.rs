//! The polyshade playground: the library compiled to WebAssembly for a static page
//! (web/static), rendering on the CPU into a canvas, no WebGL.
//!
//! The page keeps its controls as a [`state::State`], writes it as a scene file
//! ([`state::scene_toml`]) and renders that text here ([`render_toml`]) the way
//! `polyshade render scene.toml -o out.png` does: the same parser, the same mesh
//! loaders (from the bytes of the page's file input), the same normals, the same
//! opaque-image rule and the same renderer, single-threaded and on the scalar
//! lanes, which give the native SIMD paths' bytes.

pub mod gl;
pub mod state;

use glam::DVec3;
use polyshade::generate::{generate, Generator};
use polyshade::mesh::{NormalWeighting, DEFAULT_CREASE_DEG};
use polyshade::render::{render_supersampled, RenderOptions, MAX_PIXELS};
use polyshade::scene::{Object, Scene, Shading, MAX_IMAGE_SIDE};
use polyshade::scene_file::MeshSource;
use polyshade::{Image, Material, Mesh};
use state::{Extent, State};
use std::collections::HashMap;
use std::sync::Arc;
use wasm_bindgen::prelude::*;

/// The name scene-file errors give the page's scene.
pub const SCENE_NAME: &str = "scene.toml";

/// The parts of a mesh, each with the material its file gives it.
pub type Parts = Vec<(Arc<Mesh>, Option<Material>)>;

/// The meshes the page draws: the one mesh file it was given, and the generated
/// shapes it has made (by their generator text).
#[derive(Default)]
pub struct Meshes {
    file: Option<(String, Parts)>,
    generated: HashMap<String, Arc<Mesh>>,
}

/// Normals as `polyshade render` computes them for a mesh without its own: by
/// face, crease angle 60 degrees (its defaults).
fn prepare(mut mesh: Mesh, facets: &[glam::Vec3]) -> Mesh {
    if !mesh.has_normals() {
        mesh.compute_creased_normals(NormalWeighting::Uniform, DEFAULT_CREASE_DEG, facets);
    }
    mesh
}

impl Meshes {
    /// Loads a mesh file from its bytes with the command line's loaders. On an error
    /// (the loader's text) the previous mesh stays. Returns a one-line summary and
    /// the loader's warnings.
    pub fn load(&mut self, name: &str, bytes: &[u8]) -> Result<(String, Vec<String>), String> {
        let model = polyshade::io::load_model_from_bytes(bytes, name).map_err(|e| e.to_string())?;
        let summary = format!(
            "{name}: {} triangles, {} vertices, {} part{}",
            model.triangle_count(),
            model.vertex_count(),
            model.parts.len(),
            if model.parts.len() == 1 { "" } else { "s" }
        );
        let parts = model
            .parts
            .into_iter()
            .map(|p| (Arc::new(prepare(p.mesh, &p.facet_normals)), p.material))
            .collect();
        self.file = Some((name.to_string(), parts));
        Ok((summary, model.warnings))
    }

    /// Whether the mesh file has materials of its own.
    pub fn file_has_materials(&self) -> bool {
        self.file
            .as_ref()
            .is_some_and(|(_, parts)| parts.iter().any(|p| p.1.is_some()))
    }

    fn generated(&mut self, spec: &serde_json::Value) -> Result<Arc<Mesh>, String> {
        let key = spec.to_string();
        if let Some(m) = self.generated.get(&key) {
            return Ok(m.clone());
        }
        let g = Generator::from_json(spec, "generate").map_err(|e| e.to_string())?;
        let mesh = Arc::new(prepare(generate(&g).map_err(|e| e.to_string())?, &[]));
        // a few shapes are kept: the ones a tessellation slider passes are not
        if self.generated.len() >= 8 {
            self.generated.clear();
        }
        self.generated.insert(key, mesh.clone());
        Ok(mesh)
    }

    fn parts(&mut self, source: &MeshSource) -> Result<Parts, String> {
        match source {
            MeshSource::File(path) => match &self.file {
                Some((name, parts)) if path.as_os_str() == name.as_str() => Ok(parts.clone()),
                _ => Err(format!(
                    "{}: no such mesh on the page (open the file with the file input)",
                    path.display()
                )),
            },
            MeshSource::Generate(spec) => Ok(vec![(self.generated(spec)?, None)]),
        }
    }

    /// The bounding sphere of what the state draws (the camera orbits its center).
    pub fn extent(&mut self, state: &State) -> Result<Extent, String> {
        let objects: Vec<Object> = match state.mesh.kind.as_str() {
            "builtin" => polyshade::builtin::builtin_scene(1, 1).objects,
            "file" => {
                let parts = self.parts(&MeshSource::File(state.mesh.file.clone().into()))?;
                parts
                    .into_iter()
                    .map(|(m, _)| Object::new(m, Material::default(), Shading::Phong))
                    .collect()
            }
            _ => {
                let text = format!("g = {}", state::generate_spec(&state.mesh));
                let spec = parse_generate(&text)?;
                let mesh = self.generated(&spec)?;
                vec![Object::new(mesh, Material::default(), Shading::Phong)]
            }
        };
        let (center, radius) =
            polyshade::autoframe::bounding_sphere(&objects).unwrap_or((DVec3::ZERO, 1.0));
        Ok(Extent { center, radius })
    }

    /// The scene of a scene file's text, at `size` when given (the page renders
    /// smaller while a control is dragged), as `polyshade render` resolves it.
    pub fn scene(&mut self, text: &str, size: Option<(u32, u32)>) -> Result<Scene, String> {
        let mut desc = polyshade::scene_file::parse(text, SCENE_NAME).map_err(|e| e.to_string())?;
        if let Some((w, h)) = size {
            desc.set_size(w, h);
        }
        desc.resolve(|source, index| {
            self.parts(source)
                .map_err(|e| format!("{}: {e}", desc.source_context(index)))
        })
    }
}

/// The JSON form of a `generate = ...` line, as the scene parser hands it on.
fn parse_generate(line: &str) -> Result<serde_json::Value, String> {
    let text = format!("[[objects]]\n{}\n", line.replacen("g = ", "generate = ", 1));
    let desc = polyshade::scene_file::parse(&text, SCENE_NAME).map_err(|e| e.to_string())?;
    match desc.objects.first().map(|o| &o.source) {
        Some(MeshSource::Generate(spec)) => Ok(spec.clone()),
        _ => Err("not a generated shape".into()),
    }
}

/// The largest supersampling factor up to `aa` that fits the renderer's limits (the
/// command line's rule).
pub fn fit_aa(width: u32, height: u32, aa: u32) -> u32 {
    let fits = |a: u32| {
        let (w, h) = (width as u64 * a as u64, height as u64 * a as u64);
        w <= MAX_IMAGE_SIDE as u64 && h <= MAX_IMAGE_SIDE as u64 && w * h <= MAX_PIXELS
    };
    (1..=aa.max(1)).rev().find(|&a| fits(a)).unwrap_or(1)
}

/// Renders a scene as `polyshade render` does: on an opaque background the image is
/// opaque (the materials' alpha dropped), supersampled `aa` x `aa`.
pub fn render_scene(mut scene: Scene, aa: u32) -> Result<Image, String> {
    let opaque = scene.clear_color.w >= 1.0;
    if opaque {
        for o in &mut scene.objects {
            o.material.diffuse.w = 1.0;
            o.back_material.diffuse.w = 1.0;
        }
    }
    let aa = fit_aa(scene.width, scene.height, aa);
    let options = RenderOptions {
        threads: Some(1),
        ..RenderOptions::default()
    };
    let mut rendered = render_supersampled(&scene, aa, &options).map_err(|e| e.to_string())?;
    if opaque {
        for p in rendered.image.data.chunks_exact_mut(4) {
            p[3] = 255;
        }
    }
    Ok(rendered.image)
}

/// Renders a scene file's text with the page's meshes.
pub fn render_toml(
    meshes: &mut Meshes,
    text: &str,
    size: Option<(u32, u32)>,
    aa: u32,
) -> Result<Image, String> {
    render_scene(meshes.scene(text, size)?, aa)
}

fn js(e: String) -> JsError {
    JsError::new(&e)
}

fn state_of(json: &str) -> Result<State, JsError> {
    serde_json::from_str(json).map_err(|e| JsError::new(&format!("the page's state: {e}")))
}

/// The page's handle on the renderer and its meshes.
#[wasm_bindgen]
#[derive(Default)]
pub struct Playground {
    meshes: Meshes,
}

#[wasm_bindgen]
impl Playground {
    #[wasm_bindgen(constructor)]
    pub fn new() -> Playground {
        Playground::default()
    }

    /// Loads a mesh file's bytes; returns `{summary, warnings}` as JSON, or the
    /// loader's error (the previous mesh stays).
    pub fn load_mesh(&mut self, name: &str, bytes: &[u8]) -> Result<String, JsError> {
        let (summary, warnings) = self.meshes.load(name, bytes).map_err(js)?;
        Ok(serde_json::json!({
            "summary": summary,
            "warnings": warnings,
            "materials": self.meshes.file_has_materials(),
        })
        .to_string())
    }

    /// The scene file of a state (JSON).
    pub fn scene_toml(&mut self, state_json: &str) -> Result<String, JsError> {
        let state = state_of(state_json)?;
        let extent = self.meshes.extent(&state).map_err(js)?;
        Ok(state::scene_toml(&state, extent))
    }

    /// Renders a scene file's text at `width` x `height` (the file's size when 0),
    /// `aa` x `aa` supersampled: RGBA8, top row first.
    pub fn render(
        &mut self,
        toml: &str,
        width: u32,
        height: u32,
        aa: u32,
    ) -> Result<Vec<u8>, JsError> {
        let size = (width > 0 && height > 0).then_some((width, height));
        Ok(render_toml(&mut self.meshes, toml, size, aa)
            .map_err(js)?
            .data)
    }

    /// The OpenGL 1.x calls that set up a scene file's state and draw it.
    pub fn gl_calls(&mut self, toml: &str) -> Result<String, JsError> {
        let scene = self.meshes.scene(toml, None).map_err(js)?;
        Ok(gl::gl_calls(&scene))
    }

    /// The default state, as JSON.
    pub fn default_state() -> String {
        serde_json::to_string(&State::default()).unwrap_or_default()
    }

    /// A state read from JSON (missing fields take their defaults), as JSON.
    pub fn normalize_state(state_json: &str) -> Result<String, JsError> {
        Ok(serde_json::to_string(&state_of(state_json)?).unwrap_or_default())
    }

    /// The state showing the built-in scene, from the page's current one.
    pub fn builtin_state(state_json: &str) -> Result<String, JsError> {
        let state = state::builtin_state(&state_of(state_json)?);
        Ok(serde_json::to_string(&state).unwrap_or_default())
    }

    /// The named material presets.
    pub fn preset_names() -> Vec<String> {
        polyshade::materials::preset_names()
            .iter()
            .map(|s| s.to_string())
            .collect()
    }

    /// A preset's colors and shininess (the page's material form) as JSON, or
    /// nothing for an unknown name.
    pub fn preset(name: &str) -> Option<String> {
        let m = polyshade::materials::preset(name)?;
        serde_json::to_string(&state::MaterialState::of(name, &m)).ok()
    }
}

#[cfg(test)]
mod tests;

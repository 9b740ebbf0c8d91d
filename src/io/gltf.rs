//! glTF 2.0 meshes, `.gltf` (JSON with external or data-URI buffers) and `.glb`.
//!
//! The `gltf` crate parses the JSON and the GLB container; everything else is read here
//! from its JSON tree, because the crate's accessor reader and buffer importer trust the
//! file: `Reader` slices buffers with unchecked view/accessor ranges (a panic on a
//! lying file), `import_buffers` unwraps the percent-decoding of a URI, and the GLB
//! header parser subtracts 12 from the declared length without checking it. So the
//! GLB header is checked before the crate sees it, buffers are resolved here (base64
//! data URIs, files relative to `base_dir`, the GLB `BIN` chunk), and every accessor,
//! buffer view and buffer range is checked, in 64-bit arithmetic, before it is read.
//!
//! # What is read
//!
//! The nodes of the default scene (`scene`, else scene 0; with no scene at all, every
//! mesh untransformed, with a warning), with their transforms (`matrix` or TRS)
//! composed down the hierarchy. Every primitive of mode TRIANGLES, TRIANGLE_STRIP or
//! TRIANGLE_FAN becomes a [`Part`] named after its mesh: POSITION (VEC3,
//! required), NORMAL (VEC3), TEXCOORD_0 (VEC2), COLOR_0 (VEC3 or VEC4, float or
//! normalized unsigned byte/short; times the material's `baseColorFactor`, which is
//! how glTF combines them, so a white COLOR_0 keeps the material's color; they become
//! the mesh's vertex colors, [`Mesh::colors`]), and indices of u8, u16 or u32 (or
//! none: the vertices in order). Attributes are floats or, as `KHR_mesh_quantization`
//! allows, (normalized) 8- and 16-bit integers; the node transform dequantizes them,
//! as gltfpack writes it.
//! Positions are transformed by the node's world matrix, normals by the inverse
//! transpose of its upper 3x3 (then renormalized); a world matrix with a negative
//! determinant flips the triangles so that front faces stay counter-clockwise, as the
//! glTF specification says. Points and lines are skipped with a warning; sparse
//! accessors are an error; skinned meshes and morph targets are drawn in the bind
//! pose (the base shape under the node transform) with a warning. A file with no
//! nodes (or no meshes) is an empty model with a warning.
//!
//! # Extensions and versions
//!
//! `EXT_meshopt_compression` buffer views are decoded with the `meshopt` crate (the
//! reference decoder, filters included) before any accessor reads them; the fallback
//! buffer they point into is never read. A file that requires an extension outside
//! `SUPPORTED_REQUIRED` (Draco's `KHR_draco_mesh_compression`, say), or that is not
//! glTF 2.x, is an error naming the extension or the version.
//!
//! # Materials: PBR metallic-roughness to Blinn-Phong
//!
//! glMaterial has no metallic-roughness model, so each glTF material becomes this
//! approximation (baseColor = `baseColorFactor`, the base color texture is ignored
//! with a warning; other textures are ignored silently):
//!
//! ```text
//! diffuse   = baseColor.rgb * (1 - metallic), alpha = baseColor.a
//! specular  = mix(0.04, baseColor.rgb, metallic)      (the F0 of the metal workflow)
//! ambient   = diffuse
//! emission  = emissiveFactor
//! alpha     = roughness^2
//! shininess = clamp(2 / alpha^2 - 2, 0, 128)           (Beckmann-Phong equivalence)
//! ```
//!
//! A primitive without a material gets `None` (the renderer's default material).

use std::borrow::Cow;
use std::path::Path;

use ::gltf as gltf_crate;
use glam::{Mat3, Mat4, Quat, Vec2, Vec3, Vec4};
use gltf_crate::json;
use gltf_crate::json::accessor::{ComponentType, Type};
use gltf_crate::json::mesh::{Mode, Semantic};
use gltf_crate::json::validation::Checked;

use super::{checked_part, plural, LoadError, Model, Part};
use crate::lighting::Material;
use crate::mesh::Mesh;

/// Parses a `.gltf` or `.glb` file held in memory; `file` names it in errors, and
/// `base_dir` is where external buffer files are looked up (none: they are errors).
pub fn parse(bytes: &[u8], file: &str, base_dir: Option<&Path>) -> Result<Model, LoadError> {
    let bad = |m: String| LoadError::invalid(file, m);
    let bytes = if bytes.starts_with(b"glTF") {
        check_glb_header(bytes).map_err(bad)?
    } else {
        bytes
    };
    let gltf = gltf_crate::Gltf::from_slice_without_validation(bytes).map_err(|e| {
        // a glTF 1.0 file (objects where 2.0 has arrays) fails to parse: say so
        match declared_version(bytes) {
            Some(v) if !v.starts_with('2') => bad(unsupported_version(&v)),
            _ => bad(format!("not a valid glTF file: {e}")),
        }
    })?;
    let root = gltf.document.as_json();
    if !root.asset.version.starts_with('2') {
        return Err(bad(unsupported_version(&root.asset.version)));
    }
    for name in &root.extensions_required {
        if !SUPPORTED_REQUIRED.contains(&name.as_str()) {
            return Err(bad(unsupported_extension(name)));
        }
    }
    let mut warnings = Vec::new();
    let buffers = load_buffers(root, gltf.blob.as_deref(), file, base_dir, &mut warnings)?;
    let decoded = decode_meshopt_views(root, &buffers).map_err(bad)?;
    let mut loader = Loader {
        file,
        root,
        buffers: &buffers,
        decoded: &decoded,
        warnings,
        warned_texture: false,
        parts: Vec::new(),
    };
    // (node, world matrix), depth first in document order.
    let mut stack: Vec<(usize, Mat4)> = Vec::new();
    let scene = root
        .scene
        .map(|s| s.value())
        .or((!root.scenes.is_empty()).then_some(0));
    match scene {
        Some(s) => {
            let scene = root.scenes.get(s).ok_or_else(|| {
                bad(format!(
                    "the default scene is {s}, but there are {} scenes",
                    root.scenes.len()
                ))
            })?;
            for n in scene.nodes.iter().rev() {
                stack.push((n.value(), Mat4::IDENTITY));
            }
        }
        None => {
            if !root.meshes.is_empty() {
                loader.warnings.push(format!(
                    "{file}: no scene; every mesh is loaded untransformed"
                ));
            }
            for m in 0..root.meshes.len() {
                loader.mesh(m, Mat4::IDENTITY)?;
            }
        }
    }
    let mut visited = vec![false; root.nodes.len()];
    while let Some((n, parent)) = stack.pop() {
        let node = root.nodes.get(n).ok_or_else(|| {
            bad(format!(
                "the scene refers to node {n}, but there are {} nodes",
                root.nodes.len()
            ))
        })?;
        match visited.get_mut(n) {
            Some(v) if *v => {
                loader.warnings.push(format!(
                    "{file}: node {n} is reached twice (the node graph is not a tree); \
                     the second time is skipped"
                ));
                continue;
            }
            Some(v) => *v = true,
            None => {}
        }
        let world = parent * local_transform(node);
        if let Some(m) = node.mesh {
            if node.skin.is_some() {
                loader.warnings.push(format!(
                    "{file}: node {n} is skinned; its mesh is drawn in the bind pose (skins are not animated)"
                ));
            }
            loader.mesh(m.value(), world)?;
        }
        for c in node.children.iter().flatten().rev() {
            stack.push((c.value(), world));
        }
    }
    if loader.parts.is_empty() {
        let why = if root.nodes.is_empty() {
            "no nodes"
        } else {
            "no node with a triangle mesh"
        };
        loader.warnings.push(format!(
            "{file}: the glTF has {why}; there is nothing to draw"
        ));
    }
    Ok(Model {
        parts: loader.parts,
        warnings: loader.warnings,
    })
}

/// The extensions a file may require: the two that change how geometry is stored,
/// which are read here, and the texture ones (textures are not drawn anyway).
const SUPPORTED_REQUIRED: &[&str] = &[
    "KHR_mesh_quantization",
    "EXT_meshopt_compression",
    "KHR_texture_transform",
    "KHR_texture_basisu",
    "EXT_texture_webp",
    "EXT_texture_avif",
];

fn unsupported_extension(name: &str) -> String {
    match name {
        "KHR_draco_mesh_compression" => "the file requires KHR_draco_mesh_compression \
            (Draco-compressed geometry), which polyshade cannot decode; export it without \
            Draco, or with meshopt compression (gltfpack -c) instead"
            .to_owned(),
        _ => {
            format!("the file requires the glTF extension {name}, which polyshade does not support")
        }
    }
}

fn unsupported_version(version: &str) -> String {
    format!(
        "glTF version {version:?}: only glTF 2.0 is supported (convert older files, e.g. \
         with the Khronos glTF 1.0 to 2.0 converters)"
    )
}

/// `asset.version` of a glTF JSON document that the crate could not parse.
fn declared_version(bytes: &[u8]) -> Option<String> {
    let json: serde_json::Value = serde_json::from_slice(bytes).ok()?;
    match json.get("asset")?.get("version")? {
        serde_json::Value::String(v) => Some(v.clone()),
        v => Some(v.to_string()),
    }
}

/// The `EXT_meshopt_compression` object of a buffer view or buffer, if any.
fn meshopt_extension(
    others: Option<&serde_json::Map<String, serde_json::Value>>,
) -> Option<&serde_json::Map<String, serde_json::Value>> {
    others?.get("EXT_meshopt_compression")?.as_object()
}

/// How much larger than its compressed bytes a meshopt stream may claim to decode:
/// the vertex codec's best case (a constant stream) is a few header bits per 16
/// bytes, the index codecs need at least a byte per triangle or index. Checked before
/// anything is allocated, so a lying count cannot exhaust memory.
const MESHOPT_MAX_RATIO: u64 = 1024;

/// The decoded data of every buffer view compressed with `EXT_meshopt_compression`
/// (`None` for the others), decoded by the `meshopt` crate (the reference C++
/// decoder, which checks its input), filters included.
fn decode_meshopt_views(
    root: &json::Root,
    buffers: &[Cow<'_, [u8]>],
) -> Result<Vec<Option<Vec<u8>>>, String> {
    let mut out = Vec::with_capacity(root.buffer_views.len());
    for (vi, view) in root.buffer_views.iter().enumerate() {
        let Some(ext) = meshopt_extension(view.extensions.as_ref().map(|e| &e.others)) else {
            out.push(None);
            continue;
        };
        let at = format!("buffer view {vi} (EXT_meshopt_compression)");
        let int = |key: &str| -> Result<Option<u64>, String> {
            match ext.get(key) {
                None => Ok(None),
                Some(v) => v
                    .as_u64()
                    .map(Some)
                    .ok_or_else(|| format!("{at}: {key} is {v}, not a non-negative integer")),
            }
        };
        let need = |key: &str| int(key)?.ok_or_else(|| format!("{at}: {key} is missing"));
        let text = |key: &str, default: &'static str| -> Result<String, String> {
            match ext.get(key) {
                None => Ok(default.to_owned()),
                Some(serde_json::Value::String(s)) => Ok(s.clone()),
                Some(v) => Err(format!("{at}: {key} is {v}, not a string")),
            }
        };
        let buffer = need("buffer")?;
        let offset = int("byteOffset")?.unwrap_or(0);
        let length = need("byteLength")?;
        let stride = need("byteStride")?;
        let count = need("count")?;
        let mode = text("mode", "")?;
        let filter = text("filter", "NONE")?;
        let data = buffers.get(buffer as usize).ok_or_else(|| {
            format!(
                "{at}: buffer {buffer}, but there are {} buffers",
                buffers.len()
            )
        })?;
        let end = offset.saturating_add(length);
        let src = data
            .get(offset as usize..end.min(usize::MAX as u64) as usize)
            .ok_or_else(|| {
                format!(
                    "{at}: bytes {offset}..{end} of buffer {buffer}, which has {} bytes",
                    data.len()
                )
            })?;
        let size = count.saturating_mul(stride);
        if size != view.byte_length.0 {
            return Err(format!(
                "{at}: count {count} x byteStride {stride} = {size} bytes, but the view declares byteLength {}",
                view.byte_length.0
            ));
        }
        if size
            > MESHOPT_MAX_RATIO
                .saturating_mul(length)
                .saturating_add(4096)
        {
            return Err(format!(
                "{at}: {length} compressed bytes cannot decode to the {size} bytes declared"
            ));
        }
        let (count, stride) = (count as usize, stride as usize); // bounded just above
        let undecodable = |e: meshopt::Error| format!("{at}: the {mode} data does not decode: {e}");
        let bytes = match mode.as_str() {
            "ATTRIBUTES" => {
                if stride == 0 || !stride.is_multiple_of(4) || stride > 256 {
                    return Err(format!(
                        "{at}: byteStride {stride} for ATTRIBUTES (a multiple of 4 up to 256)"
                    ));
                }
                decode_attributes(src, count, stride, &filter).map_err(|e| match e {
                    Some(e) => undecodable(e),
                    None => format!("{at}: filter {filter} with byteStride {stride} is not valid"),
                })?
            }
            "TRIANGLES" | "INDICES" => {
                if filter != "NONE" {
                    return Err(format!("{at}: filter {filter} on {mode} data"));
                }
                if mode == "TRIANGLES" && !count.is_multiple_of(3) {
                    return Err(format!(
                        "{at}: TRIANGLES with a count of {count}, not a multiple of 3"
                    ));
                }
                let tri = mode == "TRIANGLES";
                match stride {
                    2 if tri => words(meshopt::decode_index_buffer::<u16>(src, count)),
                    4 if tri => words(meshopt::decode_index_buffer::<u32>(src, count)),
                    2 => words(meshopt::decode_index_sequence::<u16>(src, count)),
                    4 => words(meshopt::decode_index_sequence::<u32>(src, count)),
                    _ => return Err(format!("{at}: byteStride {stride} for {mode} (2 or 4)")),
                }
                .map_err(undecodable)?
            }
            m => {
                return Err(format!(
                    "{at}: unknown mode {m:?} (ATTRIBUTES, TRIANGLES or INDICES)"
                ))
            }
        };
        out.push(Some(bytes));
    }
    Ok(out)
}

/// Little-endian bytes of decoded indices.
fn words<T: IndexBytes>(decoded: meshopt::Result<Vec<T>>) -> meshopt::Result<Vec<u8>> {
    Ok(decoded?.iter().flat_map(|w| w.le_bytes()).collect())
}

trait IndexBytes {
    fn le_bytes(&self) -> Vec<u8>;
}

impl IndexBytes for u16 {
    fn le_bytes(&self) -> Vec<u8> {
        self.to_le_bytes().to_vec()
    }
}

impl IndexBytes for u32 {
    fn le_bytes(&self) -> Vec<u8> {
        self.to_le_bytes().to_vec()
    }
}

/// One vertex of `N` 4-byte words: the element type the generic decoder fills.
#[derive(Clone, Copy)]
#[repr(transparent)]
struct Vertex<const N: usize>([u32; N]);

impl<const N: usize> Default for Vertex<N> {
    fn default() -> Self {
        Vertex([0; N])
    }
}

/// Decodes an ATTRIBUTES stream of `count` vertices of `stride` bytes (a multiple
/// of 4, at most 256) and applies its filter; `Err(None)` for a filter that does not
/// fit the stride.
fn decode_attributes(
    src: &[u8],
    count: usize,
    stride: usize,
    filter: &str,
) -> Result<Vec<u8>, Option<meshopt::Error>> {
    fn run<const N: usize>(
        src: &[u8],
        count: usize,
        filter: &str,
    ) -> Result<Vec<u8>, Option<meshopt::Error>> {
        let mut v: Vec<Vertex<N>> = meshopt::decode_vertex_buffer(src, count).map_err(Some)?;
        // the decoder writes bytes in file order: native-endian words give them back
        let bytes = |v: &[Vertex<N>]| -> Vec<u8> {
            v.iter()
                .flat_map(|w| w.0)
                .flat_map(u32::to_ne_bytes)
                .collect()
        };
        match (filter, N) {
            ("NONE", _) => Ok(bytes(&v)),
            ("EXPONENTIAL", _) => {
                let mut words: Vec<[u32; N]> = v.iter().map(|w| w.0).collect();
                meshopt::decode_filter_exp(&mut words);
                v = words.into_iter().map(Vertex).collect();
                Ok(bytes(&v))
            }
            ("OCTAHEDRAL" | "COLOR", 1) => {
                let mut c: Vec<[i8; 4]> = bytes(&v)
                    .chunks_exact(4)
                    .map(|b| [b[0], b[1], b[2], b[3]].map(|x| x as i8))
                    .collect();
                if filter == "OCTAHEDRAL" {
                    meshopt::decode_filter_oct(&mut c);
                } else {
                    let mut u: Vec<[u8; 4]> = c.iter().map(|x| x.map(|b| b as u8)).collect();
                    meshopt::decode_filter_color(&mut u);
                    return Ok(u.into_iter().flatten().collect());
                }
                Ok(c.into_iter().flatten().map(|x| x as u8).collect())
            }
            ("OCTAHEDRAL" | "QUATERNION" | "COLOR", 2) => {
                let mut c: Vec<[i16; 4]> = bytes(&v)
                    .chunks_exact(8)
                    .map(|b| [0, 2, 4, 6].map(|k| i16::from_ne_bytes([b[k], b[k + 1]])))
                    .collect();
                match filter {
                    "OCTAHEDRAL" => meshopt::decode_filter_oct(&mut c),
                    "QUATERNION" => meshopt::decode_filter_quat(&mut c),
                    _ => {
                        let mut u: Vec<[u16; 4]> = c.iter().map(|x| x.map(|w| w as u16)).collect();
                        meshopt::decode_filter_color(&mut u);
                        return Ok(u.into_iter().flatten().flat_map(u16::to_ne_bytes).collect());
                    }
                }
                Ok(c.into_iter().flatten().flat_map(i16::to_ne_bytes).collect())
            }
            _ => Err(None),
        }
    }
    macro_rules! by_words {
        ($($n:literal)*) => {
            match stride / 4 {
                $($n => run::<$n>(src, count, filter),)*
                _ => Err(None),
            }
        };
    }
    by_words!(1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30
        31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59
        60 61 62 63 64)
}

/// Checks the 12-byte GLB header (the crate underflows on a declared length below 12)
/// and returns the bytes it declares.
fn check_glb_header(bytes: &[u8]) -> Result<&[u8], String> {
    let word = |i: usize| {
        bytes
            .get(i..i + 4)
            .and_then(|b| <[u8; 4]>::try_from(b).ok())
            .map(u32::from_le_bytes)
    };
    let (Some(version), Some(length)) = (word(4), word(8)) else {
        return Err(format!(
            "GLB header needs 12 bytes, the file has {}",
            bytes.len()
        ));
    };
    if version != 2 {
        return Err(format!("GLB version {version}, only 2 is supported"));
    }
    let length = length as usize;
    if length < 20 || length > bytes.len() {
        return Err(format!(
            "GLB header declares {length} bytes, but the file has {} (and a GLB needs at least 20)",
            bytes.len()
        ));
    }
    // The chunks must lie inside the declared length: the JSON chunk at byte 12, then
    // an optional BIN chunk (the glTF crate reports these without the offsets).
    let mut at = 12u64;
    for (index, kind) in ["JSON", "BIN"].iter().enumerate() {
        if at + 8 > length as u64 {
            if index == 0 {
                return Err("GLB has no JSON chunk at byte 12".to_owned());
            }
            break;
        }
        let chunk_len = word(at as usize).unwrap_or(0) as u64;
        let end = at + 8 + chunk_len;
        if end > length as u64 {
            return Err(format!(
                "GLB {kind} chunk at byte {at} declares {chunk_len} bytes, but only {} follow it in the {length} bytes of the file",
                length as u64 - at - 8
            ));
        }
        at = end;
    }
    bytes
        .get(..length)
        .ok_or_else(|| "GLB length out of range".to_owned())
}

/// The data of every buffer: the GLB blob, a base64 data URI or a file next to the
/// glTF file.
fn load_buffers<'a>(
    root: &json::Root,
    blob: Option<&'a [u8]>,
    file: &str,
    base_dir: Option<&Path>,
    warnings: &mut Vec<String>,
) -> Result<Vec<Cow<'a, [u8]>>, LoadError> {
    let mut out = Vec::with_capacity(root.buffers.len());
    for (i, b) in root.buffers.iter().enumerate() {
        let fallback = meshopt_extension(b.extensions.as_ref().map(|e| &e.others))
            .is_some_and(|e| e.get("fallback") == Some(&serde_json::Value::Bool(true)));
        if fallback {
            // EXT_meshopt_compression: a placeholder for the uncompressed data, never
            // read (the views that point into it carry their compressed bytes)
            out.push(Cow::Borrowed(&[][..]));
            continue;
        }
        let data: Cow<'a, [u8]> = match b.uri.as_deref() {
            None => match blob {
                Some(blob) if i == 0 => Cow::Borrowed(blob),
                _ => {
                    return Err(LoadError::invalid(
                        file,
                        format!("buffer {i} has no URI and there is no GLB binary chunk for it"),
                    ))
                }
            },
            Some(uri) if uri.starts_with("data:") => {
                let Some((_, b64)) = uri.split_once("base64,") else {
                    return Err(LoadError::invalid(
                        file,
                        format!("buffer {i} has a data URI that is not base64"),
                    ));
                };
                Cow::Owned(base64::decode(b64).map_err(|e| {
                    LoadError::invalid(file, format!("buffer {i} has bad base64 data: {e}"))
                })?)
            }
            Some(uri) => {
                if uri.contains(':') {
                    return Err(LoadError::invalid(
                        file,
                        format!("buffer {i} has URI '{uri}' with an unsupported scheme"),
                    ));
                }
                let Some(dir) = base_dir else {
                    return Err(LoadError::invalid(
                        file,
                        format!("buffer {i} is the external file '{uri}', but no directory was given to find it in"),
                    ));
                };
                let decoded = urlencoding::decode_binary(uri.as_bytes());
                let name = String::from_utf8_lossy(&decoded).into_owned();
                let path = dir.join(name);
                Cow::Owned(std::fs::read(&path).map_err(|e| {
                    LoadError::invalid(
                        file,
                        format!("buffer {i}: cannot read {}: {e}", path.display()),
                    )
                })?)
            }
        };
        if (data.len() as u64) < b.byte_length.0 {
            warnings.push(format!(
                "{file}: buffer {i} declares {} bytes but has {}",
                b.byte_length.0,
                data.len()
            ));
        }
        out.push(data);
    }
    Ok(out)
}

fn local_transform(node: &json::Node) -> Mat4 {
    if let Some(m) = node.matrix {
        return Mat4::from_cols_array(&m);
    }
    let t = node.translation.map(Vec3::from_array).unwrap_or(Vec3::ZERO);
    let r = node
        .rotation
        .map(|q| Quat::from_array(q.0))
        .unwrap_or(Quat::IDENTITY);
    let s = node.scale.map(Vec3::from_array).unwrap_or(Vec3::ONE);
    Mat4::from_scale_rotation_translation(s, r, t)
}

struct Loader<'a> {
    file: &'a str,
    root: &'a json::Root,
    buffers: &'a [Cow<'a, [u8]>],
    /// The decoded bytes of the meshopt-compressed buffer views.
    decoded: &'a [Option<Vec<u8>>],
    warnings: Vec<String>,
    warned_texture: bool,
    parts: Vec<Part>,
}

/// A checked accessor: where its elements are.
struct View<'a> {
    data: &'a [u8],
    /// Byte offset of element 0 in `data`.
    start: usize,
    stride: usize,
    count: usize,
    component: ComponentType,
    normalized: bool,
    /// Components per element (VEC3: 3).
    components: usize,
}

impl View<'_> {
    fn bytes<const N: usize>(&self, at: usize) -> Option<[u8; N]> {
        self.data
            .get(at..at.checked_add(N)?)
            .and_then(|b| <[u8; N]>::try_from(b).ok())
    }

    /// Component `c` of element `i`, as f32 (normalized integers scaled to [0, 1]).
    fn float(&self, i: usize, c: usize) -> f32 {
        let size = component_size(self.component);
        let at = self.start + i * self.stride + c * size;
        let v = match self.component {
            ComponentType::F32 => self.bytes::<4>(at).map(f32::from_le_bytes),
            ComponentType::U8 => self.bytes::<1>(at).map(|b| f32::from(b[0])),
            ComponentType::U16 => self
                .bytes::<2>(at)
                .map(|b| f32::from(u16::from_le_bytes(b))),
            ComponentType::I8 => self.bytes::<1>(at).map(|b| f32::from(b[0] as i8)),
            ComponentType::I16 => self
                .bytes::<2>(at)
                .map(|b| f32::from(i16::from_le_bytes(b))),
            ComponentType::U32 => self.bytes::<4>(at).map(|b| u32::from_le_bytes(b) as f32),
        }
        .unwrap_or(f32::NAN);
        if !self.normalized {
            return v;
        }
        match self.component {
            ComponentType::U8 => v / 255.0,
            ComponentType::U16 => v / 65535.0,
            ComponentType::I8 => (v / 127.0).max(-1.0),
            ComponentType::I16 => (v / 32767.0).max(-1.0),
            _ => v,
        }
    }

    fn index(&self, i: usize) -> Option<u32> {
        let at = self.start + i * self.stride;
        match self.component {
            ComponentType::U8 => self.bytes::<1>(at).map(|b| u32::from(b[0])),
            ComponentType::U16 => self
                .bytes::<2>(at)
                .map(|b| u32::from(u16::from_le_bytes(b))),
            ComponentType::U32 => self.bytes::<4>(at).map(u32::from_le_bytes),
            _ => None,
        }
    }
}

fn component_size(c: ComponentType) -> usize {
    match c {
        ComponentType::I8 | ComponentType::U8 => 1,
        ComponentType::I16 | ComponentType::U16 => 2,
        ComponentType::U32 | ComponentType::F32 => 4,
    }
}

fn components(t: Type) -> usize {
    match t {
        Type::Scalar => 1,
        Type::Vec2 => 2,
        Type::Vec3 => 3,
        Type::Vec4 | Type::Mat2 => 4,
        Type::Mat3 => 9,
        Type::Mat4 => 16,
    }
}

impl<'a> Loader<'a> {
    fn bad(&self, m: String) -> LoadError {
        LoadError::invalid(self.file, m)
    }

    /// Checks accessor `index` (used as `what`) and returns where its data is.
    fn accessor(
        &self,
        index: usize,
        what: &str,
        types: &[Type],
        comps: &[ComponentType],
    ) -> Result<View<'a>, LoadError> {
        let root = self.root;
        let a = root.accessors.get(index).ok_or_else(|| {
            self.bad(format!(
                "{what} refers to accessor {index}, but there are {} accessors",
                root.accessors.len()
            ))
        })?;
        let name = format!("accessor {index} ({what})");
        let (Checked::Valid(ty), Checked::Valid(json::accessor::GenericComponentType(comp))) =
            (a.type_, a.component_type)
        else {
            return Err(self.bad(format!("{name} has an invalid type or component type")));
        };
        if !types.contains(&ty) || !comps.contains(&comp) {
            return Err(self.bad(format!(
                "{name} is {ty:?} of {comp:?}, expected {types:?} of one of {comps:?}"
            )));
        }
        if a.sparse.is_some() {
            return Err(self.bad(format!("{name} is sparse, which is not supported")));
        }
        let view_index = a
            .buffer_view
            .ok_or_else(|| self.bad(format!("{name} has no buffer view")))?
            .value();
        let view = root.buffer_views.get(view_index).ok_or_else(|| {
            self.bad(format!(
                "{name} refers to buffer view {view_index}, but there are {} buffer views",
                root.buffer_views.len()
            ))
        })?;
        let buffer_index = view.buffer.value();
        let decoded = self.decoded.get(view_index).and_then(|d| d.as_deref());
        let data: &'a [u8] = match decoded {
            Some(d) => d,
            None => self.buffers.get(buffer_index).map(|b| b.as_ref()).ok_or_else(|| {
                self.bad(format!(
                    "buffer view {view_index} refers to buffer {buffer_index}, but there are {} buffers",
                    self.buffers.len()
                ))
            })?,
        };
        let elem = (components(ty) * component_size(comp)) as u64;
        let stride = view.byte_stride.map(|s| s.0 as u64).unwrap_or(elem);
        if stride < elem {
            return Err(self.bad(format!(
                "buffer view {view_index} has stride {stride}, less than the {elem}-byte elements of {name}"
            )));
        }
        let count = a.count.0;
        // a decoded meshopt view is its own buffer
        let view_offset = match decoded {
            Some(_) => 0,
            None => view.byte_offset.map(|o| o.0).unwrap_or(0),
        };
        let acc_offset = a.byte_offset.map(|o| o.0).unwrap_or(0);
        let span = if count == 0 {
            0
        } else {
            (count - 1)
                .checked_mul(stride)
                .and_then(|s| s.checked_add(elem))
                .unwrap_or(u64::MAX)
        };
        let in_view = acc_offset.saturating_add(span);
        let start = view_offset.saturating_add(acc_offset);
        let end = start.saturating_add(span);
        let have = data.len() as u64;
        if end > have {
            return Err(self.bad(format!(
                "{name} reaches byte {end} of buffer {buffer_index}, which has {have} bytes"
            )));
        }
        let view_end = view_offset.saturating_add(view.byte_length.0);
        if view_end > have {
            return Err(self.bad(format!(
                "buffer view {view_index} reaches byte {view_end} of buffer {buffer_index}, which has {have} bytes"
            )));
        }
        if in_view > view.byte_length.0 {
            return Err(self.bad(format!(
                "{name} reaches byte {in_view} of buffer view {view_index}, which has {} bytes",
                view.byte_length.0
            )));
        }
        // All of these are bounded by data.len() now.
        let to_usize =
            |v: u64| usize::try_from(v).map_err(|_| self.bad(format!("{name} is too large")));
        Ok(View {
            data,
            start: to_usize(start)?,
            stride: to_usize(stride)?,
            count: to_usize(count)?,
            component: comp,
            normalized: a.normalized,
            components: components(ty),
        })
    }

    fn mesh(&mut self, mesh_index: usize, world: Mat4) -> Result<(), LoadError> {
        let root = self.root;
        let file = self.file;
        let mesh = root.meshes.get(mesh_index).ok_or_else(|| {
            self.bad(format!(
                "a node refers to mesh {mesh_index}, but there are {} meshes",
                root.meshes.len()
            ))
        })?;
        let normal_matrix = Mat3::from_mat4(world).inverse().transpose();
        let flip = world.determinant() < 0.0;
        for (pi, prim) in mesh.primitives.iter().enumerate() {
            let place = format!("mesh {mesh_index} primitive {pi}");
            let mode = match prim.mode {
                Checked::Valid(m) => m,
                Checked::Invalid => {
                    return Err(self.bad(format!("{place} has an invalid mode")));
                }
            };
            if !matches!(
                mode,
                Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan
            ) {
                self.warnings.push(format!(
                    "{file}: {place} draws {mode:?}, not triangles; skipped"
                ));
                continue;
            }
            if prim.targets.as_ref().is_some_and(|t| !t.is_empty()) {
                self.warnings.push(format!(
                    "{file}: {place} has morph targets; it is drawn in its base shape \
                     (the bind pose, no target applied)"
                ));
            }
            let attr = |s: Semantic| prim.attributes.get(&Checked::Valid(s)).map(|a| a.value());
            let Some(pos_index) = attr(Semantic::Positions) else {
                return Err(self.bad(format!("{place} has no POSITION attribute")));
            };
            // floats, or KHR_mesh_quantization's integers (normalized or not; the node
            // transform dequantizes them)
            let quantized = [
                ComponentType::F32,
                ComponentType::I8,
                ComponentType::U8,
                ComponentType::I16,
                ComponentType::U16,
            ];
            let pos = self.accessor(
                pos_index,
                &format!("POSITION of {place}"),
                &[Type::Vec3],
                &quantized,
            )?;
            let n = pos.count;
            let mut out = Mesh {
                positions: (0..n)
                    .map(|i| {
                        let p = Vec3::new(pos.float(i, 0), pos.float(i, 1), pos.float(i, 2));
                        world.transform_point3(p)
                    })
                    .collect(),
                ..Mesh::default()
            };
            if let Some(ni) = attr(Semantic::Normals) {
                let nv = self.accessor(
                    ni,
                    &format!("NORMAL of {place}"),
                    &[Type::Vec3],
                    &[ComponentType::F32, ComponentType::I8, ComponentType::I16],
                )?;
                if nv.count != n {
                    return Err(self.bad(format!(
                        "accessor {ni} (NORMAL of {place}) has {} elements, POSITION has {n}",
                        nv.count
                    )));
                }
                out.normals = (0..n)
                    .map(|i| {
                        let v = Vec3::new(nv.float(i, 0), nv.float(i, 1), nv.float(i, 2));
                        (normal_matrix * v).normalize_or_zero()
                    })
                    .collect();
            }
            if let Some(ti) = attr(Semantic::TexCoords(0)) {
                let what = format!("TEXCOORD_0 of {place}");
                let tv = self.accessor(ti, &what, &[Type::Vec2], &quantized)?;
                if tv.count != n {
                    return Err(self.bad(format!(
                        "accessor {ti} ({what}) has {} elements, POSITION has {n}",
                        tv.count
                    )));
                }
                out.texcoords = (0..n)
                    .map(|i| Vec2::new(tv.float(i, 0), tv.float(i, 1)))
                    .collect();
            }
            if let Some(ci) = attr(Semantic::Colors(0)) {
                let what = format!("COLOR_0 of {place}");
                let cv = self.accessor(
                    ci,
                    &what,
                    &[Type::Vec3, Type::Vec4],
                    &[ComponentType::F32, ComponentType::U8, ComponentType::U16],
                )?;
                if cv.count != n {
                    return Err(self.bad(format!(
                        "accessor {ci} ({what}) has {} elements, POSITION has {n}",
                        cv.count
                    )));
                }
                if cv.component != ComponentType::F32 && !cv.normalized {
                    return Err(self.bad(format!(
                        "accessor {ci} ({what}) has integer components that are not normalized"
                    )));
                }
                let base = prim
                    .material
                    .and_then(|m| self.root.materials.get(m.value()))
                    .map_or(Vec4::ONE, |m| {
                        Vec4::from_array(m.pbr_metallic_roughness.base_color_factor.0)
                    });
                let rgba = cv.components == 4;
                out.colors = (0..n)
                    .map(|i| {
                        let a = if rgba { cv.float(i, 3) } else { 1.0 };
                        let c = Vec4::new(cv.float(i, 0), cv.float(i, 1), cv.float(i, 2), a);
                        // NaN (a short read) to 0, the rest into [0, 1]
                        (c * base).max(Vec4::ZERO).min(Vec4::ONE)
                    })
                    .collect();
            }
            let order: Vec<u32> = match prim.indices {
                Some(ii) => {
                    let ii = ii.value();
                    let what = format!("indices of {place}");
                    let iv = self.accessor(
                        ii,
                        &what,
                        &[Type::Scalar],
                        &[ComponentType::U8, ComponentType::U16, ComponentType::U32],
                    )?;
                    let mut order = Vec::with_capacity(iv.count);
                    for k in 0..iv.count {
                        let v = iv.index(k).unwrap_or(u32::MAX);
                        if v as usize >= n {
                            return Err(self.bad(format!(
                                "accessor {ii} ({what}) element {k} is {v}, but POSITION has {n} {}",
                                plural(n as u64, "vertex", "vertices")
                            )));
                        }
                        order.push(v);
                    }
                    order
                }
                None => (0..n as u32).collect(),
            };
            out.triangles = triangles(mode, &order);
            if mode == Mode::Triangles && !order.len().is_multiple_of(3) {
                self.warnings.push(format!(
                    "{file}: {place} has {} indices, not a multiple of 3; the last {} ignored",
                    order.len(),
                    order.len() % 3
                ));
            }
            if flip {
                for t in &mut out.triangles {
                    t.swap(1, 2);
                }
            }
            let material = match prim.material {
                None => None,
                Some(m) => Some(self.material(m.value())?),
            };
            let name = mesh
                .name
                .clone()
                .unwrap_or_else(|| format!("mesh {mesh_index}"));
            let name = if mesh.primitives.len() > 1 {
                format!("{name} primitive {pi}")
            } else {
                name
            };
            self.parts.push(checked_part(file, name, out, material)?);
        }
        Ok(())
    }

    fn material(&mut self, index: usize) -> Result<Material, LoadError> {
        let m = self.root.materials.get(index).ok_or_else(|| {
            self.bad(format!(
                "a primitive refers to material {index}, but there are {} materials",
                self.root.materials.len()
            ))
        })?;
        let pbr = &m.pbr_metallic_roughness;
        if pbr.base_color_texture.is_some() && !self.warned_texture {
            self.warned_texture = true;
            self.warnings.push(format!(
                "{}: base color textures are ignored; materials use baseColorFactor",
                self.file
            ));
        }
        Ok(pbr_to_material(
            Vec4::from_array(pbr.base_color_factor.0),
            pbr.metallic_factor.0,
            pbr.roughness_factor.0,
            Vec3::from_array(m.emissive_factor.0),
        ))
    }
}

/// The Blinn-Phong approximation of a metallic-roughness material (see the module doc).
pub fn pbr_to_material(base: Vec4, metallic: f32, roughness: f32, emissive: Vec3) -> Material {
    let metallic = if metallic.is_nan() {
        1.0
    } else {
        metallic.clamp(0.0, 1.0)
    };
    let roughness = if roughness.is_nan() {
        1.0
    } else {
        roughness.clamp(0.0, 1.0)
    };
    let rgb = base.truncate();
    let diffuse = (rgb * (1.0 - metallic)).extend(base.w);
    let specular = Vec3::splat(0.04).lerp(rgb, metallic).extend(1.0);
    let alpha = roughness * roughness;
    let shininess = 2.0 / (alpha * alpha) - 2.0;
    let shininess = if shininess.is_nan() {
        128.0
    } else {
        shininess.clamp(0.0, 128.0)
    };
    Material {
        ambient: diffuse.truncate().extend(1.0),
        diffuse,
        specular,
        emission: emissive.extend(1.0),
        shininess,
    }
}

/// Triangles of a TRIANGLES, TRIANGLE_STRIP or TRIANGLE_FAN vertex sequence.
fn triangles(mode: Mode, order: &[u32]) -> Vec<[u32; 3]> {
    match mode {
        Mode::TriangleStrip => order
            .windows(3)
            .enumerate()
            .filter_map(|(k, w)| match *w {
                [a, b, c] if k % 2 == 0 => Some([a, b, c]),
                [a, b, c] => Some([b, a, c]),
                _ => None,
            })
            .collect(),
        Mode::TriangleFan => match order.split_first() {
            Some((&first, rest)) => rest
                .windows(2)
                .filter_map(|w| match *w {
                    [b, c] => Some([first, b, c]),
                    _ => None,
                })
                .collect(),
            None => Vec::new(),
        },
        _ => order
            .chunks_exact(3)
            .filter_map(|c| match *c {
                [a, b, c] => Some([a, b, c]),
                _ => None,
            })
            .collect(),
    }
}

#[cfg(test)]
mod glb_header_tests {
    use super::*;

    fn glb(json_len: u32, total: usize) -> Vec<u8> {
        let mut b = Vec::new();
        b.extend(b"glTF");
        b.extend(2u32.to_le_bytes());
        b.extend((total as u32).to_le_bytes());
        b.extend(json_len.to_le_bytes());
        b.extend(b"JSON");
        b.resize(total, b' ');
        b
    }

    #[test]
    fn a_json_chunk_longer_than_the_file_is_named_with_its_offset() {
        let e = parse(&glb(0x7fff_fff0, 64), "c.glb", None).unwrap_err();
        assert!(
            e.to_string()
                .starts_with("c.glb: GLB JSON chunk at byte 12 declares 2147483632 bytes"),
            "{e}"
        );
        let mut two = glb(4, 40);
        two[24..28].copy_from_slice(&1000u32.to_le_bytes());
        let e = parse(&two, "c.glb", None).unwrap_err();
        assert!(e.to_string().contains("BIN chunk at byte 24"), "{e}");
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A GLB with one triangle (u16 indices) under a node that scales by 2 and
    /// translates by (10, 0, 0), inside a parent node that translates by (0, 5, 0).
    /// `position_count` is what the POSITION accessor declares (3 is honest).
    fn glb(position_count: u32, edit: &dyn Fn(String) -> String) -> Vec<u8> {
        let mut bin = Vec::new();
        for p in [[0.0f32, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]] {
            for c in p {
                bin.extend(c.to_le_bytes());
            }
        }
        for n in [[0.0f32, 0.0, 1.0]; 3] {
            for c in n {
                bin.extend(c.to_le_bytes());
            }
        }
        for i in [0u16, 1, 2] {
            bin.extend(i.to_le_bytes());
        }
        bin.extend([0, 0]); // pad to 4
        let json = format!(
            r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[0]}}],
            "nodes":[{{"children":[1],"translation":[0,5,0]}},{{"mesh":0,"scale":[2,2,2],"translation":[10,0,0]}}],
            "meshes":[{{"name":"tri","primitives":[{{"attributes":{{"POSITION":0,"NORMAL":1}},"indices":2,"material":0}}]}}],
            "materials":[{{"pbrMetallicRoughness":{{"baseColorFactor":[1,0.5,0,1],"metallicFactor":0,"roughnessFactor":0.5}},"emissiveFactor":[0.1,0,0]}}],
            "buffers":[{{"byteLength":{len}}}],
            "bufferViews":[{{"buffer":0,"byteLength":72}},{{"buffer":0,"byteOffset":72,"byteLength":6}}],
            "accessors":[{{"bufferView":0,"componentType":5126,"count":{position_count},"type":"VEC3"}},
                {{"bufferView":0,"byteOffset":36,"componentType":5126,"count":3,"type":"VEC3"}},
                {{"bufferView":1,"componentType":5123,"count":3,"type":"SCALAR"}}]}}"#,
            len = bin.len()
        );
        let mut json = edit(json).into_bytes();
        while !json.len().is_multiple_of(4) {
            json.push(b' ');
        }
        let total = 12 + 8 + json.len() + 8 + bin.len();
        let mut out = Vec::new();
        out.extend(b"glTF");
        out.extend(2u32.to_le_bytes());
        out.extend((total as u32).to_le_bytes());
        out.extend((json.len() as u32).to_le_bytes());
        out.extend(b"JSON");
        out.extend(json);
        out.extend((bin.len() as u32).to_le_bytes());
        out.extend(b"BIN\0");
        out.extend(bin);
        out
    }

    fn same(j: String) -> String {
        j
    }

    #[test]
    fn glb_with_u16_indices_and_node_transforms() {
        let m = parse(&glb(3, &same), "t.glb", None).unwrap();
        assert_eq!(m.parts.len(), 1);
        let p = &m.parts[0];
        assert_eq!(p.name, "tri");
        assert_eq!(
            p.mesh.positions,
            vec![
                Vec3::new(10.0, 5.0, 0.0),
                Vec3::new(12.0, 5.0, 0.0),
                Vec3::new(10.0, 7.0, 0.0)
            ]
        );
        assert_eq!(p.mesh.normals, vec![Vec3::Z; 3]);
        assert!(p.mesh.texcoords.is_empty());
        assert_eq!(p.mesh.triangles, vec![[0, 1, 2]]);
        let mat = p.material.unwrap();
        assert_eq!(mat.diffuse, Vec4::new(1.0, 0.5, 0.0, 1.0));
        assert_eq!(mat.ambient, Vec4::new(1.0, 0.5, 0.0, 1.0));
        assert!((mat.specular.truncate() - Vec3::splat(0.04)).length() < 1e-6);
        assert_eq!(mat.emission, Vec4::new(0.1, 0.0, 0.0, 1.0));
        // roughness 0.5: alpha 0.25, 2 / 0.0625 - 2 = 30
        assert!((mat.shininess - 30.0).abs() < 1e-4, "{}", mat.shininess);
        assert!(m.warnings.is_empty(), "{:?}", m.warnings);
    }

    #[test]
    fn accessor_beyond_its_buffer_is_an_error_naming_it() {
        let e = parse(&glb(1000, &same), "x.glb", None).unwrap_err();
        assert_eq!(
            e.to_string(),
            "x.glb: accessor 0 (POSITION of mesh 0 primitive 0) reaches byte 12000 of buffer 0, \
             which has 80 bytes"
        );
        // inside the buffer but beyond its view
        let short_view = |j: String| j.replacen(r#""byteLength":72"#, r#""byteLength":30"#, 1);
        let e = parse(&glb(3, &short_view), "x.glb", None).unwrap_err();
        assert_eq!(
            e.to_string(),
            "x.glb: accessor 0 (POSITION of mesh 0 primitive 0) reaches byte 36 of buffer view 0, \
             which has 30 bytes"
        );
        // an index out of range
        let bad_index = |j: String| {
            j.replacen(
                r#""count":3,"type":"SCALAR""#,
                r#""count":2,"type":"SCALAR""#,
                1,
            )
            .replacen(
                r#""count":3,"type":"VEC3"},"#,
                r#""count":1,"type":"VEC3"},"#,
                1,
            )
        };
        let e = parse(&glb(1, &|j| bad_index(j)), "x.glb", None).unwrap_err();
        assert!(
            e.to_string()
                .contains("element 1 is 1, but POSITION has 1 vertex"),
            "{e}"
        );
    }

    #[test]
    fn mirroring_transform_flips_winding_and_normals_use_inverse_transpose() {
        let mirror = |j: String| j.replace(r#""scale":[2,2,2]"#, r#""scale":[-1,4,1]"#);
        let b = glb(3, &mirror);
        let m = parse(&b, "m.glb", None).unwrap();
        let mesh = &m.parts[0].mesh;
        assert_eq!(mesh.triangles, vec![[0, 2, 1]]);
        assert!((mesh.normals[0] - Vec3::Z).length() < 1e-6);
        assert_eq!(mesh.positions[1], Vec3::new(9.0, 5.0, 0.0));
    }

    #[test]
    fn gltf_json_with_data_uri_and_external_buffer() {
        // a fan of 4 vertices, not indexed, positions in an external file and
        // texcoords in a data URI
        let positions: Vec<u8> = [
            [0.0f32, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
        ]
        .iter()
        .flatten()
        .flat_map(|c| c.to_le_bytes())
        .collect();
        let uv: Vec<u8> = [0u16, 0, 65535, 0, 65535, 65535, 0, 65535]
            .iter()
            .flat_map(|c| c.to_le_bytes())
            .collect();
        let path = super::super::temp_path("fan.gltf");
        let dir = path.parent().unwrap();
        std::fs::write(dir.join("fan data.bin"), &positions).unwrap();
        let json = format!(
            r#"{{"asset":{{"version":"2.0"}},"scenes":[{{"nodes":[0]}}],"nodes":[{{"mesh":0}}],
            "meshes":[{{"primitives":[{{"attributes":{{"POSITION":0,"TEXCOORD_0":1}},"mode":6}}]}}],
            "buffers":[{{"byteLength":48,"uri":"fan%20data.bin"}},{{"byteLength":16,"uri":"data:application/octet-stream;base64,{}"}}],
            "bufferViews":[{{"buffer":0,"byteLength":48}},{{"buffer":1,"byteLength":16}}],
            "accessors":[{{"bufferView":0,"componentType":5126,"count":4,"type":"VEC3"}},
                {{"bufferView":1,"componentType":5123,"normalized":true,"count":4,"type":"VEC2"}}]}}"#,
            base64::encode(&uv)
        );
        std::fs::write(&path, &json).unwrap();
        let m = super::super::load_model(&path).unwrap();
        let mesh = &m.parts[0].mesh;
        assert_eq!(m.parts[0].name, "mesh 0");
        assert_eq!(mesh.triangles, vec![[0, 1, 2], [0, 2, 3]]);
        assert_eq!(mesh.texcoords[2], Vec2::ONE);
        assert!(mesh.normals.is_empty());
        // without a directory the external buffer is an error
        let e = parse(json.as_bytes(), "fan.gltf", None).unwrap_err();
        assert!(
            e.to_string().contains("external file 'fan%20data.bin'"),
            "{e}"
        );
        // a missing external file is an error naming the glTF file, the buffer and the file
        let e = parse(
            json.replace("fan%20data", "nothing").as_bytes(),
            "fan.gltf",
            Some(dir),
        )
        .unwrap_err();
        assert!(
            matches!(e, LoadError::Invalid { .. }) && e.to_string().contains("nothing.bin"),
            "{e}"
        );
    }

    /// A triangle with COLOR_0 of `ty` and component type `comp` (`bytes` its data,
    /// `normalized` as given) and a material of base color (1, 0.5, 1, 1).
    fn colored(ty: &str, comp: u32, normalized: bool, bytes: &[u8]) -> Result<Model, LoadError> {
        let positions: Vec<u8> = [0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0]
            .iter()
            .flat_map(|c| c.to_le_bytes())
            .collect();
        let json = format!(
            r#"{{"asset":{{"version":"2.0"}},"scenes":[{{"nodes":[0]}}],"nodes":[{{"mesh":0}}],
            "meshes":[{{"primitives":[{{"attributes":{{"POSITION":0,"COLOR_0":1}},"material":0}}]}}],
            "materials":[{{"pbrMetallicRoughness":{{"baseColorFactor":[1,0.5,1,1]}}}}],
            "buffers":[{{"byteLength":36,"uri":"data:application/octet-stream;base64,{}"}},
                {{"byteLength":{},"uri":"data:application/octet-stream;base64,{}"}}],
            "bufferViews":[{{"buffer":0,"byteLength":36}},{{"buffer":1,"byteLength":{}}}],
            "accessors":[{{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3"}},
                {{"bufferView":1,"componentType":{comp},"normalized":{normalized},"count":3,"type":"{ty}"}}]}}"#,
            base64::encode(&positions),
            bytes.len(),
            base64::encode(bytes),
            bytes.len()
        );
        parse(json.as_bytes(), "c.gltf", None)
    }

    #[test]
    fn color_0_float_vec3_and_normalized_vec4_times_the_base_color() {
        let f: Vec<u8> = [1.0f32, 1.0, 1.0, 0.5, 0.25, 0.0, 0.0, 0.0, 1.0]
            .iter()
            .flat_map(|c| c.to_le_bytes())
            .collect();
        let m = colored("VEC3", 5126, false, &f).unwrap();
        let c = &m.parts[0].mesh.colors;
        assert_eq!(c[0], Vec4::new(1.0, 0.5, 1.0, 1.0));
        assert_eq!(c[1], Vec4::new(0.5, 0.125, 0.0, 1.0));
        let b = [255u8, 255, 255, 51, 0, 0, 0, 255, 255, 0, 0, 0];
        let m = colored("VEC4", 5121, true, &b).unwrap();
        let c = &m.parts[0].mesh.colors;
        assert_eq!(c[0], Vec4::new(1.0, 0.5, 1.0, 0.2));
        assert_eq!(c[1], Vec4::new(0.0, 0.0, 0.0, 1.0));
        let s: Vec<u8> = [65535u16, 0, 0, 0, 65535, 0, 0, 0, 65535]
            .iter()
            .flat_map(|c| c.to_le_bytes())
            .collect();
        let m = colored("VEC3", 5123, true, &s).unwrap();
        assert_eq!(m.parts[0].mesh.colors[1], Vec4::new(0.0, 0.5, 0.0, 1.0));
        // integers that are not normalized are an error naming the accessor
        let e = colored("VEC4", 5121, false, &b).unwrap_err().to_string();
        assert!(e.contains("accessor 1 (COLOR_0 of mesh 0"), "{e}");
    }

    #[test]
    fn base_color_texture_is_ignored_with_a_warning() {
        let textured = |j: String| {
            j.replace(
                r#""metallicFactor":0"#,
                r#""metallicFactor":0,"baseColorTexture":{"index":0}"#,
            )
        };
        let m = parse(&glb(3, &textured), "t.glb", None).unwrap();
        assert!(m.parts[0].material.is_some());
        assert!(
            m.warnings
                .iter()
                .any(|w| w.contains("base color textures are ignored")),
            "{:?}",
            m.warnings
        );
    }

    #[test]
    fn strips_and_fans() {
        assert_eq!(
            triangles(Mode::TriangleStrip, &[0, 1, 2, 3, 4]),
            vec![[0, 1, 2], [2, 1, 3], [2, 3, 4]]
        );
        assert_eq!(
            triangles(Mode::TriangleFan, &[0, 1, 2, 3]),
            vec![[0, 1, 2], [0, 2, 3]]
        );
        assert_eq!(triangles(Mode::Triangles, &[0, 1, 2, 3]), vec![[0, 1, 2]]);
    }

    #[test]
    fn pbr_mapping() {
        let m = pbr_to_material(Vec4::new(0.5, 0.5, 0.5, 0.8), 1.0, 0.0, Vec3::ZERO);
        assert_eq!(m.diffuse, Vec4::new(0.0, 0.0, 0.0, 0.8));
        assert_eq!(m.specular, Vec4::new(0.5, 0.5, 0.5, 1.0));
        assert_eq!(m.shininess, 128.0);
        let m = pbr_to_material(Vec4::ONE, 0.0, 1.0, Vec3::ZERO);
        assert_eq!(m.shininess, 0.0);
    }

    #[test]
    fn bad_references_and_garbage_are_errors_not_panics() {
        let e = parse(&glb(3, &same), "x.glb", None).map(|_| ());
        assert!(e.is_ok());
        let b = glb(3, &same);
        for len in 0..b.len() {
            let _ = parse(b.get(..len).unwrap(), "g.glb", None);
        }
        let mut flipped = b.clone();
        for i in 0..flipped.len() {
            flipped[i] ^= 0x5A;
            let _ = parse(&flipped, "g.glb", None);
            flipped[i] ^= 0x5A;
        }
        let mut b = glb(3, &same);
        b[8..12].copy_from_slice(&4u32.to_le_bytes());
        assert!(parse(&b, "g.glb", None).is_err());
        let e = parse(br#"{"asset":{"version":"2.0"},"scene":3}"#, "s.gltf", None).unwrap_err();
        assert!(e.to_string().contains("default scene is 3"), "{e}");
        let e = parse(b"{", "s.gltf", None).unwrap_err();
        assert!(
            e.to_string().starts_with("s.gltf: not a valid glTF file"),
            "{e}"
        );
    }
}

/// glTF as shipped: KHR_mesh_quantization, EXT_meshopt_compression (encoded here with
/// the meshopt crate's encoder), and the extensions and versions that are refused.
#[cfg(test)]
mod shipped_tests {
    use super::*;

    /// A `.gltf` document: `body` (JSON members, without braces) plus one base64
    /// buffer holding `bin`, appended as the first entry of `buffers`, followed by
    /// `more_buffers` (JSON objects, comma-led).
    fn document(bin: &[u8], body: &str, more_buffers: &str) -> Vec<u8> {
        format!(
            r#"{{"asset":{{"version":"2.0"}},{body},
            "buffers":[{{"byteLength":{},"uri":"data:application/octet-stream;base64,{}"}}{more_buffers}]}}"#,
            bin.len(),
            base64::encode(bin)
        )
        .into_bytes()
    }

    fn pad4(bin: &mut Vec<u8>) {
        while !bin.len().is_multiple_of(4) {
            bin.push(0);
        }
    }

    /// gltfpack's default layout: u16 positions padded to 8 bytes, dequantized by
    /// the node's scale and translation; i8 normalized normals padded to 4; u16
    /// normalized texture coordinates; u8 indices.
    fn quantized(required: &str) -> Vec<u8> {
        let mut bin = Vec::new();
        for p in [[0u16, 0, 0], [1000, 0, 0], [0, 1000, 0]] {
            for c in p {
                bin.extend(c.to_le_bytes());
            }
            bin.extend([0, 0]);
        }
        for _ in 0..3 {
            bin.extend([0u8, 0, 127, 0]);
        }
        for t in [[0u16, 0], [65535, 0], [0, 65535]] {
            for c in t {
                bin.extend(c.to_le_bytes());
            }
        }
        bin.extend([0u8, 1, 2]);
        pad4(&mut bin);
        let body = format!(
            r#""extensionsUsed":["KHR_mesh_quantization"],"extensionsRequired":[{required}],
            "scene":0,"scenes":[{{"nodes":[0]}}],
            "nodes":[{{"mesh":0,"scale":[0.001,0.001,0.001],"translation":[1,2,3]}}],
            "meshes":[{{"primitives":[{{"attributes":{{"POSITION":0,"NORMAL":1,"TEXCOORD_0":2}},"indices":3}}]}}],
            "bufferViews":[{{"buffer":0,"byteLength":24,"byteStride":8}},
                {{"buffer":0,"byteOffset":24,"byteLength":12,"byteStride":4}},
                {{"buffer":0,"byteOffset":36,"byteLength":12}},
                {{"buffer":0,"byteOffset":48,"byteLength":3}}],
            "accessors":[{{"bufferView":0,"componentType":5123,"count":3,"type":"VEC3"}},
                {{"bufferView":1,"componentType":5120,"normalized":true,"count":3,"type":"VEC3"}},
                {{"bufferView":2,"componentType":5123,"normalized":true,"count":3,"type":"VEC2"}},
                {{"bufferView":3,"componentType":5121,"count":3,"type":"SCALAR"}}]"#
        );
        document(&bin, &body, "")
    }

    fn close(a: &[Vec3], b: &[Vec3]) -> bool {
        a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (*x - *y).length() < 1e-5)
    }

    #[test]
    fn quantized_accessors_are_dequantized_by_the_node_transform() {
        let m = parse(&quantized(r#""KHR_mesh_quantization""#), "q.gltf", None).unwrap();
        assert!(m.warnings.is_empty(), "{:?}", m.warnings);
        let mesh = &m.parts[0].mesh;
        let want = [
            Vec3::new(1.0, 2.0, 3.0),
            Vec3::new(2.0, 2.0, 3.0),
            Vec3::new(1.0, 3.0, 3.0),
        ];
        assert!(close(&mesh.positions, &want), "{:?}", mesh.positions);
        assert!(close(&mesh.normals, &[Vec3::Z; 3]), "{:?}", mesh.normals);
        assert_eq!(
            mesh.texcoords,
            vec![Vec2::ZERO, Vec2::new(1.0, 0.0), Vec2::new(0.0, 1.0)]
        );
        assert_eq!(mesh.triangles, vec![[0, 1, 2]]);
    }

    /// A quad (4 vertices, 2 triangles) whose positions (u16, stride 8), normals
    /// (octahedral i8, stride 4) and indices are meshopt-compressed into buffer 0,
    /// with buffer 1 the uncompressed fallback that has no data.
    fn meshopt_quad(edit: &dyn Fn(String) -> String) -> Vec<u8> {
        let positions: Vec<[u16; 4]> = vec![[0, 0, 0, 0], [4, 0, 0, 0], [4, 4, 0, 0], [0, 4, 0, 0]];
        let normals = meshopt::encode_filter_oct::<i8>(&[[0.0, 0.0, 1.0, 0.0]; 4], 8);
        let indices = [0u32, 1, 2, 0, 2, 3];
        let streams = [
            meshopt::encode_vertex_buffer(&positions).unwrap(),
            meshopt::encode_vertex_buffer(&normals).unwrap(),
            meshopt::encode_index_buffer(&indices, 4).unwrap(),
        ];
        let mut bin = Vec::new();
        let mut at = Vec::new();
        for s in &streams {
            at.push((bin.len(), s.len()));
            bin.extend(s);
            pad4(&mut bin);
        }
        let ext = |k: usize, stride: u32, count: u32, mode: &str, filter: &str| {
            format!(
                r#""extensions":{{"EXT_meshopt_compression":{{"buffer":0,"byteOffset":{},"byteLength":{},"byteStride":{stride},"count":{count},"mode":"{mode}","filter":"{filter}"}}}}"#,
                at[k].0, at[k].1
            )
        };
        let body = format!(
            r#""extensionsUsed":["EXT_meshopt_compression","KHR_mesh_quantization"],
            "extensionsRequired":["EXT_meshopt_compression","KHR_mesh_quantization"],
            "scenes":[{{"nodes":[0]}}],"nodes":[{{"mesh":0,"scale":[0.25,0.25,0.25]}}],
            "meshes":[{{"primitives":[{{"attributes":{{"POSITION":0,"NORMAL":1}},"indices":2}}]}}],
            "bufferViews":[{{"buffer":1,"byteLength":32,"byteStride":8,{}}},
                {{"buffer":1,"byteOffset":32,"byteLength":16,"byteStride":4,{}}},
                {{"buffer":1,"byteOffset":48,"byteLength":12,{}}}],
            "accessors":[{{"bufferView":0,"componentType":5123,"count":4,"type":"VEC3"}},
                {{"bufferView":1,"componentType":5120,"normalized":true,"count":4,"type":"VEC3"}},
                {{"bufferView":2,"componentType":5123,"count":6,"type":"SCALAR"}}]"#,
            ext(0, 8, 4, "ATTRIBUTES", "NONE"),
            ext(1, 4, 4, "ATTRIBUTES", "OCTAHEDRAL"),
            ext(2, 2, 6, "TRIANGLES", "NONE"),
        );
        let more =
            r#",{"byteLength":60,"extensions":{"EXT_meshopt_compression":{"fallback":true}}}"#;
        edit(String::from_utf8(document(&bin, &body, more)).unwrap()).into_bytes()
    }

    /// A triangle with its corners rotated so that the smallest index comes first
    /// (the index codec may rotate triangles, never change their winding).
    fn canonical(t: [u32; 3]) -> [u32; 3] {
        let k = (0..3).min_by_key(|&k| t[k]).unwrap_or(0);
        [t[k], t[(k + 1) % 3], t[(k + 2) % 3]]
    }

    #[test]
    fn meshopt_compressed_views_are_decoded() {
        let m = parse(&meshopt_quad(&|j| j), "c.gltf", None).unwrap();
        assert!(m.warnings.is_empty(), "{:?}", m.warnings);
        let mesh = &m.parts[0].mesh;
        let want = [Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y];
        assert!(close(&mesh.positions, &want), "{:?}", mesh.positions);
        assert!(close(&mesh.normals, &[Vec3::Z; 4]), "{:?}", mesh.normals);
        let mut t: Vec<[u32; 3]> = mesh.triangles.iter().map(|&t| canonical(t)).collect();
        t.sort();
        assert_eq!(t, vec![[0, 1, 2], [0, 2, 3]]);
    }

    #[test]
    fn meshopt_data_that_lies_is_an_error_not_a_panic() {
        // a count that would decode to far more than the compressed bytes can hold
        let huge = |j: String| {
            j.replacen(
                r#""byteLength":32,"byteStride":8"#,
                r#""byteLength":8000000000,"byteStride":8"#,
                1,
            )
            .replacen(
                r#""byteStride":8,"count":4"#,
                r#""byteStride":8,"count":1000000000"#,
                1,
            )
        };
        let e = parse(&meshopt_quad(&huge), "c.gltf", None)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("buffer view 0 (EXT_meshopt_compression)") && e.contains("cannot decode"),
            "{e}"
        );
        // a count that does not match the view's length
        let wrong = |j: String| {
            j.replacen(
                r#""count":4,"mode":"ATTRIBUTES","filter":"NONE""#,
                r#""count":3,"mode":"ATTRIBUTES","filter":"NONE""#,
                1,
            )
        };
        let e = parse(&meshopt_quad(&wrong), "c.gltf", None)
            .unwrap_err()
            .to_string();
        assert!(e.contains("byteLength 32"), "{e}");
        // a triangle stream read as an index sequence: garbage, never a panic nor an
        // index out of range
        let garbage = |j: String| j.replacen(r#""mode":"TRIANGLES""#, r#""mode":"INDICES""#, 1);
        if let Ok(m) = parse(&meshopt_quad(&garbage), "c.gltf", None) {
            assert!(m.parts.iter().all(|p| p.mesh.validate().is_ok()));
        }
        let filter =
            |j: String| j.replacen(r#""filter":"OCTAHEDRAL""#, r#""filter":"QUATERNION""#, 1);
        let e = parse(&meshopt_quad(&filter), "c.gltf", None)
            .unwrap_err()
            .to_string();
        assert!(e.contains("QUATERNION with byteStride 4"), "{e}");
        let mode = |j: String| j.replacen(r#""mode":"TRIANGLES""#, r#""mode":"LINES""#, 1);
        let e = parse(&meshopt_quad(&mode), "c.gltf", None)
            .unwrap_err()
            .to_string();
        assert!(e.contains("unknown mode \"LINES\""), "{e}");
    }

    #[test]
    fn unsupported_required_extensions_and_versions_are_named() {
        let draco = quantized(r#""KHR_mesh_quantization","KHR_draco_mesh_compression""#);
        let e = parse(&draco, "d.gltf", None).unwrap_err().to_string();
        assert!(
            e.starts_with("d.gltf: the file requires KHR_draco_mesh_compression"),
            "{e}"
        );
        let other = quantized(r#""EXT_mesh_gpu_instancing""#);
        let e = parse(&other, "i.gltf", None).unwrap_err().to_string();
        assert!(
            e.contains("requires the glTF extension EXT_mesh_gpu_instancing"),
            "{e}"
        );
        // textures are not drawn, so the texture extensions do not stop a file
        assert!(parse(&quantized(r#""KHR_texture_basisu""#), "t.gltf", None).is_ok());
        let v1 = br#"{"asset":{"version":"1.0"},"meshes":{"box":{"primitives":[]}},"scene":"s"}"#;
        let e = parse(v1, "old.gltf", None).unwrap_err().to_string();
        assert!(
            e.contains("glTF version \"1.0\": only glTF 2.0 is supported"),
            "{e}"
        );
        let v3 = br#"{"asset":{"version":"3.0"}}"#;
        let e = parse(v3, "new.gltf", None).unwrap_err().to_string();
        assert!(e.contains("glTF version \"3.0\""), "{e}");
    }

    #[test]
    fn a_gltf_without_nodes_is_an_empty_model_with_a_warning() {
        for json in [
            &br#"{"asset":{"version":"2.0"}}"#[..],
            br#"{"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[]}]}"#,
        ] {
            let m = parse(json, "e.gltf", None).unwrap();
            assert!(m.parts.is_empty());
            assert_eq!(
                m.warnings,
                vec!["e.gltf: the glTF has no nodes; there is nothing to draw"]
            );
        }
    }

    #[test]
    fn skins_and_morph_targets_are_drawn_in_bind_pose_with_a_warning() {
        let json = String::from_utf8(quantized("")).unwrap();
        let skinned = json
            .replace(
                r#""nodes":[{"mesh":0,"#,
                r#""skins":[{"joints":[0]}],"nodes":[{"mesh":0,"skin":0,"#,
            )
            .replace(
                r#""indices":3}"#,
                r#""indices":3,"targets":[{"POSITION":0}]}"#,
            );
        let m = parse(skinned.as_bytes(), "s.gltf", None).unwrap();
        assert_eq!(m.triangle_count(), 1);
        assert!(
            m.warnings
                .iter()
                .any(|w| w.contains("node 0 is skinned") && w.contains("bind pose")),
            "{:?}",
            m.warnings
        );
        assert!(
            m.warnings
                .iter()
                .any(|w| w.contains("morph targets") && w.contains("bind pose")),
            "{:?}",
            m.warnings
        );
    }
}

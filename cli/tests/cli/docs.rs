//! The documentation is true: every TOML and shell example in README.md and
//! docs/*.md runs, and every image in docs/images is what its command renders today.
//!
//! # How the examples are found and run
//!
//! Code blocks are taken from the markdown with a CommonMark parser (fenced and
//! indented blocks alike). A block may be preceded by one HTML comment that says
//! how to treat it:
//!
//! - `<!-- not run: REASON -->`: the block is skipped (counted and printed with the
//!   reason).
//! - `<!-- file: PATH -->` (TOML): the block must equal the repository file PATH byte
//!   for byte (an example shown in full stays the file it says it is); it is then
//!   rendered like any scene.
//! - `<!-- fragment: top level -->` (TOML): the block is top-level tables or keys of a
//!   scene; it is put in front of a minimal scene (one light, one generated sphere)
//!   and rendered.
//! - `<!-- fragment: [[objects]] -->` (TOML): the block is keys of one `[[objects]]`
//!   entry; they are added to the minimal scene's sphere and rendered.
//!
//! **TOML blocks** (` ```toml `) without a fragment marker are whole scenes: each is
//! written to a fresh temporary directory and rendered with `--size 64x48 --aa 1`;
//! the command must exit 0. Mesh files and PNGs the scene names (`mesh = "x.obj"`,
//! `image = "sky.png"`) are provided as below.
//!
//! **Shell blocks** (` ```sh `, `shell`, `bash`, `console`, no info string, or
//! indented) are read line by line (a trailing `\` continues a line, a leading `$ `
//! prompt is dropped). A line whose command starts with `polyshade ` or
//! `cargo run --release -- ` is run with the built binary under `sh -c`, in a
//! temporary directory of its block (the commands of one block share it, in order,
//! so a later one can use an earlier one's output), with:
//!
//! - `-o`/`--output` paths (and `>` redirection targets) replaced by their file name
//!   in that directory (`-` and `/dev/...` kept); after a success each must exist
//!   and be non-empty;
//! - a word that names an existing file of the repository (`examples/scenes/x.toml`)
//!   made absolute;
//! - every mesh it names (`.obj`, `.ply`, `.stl`, `.gltf`, `.glb`) that is not in the
//!   repository written there as a small UV sphere (positions, normals, texture
//!   coordinates where the format has them) in that format, and every input PNG as a
//!   small gradient picture (an environment map, or an image to compare);
//! - `--size WxH` shrunk to at most 96 pixels a side (aspect kept), and for a
//!   `render` that writes an image (`-o`) without `--size` (and is not a `.json`
//!   case, where `--size` is refused, nor a listing `--list-*`), `--size 96x72`
//!   added.
//!
//! The command must exit 0, or N where the line ends with the comment `# exit N`,
//! and must never panic. Lines of other commands (`cargo test`, scripts, ...) are
//! skipped and counted, as are synopsis lines: a line with a metavariable, a word
//! such as `INPUT`, `[options]` or `OUT.png` whose name is in capitals or in
//! brackets. Any other input file a command or scene names that is missing (a
//! `.json` case, a `.toml` scene) is a failure that says so: give the real path.
//!
//! Blocks of other languages (` ```text `, ` ```rust `, ...) are not examples here.
//!
//! # The images
//!
//! `scripts/docs-images.sh` lists each image of docs/images with the `polyshade`
//! arguments that make it (`image NAME ARGS...`). `docs_images_are_current` renders
//! each at its real size and compares the pixels with the committed file; run the
//! script to regenerate them.

use pulldown_cmark::{CodeBlockKind, Event, Parser, Tag};
use std::collections::BTreeSet;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

const MESH_EXTENSIONS: [&str; 5] = ["obj", "ply", "stl", "gltf", "glb"];
/// The largest side of a shell example's image (`--size` is shrunk to it).
const MAX_SIDE: u32 = 96;
const DEFAULT_SIZE: &str = "96x72";
/// The size and anti-aliasing TOML scenes are rendered at.
const SCENE_ARGS: [&str; 4] = ["--size", "64x48", "--aa", "1"];
/// The scene a fragment is completed with.
const MINIMAL_SCENE: &str = "[[lights]]\ndirection = [1, 1, 1]\n\n[[objects]]\n\
generate = { uv_sphere = { slices = 16, stacks = 8 } }\nshading = \"phong\"\n";

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap()
}

fn binary() -> &'static str {
    env!("CARGO_BIN_EXE_polyshade")
}

// ---------------------------------------------------------------------------
// Extraction

#[derive(Debug, Clone, Copy, PartialEq)]
enum Lang {
    Toml,
    Shell,
    Other,
}

#[derive(Debug)]
struct Block {
    /// `README.md`, for messages.
    file: String,
    /// The line of the block's first line of code (1-based).
    line: usize,
    lang: Lang,
    /// The text of the HTML comment right before the block, trimmed.
    marker: Option<String>,
    text: String,
}

fn markdown_files() -> Vec<PathBuf> {
    let mut files = vec![root().join("README.md")];
    let mut docs: Vec<PathBuf> = fs::read_dir(root().join("docs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    docs.sort();
    files.extend(docs);
    files
}

fn relative(path: &Path) -> String {
    path.strip_prefix(root())
        .unwrap_or(path)
        .display()
        .to_string()
}

fn code_blocks(path: &Path) -> Vec<Block> {
    let text = fs::read_to_string(path).unwrap();
    let line_of = |offset: usize| text[..offset].matches('\n').count() + 1;
    let mut blocks = Vec::new();
    let mut marker: Option<String> = None;
    let mut current: Option<Block> = None;
    for (event, range) in Parser::new(&text).into_offset_iter() {
        match event {
            Event::Html(html) => {
                let html = html.trim();
                if let Some(inner) = html
                    .strip_prefix("<!--")
                    .and_then(|s| s.strip_suffix("-->"))
                {
                    marker = Some(inner.trim().to_string());
                }
            }
            Event::Start(Tag::CodeBlock(kind)) => {
                let lang = match &kind {
                    CodeBlockKind::Indented => Lang::Shell,
                    CodeBlockKind::Fenced(info) => {
                        match info.split_whitespace().next().unwrap_or("") {
                            "toml" => Lang::Toml,
                            "" | "sh" | "shell" | "bash" | "console" => Lang::Shell,
                            _ => Lang::Other,
                        }
                    }
                };
                let fence = matches!(kind, CodeBlockKind::Fenced(_)) as usize;
                current = Some(Block {
                    file: relative(path),
                    line: line_of(range.start) + fence,
                    lang,
                    marker: marker.take(),
                    text: String::new(),
                });
            }
            Event::Text(t) => {
                if let Some(block) = current.as_mut() {
                    block.text.push_str(&t);
                }
            }
            Event::End(pulldown_cmark::TagEnd::CodeBlock) => blocks.extend(current.take()),
            // any other block between the comment and the code detaches the comment
            Event::Start(Tag::HtmlBlock) => {}
            Event::Start(_) => marker = None,
            _ => {}
        }
    }
    blocks
}

// ---------------------------------------------------------------------------
// Meshes and pictures the examples name

/// A UV sphere of radius 1: positions, unit normals, texture coordinates and
/// counter-clockwise triangles (seen from outside), no degenerate ones.
struct Sphere {
    positions: Vec<[f32; 3]>,
    texcoords: Vec<[f32; 2]>,
    triangles: Vec<[u32; 3]>,
}

fn sphere() -> Sphere {
    let (slices, stacks) = (16u32, 8u32);
    let mut positions = Vec::new();
    let mut texcoords = Vec::new();
    for i in 0..=stacks {
        let theta = std::f32::consts::PI * i as f32 / stacks as f32;
        for j in 0..=slices {
            let phi = 2.0 * std::f32::consts::PI * j as f32 / slices as f32;
            positions.push([
                theta.sin() * phi.sin(),
                theta.cos(),
                theta.sin() * phi.cos(),
            ]);
            texcoords.push([j as f32 / slices as f32, 1.0 - i as f32 / stacks as f32]);
        }
    }
    let at = |i: u32, j: u32| i * (slices + 1) + j;
    let mut triangles = Vec::new();
    for i in 0..stacks {
        for j in 0..slices {
            let (a, b, c, d) = (at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
            if i != 0 {
                triangles.push([a, b, d]);
            }
            if i != stacks - 1 {
                triangles.push([b, c, d]);
            }
        }
    }
    Sphere {
        positions,
        texcoords,
        triangles,
    }
}

fn obj_bytes(s: &Sphere) -> Vec<u8> {
    let mut out = String::from("# a UV sphere written by tests/docs.rs\n");
    for p in &s.positions {
        out += &format!(
            "v {} {} {}\nvn {} {} {}\n",
            p[0], p[1], p[2], p[0], p[1], p[2]
        );
    }
    for t in &s.texcoords {
        out += &format!("vt {} {}\n", t[0], t[1]);
    }
    for t in &s.triangles {
        let [a, b, c] = t.map(|i| i + 1);
        out += &format!("f {a}/{a}/{a} {b}/{b}/{b} {c}/{c}/{c}\n");
    }
    out.into_bytes()
}

fn ply_bytes(s: &Sphere) -> Vec<u8> {
    let mut out = format!(
        "ply\nformat ascii 1.0\ncomment a UV sphere written by tests/docs.rs\n\
         element vertex {}\nproperty float x\nproperty float y\nproperty float z\n\
         property float nx\nproperty float ny\nproperty float nz\n\
         element face {}\nproperty list uchar int vertex_indices\nend_header\n",
        s.positions.len(),
        s.triangles.len()
    );
    for p in &s.positions {
        out += &format!("{} {} {} {} {} {}\n", p[0], p[1], p[2], p[0], p[1], p[2]);
    }
    for t in &s.triangles {
        out += &format!("3 {} {} {}\n", t[0], t[1], t[2]);
    }
    out.into_bytes()
}

fn stl_bytes(s: &Sphere) -> Vec<u8> {
    // binary STL; the header must not start with "solid" (the ASCII form's keyword)
    let mut out = vec![b' '; 80];
    out[..24].copy_from_slice(b"binary STL, tests/docs.r");
    out.extend((s.triangles.len() as u32).to_le_bytes());
    for t in &s.triangles {
        let [a, b, c] = t.map(|i| s.positions[i as usize]);
        let (u, v) = (sub(b, a), sub(c, a));
        let n = [
            u[1] * v[2] - u[2] * v[1],
            u[2] * v[0] - u[0] * v[2],
            u[0] * v[1] - u[1] * v[0],
        ];
        let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        for x in n.map(|x| x / len).iter().chain(&a).chain(&b).chain(&c) {
            out.extend(x.to_le_bytes());
        }
        out.extend([0, 0]);
    }
    out
}

fn sub(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// The glTF JSON and its binary buffer (positions, normals, texcoords, u32 indices).
fn gltf_parts(s: &Sphere, uri: Option<&str>) -> (String, Vec<u8>) {
    let mut bin = Vec::new();
    for p in &s.positions {
        p.iter().for_each(|x| bin.extend(x.to_le_bytes()));
    }
    for p in &s.positions {
        p.iter().for_each(|x| bin.extend(x.to_le_bytes()));
    }
    for t in &s.texcoords {
        t.iter().for_each(|x| bin.extend(x.to_le_bytes()));
    }
    for t in &s.triangles {
        t.iter().for_each(|i| bin.extend(i.to_le_bytes()));
    }
    let n = s.positions.len();
    let (p_len, t_len, i_len) = (n * 12, n * 8, s.triangles.len() * 12);
    let uri = uri.map(|u| format!(",\"uri\":\"{u}\"")).unwrap_or_default();
    let json = format!(
        r#"{{"asset":{{"version":"2.0","generator":"tests/docs.rs"}},"scene":0,
"scenes":[{{"nodes":[0]}}],"nodes":[{{"mesh":0}}],
"meshes":[{{"primitives":[{{"attributes":{{"POSITION":0,"NORMAL":1,"TEXCOORD_0":2}},"indices":3}}]}}],
"buffers":[{{"byteLength":{total}{uri}}}],
"bufferViews":[{{"buffer":0,"byteOffset":0,"byteLength":{p_len}}},
{{"buffer":0,"byteOffset":{p_len},"byteLength":{p_len}}},
{{"buffer":0,"byteOffset":{o2},"byteLength":{t_len}}},
{{"buffer":0,"byteOffset":{o3},"byteLength":{i_len}}}],
"accessors":[{{"bufferView":0,"componentType":5126,"count":{n},"type":"VEC3","min":[-1,-1,-1],"max":[1,1,1]}},
{{"bufferView":1,"componentType":5126,"count":{n},"type":"VEC3"}},
{{"bufferView":2,"componentType":5126,"count":{n},"type":"VEC2"}},
{{"bufferView":3,"componentType":5125,"count":{ni},"type":"SCALAR"}}]}}"#,
        total = bin.len(),
        o2 = 2 * p_len,
        o3 = 2 * p_len + t_len,
        ni = s.triangles.len() * 3,
    );
    (json, bin)
}

fn gltf_bytes(s: &Sphere) -> Vec<u8> {
    let (_, bin) = gltf_parts(s, None);
    let uri = format!(
        "data:application/octet-stream;base64,{}",
        base64::encode(&bin)
    );
    gltf_parts(s, Some(&uri)).0.into_bytes()
}

fn glb_bytes(s: &Sphere) -> Vec<u8> {
    let (json, mut bin) = gltf_parts(s, None);
    let mut json = json.into_bytes();
    while json.len() % 4 != 0 {
        json.push(b' ');
    }
    while bin.len() % 4 != 0 {
        bin.push(0);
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

fn extension(word: &str) -> Option<String> {
    Path::new(word)
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
}

/// Writes the mesh or picture `name` (relative to `dir`) unless it is there already.
/// Returns false when `name` is neither a mesh nor a PNG.
fn provide(dir: &Path, name: &str) -> bool {
    let Some(ext) = extension(name) else {
        return false;
    };
    let bytes = match ext.as_str() {
        "obj" => obj_bytes(&sphere()),
        "ply" => ply_bytes(&sphere()),
        "stl" => stl_bytes(&sphere()),
        "gltf" => gltf_bytes(&sphere()),
        "glb" => glb_bytes(&sphere()),
        "png" => {
            let mut img = polyshade::Image::filled(32, 16, [0, 0, 0, 255]);
            for y in 0..16 {
                for x in 0..32 {
                    img.set_pixel(x, y, [(x * 8) as u8, (255 - y * 16) as u8, 128, 255]);
                }
            }
            img.to_png().unwrap()
        }
        _ => return false,
    };
    let path = dir.join(name);
    if !path.exists() {
        fs::create_dir_all(path.parent().unwrap()).unwrap();
        fs::write(path, bytes).unwrap();
    }
    true
}

// ---------------------------------------------------------------------------
// Shell lines

#[derive(Debug, Clone, PartialEq)]
enum Token {
    Word(String),
    /// `|`, `||`, `&&`, `;`, `>`, `>>`, `2>`, `<`, `2>&1`
    Op(String),
}

/// Splits a command line into words (with POSIX quoting and backslashes) and the
/// few operators the docs could use, and drops a trailing comment. A hand-written
/// lexer because the `shlex` crate gives words only: a `>` or `|` would come back
/// as a word, quoted or not, and the redirections must be told apart to be moved
/// into the temporary directory.
fn tokenize(line: &str) -> Result<(Vec<Token>, Option<String>), String> {
    let chars: Vec<char> = line.chars().collect();
    let mut tokens = Vec::new();
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        if c.is_whitespace() {
            i += 1;
            continue;
        }
        if c == '#' {
            let comment: String = chars[i + 1..].iter().collect();
            return Ok((tokens, Some(comment.trim().to_string())));
        }
        let rest: String = chars[i..].iter().take(4).collect();
        if let Some(op) = ["2>&1", "2>", ">>", "&&", "||", ">", "<", "|", ";"]
            .iter()
            .find(|op| rest.starts_with(**op))
        {
            tokens.push(Token::Op(op.to_string()));
            i += op.chars().count();
            continue;
        }
        if c == '&' {
            return Err("a command in the background (`&`) cannot be checked".into());
        }
        let mut word = String::new();
        while i < chars.len() {
            let c = chars[i];
            if c.is_whitespace() || "|;<>&".contains(c) {
                break;
            }
            match c {
                '\'' => {
                    let end = chars[i + 1..]
                        .iter()
                        .position(|&c| c == '\'')
                        .ok_or("unterminated '")?;
                    word.extend(&chars[i + 1..i + 1 + end]);
                    i += end + 2;
                }
                '"' => {
                    i += 1;
                    loop {
                        match chars.get(i) {
                            None => return Err("unterminated \"".into()),
                            Some('"') => break,
                            Some('\\') if chars.get(i + 1).is_some() => {
                                word.push(chars[i + 1]);
                                i += 2;
                            }
                            Some(&c) => {
                                word.push(c);
                                i += 1;
                            }
                        }
                    }
                    i += 1;
                }
                '\\' => {
                    word.extend(chars.get(i + 1));
                    i += 2;
                }
                _ => {
                    word.push(c);
                    i += 1;
                }
            }
        }
        tokens.push(Token::Word(word));
    }
    Ok((tokens, None))
}

fn quote(word: &str) -> String {
    format!("'{}'", word.replace('\'', r"'\''"))
}

/// A word that stands for something (`INPUT`, `OUT.png`, `[options]`, `R,G,B`).
fn is_metavariable(word: &str) -> bool {
    if word.starts_with('[') {
        return true;
    }
    let stem = word.split('.').next().unwrap_or("");
    stem.chars().any(|c| c.is_ascii_uppercase())
        && stem
            .chars()
            .all(|c| c.is_ascii_uppercase() || c.is_ascii_digit() || "_,|[]-".contains(c))
}

/// What a run of one shell line must produce.
struct Prepared {
    script: String,
    /// Files (relative to the block's directory) that must exist after a success.
    outputs: Vec<String>,
}

fn file_name(path: &str) -> String {
    Path::new(path)
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| path.to_string())
}

/// Rewrites one input word: a repository file made absolute, a missing mesh or
/// picture provided in `dir`, any other missing input file an error.
fn input_word(word: &str, dir: &Path) -> Result<String, String> {
    if word == "-" || word.is_empty() {
        return Ok(word.to_string());
    }
    let in_repo = root().join(word);
    if Path::new(word).is_relative() && in_repo.is_file() {
        return Ok(in_repo.display().to_string());
    }
    if dir.join(word).exists() || provide(dir, word) {
        return Ok(word.to_string());
    }
    match extension(word).as_deref() {
        Some("toml" | "json" | "mtl" | "bin" | "jpg" | "jpeg") => Err(format!(
            "names the input {word}, which is not in the repository and which this test \
             cannot make up (it provides meshes and PNGs only)"
        )),
        _ => Ok(word.to_string()),
    }
}

/// The `polyshade` arguments (after the program) rewritten for the test.
fn rewrite_polyshade(
    args: &[String],
    dir: &Path,
    outputs: &mut Vec<String>,
) -> Result<Vec<String>, String> {
    let subcommand = args.first().map(String::as_str).unwrap_or("");
    let mut out = Vec::new();
    let mut has_size = false;
    let mut writes = false;
    let mut listing = false;
    let mut case = false;
    let mut i = 0;
    let value = |i: usize| -> Result<&String, String> {
        args.get(i + 1)
            .ok_or_else(|| format!("{} has no value", args[i]))
    };
    while i < args.len() {
        let a = args[i].as_str();
        if a == "-o" || a == "--output" {
            let v = value(i)?;
            out.push(a.to_string());
            out.push(output_word(v, outputs, &mut writes));
            i += 2;
            continue;
        }
        if let Some(v) = a.strip_prefix("--output=") {
            out.push(format!("--output={}", output_word(v, outputs, &mut writes)));
        } else if let Some(v) = a
            .strip_prefix("-o")
            .filter(|v| !v.is_empty() && !a.starts_with("--"))
        {
            out.push(format!("-o{}", output_word(v, outputs, &mut writes)));
        } else if a == "--size" {
            has_size = true;
            out.push(a.to_string());
            out.push(shrink_size(value(i)?));
            i += 2;
            continue;
        } else if let Some(v) = a.strip_prefix("--size=") {
            has_size = true;
            out.push(format!("--size={}", shrink_size(v)));
        } else if let Some((option, v)) = a.split_once('=').filter(|_| a.starts_with("--")) {
            out.push(format!("{option}={}", input_word(v, dir)?));
        } else if a.starts_with('-') && a != "-" {
            listing |= a.starts_with("--list");
            out.push(a.to_string());
        } else {
            case |= extension(a).as_deref() == Some("json");
            out.push(input_word(a, dir)?);
        }
        i += 1;
    }
    if subcommand == "render" && writes && !has_size && !listing && !case {
        out.extend(["--size".to_string(), DEFAULT_SIZE.to_string()]);
    }
    Ok(out)
}

fn output_word(path: &str, outputs: &mut Vec<String>, writes: &mut bool) -> String {
    *writes = true;
    if path == "-" || path.starts_with("/dev/") {
        return path.to_string();
    }
    let name = file_name(path);
    outputs.push(name.clone());
    name
}

fn shrink_size(value: &str) -> String {
    let Some((w, h)) = value
        .split_once('x')
        .and_then(|(w, h)| Some((w.parse::<u32>().ok()?, h.parse::<u32>().ok()?)))
    else {
        return value.to_string(); // not a size: let the program say so
    };
    let side = w.max(h);
    if side <= MAX_SIDE || w == 0 || h == 0 {
        return value.to_string();
    }
    let scale = |v: u32| ((v as u64 * MAX_SIDE as u64 + side as u64 / 2) / side as u64).max(1);
    format!("{}x{}", scale(w), scale(h))
}

/// The shell script that runs a line, its `polyshade` commands rewritten.
fn prepare(line: &str, dir: &Path) -> Result<Prepared, String> {
    let (tokens, _) = tokenize(line).map_err(|e| format!("cannot split: {e}"))?;
    let mut script = Vec::new();
    let mut outputs = Vec::new();
    let mut command: Vec<String> = Vec::new();
    let mut redirect: Option<String> = None;
    let flush = |command: &mut Vec<String>,
                 script: &mut Vec<String>,
                 outputs: &mut Vec<String>|
     -> Result<(), String> {
        let words = std::mem::take(command);
        let program_args = if words.first().is_some_and(|w| w == "polyshade") {
            Some(&words[1..])
        } else if words.len() >= 4 && words[..4] == ["cargo", "run", "--release", "--"] {
            Some(&words[4..])
        } else {
            None
        };
        match program_args {
            Some(args) => {
                script.push(quote(binary()));
                for w in rewrite_polyshade(args, dir, outputs)? {
                    script.push(quote(&w));
                }
            }
            None => script.extend(words.iter().map(|w| quote(w))),
        }
        Ok(())
    };
    for token in tokens {
        match token {
            Token::Word(w) => match redirect.take() {
                Some(op) => {
                    let target = if op == "<" {
                        input_word(&w, dir).map_err(|e| format!("the line {e}"))?
                    } else {
                        let name = file_name(&w);
                        if op != "2>" {
                            outputs.push(name.clone());
                        }
                        name
                    };
                    script.push(op);
                    script.push(quote(&target));
                }
                None => command.push(w),
            },
            Token::Op(op) if [">", ">>", "2>", "<"].contains(&op.as_str()) => redirect = Some(op),
            Token::Op(op) => {
                flush(&mut command, &mut script, &mut outputs)
                    .map_err(|e| format!("the line {e}"))?;
                script.push(op);
            }
        }
    }
    flush(&mut command, &mut script, &mut outputs).map_err(|e| format!("the line {e}"))?;
    Ok(Prepared {
        script: script.join(" "),
        outputs,
    })
}

/// Why a shell line is not run, or None when it is.
fn skip_reason(tokens: &[Token]) -> Option<String> {
    let words: Vec<&str> = tokens
        .iter()
        .map_while(|t| match t {
            Token::Word(w) => Some(w.as_str()),
            Token::Op(_) => None,
        })
        .collect();
    let ours = words.first() == Some(&"polyshade")
        || (words.len() >= 4 && words[..4] == ["cargo", "run", "--release", "--"]);
    if !ours {
        return Some("not a polyshade command".into());
    }
    tokens.iter().find_map(|t| match t {
        Token::Word(w) if !w.starts_with('-') && is_metavariable(w) => {
            Some(format!("a synopsis (metavariable {w})"))
        }
        _ => None,
    })
}

impl Block {
    /// `README.md:42` for the block's line `k` (0-based).
    fn place(&self, k: usize) -> String {
        format!("{}:{}", self.file, self.line + k)
    }
}

/// The logical lines of a shell block with the index of their first line:
/// continuations joined, prompts dropped, blank lines and comment lines left out.
fn shell_lines(text: &str) -> Vec<(usize, String)> {
    let mut lines = Vec::new();
    let mut pending = String::new();
    let mut first = 0;
    for (k, raw) in text.lines().enumerate() {
        let mut line = raw.trim();
        if pending.is_empty() {
            first = k;
            line = line.strip_prefix("$ ").unwrap_or(line);
        }
        if let Some(head) = line.strip_suffix('\\') {
            pending.push_str(head.trim_end());
            pending.push(' ');
            continue;
        }
        pending.push_str(line);
        let full = std::mem::take(&mut pending);
        if !full.is_empty() && !full.starts_with('#') {
            lines.push((first, full));
        }
    }
    if !pending.trim().is_empty() {
        lines.push((first, pending.trim().to_string()));
    }
    lines
}

/// `# exit N` at the end of a line: the status the docs say it exits with.
fn expected_status(comment: Option<&str>) -> Result<i32, String> {
    let Some(comment) = comment else {
        return Ok(0);
    };
    let words: Vec<&str> = comment.split_whitespace().collect();
    match words.as_slice() {
        ["exit" | "exits", n, ..] => n
            .parse()
            .map_err(|_| format!("bad exit status comment `# {comment}`")),
        _ => Ok(0),
    }
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("polyshade-docs-{}-{name}", std::process::id()));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    dir
}

/// Runs `sh -c script` in `dir`; checks the status, panics and outputs.
fn run_script(script: &str, dir: &Path, expected: i32, outputs: &[String]) -> Result<(), String> {
    let result = Command::new("sh")
        .arg("-c")
        .arg(script)
        .current_dir(dir)
        .output()
        .map_err(|e| format!("cannot run sh: {e}"))?;
    let stderr = String::from_utf8_lossy(&result.stderr);
    let status = result.status.code();
    if status != Some(expected) {
        return Err(format!(
            "exit status {status:?}, the docs say {expected}\n  ran: {script}\n  stderr: {}",
            stderr.trim()
        ));
    }
    if stderr.contains("panicked") {
        return Err(format!(
            "panicked\n  ran: {script}\n  stderr: {}",
            stderr.trim()
        ));
    }
    if expected == 0 {
        for name in outputs {
            let ok = fs::metadata(dir.join(name)).is_ok_and(|m| m.len() > 0);
            if !ok {
                return Err(format!("wrote no {name}\n  ran: {script}"));
            }
        }
    }
    Ok(())
}

// ---------------------------------------------------------------------------
// TOML blocks

enum TomlUse {
    Scene,
    TopLevel,
    Object,
}

fn toml_use(block: &Block) -> Result<TomlUse, String> {
    match block.marker.as_deref() {
        Some("fragment: top level") => Ok(TomlUse::TopLevel),
        Some("fragment: [[objects]]") => Ok(TomlUse::Object),
        Some(m) if m.starts_with("fragment") => Err(format!(
            "unknown marker <!-- {m} --> (`fragment: top level` or `fragment: [[objects]]`)"
        )),
        _ => Ok(TomlUse::Scene),
    }
}

/// Whether the comment before a block is one of the markers this test knows.
fn known_marker(marker: &str, lang: Lang) -> bool {
    marker.starts_with("not run:")
        || (lang == Lang::Toml
            && (marker.starts_with("file:")
                || marker == "fragment: top level"
                || marker == "fragment: [[objects]]"))
}

/// Renders one TOML block as a scene; provides the meshes and pictures it names.
fn run_toml(block: &Block, dir: &Path) -> Result<(), String> {
    if let Some(path) = block
        .marker
        .as_deref()
        .and_then(|m| m.strip_prefix("file:"))
    {
        let path = path.trim();
        let file = fs::read_to_string(root().join(path))
            .map_err(|e| format!("<!-- file: {path} -->: {e}"))?;
        if file != block.text {
            return Err(format!("differs from {path}: show the file as it is"));
        }
    }
    let scene = match toml_use(block)? {
        TomlUse::Scene => block.text.clone(),
        TomlUse::TopLevel => format!("{}\n{MINIMAL_SCENE}", block.text),
        TomlUse::Object => format!("{MINIMAL_SCENE}{}", block.text),
    };
    // the files a scene names are its quoted strings with a mesh or picture extension
    for (k, piece) in scene.split('"').enumerate() {
        let named =
            extension(piece).is_some_and(|e| MESH_EXTENSIONS.contains(&e.as_str()) || e == "png");
        if k % 2 == 1 && named && Path::new(piece).is_relative() {
            provide(dir, piece);
        }
    }
    fs::write(dir.join("scene.toml"), &scene).unwrap();
    let mut script = vec![quote(binary()), "render".into(), "scene.toml".into()];
    script.extend(SCENE_ARGS.iter().map(|a| a.to_string()));
    script.extend(["-o".into(), "scene.png".into()]);
    run_script(&script.join(" "), dir, 0, &["scene.png".to_string()])
        .map_err(|e| format!("{e}\n  scene:\n{scene}"))
}

// ---------------------------------------------------------------------------
// The tests

#[test]
fn every_toml_and_shell_example_runs() {
    let mut failures = Vec::new();
    let mut skipped = Vec::new();
    let (mut scenes, mut fragments, mut commands) = (0, 0, 0);
    for file in markdown_files() {
        for (n, block) in code_blocks(&file).into_iter().enumerate() {
            if block.lang == Lang::Other {
                continue;
            }
            if let Some(reason) = block
                .marker
                .as_deref()
                .and_then(|m| m.strip_prefix("not run:"))
            {
                skipped.push(format!("{}: block: {}", block.place(0), reason.trim()));
                continue;
            }
            if let Some(marker) = block
                .marker
                .as_deref()
                .filter(|m| !known_marker(m, block.lang))
            {
                failures.push(format!(
                    "{}: unknown marker <!-- {marker} --> before a {:?} block (see tests/docs.rs)",
                    block.place(0),
                    block.lang
                ));
                continue;
            }
            let dir = temp_dir(&format!(
                "{}-{n}",
                file.file_stem().unwrap().to_string_lossy()
            ));
            match block.lang {
                Lang::Toml => {
                    match toml_use(&block) {
                        Ok(TomlUse::Scene) => scenes += 1,
                        _ => fragments += 1,
                    }
                    if let Err(e) = run_toml(&block, &dir) {
                        failures.push(format!("{} (TOML): {e}", block.place(0)));
                    }
                }
                Lang::Shell => {
                    for (k, line) in shell_lines(&block.text) {
                        let place = block.place(k);
                        let (tokens, comment) = match tokenize(&line) {
                            Ok(t) => t,
                            Err(e) => {
                                failures.push(format!("{place}: `{line}`: {e}"));
                                continue;
                            }
                        };
                        if let Some(reason) = skip_reason(&tokens) {
                            skipped.push(format!("{place}: `{line}`: {reason}"));
                            continue;
                        }
                        commands += 1;
                        println!("  ran {place}: {line}");
                        let result = expected_status(comment.as_deref()).and_then(|expected| {
                            let p = prepare(&line, &dir)?;
                            run_script(&p.script, &dir, expected, &p.outputs)
                        });
                        if let Err(e) = result {
                            failures.push(format!("{place}: `{line}`: {e}"));
                        }
                    }
                }
                Lang::Other => unreachable!(),
            }
            let _ = fs::remove_dir_all(&dir);
        }
    }
    println!(
        "docs examples: ran {} ({scenes} TOML scenes, {fragments} TOML fragments, \
         {commands} shell commands), skipped {}",
        scenes + fragments + commands,
        skipped.len()
    );
    for s in &skipped {
        println!("  skipped {s}");
    }
    assert!(
        failures.is_empty(),
        "{} docs example(s) failed:\n\n{}",
        failures.len(),
        failures.join("\n\n")
    );
    // the extraction itself works: the docs have at least these many
    assert!(
        scenes >= 3 && fragments >= 2 && commands >= 8,
        "found too few examples"
    );
}

/// `image NAME ARGS...` lines of scripts/docs-images.sh.
fn image_commands() -> Vec<(String, Vec<String>)> {
    let script = fs::read_to_string(root().join("scripts/docs-images.sh")).unwrap();
    script
        .lines()
        .filter_map(|l| l.strip_prefix("image "))
        .map(|l| {
            let mut words = l.split_whitespace().map(str::to_string);
            (words.next().unwrap(), words.collect())
        })
        .collect()
}

#[test]
fn docs_images_are_current() {
    let commands = image_commands();
    assert!(
        commands.len() >= 3,
        "scripts/docs-images.sh lists {} images",
        commands.len()
    );
    let dir = temp_dir("images");
    let mut stale = Vec::new();
    for (name, args) in &commands {
        let fresh = dir.join(name);
        fs::create_dir_all(fresh.parent().unwrap()).unwrap();
        let result = Command::new(binary())
            .args(args)
            .arg("-o")
            .arg(&fresh)
            .current_dir(root())
            .output()
            .unwrap();
        assert!(
            result.status.success(),
            "polyshade {}: {}",
            args.join(" "),
            String::from_utf8_lossy(&result.stderr)
        );
        let committed = root().join("docs/images").join(name);
        let Ok(committed_bytes) = fs::read(&committed) else {
            stale.push(format!("{name}: missing"));
            continue;
        };
        let fresh_bytes = fs::read(&fresh).unwrap();
        if committed_bytes == fresh_bytes {
            continue;
        }
        if !name.ends_with(".png") {
            // an animation (GIF): only its bytes say it is current
            stale.push(format!("{name}: differs from a fresh render"));
            continue;
        }
        // the same pixels under another encoder's bytes are current too
        let a = polyshade::Image::from_png(&committed_bytes).unwrap();
        let b = polyshade::Image::from_png(&fresh_bytes).unwrap();
        if (a.width, a.height) != (b.width, b.height) {
            stale.push(format!(
                "{name}: {}x{} committed, {}x{} rendered",
                a.width, a.height, b.width, b.height
            ));
            continue;
        }
        let differing = (0..a.height)
            .flat_map(|y| (0..a.width).map(move |x| (x, y)))
            .filter(|&(x, y)| a.pixel(x, y) != b.pixel(x, y))
            .count();
        if differing > 0 {
            stale.push(format!(
                "{name}: {differing} pixels differ from a fresh render"
            ));
        }
    }
    let _ = fs::remove_dir_all(&dir);
    assert!(
        stale.is_empty(),
        "docs/images is stale (run scripts/docs-images.sh):\n{}",
        stale.join("\n")
    );
}

#[test]
fn every_docs_image_has_a_command_and_every_link_an_image() {
    let listed: BTreeSet<String> = image_commands().into_iter().map(|(n, _)| n).collect();
    let mut on_disk = BTreeSet::new();
    let mut dirs = vec![root().join("docs/images")];
    while let Some(dir) = dirs.pop() {
        for entry in fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                dirs.push(path);
            } else {
                let name = path.strip_prefix(root().join("docs/images")).unwrap();
                on_disk.insert(name.to_string_lossy().into_owned());
            }
        }
    }
    assert_eq!(
        listed, on_disk,
        "docs/images and the images of scripts/docs-images.sh differ"
    );
    // every image a document links to exists
    for file in markdown_files() {
        let text = fs::read_to_string(&file).unwrap();
        for piece in text.split("](").skip(1) {
            let target = piece.split(')').next().unwrap();
            if target.ends_with(".png") && !target.contains("://") {
                let path = file.parent().unwrap().join(target);
                assert!(
                    path.is_file(),
                    "{} links to {target}, which is missing",
                    relative(&file)
                );
            }
        }
    }
}

/// A command in the docs that writes an image of docs/images is the script's.
#[test]
fn docs_commands_that_make_images_are_the_scripts() {
    let commands = image_commands();
    let mut checked = 0;
    for file in markdown_files() {
        for block in code_blocks(&file) {
            if block.lang != Lang::Shell {
                continue;
            }
            for (n, line) in shell_lines(&block.text) {
                let (tokens, _) = tokenize(&line).unwrap();
                let words: Vec<String> = tokens
                    .into_iter()
                    .filter_map(|t| match t {
                        Token::Word(w) => Some(w),
                        Token::Op(_) => None,
                    })
                    .collect();
                let Some(k) = words.iter().position(|w| w == "-o") else {
                    continue;
                };
                let Some(name) = words
                    .get(k + 1)
                    .and_then(|o| o.strip_prefix("docs/images/").or(o.strip_prefix("images/")))
                else {
                    continue;
                };
                let mut args: Vec<String> = words[1..].to_vec();
                args.drain(k - 1..k + 1);
                let script = commands.iter().find(|(n, _)| n == name);
                assert_eq!(
                    script.map(|(_, a)| a),
                    Some(&args),
                    "{}: `{line}` makes docs/images/{name} otherwise than scripts/docs-images.sh",
                    block.place(n)
                );
                checked += 1;
            }
        }
    }
    assert!(checked >= 2, "only {checked} image commands in the docs");
}

// ---------------------------------------------------------------------------
// The harness's own rules

#[test]
fn tokenize_splits_words_quotes_operators_and_comments() {
    let (tokens, comment) = tokenize(
        r#"polyshade render 'a b.obj' -o "x\"y.png" --size=2x2 > out.png | head -1 # exit 2"#,
    )
    .unwrap();
    let w = |s: &str| Token::Word(s.to_string());
    let op = |s: &str| Token::Op(s.to_string());
    assert_eq!(
        tokens,
        vec![
            w("polyshade"),
            w("render"),
            w("a b.obj"),
            w("-o"),
            w("x\"y.png"),
            w("--size=2x2"),
            op(">"),
            w("out.png"),
            op("|"),
            w("head"),
            w("-1"),
        ]
    );
    assert_eq!(expected_status(comment.as_deref()), Ok(2));
    assert!(tokenize("polyshade 'open").is_err());
    assert!(tokenize("polyshade render -o x.png &").is_err());
}

#[test]
fn synopsis_lines_and_other_commands_are_skipped() {
    let skip = |line: &str| skip_reason(&tokenize(line).unwrap().0);
    assert!(skip("polyshade render [INPUT] -o OUT.png [options]").is_some());
    assert!(skip("polyshade bench CASE.json --frames N").is_some());
    assert!(skip("cargo test --release").is_some());
    assert!(skip("polyshade render bunny.obj -o b.png --light dir:1,1,1:1,0.9,0.8").is_none());
    assert!(skip("cargo run --release -- render -o polyshade.png").is_none());
}

#[test]
fn rewriting_moves_outputs_shrinks_sizes_and_provides_meshes() {
    let dir = temp_dir("rewrite");
    let args: Vec<String> = [
        "render",
        "teapot.obj",
        "-o",
        "docs/images/t.png",
        "--size",
        "1280x720",
    ]
    .map(String::from)
    .to_vec();
    let mut outputs = Vec::new();
    let out = rewrite_polyshade(&args, &dir, &mut outputs).unwrap();
    assert_eq!(
        out,
        ["render", "teapot.obj", "-o", "t.png", "--size", "96x54"]
    );
    assert_eq!(outputs, ["t.png"]);
    assert!(dir.join("teapot.obj").is_file());
    // a size is added, a repository file made absolute
    let args: Vec<String> = ["render", "examples/scenes/optics.toml", "-o", "o.png"]
        .map(String::from)
        .to_vec();
    let out = rewrite_polyshade(&args, &dir, &mut outputs).unwrap();
    assert_eq!(
        out[1],
        root()
            .join("examples/scenes/optics.toml")
            .display()
            .to_string()
    );
    assert_eq!(out[4..], ["--size", DEFAULT_SIZE]);
    // a case gets no --size; a missing one is an error that names it
    let args: Vec<String> = ["render", "nowhere.json", "-o", "o.png"]
        .map(String::from)
        .to_vec();
    let err = rewrite_polyshade(&args, &dir, &mut outputs).unwrap_err();
    assert!(err.contains("nowhere.json"), "{err}");
    let _ = fs::remove_dir_all(&dir);
}

/// The meshes the harness writes load in every format and render something.
#[test]
fn provided_meshes_render_in_every_format() {
    let dir = temp_dir("meshes");
    for ext in MESH_EXTENSIONS {
        let name = format!("sphere.{ext}");
        assert!(provide(&dir, &name));
        let out = dir.join(format!("{ext}.png"));
        let result = Command::new(binary())
            .args(["render", &name, "--size", "32x32", "--aa", "1", "-o"])
            .arg(&out)
            .current_dir(&dir)
            .output()
            .unwrap();
        assert!(
            result.status.success(),
            "{name}: {}",
            String::from_utf8_lossy(&result.stderr)
        );
        let img = polyshade::Image::from_png(&fs::read(&out).unwrap()).unwrap();
        let center = img.pixel(16, 16);
        assert!(
            center[3] == 255 && center[..3] != [0, 0, 0],
            "{name}: center {center:?}"
        );
        assert_eq!(img.pixel(0, 0)[3], 0, "{name}: the corner is background");
    }
    let _ = fs::remove_dir_all(&dir);
}

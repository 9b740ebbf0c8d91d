//! The byte snapshot: pins polyshade's own output, so that any change of a byte is a
//! reviewed decision (conformance allows a level of difference against Mesa, so a
//! change to the reference's arithmetic could pass it unnoticed).
//!
//! Every conformance case (`tests/data/conformance/cases`), every bench case
//! (`tests/data/bench/cases`, at their full 1080p size) and every example scene
//! (`examples/scenes`) is rendered at 1, 2 and 3 threads with every lane width this
//! build can run (the scalar reference, SIMD held to 8 lanes, and the widest this
//! CPU has). All of them must give the same bytes, and the FNV-1a 64 hash of the
//! image (width and height as little-endian u32, then the RGBA8 bytes, top row
//! first) must equal the line of `tests/data/snapshot.txt` (`name hash`, one a line,
//! sorted by name).
//!
//! To accept new bytes on purpose, rewrite the file and commit it with the reason:
//!
//! ```text
//! POLYSHADE_UPDATE_SNAPSHOT=1 cargo test --release --test library snapshot
//! ```
//!
//! To look at what changed, `POLYSHADE_SNAPSHOT_DUMP=DIR` also writes each scene's
//! image as `DIR/<name>.png` (run it before and after the change, then
//! `polyshade compare` the two).
//!
//! Example scenes are rendered from their TOML with the library alone (generated
//! meshes as the generator gives them, procedural environments), not through the
//! command's option handling.

use polyshade::case::load_case_file;
use polyshade::render::{RenderOptions, Renderer};
use polyshade::scene::Scene;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// FNV-1a, 64 bits: a fixed, documented hash whose values never change between Rust
/// or crate versions (std's default hasher makes no such promise). Written here as
/// it is four lines; a crate would add a dependency for no gain.
fn fnv1a64(bytes: impl IntoIterator<Item = u8>) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bytes {
        h = (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

fn files(dir: &Path, ext: &str) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == ext))
        .collect();
    v.sort();
    v
}

fn stem(p: &Path) -> String {
    p.file_stem().unwrap().to_string_lossy().into_owned()
}

/// Every scene the snapshot pins, with its name.
fn scenes() -> Vec<(String, Scene)> {
    let mut out = Vec::new();
    for (prefix, dir) in [
        ("conformance", "tests/data/conformance/cases"),
        ("bench", "tests/data/bench/cases"),
    ] {
        for path in files(&root().join(dir), "json") {
            let (case, mesh) = load_case_file(&path).unwrap_or_else(|e| panic!("{e}"));
            out.push((
                format!("{prefix}/{}", stem(&path)),
                case.scene(Arc::new(mesh)),
            ));
        }
    }
    for path in files(&root().join("examples/scenes"), "toml") {
        let text = std::fs::read_to_string(&path).unwrap();
        let desc = polyshade::scene_file::parse(&text, &path.display().to_string())
            .unwrap_or_else(|e| panic!("{e}"));
        let scene = desc
            .resolve(|source, _| -> Result<_, String> {
                match source {
                    polyshade::scene_file::MeshSource::Generate(spec) => {
                        let g = polyshade::generate::Generator::from_json(spec, "generate")
                            .map_err(|e| e.to_string())?;
                        let mut mesh =
                            polyshade::generate::generate(&g).map_err(|e| e.to_string())?;
                        if !mesh.has_normals() {
                            mesh.compute_creased_normals(
                                polyshade::mesh::NormalWeighting::Uniform,
                                polyshade::mesh::DEFAULT_CREASE_DEG,
                                &[],
                            );
                        }
                        Ok(vec![(Arc::new(mesh), None)])
                    }
                    polyshade::scene_file::MeshSource::File(p) => Err(format!(
                        "{}: example scenes in the snapshot must generate their meshes ({})",
                        path.display(),
                        p.display()
                    )),
                }
            })
            .unwrap_or_else(|e| panic!("{e}"));
        out.push((format!("examples/{}", stem(&path)), scene));
    }
    out
}

/// The lane widths this build can run: the scalar reference, 8 lanes, the widest.
fn widths() -> [(&'static str, bool, Option<usize>); 3] {
    [
        ("scalar", true, None),
        ("lanes8", false, Some(8)),
        ("widest", false, None),
    ]
}

fn snapshot_path() -> PathBuf {
    root().join("tests/data/snapshot.txt")
}

fn read_snapshot() -> BTreeMap<String, String> {
    let text = std::fs::read_to_string(snapshot_path()).unwrap_or_default();
    text.lines()
        .filter(|l| !l.trim().is_empty() && !l.starts_with('#'))
        .map(|l| {
            let (name, hash) = l.split_once(' ').expect("`name hash` lines");
            (name.to_string(), hash.trim().to_string())
        })
        .collect()
}

#[test]
fn every_scene_matches_the_byte_snapshot() {
    let update = std::env::var_os("POLYSHADE_UPDATE_SNAPSHOT").is_some_and(|v| v == "1");
    let mut renderer = Renderer::new();
    let mut got = BTreeMap::new();
    let mut failures = Vec::new();
    for (name, scene) in scenes() {
        let mut first: Option<(String, Vec<u8>)> = None;
        for threads in [1, 2, 3] {
            for (width, scalar_only, max_lanes) in widths() {
                let options = RenderOptions {
                    threads: Some(threads),
                    scalar_only,
                    max_lanes,
                };
                renderer
                    .render(&scene, &options)
                    .unwrap_or_else(|e| panic!("{name}: {e}"));
                let pixels = renderer.pixels().unwrap();
                let label = format!("{width}, {threads} threads");
                match &first {
                    None => first = Some((label, pixels.to_vec())),
                    Some((l0, p0)) => {
                        if p0.as_slice() != pixels {
                            let at = p0.iter().zip(pixels).position(|(a, b)| a != b);
                            failures.push(format!(
                                "{name}: {label} differs from {l0} (first byte {at:?})"
                            ));
                        }
                    }
                }
            }
        }
        let pixels = first.unwrap().1;
        if let Some(dir) = std::env::var_os("POLYSHADE_SNAPSHOT_DUMP") {
            let path = Path::new(&dir).join(format!("{name}.png"));
            std::fs::create_dir_all(path.parent().unwrap()).unwrap();
            let image = polyshade::image::Image {
                width: scene.width,
                height: scene.height,
                data: pixels.clone(),
            };
            std::fs::write(&path, image.to_png().unwrap()).unwrap();
        }
        let header = scene
            .width
            .to_le_bytes()
            .into_iter()
            .chain(scene.height.to_le_bytes());
        let hash = fnv1a64(header.chain(pixels));
        got.insert(name, format!("{hash:016x}"));
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    if update {
        let mut text = String::from(
            "# FNV-1a 64 of each image (width, height as LE u32, RGBA8 top row first);\n\
             # rewrite with POLYSHADE_UPDATE_SNAPSHOT=1 cargo test --release --test library snapshot\n",
        );
        for (name, hash) in &got {
            text.push_str(&format!("{name} {hash}\n"));
        }
        std::fs::write(snapshot_path(), text).unwrap();
        return;
    }
    let want = read_snapshot();
    let mut diffs = Vec::new();
    for (name, hash) in &got {
        match want.get(name) {
            Some(w) if w == hash => {}
            Some(w) => diffs.push(format!("{name}: {hash}, snapshot has {w}")),
            None => diffs.push(format!("{name}: {hash}, not in the snapshot")),
        }
    }
    for name in want.keys().filter(|n| !got.contains_key(*n)) {
        diffs.push(format!("{name}: in the snapshot, not rendered"));
    }
    assert!(
        diffs.is_empty(),
        "the bytes changed (POLYSHADE_UPDATE_SNAPSHOT=1 rewrites {} once the change is reviewed):\n{}",
        snapshot_path().display(),
        diffs.join("\n")
    );
}

#[test]
fn fnv1a64_is_the_published_function() {
    // the test vectors of the FNV reference page
    assert_eq!(fnv1a64(*b""), 0xcbf2_9ce4_8422_2325);
    assert_eq!(fnv1a64(*b"a"), 0xaf63_dc4c_8601_ec8c);
    assert_eq!(fnv1a64(*b"foobar"), 0x8594_4171_f739_67e8);
}

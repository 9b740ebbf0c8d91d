//! Scene TOML: parse, then resolve with small generated meshes (a generator asking
//! for more than a few thousand triangles is skipped: its size limit is tested
//! elsewhere, and a fuzzer should not spend a gigabyte on it) and file meshes as an
//! empty mesh.
#![no_main]
use libfuzzer_sys::fuzz_target;
use polyshade::generate::{generate, Generator};
use polyshade::scene_file::{parse, MeshSource};
use polyshade::Mesh;
use std::sync::Arc;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(desc) = parse(text, "fuzz.toml") else {
        return;
    };
    let _ = desc.resolve(|source, _index| -> Result<_, String> {
        let mesh = match source {
            MeshSource::File(_) => Mesh::default(),
            MeshSource::Generate(spec) => {
                let g = Generator::from_json(spec, "generate").map_err(|e| e.to_string())?;
                if g.triangle_count() > 4096 {
                    return Err("too large for fuzzing".into());
                }
                generate(&g).map_err(|e| e.to_string())?
            }
        };
        Ok(vec![(Arc::new(mesh), None)])
    });
});

//! Conformance case JSON, and the same bytes as the case format's OBJ subset; a
//! parsed case with a small generated mesh is turned into its scene.
#![no_main]
use libfuzzer_sys::fuzz_target;
use polyshade::case::{parse_case, parse_case_obj, CaseMesh};
use std::sync::Arc;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let _ = parse_case_obj(text, "fuzz.obj");
    let Ok(case) = parse_case(text, "fuzz.json") else {
        return;
    };
    if let CaseMesh::Generate(g) = &case.mesh {
        if g.triangle_count() <= 4096 {
            if let Ok(mesh) = polyshade::generate::generate(g) {
                let _ = case.scene(Arc::new(mesh));
            }
        }
    }
});

#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(model) = polyshade::io::ply::parse(data, "fuzz.ply") {
        for p in &model.parts {
            p.mesh
                .validate()
                .expect("a loader handed out an invalid mesh");
        }
    }
});

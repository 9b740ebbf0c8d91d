#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(model) = polyshade::io::stl::parse(data, "fuzz.stl") {
        for p in &model.parts {
            p.mesh
                .validate()
                .expect("a loader handed out an invalid mesh");
        }
    }
});

//! OBJ text, with MTL files served from memory: the bytes after the first NUL are the
//! MTL every `mtllib` gets (without a NUL, the whole input is).
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let (obj, mtl) = match data.iter().position(|&b| b == 0) {
        Some(i) => (&data[..i], &data[i + 1..]),
        None => (data, data),
    };
    let mut loader = |_name: &str| -> std::io::Result<Vec<u8>> { Ok(mtl.to_vec()) };
    if let Ok(model) = polyshade::io::obj::parse(obj, "fuzz.obj", &mut loader) {
        for p in &model.parts {
            p.mesh
                .validate()
                .expect("a loader handed out an invalid mesh");
        }
    }
});

//! glTF: the bytes as they are (JSON, or GLB when they start with the magic), and the
//! bytes wrapped in a well-formed GLB: the part before the first NUL as the JSON
//! chunk, the rest as the BIN chunk (so that accessors read a real blob).
#![no_main]
use libfuzzer_sys::fuzz_target;

fn check(bytes: &[u8]) {
    if let Ok(model) = polyshade::io::gltf::parse(bytes, "fuzz.glb", None) {
        for p in &model.parts {
            p.mesh
                .validate()
                .expect("a loader handed out an invalid mesh");
        }
    }
}

fn glb(json: &[u8], bin: &[u8]) -> Vec<u8> {
    let pad = |n: usize| n + (4 - n % 4) % 4;
    let (jl, bl) = (pad(json.len()), pad(bin.len()));
    let total = 12 + 8 + jl + 8 + bl;
    let mut out = Vec::with_capacity(total);
    out.extend(b"glTF");
    out.extend(2u32.to_le_bytes());
    out.extend((total as u32).to_le_bytes());
    out.extend((jl as u32).to_le_bytes());
    out.extend(b"JSON");
    out.extend(json);
    out.resize(20 + jl, b' ');
    out.extend((bl as u32).to_le_bytes());
    out.extend(b"BIN\0");
    out.extend(bin);
    out.resize(total, 0);
    out
}

fuzz_target!(|data: &[u8]| {
    check(data);
    let (json, bin) = match data.iter().position(|&b| b == 0) {
        Some(i) => (&data[..i], &data[i + 1..]),
        None => (data, &[][..]),
    };
    check(&glb(json, bin));
});

//! The renderer on random small scenes decoded from the bytes (`render_scene.rs`):
//! the scalar reference's bytes against every SIMD width's, on one and two threads.
#![no_main]
use libfuzzer_sys::fuzz_target;

#[path = "render_scene.rs"]
mod render_scene;

fuzz_target!(|data: &[u8]| render_scene::check(data));

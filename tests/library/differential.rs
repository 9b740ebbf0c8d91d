//! The render fuzz target's differential check (`fuzz/fuzz_targets/render_scene.rs`:
//! scalar reference bytes against every SIMD width's) on seeded random inputs, so it
//! runs on every `cargo test` without a fuzzer. `POLYSHADE_FUZZ_RUNS=N` sets the
//! number of inputs (default 2000), e.g. a million:
//!
//! ```text
//! POLYSHADE_FUZZ_RUNS=1000000 cargo test --release --test library differential
//! ```

#[path = "../../fuzz/fuzz_targets/render_scene.rs"]
mod render_scene;

#[test]
fn random_scenes_give_the_scalar_bytes_at_every_width() {
    let runs: u64 = std::env::var("POLYSHADE_FUZZ_RUNS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(2000);
    // xorshift64*: inputs of 0 to 400 bytes, the decoder's zeros past the end
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = move || {
        state ^= state >> 12;
        state ^= state << 25;
        state ^= state >> 27;
        state.wrapping_mul(0x2545_f491_4f6c_dd1d)
    };
    let mut data = Vec::new();
    for run in 0..runs {
        let len = (next() % 401) as usize;
        data.clear();
        data.extend((0..len).map(|_| next() as u8));
        if let Err(e) = std::panic::catch_unwind(|| render_scene::check(&data)) {
            panic!("run {run}, input {data:?}: {e:?}");
        }
    }
}

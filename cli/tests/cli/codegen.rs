//! The SIMD paths' code as built: no lane operation compiled as a call.
//!
//! The `std::arch` intrinsics only become single instructions when they are inlined
//! into a function compiled with their target features. A closure or generic helper
//! that the compiler does not inline is compiled without them, and every intrinsic
//! in it turns into a call of an out-of-line copy. The pixels stay the same, so no
//! other test sees it; the vertex stage once ran ten times slower that way (an
//! `array::from_fn` closure in `render::simd::vertex::block`). This disassembles
//! the `polyshade` binary that this test run built and fails on any call of an
//! intrinsic (the CPU-feature probes of std excepted).

use std::process::Command;

#[test]
fn no_intrinsic_is_called_out_of_line() {
    if cfg!(debug_assertions) {
        // unoptimized builds inline nothing; the check is for `cargo test --release`
        eprintln!("skipped: an unoptimized build (run with --release)");
        return;
    }
    let binary = env!("CARGO_BIN_EXE_polyshade");
    let out = match Command::new("objdump")
        .args(["-d", "--no-show-raw-insn", "-C", binary])
        .output()
    {
        Ok(out) if out.status.success() => out,
        Ok(out) => panic!(
            "objdump failed on {binary}: {}",
            String::from_utf8_lossy(&out.stderr)
        ),
        Err(e) => panic!("objdump (binutils) is needed for this test: {e}"),
    };
    let text = String::from_utf8_lossy(&out.stdout);
    let mut function = "";
    let mut offenders = Vec::new();
    for line in text.lines() {
        if line.ends_with(">:") {
            function = line;
        } else if line.contains("call") && line.contains("core_arch::") {
            // std's own CPU-feature detection calls xgetbv out of line; that is not ours
            let ours = !function.contains("std_detect")
                && !function.contains("compiler_builtins")
                && !line.contains("_xgetbv");
            if ours {
                offenders.push(format!("{function}\n    {}", line.trim()));
            }
        }
    }
    assert!(
        offenders.is_empty(),
        "{} calls of out-of-line intrinsics (a closure or helper not inlined into a \
         #[target_feature] function; use #[inline(always)] fns):\n{}",
        offenders.len(),
        offenders[..offenders.len().min(20)].join("\n")
    );
}

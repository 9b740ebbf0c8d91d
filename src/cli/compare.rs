//! `polyshade compare`: the conformance metrics of two PNGs.

use super::args::CompareArgs;
use anyhow::{anyhow, Context, Result};
use std::path::Path;
use std::process::ExitCode;

pub fn compare_command(args: CompareArgs) -> Result<ExitCode> {
    use polyshade::compare::{compare, Bars};
    let read = |p: &Path| -> Result<polyshade::Image> {
        let bytes = std::fs::read(p).with_context(|| format!("cannot read {}", p.display()))?;
        polyshade::Image::from_png(&bytes).map_err(|e| anyhow!("{}: {e}", p.display()))
    };
    let (expected, got) = match (read(&args.expected), read(&args.rendered)) {
        (Ok(a), Ok(b)) => (a, b),
        (Err(e), _) | (_, Err(e)) => {
            eprintln!("polyshade: error: {e:#}");
            return Ok(ExitCode::from(2));
        }
    };
    let cmp = match compare(&expected, &got) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("polyshade: error: {e}");
            return Ok(ExitCode::from(2));
        }
    };
    let m = cmp.metrics;
    println!(
        "coverage_mismatch: {} ({:.6})",
        m.coverage_mismatch, m.coverage_mismatch_fraction
    );
    println!("interior: {}", m.interior);
    println!("max_diff: {}", m.max_diff);
    println!("p999_diff: {}", m.p999_diff);
    println!("mean_diff: {:.6}", m.mean_diff);
    println!("within1: {:.6}", m.within1);
    if let Some(d) = &args.diff {
        let png = cmp.diff_image(&expected, args.amplify).to_png()?;
        super::output::write_atomic(d, &png)
            .with_context(|| format!("cannot write {}", d.display()))?;
    }
    let bars = Bars {
        max_diff: args.max_diff,
        min_within1: args.min_within1,
        max_coverage: args.max_coverage,
    };
    let pass = m.passes(&bars);
    println!("result: {}", if pass { "pass" } else { "FAIL" });
    Ok(ExitCode::from(if pass { 0 } else { 1 }))
}

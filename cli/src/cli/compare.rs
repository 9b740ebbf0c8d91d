//! `polyshade compare`: the conformance metrics of two PNGs.

use super::args::CompareArgs;
use super::{print_out, usage};
use anyhow::{Context, Result};
use std::path::Path;
use std::process::ExitCode;

/// Prints the metrics and `result: pass|FAIL`; exit status 0 on pass, 1 on FAIL, 2
/// when an input cannot be read or the two images cannot be compared (a usage error:
/// the command was given the wrong files).
pub fn compare_command(args: CompareArgs) -> Result<ExitCode> {
    use polyshade::compare::{compare, Bars};
    use std::fmt::Write;
    let read = |p: &Path| -> Result<polyshade::Image> {
        let bytes = std::fs::read(p).map_err(|e| usage!("cannot read {}: {e}", p.display()))?;
        polyshade::Image::from_png(&bytes).map_err(|e| usage!("{}: {e}", p.display()))
    };
    let expected = read(&args.expected)?;
    let got = read(&args.rendered)?;
    let cmp = compare(&expected, &got).map_err(|e| usage!("{e}"))?;
    let m = cmp.metrics;
    let mut text = String::new();
    let _ = writeln!(
        text,
        "coverage_mismatch: {} ({:.6})",
        m.coverage_mismatch, m.coverage_mismatch_fraction
    );
    let _ = writeln!(text, "interior: {}", m.interior);
    let _ = writeln!(text, "max_diff: {}", m.max_diff);
    let _ = writeln!(text, "p999_diff: {}", m.p999_diff);
    let _ = writeln!(text, "mean_diff: {:.6}", m.mean_diff);
    let _ = writeln!(text, "within1: {:.6}", m.within1);
    let _ = writeln!(text, "exact: {:.6}", m.exact);
    print_out(&text)?;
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
    print_out(&format!("result: {}\n", if pass { "pass" } else { "FAIL" }))?;
    Ok(ExitCode::from(if pass { 0 } else { 1 }))
}

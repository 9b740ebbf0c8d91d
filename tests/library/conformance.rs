//! The golden-image harness: renders every case of a conformance suite and compares
//! it with Mesa's image under compare.py's bars.
//!
//! The suite is `tests/data/conformance` (copied from the shared suite), or the
//! directory named by `POLYSHADE_CONFORMANCE_DIR` (same layout: `cases/`, `meshes/`,
//! `expected/`). On a failure it writes `expected | diff | actual` to
//! `target/conformance-failures/NAME.png`.

use polyshade::case::load_case_file;
use polyshade::compare::{compare, side_by_side, Bars, Metrics};
use polyshade::render::render;
use polyshade::Image;
use std::path::{Path, PathBuf};
use std::sync::Arc;

fn suite_dir() -> PathBuf {
    match std::env::var_os("POLYSHADE_CONFORMANCE_DIR") {
        Some(d) => PathBuf::from(d),
        None => Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/conformance"),
    }
}

/// Renders one case and compares it; writes the triptych on failure.
fn check_case(case_path: &Path, bars: &Bars) -> Result<Metrics, String> {
    let (case, mesh) = load_case_file(case_path).map_err(|e| e.to_string())?;
    let scene = case.scene(Arc::new(mesh));
    let got = render(&scene).map_err(|e| e.to_string())?.image;
    let suite = case_path.parent().and_then(Path::parent).unwrap();
    let stem = case_path.file_stem().unwrap().to_string_lossy().to_string();
    let expected_path = suite.join("expected").join(format!("{stem}.png"));
    let bytes =
        std::fs::read(&expected_path).map_err(|e| format!("{}: {e}", expected_path.display()))?;
    let expected = Image::from_png(&bytes).map_err(|e| e.to_string())?;
    let cmp = compare(&expected, &got).map_err(|e| e.to_string())?;
    if !cmp.metrics.passes(bars) {
        let out = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/conformance-failures");
        let _ = std::fs::create_dir_all(&out);
        let diff = cmp.diff_image(&expected, 32);
        let strip = side_by_side(&[&expected, &diff, &got]);
        if let Ok(png) = strip.to_png() {
            let _ = std::fs::write(out.join(format!("{stem}.png")), png);
        }
        return Err(cmp.metrics.to_string());
    }
    Ok(cmp.metrics)
}

fn case_files(suite: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(suite.join("cases"))
        .unwrap_or_else(|e| panic!("{}: {e}", suite.join("cases").display()))
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    files.sort();
    files
}

#[test]
fn every_case_matches_mesa() {
    run_suite(
        &suite_dir(),
        std::env::var_os("POLYSHADE_CONFORMANCE_DIR").is_none(),
    );
}

/// The benchmark scenes whose meshes are generated (1080p, up to a million
/// triangles), copied from the shared bench suite with Mesa's images.
#[test]
fn generated_bench_cases_match_mesa() {
    run_suite(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/bench"),
        true,
    );
}

/// Renders every case of `suite`; `strict` also requires zero coverage mismatch, a
/// max diff of at most 1 and at least 99.9% of each case's interior pixels equal to
/// Mesa's in every channel (what the bundled suites reach: depth and varyings as
/// llvmpipe computes them leave only the lighting's own last-bit differences).
fn run_suite(suite: &Path, strict: bool) {
    let files = case_files(suite);
    assert!(!files.is_empty(), "no cases in {}", suite.display());
    let bars = Bars::default();
    let mut failures = Vec::new();
    let mut worst = 0;
    let (mut worst_exact, mut differ, mut interior) = (1.0f64, 0.0, 0u64);
    for f in &files {
        let name = f.file_stem().unwrap().to_string_lossy().to_string();
        match check_case(f, &bars) {
            Ok(m) => {
                worst = worst.max(m.max_diff);
                worst_exact = worst_exact.min(m.exact);
                differ += (1.0 - m.exact) * m.interior as f64;
                interior += m.interior;
                if std::env::var_os("POLYSHADE_CONFORMANCE_DIR").is_none()
                    && m.coverage_mismatch > 0
                {
                    failures.push(format!(
                        "{name}: coverage differs on {} pixels",
                        m.coverage_mismatch
                    ));
                }
                println!("pass {name}: {m}");
            }
            Err(e) => {
                println!("FAIL {name}: {e}");
                failures.push(format!("{name}: {e}"));
            }
        }
    }
    println!(
        "{} cases, worst max_diff {worst}, {} of {interior} interior pixels differ from Mesa's, \
         worst exact {:.4}%",
        files.len(),
        differ.round(),
        worst_exact * 100.0
    );
    if strict {
        // The bundled suites are held to what a literal implementation of the case
        // format reaches: every case within one level.
        assert!(
            worst <= 1,
            "worst max_diff {worst} > 1 on the bundled suite"
        );
        assert!(
            worst_exact >= 0.999,
            "a case has {:.4}% of its interior pixels equal to Mesa's, below 99.9%",
            worst_exact * 100.0
        );
    }
    assert!(
        failures.is_empty(),
        "{} of {} cases fail (triptychs in target/conformance-failures):\n{}",
        failures.len(),
        files.len(),
        failures.join("\n")
    );
}

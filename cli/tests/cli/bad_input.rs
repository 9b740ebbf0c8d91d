//! The command line against bad and odd input (issue 5), through the built binary.
//!
//! - `tests/bad-input/`: every file listed in its `expected.toml` is rendered with
//!   `render FILE -o OUT.png` into a directory where OUT.png already exists; the exit
//!   status and a piece of the error message must match, OUT.png must keep its bytes
//!   and nothing else (no temporary file) may be left there. A second run into an
//!   empty directory must leave it empty.
//! - `tests/odd-input/`: odd but legal geometry renders (exit 0) with the documented
//!   warnings and a PNG of the right size.
//! - image size limits on the command line and in scene files;
//! - determinism: the same bytes at every `--threads` value, run after run.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_polyshade");
const EXISTING: &[u8] = b"an existing output file that a failed run must not touch";

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap()
}

/// A fresh, empty directory under the system temp directory.
fn temp_dir(tag: &str) -> PathBuf {
    use std::sync::atomic::{AtomicU32, Ordering};
    static N: AtomicU32 = AtomicU32::new(0);
    let n = N.fetch_add(1, Ordering::Relaxed);
    let d = std::env::temp_dir().join(format!("polyshade-bad-{tag}-{}-{n}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn names_in(dir: &Path) -> BTreeSet<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect()
}

fn polyshade(cwd: &Path, args: &[&str]) -> Output {
    Command::new(BIN)
        .current_dir(cwd)
        .args(args)
        .output()
        .expect("cannot run the polyshade binary")
}

fn stderr_of(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn read_expected(dir: &Path) -> toml::Table {
    let text = std::fs::read_to_string(dir.join("expected.toml")).unwrap();
    text.parse::<toml::Table>()
        .unwrap_or_else(|e| panic!("{}: {e}", dir.join("expected.toml").display()))
}

/// Checks a run that must fail: status, message, no output written, nothing left.
fn check_failure(
    cwd: &Path,
    label: &str,
    args: &[&str],
    code: i32,
    needle: &str,
) -> Result<(), String> {
    // into a directory where OUT.png exists
    let dir = temp_dir("fail");
    let out = dir.join("OUT.png");
    std::fs::write(&out, EXISTING).unwrap();
    let out_s = out.to_str().unwrap();
    let mut full: Vec<&str> = vec!["render"];
    full.extend_from_slice(args);
    full.extend_from_slice(&["-o", out_s]);
    let o = polyshade(cwd, &full);
    let err = stderr_of(&o);
    let mut problems = Vec::new();
    if o.status.code() != Some(code) {
        problems.push(format!(
            "exit status {:?}, expected {code}",
            o.status.code()
        ));
    }
    if !err.contains(needle) {
        problems.push(format!("stderr lacks {needle:?}"));
    }
    if err.contains("panicked") {
        problems.push("panicked".to_owned());
    }
    if std::fs::read(&out).ok().as_deref() != Some(EXISTING) {
        problems.push("OUT.png was changed".to_owned());
    }
    let left = names_in(&dir);
    if left.len() != 1 {
        problems.push(format!("files left: {left:?}"));
    }
    // into an empty directory: nothing may appear
    let empty = temp_dir("fail-empty");
    let new = empty.join("NEW.png");
    full.pop();
    full.push(new.to_str().unwrap());
    let o2 = polyshade(cwd, &full);
    if o2.status.code() != Some(code) {
        problems.push(format!(
            "second run: exit status {:?}, expected {code}",
            o2.status.code()
        ));
    }
    let left = names_in(&empty);
    if !left.is_empty() {
        problems.push(format!("second run left files: {left:?}"));
    }
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_dir_all(&empty);
    if problems.is_empty() {
        Ok(())
    } else {
        Err(format!(
            "{label}: {}\n    stderr: {err}",
            problems.join("; ")
        ))
    }
}

#[test]
fn every_bad_input_is_a_clear_error_and_writes_nothing() {
    let dir = root().join("tests/bad-input");
    let expected = read_expected(&dir);
    let files = expected["files"].as_table().expect("[files]");
    let helpers: BTreeSet<String> = expected["helpers"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap().to_owned())
        .collect();
    // every file of the directory is an input with an expectation, or a helper
    let mut unlisted: Vec<String> = names_in(&dir)
        .into_iter()
        .filter(|n| n != "expected.toml" && !files.contains_key(n) && !helpers.contains(n))
        .collect();
    unlisted.sort();
    assert!(
        unlisted.is_empty(),
        "files without an expectation: {unlisted:?}"
    );
    assert!(files.len() >= 40, "only {} bad files", files.len());

    let mut failures = Vec::new();
    for (name, want) in files {
        let code = want["exit"].as_integer().unwrap() as i32;
        let needle = want["stderr"].as_str().unwrap();
        assert_ne!(code, 0, "{name}: a bad file must fail");
        if let Err(e) = check_failure(&dir, name, &[name.as_str()], code, needle) {
            failures.push(e);
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} bad files misbehaved:\n{}",
        failures.len(),
        files.len(),
        failures.join("\n")
    );
}

#[test]
fn odd_but_legal_input_renders_with_its_warnings() {
    let dir = root().join("tests/odd-input");
    let expected = read_expected(&dir);
    let files = expected["files"].as_table().expect("[files]");
    let mut unlisted: Vec<String> = names_in(&dir)
        .into_iter()
        .filter(|n| n != "expected.toml" && !files.contains_key(n))
        .collect();
    unlisted.sort();
    assert!(
        unlisted.is_empty(),
        "files without an expectation: {unlisted:?}"
    );
    let mut failures = Vec::new();
    for (name, want) in files {
        let out_dir = temp_dir("odd");
        let out = out_dir.join("out.png");
        let mut args = vec!["render", name.as_str(), "-o", out.to_str().unwrap()];
        let extra: Vec<&str> = want["args"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_str().unwrap())
            .collect();
        args.extend(extra);
        let o = polyshade(&dir, &args);
        let err = stderr_of(&o);
        let mut problems = Vec::new();
        if !o.status.success() {
            problems.push(format!("exit status {:?}", o.status.code()));
        }
        for w in want["warnings"].as_array().unwrap() {
            let w = w.as_str().unwrap();
            if !err.contains(w) {
                problems.push(format!("no warning {w:?}"));
            }
        }
        let size: Vec<u32> = want["size"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_integer().unwrap() as u32)
            .collect();
        match std::fs::read(&out)
            .map_err(|e| e.to_string())
            .and_then(|b| polyshade::Image::from_png(&b).map_err(|e| e.to_string()))
        {
            Ok(img) if [img.width, img.height] == size[..] => {}
            Ok(img) => problems.push(format!("image is {}x{}", img.width, img.height)),
            Err(e) => problems.push(format!("no PNG: {e}")),
        }
        if names_in(&out_dir).len() != 1 {
            problems.push(format!("files left: {:?}", names_in(&out_dir)));
        }
        let _ = std::fs::remove_dir_all(&out_dir);
        if !problems.is_empty() {
            failures.push(format!(
                "{name}: {}\n    stderr: {err}",
                problems.join("; ")
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn image_sizes_are_refused_before_any_work() {
    let cwd = root();
    let mut failures = Vec::new();
    let bad_usage: &[(&[&str], &str)] = &[
        (&["--size", "0x10"], "each side must be in 1..=16384"),
        (&["--size", "10x0"], "each side must be in 1..=16384"),
        (&["--size", "20000x20000"], "each side must be in 1..=16384"),
        (&["--size", "16385x1"], "each side must be in 1..=16384"),
        (&["--size", "10"], "expected WxH"),
        (&["--size=-5x10"], "expected WxH"),
        (&["--aa", "0"], "--aa"),
        (&["--aa", "100"], "--aa"),
        (&["--threads", "0"], "--threads"),
        (&["--no-such-option"], "--no-such-option"),
    ];
    for (args, needle) in bad_usage {
        if let Err(e) = check_failure(cwd, &args.join(" "), args, 2, needle) {
            failures.push(e);
        }
    }
    // the same size errors through a scene file's input, and on a mesh
    for input in [
        "tests/odd-input/behind-the-eye.toml",
        "tests/odd-input/zero-area.stl",
    ] {
        if let Err(e) = check_failure(
            cwd,
            input,
            &[input, "--size", "0x10"],
            2,
            "each side must be in 1..=16384",
        ) {
            failures.push(e);
        }
    }
    // a size each side of which is allowed, but not at the supersampling factor
    // asked for: refused with the factor that fits (a default factor is lowered
    // instead, tests/cli.rs)
    if let Err(e) = check_failure(
        cwd,
        "--aa 8 --size 8000x8000",
        &["--aa", "8", "--size", "8000x8000"],
        2,
        "8000x8000 at --aa 8 would be 64000x64000 samples, past the limits (16384 a side, 268435456 in all): the most that fits is --aa 2",
    ) {
        failures.push(e);
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn a_failed_write_leaves_nothing_behind() {
    let dir = temp_dir("write");
    let missing = dir.join("no-such-dir").join("out.png");
    let o = polyshade(
        root(),
        &[
            "render",
            "--size",
            "8x8",
            "--aa",
            "1",
            "-o",
            missing.to_str().unwrap(),
        ],
    );
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr_of(&o).contains("cannot write"), "{}", stderr_of(&o));
    // an output path that is a directory
    let sub = dir.join("sub.png");
    std::fs::create_dir(&sub).unwrap();
    let o = polyshade(
        root(),
        &[
            "render",
            "--size",
            "8x8",
            "--aa",
            "1",
            "-o",
            sub.to_str().unwrap(),
        ],
    );
    assert_eq!(o.status.code(), Some(1));
    assert!(sub.is_dir());
    assert_eq!(names_in(&dir).len(), 1, "{:?}", names_in(&dir));
    let _ = std::fs::remove_dir_all(&dir);
}

/// Renders `args` at `--threads` 1, 2 and 3, twice each, and returns the PNG bytes.
fn renders(args: &[&str]) -> Vec<(String, Vec<u8>)> {
    let dir = temp_dir("det");
    let mut out = Vec::new();
    for round in 0..2 {
        for threads in ["1", "2", "3"] {
            let path = dir.join(format!("r{round}-t{threads}.png"));
            let mut full = vec!["render"];
            full.extend_from_slice(args);
            full.extend_from_slice(&["--threads", threads, "-o", path.to_str().unwrap()]);
            let o = polyshade(root(), &full);
            assert!(o.status.success(), "{args:?}: {}", stderr_of(&o));
            out.push((
                format!("round {round}, --threads {threads}"),
                std::fs::read(&path).unwrap(),
            ));
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    out
}

#[test]
fn the_same_input_gives_the_same_bytes_at_every_thread_count() {
    let inputs: &[&[&str]] = &[
        &["--size", "160x96"],
        &["tests/data/conformance/cases/near_plane_clip.json"],
        &["tests/data/conformance/cases/spot_phong.json"],
        &["tests/odd-input/behind-the-eye.toml", "--aa", "2"],
        &["tests/odd-input/nan-coordinates.obj", "--size", "64x48"],
    ];
    for args in inputs {
        let all = renders(args);
        let (first_label, first) = &all[0];
        for (label, bytes) in &all[1..] {
            assert!(
                bytes == first,
                "{args:?}: {label} differs from {first_label}"
            );
        }
    }
}

//! The GL state ranges are the library's (`polyshade::gl_state`), so the three front
//! ends agree: a conformance case, a scene file and the command line's `--light`
//! accept and refuse the same values. A spot cutoff of 180 (no cone) was once
//! accepted by the case and scene parsers and refused on the command line.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_polyshade");

fn temp_dir(tag: &str) -> PathBuf {
    use std::sync::atomic::{AtomicU32, Ordering};
    static N: AtomicU32 = AtomicU32::new(0);
    let n = N.fetch_add(1, Ordering::Relaxed);
    let d = std::env::temp_dir().join(format!(
        "polyshade-gl-ranges-{tag}-{}-{n}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn render(dir: &Path, args: &[&str]) -> Output {
    let out = dir.join("out.png");
    Command::new(BIN)
        .current_dir(dir)
        .arg("render")
        .args(args)
        .args(["--threads", "1", "-o", out.to_str().unwrap()])
        .output()
        .expect("cannot run the polyshade binary")
}

/// A case with one spot light of this cutoff, its mesh generated.
fn case_json(cutoff: &str) -> String {
    format!(
        r#"{{
  "name": "spot", "size": [16, 16], "clear_color": [0, 0, 0, 0],
  "mesh": {{"generate": {{"plane_grid": {{"n": 2}}}}}},
  "projection": {{"perspective": {{"fovy_deg": 40, "near": 0.5, "far": 20}}}},
  "view": {{"eye": [0, 0, 4], "center": [0, 0, 0], "up": [0, 1, 0]}},
  "model": [], "shading": "gouraud", "normalize": false, "cull": "none",
  "light_model": {{"ambient": [0.2, 0.2, 0.2, 1], "local_viewer": false, "two_side": false, "separate_specular": false}},
  "material": {{"ambient": [0.2, 0.2, 0.2, 1], "diffuse": [0.8, 0.8, 0.8, 1], "specular": [0, 0, 0, 1], "emission": [0, 0, 0, 1], "shininess": 0}},
  "lights": [{{"position": [0, 0, 2, 1], "ambient": [0, 0, 0, 1], "diffuse": [1, 1, 1, 1], "specular": [1, 1, 1, 1], "spot_direction": [0, 0, -1], "spot_exponent": 0, "spot_cutoff": {cutoff}, "attenuation": [1, 0, 0]}}]
}}"#
    )
}

/// A scene file with one spot light of this cutoff.
fn scene_toml(cutoff: &str) -> String {
    format!(
        "[image]\nsize = [16, 16]\n\n[[lights]]\ntype = \"spot\"\nposition = [0, 0, 2]\n\
         spot_direction = [0, 0, -1]\nspot_cutoff = {cutoff}\n\n[[objects]]\n\
         generate = {{ cube = {{}} }}\n"
    )
}

/// Whether each front end accepts the cutoff: (case, scene file, `--light`), each
/// through the library's parser and through the binary.
fn verdicts(cutoff: &str) -> [bool; 3] {
    let dir = temp_dir("cutoff");
    let case = case_json(cutoff);
    let scene = scene_toml(cutoff);
    let parsed = [
        polyshade::case::parse_case(&case, "spot.json").is_ok(),
        polyshade::scene_file::parse(&scene, "spot.toml").is_ok(),
    ];
    std::fs::write(dir.join("spot.json"), &case).unwrap();
    std::fs::write(dir.join("spot.toml"), &scene).unwrap();
    let light = format!("spot:0,0,2:0,0,-1:{cutoff}");
    let runs = [
        render(&dir, &["spot.json"]),
        render(&dir, &["spot.toml"]),
        render(&dir, &["cube", "--size", "16x16", "--light", &light]),
    ];
    let mut ok = [false; 3];
    for (k, o) in runs.iter().enumerate() {
        let err = String::from_utf8_lossy(&o.stderr);
        ok[k] = o.status.success();
        if !ok[k] {
            // refused as a bad value that names the field, not a crash
            assert!(
                err.contains("spot_cutoff") || err.contains("spot cutoff"),
                "{cutoff} {k}: {err}"
            );
            assert!(
                err.contains("[0, 90] or exactly 180"),
                "{cutoff} {k}: {err}"
            );
        }
        if k < 2 {
            assert_eq!(
                ok[k], parsed[k],
                "{cutoff} {k}: the binary and the library differ"
            );
        }
    }
    let _ = std::fs::remove_dir_all(dir);
    ok
}

#[test]
fn a_spot_cutoff_of_180_is_accepted_by_every_front_end() {
    assert_eq!(verdicts("180"), [true; 3]);
    assert_eq!(verdicts("90"), [true; 3]);
    assert_eq!(verdicts("0"), [true; 3]);
}

#[test]
fn a_spot_cutoff_outside_the_gl_range_is_refused_by_every_front_end() {
    for bad in ["90.5", "120", "179", "-1"] {
        assert_eq!(verdicts(bad), [false; 3], "{bad}");
    }
}

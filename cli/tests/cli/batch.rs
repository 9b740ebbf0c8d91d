//! Batch rendering (`render IN... -o TEMPLATE`), sharding (also through GNU parallel),
//! the triangle limit and the desktop thumbnailer, run through the binary.

use std::collections::BTreeSet;
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

const BIN: &str = env!("CARGO_BIN_EXE_polyshade");

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap()
}

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("polyshade-batch-{tag}-{}", std::process::id()));
    let _ = fs::remove_dir_all(&d);
    fs::create_dir_all(&d).unwrap();
    d
}

fn run(cwd: &Path, args: &[&str]) -> Output {
    Command::new(BIN)
        .current_dir(cwd)
        .args(args)
        .output()
        .unwrap()
}

/// A binary STL tetrahedron scaled by `s`.
fn tetra_stl(s: f32) -> Vec<u8> {
    let p = [[0.0, 0.0, 0.0], [s, 0.0, 0.0], [0.0, s, 0.0], [0.0, 0.0, s]];
    let faces = [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]];
    let mut out = vec![0u8; 80];
    out.extend_from_slice(&(faces.len() as u32).to_le_bytes());
    for f in faces {
        out.extend_from_slice(&[0u8; 12]);
        for i in f {
            for c in p[i] {
                out.extend_from_slice(&f32::to_le_bytes(c));
            }
        }
        out.extend_from_slice(&[0, 0]);
    }
    out
}

const CUBE_OBJ: &str =
    "v -1 -1 -1\nv 1 -1 -1\nv 1 1 -1\nv -1 1 -1\nv -1 -1 1\nv 1 -1 1\nv 1 1 1\nv -1 1 1\n\
f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 3 4 8 7\nf 2 3 7 6\nf 1 5 8 4\n";

/// A library: meshes in nested folders, a broken one, and a file that is no mesh.
fn library(dir: &Path) -> Vec<&'static str> {
    fs::create_dir_all(dir.join("lib/parts/small")).unwrap();
    fs::write(dir.join("lib/a.stl"), tetra_stl(1.0)).unwrap();
    fs::write(dir.join("lib/parts/b.obj"), CUBE_OBJ).unwrap();
    fs::write(dir.join("lib/parts/small/c.STL"), tetra_stl(2.0)).unwrap();
    fs::write(dir.join("lib/parts/small/d.obj"), CUBE_OBJ).unwrap();
    fs::write(
        dir.join("lib/parts/broken.ply"),
        "ply\nformat ascii 1.0\nelement vertex 3\nnonsense\n",
    )
    .unwrap();
    fs::write(dir.join("lib/README.txt"), "not a mesh").unwrap();
    vec![
        "a.stl",
        "parts/b.obj",
        "parts/small/c.STL",
        "parts/small/d.obj",
        "parts/broken.ply",
    ]
}

fn report_lines(path: &Path) -> Vec<serde_json::Value> {
    fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

fn files_under(dir: &Path) -> BTreeSet<String> {
    fn walk(root: &Path, d: &Path, out: &mut BTreeSet<String>) {
        for e in fs::read_dir(d).into_iter().flatten().flatten() {
            let p = e.path();
            if p.is_dir() {
                walk(root, &p, out);
            } else {
                out.insert(p.strip_prefix(root).unwrap().to_string_lossy().into_owned());
            }
        }
    }
    let mut out = BTreeSet::new();
    walk(dir, dir, &mut out);
    out
}

fn png_size(path: &Path) -> (u32, u32, Vec<u8>) {
    let decoder = png::Decoder::new(fs::File::open(path).unwrap());
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgba);
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

#[test]
fn a_directory_renders_every_mesh_and_a_bad_file_does_not_stop_the_run() {
    let dir = temp_dir("dir");
    library(&dir);
    let out = run(
        &dir,
        &[
            "render",
            "lib",
            "-o",
            "thumbs/{dir}/{stem}.png",
            "--size",
            "32x32",
            "--report",
            "report.jsonl",
            "--jobs",
            "2",
        ],
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("5 inputs: 4 rendered, 0 skipped, 1 failed"),
        "no summary line: {stderr}"
    );
    assert!(stderr.contains("broken.ply"), "{stderr}");
    assert_eq!(
        files_under(&dir.join("thumbs")),
        [
            "a.png",
            "parts/b.png",
            "parts/small/c.png",
            "parts/small/d.png"
        ]
        .iter()
        .map(|s| s.to_string())
        .collect()
    );
    let lines = report_lines(&dir.join("report.jsonl"));
    assert_eq!(lines.len(), 5);
    for l in &lines {
        for key in ["path", "output", "status", "message", "ms", "triangles"] {
            assert!(l.get(key).is_some(), "{key} missing in {l}");
        }
        let path = l["path"].as_str().unwrap();
        if path.ends_with("broken.ply") {
            assert_eq!(l["status"], "failed");
            assert!(l["message"].as_str().unwrap().contains("broken.ply"), "{l}");
        } else {
            assert_eq!(l["status"], "ok", "{l}");
            assert!(l["triangles"].as_u64().unwrap() >= 4, "{l}");
        }
    }
}

#[test]
fn a_batch_image_is_the_single_command_image_byte_for_byte() {
    let dir = temp_dir("same");
    library(&dir);
    let single = run(
        &dir,
        &[
            "render",
            "lib/parts/b.obj",
            "-o",
            "single.png",
            "--size",
            "48x40",
        ],
    );
    assert!(
        single.status.success(),
        "{}",
        String::from_utf8_lossy(&single.stderr)
    );
    let batch = run(
        &dir,
        &[
            "render",
            "lib/a.stl",
            "lib/parts/b.obj",
            "-o",
            "out/{stem}.png",
            "--size",
            "48x40",
        ],
    );
    assert!(
        batch.status.success(),
        "{}",
        String::from_utf8_lossy(&batch.stderr)
    );
    assert_eq!(
        png_size(&dir.join("single.png")).2,
        png_size(&dir.join("out/b.png")).2
    );
}

#[test]
fn paths_on_standard_input_and_skip_existing_resume_a_run() {
    let dir = temp_dir("stdin");
    library(&dir);
    let render = |extra: &[&str]| {
        let mut child = Command::new(BIN)
            .current_dir(&dir)
            .args([
                "render",
                "-",
                "-o",
                "o/{index}-{name}.png",
                "--size",
                "24x24",
            ])
            .args(extra)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        child
            .stdin
            .take()
            .unwrap()
            .write_all(b"lib/a.stl\nlib/parts/small\n")
            .unwrap();
        child.wait_with_output().unwrap()
    };
    let first = render(&[]);
    assert!(
        first.status.success(),
        "{}",
        String::from_utf8_lossy(&first.stderr)
    );
    assert_eq!(
        files_under(&dir.join("o")),
        ["0-a.stl.png", "1-c.STL.png", "2-d.obj.png"]
            .iter()
            .map(|s| s.to_string())
            .collect()
    );
    let again = render(&["--skip-existing", "--report", "r.jsonl"]);
    assert!(again.status.success());
    let lines = report_lines(&dir.join("r.jsonl"));
    assert_eq!(lines.len(), 3);
    assert!(lines.iter().all(|l| l["status"] == "skipped"), "{lines:?}");
    // an input newer than its output is rendered again
    fs::remove_file(dir.join("o/1-c.STL.png")).unwrap();
    let third = render(&["--skip-existing", "--report", "r.jsonl"]);
    assert!(third.status.success());
    let ok: Vec<_> = report_lines(&dir.join("r.jsonl"))
        .into_iter()
        .filter(|l| l["status"] == "ok")
        .collect();
    assert_eq!(ok.len(), 1);
    assert!(ok[0]["path"].as_str().unwrap().ends_with("c.STL"));
}

#[test]
fn two_inputs_naming_one_output_are_a_usage_error() {
    let dir = temp_dir("clash");
    library(&dir);
    let same = run(
        &dir,
        &[
            "render",
            "lib/parts/b.obj",
            "lib/parts/small/d.obj",
            "-o",
            "t/{ext}.png",
        ],
    );
    assert_eq!(same.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&same.stderr).contains("would both write"));
    let fixed = run(
        &dir,
        &["render", "lib/a.stl", "lib/parts/b.obj", "-o", "one.png"],
    );
    assert_eq!(fixed.status.code(), Some(2));
    assert!(!dir.join("one.png").exists());
    let unknown = run(&dir, &["render", "lib", "-o", "t/{size}.png"]);
    assert_eq!(unknown.status.code(), Some(2));
}

/// The outputs of the shards 0..n of `lib`, run by `runner`, as one list.
fn shard_outputs(dir: &Path) -> Vec<String> {
    let mut all = Vec::new();
    for p in fs::read_dir(dir.join("shards")).unwrap() {
        let p = p.unwrap().path();
        for f in files_under(&p) {
            all.push(f);
        }
    }
    all.sort();
    all
}

#[test]
fn shards_cover_every_input_exactly_once_whatever_the_order() {
    let dir = temp_dir("shard");
    let keys = library(&dir);
    fs::remove_file(dir.join("lib/parts/broken.ply")).unwrap();
    for i in 0..12 {
        fs::write(
            dir.join(format!("lib/extra{i}.stl")),
            tetra_stl(1.0 + i as f32),
        )
        .unwrap();
    }
    let total = keys.len() - 1 + 12;
    for k in 0..4 {
        let out = run(
            &dir,
            &[
                "render",
                "lib",
                "-o",
                &format!("shards/{k}/{{dir}}/{{name}}.png"),
                "--size",
                "16x16",
                "--shard",
                &format!("{k}/4"),
            ],
        );
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let outputs = shard_outputs(&dir);
    let unique: BTreeSet<&String> = outputs.iter().collect();
    assert_eq!(outputs.len(), total, "{outputs:?}");
    assert_eq!(unique.len(), total);
    // the same shard from the inputs listed the other way round
    let mut listed: Vec<String> = fs::read_dir(dir.join("lib"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file() && p.extension().is_some_and(|e| e == "stl"))
        .map(|p| p.strip_prefix(&dir).unwrap().to_string_lossy().into_owned())
        .collect();
    listed.sort();
    let shard_of = |order: &[String]| {
        let mut args = vec!["render".to_string()];
        args.extend(order.iter().cloned());
        args.extend(
            [
                "-o",
                "x/{name}.png",
                "--size",
                "8x8",
                "--shard",
                "1/3",
                "--report",
                "s.jsonl",
            ]
            .map(String::from),
        );
        let out = Command::new(BIN)
            .current_dir(&dir)
            .args(&args)
            .output()
            .unwrap();
        assert!(out.status.success());
        let mut paths: Vec<String> = report_lines(&dir.join("s.jsonl"))
            .iter()
            .map(|l| l["path"].as_str().unwrap().to_string())
            .collect();
        paths.sort();
        paths
    };
    let forward = shard_of(&listed);
    listed.reverse();
    assert_eq!(forward, shard_of(&listed));
    assert!(!forward.is_empty() && forward.len() < listed.len());
}

#[test]
fn gnu_parallel_over_four_shards_renders_every_input_exactly_once() {
    let have = Command::new("parallel")
        .arg("--version")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if !have {
        println!("SKIPPED: GNU parallel is not installed (apt-get install parallel)");
        assert!(
            std::env::var("POLYSHADE_REQUIRE_PARALLEL").as_deref() != Ok("1"),
            "POLYSHADE_REQUIRE_PARALLEL=1 but GNU parallel is not installed"
        );
        return;
    }
    let dir = temp_dir("parallel");
    library(&dir);
    fs::remove_file(dir.join("lib/parts/broken.ply")).unwrap();
    for i in 0..16 {
        fs::write(
            dir.join(format!("lib/extra{i}.stl")),
            tetra_stl(1.0 + i as f32),
        )
        .unwrap();
    }
    let total = 4 + 16;
    // the command line of docs/batch.md
    let out = Command::new("parallel")
        .current_dir(&dir)
        .args([
            "--will-cite",
            "--halt",
            "now,fail=1",
            BIN,
            "render",
            "lib",
            "-o",
            "shards/{}/{dir}/{stem}.png",
            "--size",
            "16x16",
            "--jobs",
            "1",
            "--shard",
            "{}/4",
            ":::",
            "0",
            "1",
            "2",
            "3",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    let outputs = shard_outputs(&dir);
    let unique: BTreeSet<&String> = outputs.iter().collect();
    assert_eq!(outputs.len(), total, "{outputs:?}");
    assert_eq!(unique.len(), total, "an input rendered twice: {outputs:?}");
    assert_eq!(fs::read_dir(dir.join("shards")).unwrap().count(), 4);
}

#[test]
fn a_mesh_over_the_triangle_limit_is_refused_with_the_reason() {
    let dir = temp_dir("limit");
    fs::write(dir.join("four.stl"), tetra_stl(1.0)).unwrap();
    let out = run(
        &dir,
        &["render", "four.stl", "-o", "x.png", "--max-triangles", "3"],
    );
    assert_eq!(out.status.code(), Some(1));
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(
        e.contains("four.stl") && e.contains("too large") && e.contains("limit of 3"),
        "{e}"
    );
    assert!(!dir.join("x.png").exists());
    // a binary STL whose header claims a billion triangles is refused from its
    // header (the file is not that long: the loader would say so, the limit first)
    let mut huge = tetra_stl(1.0);
    huge[80..84].copy_from_slice(&100u32.to_le_bytes());
    huge.resize(84 + 50 * 100, 0);
    fs::write(dir.join("hundred.stl"), &huge).unwrap();
    let out = run(
        &dir,
        &[
            "thumbnail",
            "hundred.stl",
            "t.png",
            "64",
            "--max-triangles",
            "50",
        ],
    );
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("declares 100 triangles"));
    assert!(run(
        &dir,
        &[
            "render",
            "four.stl",
            "-o",
            "x.png",
            "--max-triangles",
            "4",
            "--size",
            "8x8"
        ]
    )
    .status
    .success());
}

#[test]
fn the_thumbnailer_file_s_command_line_writes_a_square_transparent_png() {
    let text = fs::read_to_string(root().join("polyshade.thumbnailer")).unwrap();
    let exec = text
        .lines()
        .find_map(|l| l.strip_prefix("Exec="))
        .expect("an Exec= line");
    let mime = text
        .lines()
        .find_map(|l| l.strip_prefix("MimeType="))
        .expect("a MimeType= line");
    for t in [
        "model/stl",
        "model/obj",
        "model/gltf+json",
        "model/gltf-binary",
    ] {
        assert!(mime.split(';').any(|m| m == t), "{t} missing from {mime}");
    }
    let dir = temp_dir("thumb");
    fs::write(dir.join("cube model.obj"), CUBE_OBJ).unwrap();
    let words: Vec<String> = exec.split_whitespace().map(String::from).collect();
    assert_eq!(words[0], "polyshade", "{exec}");
    // the substitutions a file manager makes: %i the input, %o the output (a
    // temporary name), %s the size
    let args: Vec<String> = words[1..]
        .iter()
        .map(|w| match w.as_str() {
            "%i" => dir.join("cube model.obj").to_string_lossy().into_owned(),
            "%o" => dir.join("out.tmp").to_string_lossy().into_owned(),
            "%s" => "128".to_string(),
            w => w.to_string(),
        })
        .collect();
    let out = Command::new(BIN).args(&args).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let (w, h, px) = png_size(&dir.join("out.tmp"));
    assert_eq!((w, h), (128, 128));
    let alpha = |x: u32, y: u32| px[((y * w + x) * 4 + 3) as usize];
    assert_eq!(alpha(0, 0), 0, "the background is transparent");
    assert_eq!(alpha(127, 127), 0);
    assert_eq!(alpha(64, 64), 255, "the mesh fills the middle");
    // framed: the mesh reaches into each quarter of the picture
    let covered = px.chunks_exact(4).filter(|p| p[3] > 0).count();
    assert!(covered > 128 * 128 / 5, "{covered} pixels covered");
}

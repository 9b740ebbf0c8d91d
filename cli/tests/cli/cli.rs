//! The command line through the built binary: exit statuses, closed pipes, output
//! paths and formats, the defaults of a bare mesh, lights and shapes, warnings, help.

use polyshade::Image;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

const BIN: &str = env!("CARGO_BIN_EXE_polyshade");

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap()
}

/// A fresh, empty directory under the system temp directory.
fn temp_dir(tag: &str) -> PathBuf {
    use std::sync::atomic::{AtomicU32, Ordering};
    static N: AtomicU32 = AtomicU32::new(0);
    let n = N.fetch_add(1, Ordering::Relaxed);
    let d = std::env::temp_dir().join(format!("polyshade-cli-{tag}-{}-{n}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn run_in(cwd: &Path, args: &[&str]) -> Output {
    Command::new(BIN)
        .current_dir(cwd)
        .args(args)
        .output()
        .expect("cannot run the polyshade binary")
}

fn run(args: &[&str]) -> Output {
    run_in(root(), args)
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// Renders `args` (without -o) into a temporary PNG and returns the image.
fn render(args: &[&str]) -> Image {
    let d = temp_dir("img");
    let out = d.join("out.png");
    let mut full = vec!["render"];
    full.extend_from_slice(args);
    full.extend_from_slice(&["-o", out.to_str().unwrap()]);
    let o = run(&full);
    assert!(o.status.success(), "{full:?}: {}", stderr(&o));
    let img = Image::from_png(&std::fs::read(&out).unwrap()).unwrap();
    let _ = std::fs::remove_dir_all(d);
    img
}

/// The mean of r + g + b over the pixels with any coverage.
fn mean_brightness(img: &Image) -> f64 {
    let lit: Vec<f64> = img
        .data
        .chunks_exact(4)
        .filter(|p| p[3] > 0)
        .map(|p| p[0] as f64 + p[1] as f64 + p[2] as f64)
        .collect();
    assert!(!lit.is_empty(), "nothing drawn");
    lit.iter().sum::<f64>() / lit.len() as f64
}

/// Writes an OBJ of a small closed, lumpy solid (an octahedron) scaled by `scale`.
fn octahedron(dir: &Path, name: &str, scale: f64) -> PathBuf {
    let v = [
        [1.0, 0.0, 0.0],
        [-1.0, 0.0, 0.0],
        [0.0, 1.3, 0.0],
        [0.0, -0.8, 0.0],
        [0.0, 0.0, 1.0],
        [0.0, 0.0, -1.0],
    ];
    let f = [
        [1, 3, 5],
        [3, 2, 5],
        [2, 4, 5],
        [4, 1, 5],
        [3, 1, 6],
        [2, 3, 6],
        [4, 2, 6],
        [1, 4, 6],
    ];
    let mut text = String::new();
    for p in v {
        text += &format!(
            "v {} {} {}\n",
            p[0] * scale + 3.0 * scale,
            p[1] * scale,
            p[2] * scale
        );
    }
    for t in f {
        text += &format!("f {} {} {}\n", t[0], t[1], t[2]);
    }
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn max_diff(a: &Image, b: &Image) -> u8 {
    assert_eq!((a.width, a.height), (b.width, b.height));
    a.data
        .iter()
        .zip(&b.data)
        .map(|(x, y)| x.abs_diff(*y))
        .max()
        .unwrap_or(0)
}

// ---- exit statuses

#[test]
fn usage_errors_exit_2_and_failed_work_exits_1() {
    let d = temp_dir("usage");
    let out = d.join("o.png");
    let out = out.to_str().unwrap();
    let case = root().join("tests/data/conformance/cases/cull_back_box_320x240.json");
    let case = case.to_str().unwrap();
    let missing = d.join("missing.png");
    let gif = d.join("o.gif");
    let gif = gif.to_str().unwrap();
    let usage: &[&[&str]] = &[
        &["render", "--fov", "180", "-o", out],
        &["render", "--eye", "1,2,3", "--center", "1,2,3", "-o", out],
        &["render", "--distance", "0", "-o", out],
        &["render", "--material", "unobtainium", "-o", out],
        &["render", case, "--size", "10x10", "-o", out],
        &["render", "-o", gif],
        &["render", "uv_sphere:3", "-o", out],
        &["render", "uv_sphere", "--ior", "1.5,1", "-o", out],
        &["render"],
        &[
            "compare",
            missing.to_str().unwrap(),
            missing.to_str().unwrap(),
        ],
    ];
    for args in usage {
        let o = run(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(!stderr(&o).contains("panicked"), "{args:?}");
    }
    assert!(!Path::new(out).exists());
    // work that failed: a mesh file that is not there
    let o = run(&["render", "no-such-mesh.obj", "-o", out]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let _ = std::fs::remove_dir_all(d);
}

#[test]
fn material_names_are_case_insensitive_and_near_misses_get_a_suggestion() {
    let a = render(&["uv_sphere:16x8", "--size", "32x24", "--material", "GOLD"]);
    let b = render(&["uv_sphere:16x8", "--size", "32x24", "--material", "gold"]);
    assert_eq!(a, b);
    let o = run(&["render", "--material", "rubby", "-o", "x.png"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("did you mean 'ruby'?"),
        "{}",
        stderr(&o)
    );
}

// ---- closed pipes and listings

/// Runs `args` with standard output a pipe whose reading end is already closed.
fn into_closed_pipe(args: &[&str]) -> Output {
    let mut child = Command::new(BIN)
        .current_dir(root())
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    child.wait_with_output().unwrap()
}

#[test]
fn a_closed_pipe_ends_every_subcommand_quietly() {
    let d = temp_dir("pipe");
    let png = d.join("a.png");
    std::fs::write(&png, Image::filled(4, 4, [1, 2, 3, 255]).to_png().unwrap()).unwrap();
    let png = png.to_str().unwrap();
    let case = root().join("tests/data/conformance/cases/cull_back_box_320x240.json");
    for args in [
        vec!["compare", png, png],
        vec!["render", "--list-materials"],
        vec!["render", "--list-shapes"],
        vec!["brdf", "check", "--samples", "100"],
        vec!["render", "cube", "--size", "64x64", "-o", "-"],
        vec!["bench", case.to_str().unwrap(), "--frames", "1"],
    ] {
        let o = into_closed_pipe(&args);
        assert_eq!(o.status.code(), Some(0), "{args:?}: {}", stderr(&o));
        assert_eq!(stderr(&o), "", "{args:?}");
    }
    let _ = std::fs::remove_dir_all(d);
}

#[test]
fn listing_flags_need_no_output() {
    let o = run(&["render", "--list-materials"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).lines().any(|l| l == "gold"));
    let o = run(&["render", "--list-shapes"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("uv_sphere[:SLICESxSTACKS]"));
    let o = run(&["render", "cube"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("-o/--output is required"),
        "{}",
        stderr(&o)
    );
}

// ---- output paths and formats

#[cfg(unix)]
#[test]
fn output_through_a_fifo_dev_null_and_a_symlink() {
    use std::os::unix::fs::FileTypeExt;
    let d = temp_dir("special");
    // /dev/null stays a device
    let o = run(&["render", "cube", "--size", "16x16", "-o", "/dev/null"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(std::fs::metadata("/dev/null")
        .unwrap()
        .file_type()
        .is_char_device());
    // a FIFO is written through and stays a FIFO
    let fifo = d.join("pipe.png");
    let made = Command::new("mkfifo").arg(&fifo).status().unwrap();
    assert!(made.success());
    let child = Command::new(BIN)
        .args(["render", "cube", "--size", "16x16", "-o"])
        .arg(&fifo)
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let bytes = std::fs::read(&fifo).unwrap();
    let o = child.wait_with_output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(Image::from_png(&bytes).unwrap().width, 16);
    assert!(std::fs::symlink_metadata(&fifo)
        .unwrap()
        .file_type()
        .is_fifo());
    // a symlink stays a link; its target is replaced
    let target = d.join("target.png");
    std::fs::write(&target, b"old").unwrap();
    let link = d.join("link.png");
    std::os::unix::fs::symlink(&target, &link).unwrap();
    let o = run(&[
        "render",
        "cube",
        "--size",
        "16x16",
        "-o",
        link.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(std::fs::symlink_metadata(&link)
        .unwrap()
        .file_type()
        .is_symlink());
    let img = Image::from_png(&std::fs::read(&target).unwrap()).unwrap();
    assert_eq!(img.width, 16);
    let mut names: Vec<String> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["link.png", "pipe.png", "target.png"]);
    let _ = std::fs::remove_dir_all(d);
}

#[test]
fn the_extension_names_the_format() {
    let d = temp_dir("formats");
    for (name, magic) in [
        ("a.jpg", &b"\xFF\xD8\xFF"[..]),
        ("a.JPEG", &b"\xFF\xD8\xFF"[..]),
        ("a.bmp", &b"BM"[..]),
        ("a.ppm", &b"P6"[..]),
        ("a.png", &b"\x89PNG"[..]),
    ] {
        let p = d.join(name);
        let o = run(&[
            "render",
            "cube",
            "--size",
            "16x16",
            "-o",
            p.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        let bytes = std::fs::read(&p).unwrap();
        assert!(bytes.starts_with(magic), "{name}: {:?}", &bytes[..4]);
    }
    let tga = d.join("a.tga");
    let o = run(&[
        "render",
        "cube",
        "--size",
        "16x16",
        "-o",
        tga.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    // TGA has no magic; its header's image type 2 or 10 (true color, plain or RLE)
    // and the width
    let b = std::fs::read(&tga).unwrap();
    assert!(b[2] == 2 || b[2] == 10, "TGA image type {}", b[2]);
    assert_eq!(u16::from_le_bytes([b[12], b[13]]), 16);
    let gif = d.join("a.gif");
    let o = run(&[
        "render",
        "cube",
        "--size",
        "16x16",
        "-o",
        gif.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("cannot write images of type .gif"));
    assert!(!gif.exists());
    // standard output stays PNG
    let o = run(&["render", "cube", "--size", "16x16", "-o", "-"]);
    assert!(o.stdout.starts_with(b"\x89PNG"));
    let _ = std::fs::remove_dir_all(d);
}

// ---- the picture

#[test]
fn a_bare_mesh_is_lit_on_both_sides_and_a_scene_file_keeps_gl_s_default() {
    // a plane seen from below: its back face
    // a plane seen from below, lit by a headlight: its back face towards the light
    let below = [
        "plane_grid:4",
        "--size",
        "48x48",
        "--elevation",
        "-40",
        "--light",
        "dir:0,0,1:space=eye",
    ];
    let two = mean_brightness(&render(&below));
    let mut one_args = below.to_vec();
    one_args.push("--one-sided");
    let one = mean_brightness(&render(&one_args));
    assert!(two > one * 2.0, "two-sided {two}, one-sided {one}");
    // the same plane in a scene file: one-sided unless the file says otherwise
    let d = temp_dir("scene");
    let scene = d.join("plane.toml");
    std::fs::write(
        &scene,
        "[camera]\neye = [0, -2, 2]\ncenter = [0, 0, 0]\n\n[[lights]]\ntype = \"directional\"\ndirection = [0, -1, 0]\n\n[[objects]]\ngenerate = { plane_grid = { n = 4 } }\n",
    )
    .unwrap();
    let s = scene.to_str().unwrap();
    let file_default = mean_brightness(&render(&[s, "--size", "48x48"]));
    let file_two = mean_brightness(&render(&[s, "--size", "48x48", "--two-sided"]));
    assert!(
        file_two > file_default * 2.0,
        "{file_two} vs {file_default}"
    );
    let _ = std::fs::remove_dir_all(d);
}

#[test]
fn transparent_edges_keep_their_color_and_opaque_backgrounds_give_opaque_images() {
    // an emission-only sphere: one color wherever it is drawn
    let img = render(&[
        "uv_sphere:24x12",
        "--size",
        "40x30",
        "--ambient",
        "0,0,0",
        "--diffuse",
        "0,0,0,1",
        "--specular-color",
        "0,0,0",
        "--emission",
        "1,0.5,0",
    ]);
    let edges = img
        .data
        .chunks_exact(4)
        .filter(|p| p[3] > 0 && p[3] < 255)
        .count();
    assert!(edges > 10, "no partly covered pixels");
    for p in img.data.chunks_exact(4).filter(|p| p[3] > 0) {
        assert_eq!(&p[..3], &[255, 128, 0], "premultiplied edge {p:?}");
    }
    // emerald's alpha is 0.55: on an opaque background the image is opaque...
    let on_white = [
        "uv_sphere:24x12",
        "--size",
        "40x30",
        "--material",
        "emerald",
    ];
    let mut args = on_white.to_vec();
    args.extend(["--background", "1,1,1"]);
    assert!(render(&args).data.chunks_exact(4).all(|p| p[3] == 255));
    // ...unless the material's alpha is asked for
    args.push("--keep-alpha");
    assert!(render(&args).data.chunks_exact(4).any(|p| p[3] == 140));
}

#[test]
fn one_light_fits_every_mesh_in_sphere_space_and_the_checker_scales() {
    let d = temp_dir("scale");
    let small = octahedron(&d, "small.obj", 0.01);
    let large = octahedron(&d, "large.obj", 100.0);
    let (small, large) = (small.to_str().unwrap(), large.to_str().unwrap());
    let lit = |mesh: &str, light: &str| {
        render(&[
            mesh,
            "--size",
            "48x36",
            "--shading",
            "flat",
            "--light",
            light,
        ])
    };
    let sphere = "point:@1.5,2,2.5:1,0.9,0.8:att=1,0.3,0";
    let diff = max_diff(&lit(small, sphere), &lit(large, sphere));
    assert!(diff <= 2, "sphere-space light differs by {diff}");
    // the same light in world units does not fit both
    let world = "point:1.5,2,2.5:1,0.9,0.8:att=1,0.3,0";
    let diff = max_diff(&lit(small, world), &lit(large, world));
    assert!(diff > 20, "world-space light differs by only {diff}");
    // a headlight from the camera: the faces turned to the viewer are lit alike
    // from any side
    let head = |az: &str| {
        mean_brightness(&render(&[
            small,
            "--size",
            "48x36",
            "--light",
            "dir:0,0,1:space=eye",
            "--azimuth",
            az,
        ]))
    };
    let (front, back) = (head("0"), head("180"));
    assert!((front - back).abs() < 0.1 * front, "{front} vs {back}");
    // the checker environment looks the same around the small and the large mesh
    let env = |mesh: &str| render(&[mesh, "--size", "48x36", "--environment", "checker"]);
    let diff = max_diff(&env(small), &env(large));
    assert!(diff <= 2, "checker differs by {diff}");
    let _ = std::fs::remove_dir_all(d);
}

#[test]
fn shapes_render_from_the_command_line_and_a_file_of_that_name_wins() {
    for spec in [
        "uv_sphere:16x8",
        "icosphere:1:faceted",
        "torus:24x12:1,0.3",
        "cube:2",
        "open_box",
        "plane_grid:3",
    ] {
        let img = render(&[spec, "--size", "24x24"]);
        assert!(img.data.chunks_exact(4).any(|p| p[3] > 0), "{spec}");
    }
    let o = run(&["render", "uvsphere:16x8", "-o", "x.png"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("did you mean 'uv_sphere'?"),
        "{}",
        stderr(&o)
    );
    let d = temp_dir("shape-file");
    std::fs::write(d.join("cube"), b"not a mesh").unwrap();
    let o = run_in(&d, &["render", "cube", "--size", "8x8", "-o", "x.png"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(!d.join("x.png").exists());
    let _ = std::fs::remove_dir_all(d);
}

#[test]
fn the_samples_are_lowered_at_the_size_limit() {
    let d = temp_dir("limit");
    let out = d.join("wide.png");
    let o = run(&[
        "render",
        "cube",
        "--size",
        "16384x1",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("rendering at --aa 1"), "{}", stderr(&o));
    let img = Image::from_png(&std::fs::read(&out).unwrap()).unwrap();
    assert_eq!((img.width, img.height), (16384, 1));
    // a scene file at the largest width, with its default aa 2
    let scene = d.join("wide.toml");
    std::fs::write(
        &scene,
        "[image]\nsize = [16384, 2]\n[[lights]]\ntype = \"directional\"\ndirection = [0, 0, 1]\n[[objects]]\ngenerate = { cube = { divisions = 1 } }\n",
    )
    .unwrap();
    let o = run(&[
        "render",
        scene.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("16384x2 at --aa 2 would be 32768x4 samples"),
        "{}",
        stderr(&o)
    );
    // a factor asked for is not changed behind the user's back
    let o = run(&[
        "render",
        "cube",
        "--size",
        "16384x1",
        "--aa",
        "2",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("the most that fits is --aa 1"),
        "{}",
        stderr(&o)
    );
    let _ = std::fs::remove_dir_all(d);
}

// ---- warnings

#[test]
fn the_energy_warning_is_for_typed_materials_only_once_with_where() {
    let d = temp_dir("energy");
    let out = d.join("o.png");
    let out = out.to_str().unwrap();
    let presets = run(&["render", "--list-materials"]);
    for name in stdout(&presets).lines() {
        let o = run(&[
            "render",
            "icosphere:1",
            "--size",
            "8x8",
            "--material",
            name,
            "-o",
            out,
        ]);
        assert!(o.status.success());
        assert!(!stderr(&o).contains("exceed"), "{name}: {}", stderr(&o));
    }
    for entry in std::fs::read_dir(root().join("examples/scenes")).unwrap() {
        let p = entry.unwrap().path();
        let o = run(&[
            "render",
            p.to_str().unwrap(),
            "--size",
            "16x12",
            "--aa",
            "1",
            "-o",
            out,
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        assert!(
            !stderr(&o).contains("exceed"),
            "{}: {}",
            p.display(),
            stderr(&o)
        );
    }
    let o = run(&[
        "render",
        "cube",
        "--size",
        "8x8",
        "--diffuse",
        "0.9,0.9,0.9",
        "--specular-color",
        "0.5,0.5,0.5",
        "-o",
        out,
    ]);
    assert_eq!(stderr(&o).matches("exceed").count(), 1, "{}", stderr(&o));
    assert!(stderr(&o).contains("--diffuse"), "{}", stderr(&o));
    let scene = d.join("hot.toml");
    std::fs::write(
        &scene,
        "[camera]\neye = [0, 0, 5]\ncenter = [0, 0, 0]\n\n[materials.hot]\ndiffuse = [0.9, 0.9, 0.9]\nspecular = [0.6, 0.6, 0.6]\n\n[[lights]]\ntype = \"directional\"\ndirection = [0, 0, 1]\n\n[[objects]]\ngenerate = { cube = {} }\nmaterial = \"hot\"\n\n[[objects]]\ngenerate = { cube = {} }\nmaterial = \"hot\"\n",
    )
    .unwrap();
    let o = run(&[
        "render",
        scene.to_str().unwrap(),
        "--size",
        "8x8",
        "-o",
        out,
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(stderr(&o).matches("exceed").count(), 1, "{}", stderr(&o));
    assert!(stderr(&o).contains("material 'hot' ("), "{}", stderr(&o));
    assert!(stderr(&o).contains("hot.toml:5)"), "{}", stderr(&o));
    let _ = std::fs::remove_dir_all(d);
}

#[test]
fn a_scene_without_lights_and_overflowing_coordinates_are_named() {
    let d = temp_dir("warn");
    let out = d.join("o.png");
    let out = out.to_str().unwrap();
    let scene = d.join("dark.toml");
    std::fs::write(
        &scene,
        "[camera]\neye = [0, 0, 5]\ncenter = [0, 0, 0]\n\n[[objects]]\ngenerate = { cube = {} }\n",
    )
    .unwrap();
    let o = run(&[
        "render",
        scene.to_str().unwrap(),
        "--size",
        "8x8",
        "-o",
        out,
    ]);
    assert!(o.status.success());
    assert!(
        stderr(&o).contains("dark.toml: the scene has no lights"),
        "{}",
        stderr(&o)
    );
    // with a light from the command line it is not dark
    let o = run(&[
        "render",
        scene.to_str().unwrap(),
        "--size",
        "8x8",
        "--light",
        "dir:0,0,1",
        "-o",
        out,
    ]);
    assert!(!stderr(&o).contains("no lights"), "{}", stderr(&o));
    let big = d.join("big.obj");
    std::fs::write(
        &big,
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 3e38 3e38 3e38\nv 1 1 1\nf 1 2 3\nf 2 4 5\n",
    )
    .unwrap();
    let o = run(&["render", big.to_str().unwrap(), "--size", "8x8", "-o", out]);
    assert!(o.status.success());
    assert!(
        stderr(&o).contains("overflow to infinity"),
        "{}",
        stderr(&o)
    );
    assert!(!stderr(&o).contains("NaN"), "{}", stderr(&o));
    let _ = std::fs::remove_dir_all(d);
}

#[test]
fn a_case_s_missing_mesh_is_named() {
    let d = temp_dir("case");
    std::fs::create_dir(d.join("cases")).unwrap();
    let text =
        std::fs::read_to_string(root().join("tests/bad-input/case-missing-mesh.json")).unwrap();
    std::fs::write(d.join("cases/c.json"), text).unwrap();
    let o = run_in(&d, &["render", "cases/c.json", "-o", "o.png"]);
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    assert!(
        e.contains("cases/c.json: case.mesh: cannot read mesh"),
        "{e}"
    );
    assert!(
        e.contains(&format!(
            "{}",
            d.canonicalize()
                .unwrap()
                .join("meshes/no-such-mesh.obj")
                .display()
        )),
        "{e}"
    );
    let _ = std::fs::remove_dir_all(d);
}

// ---- help and the README

#[test]
fn help_states_the_defaults_and_the_readme_lists_every_option() {
    let o = run(&["render", "--help"]);
    let help = stdout(&o);
    for needle in [
        "[default: 1024x768 for meshes",
        "1280x720 for the built-in scene",
        "phong for meshes",
        "[default: 2 for meshes",
        "1 for conformance cases",
        "[default: transparent black]",
        "[default: 35 for meshes",
    ] {
        assert!(help.contains(needle), "render --help lacks {needle:?}");
    }
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    for long in help.split_whitespace().filter(|w| w.starts_with("--")) {
        let flag: String = long
            .chars()
            .take_while(|c| c.is_ascii_alphanumeric() || *c == '-')
            .collect();
        if flag == "--help" || flag.len() < 3 {
            continue;
        }
        assert!(
            readme.contains(&format!("`{flag}"))
                || readme.contains(&format!(" {flag} "))
                || readme.contains(&format!("{flag}`")),
            "README's option table lacks {flag}"
        );
    }
    let o = run(&["compare", "--help"]);
    // every argument and option has a description (whitespace collapsed)
    let help = stdout(&o).split_whitespace().collect::<Vec<_>>().join(" ");
    for needle in [
        "<EXPECTED> The reference",
        "<RENDERED> The image to check",
        "--max-diff <LEVELS> Bar",
        "--min-within1 <FRACTION> Bar",
        "--max-coverage <FRACTION> Bar",
        "--diff <PATH.png> Write",
        "--amplify <GAIN> The difference",
    ] {
        assert!(
            help.contains(needle),
            "compare --help lacks {needle:?}: {help}"
        );
    }
}

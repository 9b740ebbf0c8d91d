//! `polyshade figure`: each panel is the image `polyshade render` gives for the same
//! state, the sheet's bytes do not depend on the thread count, and misused options
//! are usage errors.

use std::path::{Path, PathBuf};
use std::process::Command;

fn polyshade() -> Command {
    Command::new(env!("CARGO_BIN_EXE_polyshade"))
}

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("polyshade-figure-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A small uv sphere as OBJ text with normals (8 slices, 4 stacks).
fn sphere_obj(path: &Path) {
    let (slices, stacks) = (8, 4);
    let mut s = String::new();
    for i in 0..=stacks {
        let theta = std::f64::consts::PI * i as f64 / stacks as f64;
        for j in 0..=slices {
            let phi = 2.0 * std::f64::consts::PI * j as f64 / slices as f64;
            let (x, y, z) = (
                theta.sin() * phi.cos(),
                theta.cos(),
                -theta.sin() * phi.sin(),
            );
            s += &format!("v {x:.6} {y:.6} {z:.6}\nvn {x:.6} {y:.6} {z:.6}\n");
        }
    }
    let at = |i: usize, j: usize| i * (slices + 1) + j + 1;
    for i in 0..stacks {
        for j in 0..slices {
            let (a, b, c, d) = (at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
            s += &format!("f {a}//{a} {b}//{b} {c}//{c}\nf {a}//{a} {c}//{c} {d}//{d}\n");
        }
    }
    std::fs::write(path, s).unwrap();
}

fn run(cmd: &mut Command) -> std::process::Output {
    let out = cmd.output().unwrap();
    assert!(
        out.status.success(),
        "{:?}: {}",
        cmd,
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

#[test]
fn a_panel_is_the_image_render_gives_for_its_state() {
    let d = temp_dir("exact");
    let mesh = d.join("sphere.obj");
    sphere_obj(&mesh);
    let common = [
        "--size",
        "96x80",
        "--light",
        "dir:-1,1,1",
        "--shininess",
        "30",
    ];
    run(polyshade()
        .args(["render"])
        .arg(&mesh)
        .args(common)
        .args([
            "--specular-color",
            "0.5,0.5,0.5",
            "--shading",
            "gouraud",
            "-o",
        ])
        .arg(d.join("render.png")));
    run(polyshade()
        .args(["figure", "shading"])
        .arg(&mesh)
        .args(common)
        .args(["--specular-color", "0.5,0.5,0.5", "-o"])
        .arg(d.join("sheet.png"))
        .arg("--panels")
        .arg(d.join("panels")));
    let rendered = std::fs::read(d.join("render.png")).unwrap();
    let panel = std::fs::read(d.join("panels/gouraud.png")).unwrap();
    assert!(
        rendered == panel,
        "the gouraud panel differs from polyshade render's image"
    );
    // the terms figure's `all` panel is the unchanged state
    run(polyshade()
        .args(["figure", "terms"])
        .arg(&mesh)
        .args(common)
        .args([
            "--specular-color",
            "0.5,0.5,0.5",
            "--shading",
            "gouraud",
            "-o",
        ])
        .arg(d.join("terms.png"))
        .arg("--panels")
        .arg(d.join("terms")));
    assert!(std::fs::read(d.join("terms/all.png")).unwrap() == rendered);
    for name in ["ambient", "diffuse", "specular"] {
        assert!(d.join(format!("terms/{name}.png")).is_file());
    }
    std::fs::remove_dir_all(d).unwrap();
}

#[test]
fn the_same_figure_at_any_thread_count_is_the_same_bytes() {
    let d = temp_dir("threads");
    let sheet = |threads: &str| {
        let out = d.join(format!("t{threads}.png"));
        run(polyshade()
            .args([
                "figure",
                "shading",
                "--diff",
                "--size",
                "64x64",
                "--threads",
                threads,
                "-o",
            ])
            .arg(&out));
        std::fs::read(out).unwrap()
    };
    let one = sheet("1");
    assert!(one == sheet("3"));
    assert!(polyshade::Image::from_png(&one).unwrap().width > 4 * 64);
    std::fs::remove_dir_all(d).unwrap();
}

#[test]
fn the_report_prints_the_measurements() {
    let d = temp_dir("report");
    let out = run(polyshade()
        .args([
            "figure",
            "tessellation",
            "--size",
            "48x48",
            "--aa",
            "1",
            "--report",
            "-o",
        ])
        .arg(d.join("t.png")));
    let text = String::from_utf8(out.stdout).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 6, "{text}");
    assert!(lines[0].contains("mean|gouraud-phong|"));
    assert!(lines[1].trim_start().starts_with("24 "), "{text}");
    std::fs::remove_dir_all(d).unwrap();
}

#[test]
fn options_of_another_figure_are_usage_errors() {
    let d = temp_dir("usage");
    for args in [
        &["figure", "terms", "--diff"][..],
        &["figure", "shading", "--exponents", "5"],
        &["figure", "specular", "--exponents", "500"],
        &["figure", "bogus"],
    ] {
        let out = polyshade()
            .args(args)
            .arg("-o")
            .arg(d.join("x.png"))
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(!d.join("x.png").exists());
    }
    std::fs::remove_dir_all(d).unwrap();
}

#[test]
fn refraction_takes_both_indices_in_one_ior() {
    let d = temp_dir("ior");
    let (a, b) = (d.join("a.csv"), d.join("b.csv"));
    for (csv, args) in [
        (&a, vec!["--ior", "1.333,1"]),
        (&b, vec!["--ior-from", "1.333", "--ior", "1"]),
    ] {
        run(polyshade()
            .args(["figure", "refraction", "-o"])
            .arg(d.join("r.png"))
            .arg("--csv")
            .arg(csv)
            .args(args));
    }
    let (a, b) = (std::fs::read(a).unwrap(), std::fs::read(b).unwrap());
    assert_eq!(a, b);
    // water into air: total internal reflection past asin(1/1.333)
    assert!(String::from_utf8_lossy(&a).starts_with("n1,n2,"));
    assert!(String::from_utf8_lossy(&a).contains("\n1.333,1,"));
    std::fs::remove_dir_all(d).unwrap();
}

/// The frames of an animated PNG, RGBA, and each frame's delay (numerator,
/// denominator).
fn apng_frames(bytes: &[u8]) -> (Vec<Vec<u8>>, Vec<(u16, u16)>) {
    let mut reader = png::Decoder::new(std::io::Cursor::new(bytes))
        .read_info()
        .unwrap();
    let n = reader.info().animation_control().unwrap().num_frames;
    let mut buf = vec![0; reader.output_buffer_size()];
    let (mut frames, mut delays) = (Vec::new(), Vec::new());
    for _ in 0..n {
        let out = reader.next_frame(&mut buf).unwrap();
        let fc = reader.info().frame_control().copied().unwrap();
        assert_eq!(
            (fc.width, fc.height),
            (out.width, out.height),
            "a partial frame"
        );
        frames.push(buf[..out.buffer_size()].to_vec());
        delays.push((fc.delay_num, fc.delay_den));
    }
    (frames, delays)
}

/// The frames of a GIF as a viewer shows them (each drawn over the one before), RGBA.
fn gif_frames(bytes: &[u8]) -> Vec<Vec<u8>> {
    let mut options = gif::DecodeOptions::new();
    options.set_color_output(gif::ColorOutput::RGBA);
    let mut d = options.read_info(std::io::Cursor::new(bytes)).unwrap();
    let w = d.width() as usize;
    let mut screen = vec![0u8; w * d.height() as usize * 4];
    let mut frames = Vec::new();
    while let Some(f) = d.read_next_frame().unwrap() {
        let (x, y, fw) = (f.left as usize, f.top as usize, f.width as usize);
        for (r, row) in f.buffer.chunks_exact(fw * 4).enumerate() {
            screen[((y + r) * w + x) * 4..][..fw * 4].copy_from_slice(row);
        }
        frames.push(screen.clone());
    }
    frames
}

#[test]
fn the_highlight_animation_is_an_apng_of_the_gifs_frames_for_either_orbit() {
    let d = temp_dir("apng");
    let animate = |orbit: &str, name: &str| {
        let out = d.join(name);
        run(polyshade()
            .args(["figure", "highlight", "--frames", "3", "--fps", "6"])
            .args(["--size", "40x40", "--aa", "1", "--orbit", orbit, "-o"])
            .arg(&out));
        std::fs::read(out).unwrap()
    };
    let apng = animate("camera", "a.png");
    let gif = animate("camera", "a.gif");
    let (frames, delays) = apng_frames(&apng);
    assert_eq!(delays, vec![(1, 6); 3]);
    let shown = gif_frames(&gif);
    assert_eq!(shown.len(), 3);
    // the GIF's frames are the APNG's under a 256-color palette
    for (a, g) in frames.iter().zip(&shown) {
        assert_eq!(a.len(), g.len());
        let error: u64 = a.iter().zip(g).map(|(p, q)| p.abs_diff(*q) as u64).sum();
        assert!(
            error < 4 * a.len() as u64,
            "mean error {}",
            error as f64 / a.len() as f64
        );
    }
    assert!(frames[0] != frames[1], "the camera does not move");
    // a light orbit is another animation; the default orbit is the light's
    let light = animate("light", "l.png");
    assert!(apng_frames(&light).0 != frames);
    let out = d.join("default.png");
    run(polyshade()
        .args(["figure", "highlight", "--frames", "3", "--fps", "6"])
        .args(["--size", "40x40", "--aa", "1", "-o"])
        .arg(&out));
    assert!(std::fs::read(out).unwrap() == light);
    std::fs::remove_dir_all(d).unwrap();
}

#[test]
fn animation_options_elsewhere_and_other_formats_are_usage_errors() {
    let d = temp_dir("anim-usage");
    for (args, name) in [
        (&["figure", "terms", "--orbit", "camera"][..], "x.png"),
        (&["figure", "terms", "--frames", "3"], "x.png"),
        (&["figure", "terms"], "x.gif"),
        (&["figure", "highlight"], "x.jpg"),
        (&["figure", "highlight", "--orbit", "sun"], "x.gif"),
    ] {
        let out = polyshade()
            .args(args)
            .arg("-o")
            .arg(d.join(name))
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?} -o {name}");
        assert!(!d.join(name).exists());
    }
    std::fs::remove_dir_all(d).unwrap();
}

//! `polyshade view` in a real X server (Xvfb): the window's pixels, captured with
//! xwd, are `polyshade render`'s for the same state (byte-identical RGB, at rest with
//! the same --aa), after each model key too; a drag changes the image and `r`
//! restores it; `g` prints a scene file that renders to what the window shows; `q`
//! exits 0. Without Xvfb, xdotool and xwd the test says it skipped, and fails where
//! POLYSHADE_REQUIRE_X=1 (CI).

use std::io::{BufRead, BufReader, Read};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// How long the test waits for the window to show a state before failing (a bound
/// on waiting, not a measurement).
const PATIENCE: Duration = Duration::from_secs(60);

fn have(tool: &str) -> bool {
    Command::new("sh")
        .args(["-c", &format!("command -v {tool}")])
        .stdout(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

/// A child killed when the test ends, however it ends.
struct Guard(Child);

impl Drop for Guard {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn temp_dir() -> PathBuf {
    let d = std::env::temp_dir().join(format!("polyshade-view-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Starts Xvfb on a free display (it prints the number on -displayfd).
fn xvfb() -> (Guard, String) {
    let mut child = Command::new("Xvfb")
        .args([
            "-displayfd",
            "1",
            "-screen",
            "0",
            "1280x1024x24",
            "-nolisten",
            "tcp",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("Xvfb starts");
    let mut line = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    let n: u32 = line.trim().parse().expect("Xvfb printed its display");
    (Guard(child), format!(":{n}"))
}

/// Runs `program args` on `display`, killed past the patience.
fn on_display(display: &str, program: &str, args: &[&str]) -> std::process::Output {
    let mut child = Command::new(program)
        .args(args)
        .env("DISPLAY", display)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap_or_else(|e| panic!("{program}: {e}"));
    // the pipes are drained while the child runs: a capture is larger than a pipe's
    // buffer, and a child blocked writing would never finish
    let drain = |mut pipe: Box<dyn Read + Send>| {
        std::thread::spawn(move || {
            let mut bytes = Vec::new();
            let _ = pipe.read_to_end(&mut bytes);
            bytes
        })
    };
    let stdout = drain(Box::new(child.stdout.take().unwrap()));
    let stderr = drain(Box::new(child.stderr.take().unwrap()));
    let start = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if start.elapsed() > PATIENCE {
            let _ = child.kill();
            panic!("{program} {args:?} did not finish");
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    std::process::Output {
        status,
        stdout: stdout.join().unwrap(),
        stderr: stderr.join().unwrap(),
    }
}

fn xdotool(display: &str, args: &[&str]) -> String {
    let out = on_display(display, "xdotool", args);
    assert!(
        out.status.success(),
        "xdotool {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// The window's pixels as RGB, from xwd's dump (X11 XWD format: a big-endian
/// header of 25 CARD32s, the window name, the color map, then the pixels in a
/// ZPixmap with the header's masks).
fn capture(display: &str, window: &str) -> (u32, u32, Vec<u8>) {
    let out = on_display(display, "xwd", &["-silent", "-id", window]);
    assert!(
        out.status.success(),
        "xwd: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let d = out.stdout;
    let word = |i: usize| u32::from_be_bytes(d[i * 4..i * 4 + 4].try_into().unwrap());
    let (header, format, width, height) = (word(0) as usize, word(2), word(4), word(5));
    let (byte_order, bpp, bytes_per_line) = (word(7), word(11), word(12) as usize);
    // red, green and blue masks: CARD32s 14 to 16 (after the visual class)
    let masks = [word(14), word(15), word(16)];
    let ncolors = word(19) as usize;
    assert_eq!((format, bpp), (2, 32), "a 24-bit ZPixmap from Xvfb");
    let at = header + ncolors * 12;
    let mut rgb = Vec::with_capacity(width as usize * height as usize * 3);
    for y in 0..height as usize {
        for x in 0..width as usize {
            let p = at + y * bytes_per_line + x * 4;
            let b: [u8; 4] = d[p..p + 4].try_into().unwrap();
            let v = if byte_order == 0 {
                u32::from_le_bytes(b)
            } else {
                u32::from_be_bytes(b)
            };
            for m in masks {
                rgb.push(((v & m) >> m.trailing_zeros()) as u8);
            }
        }
    }
    (width, height, rgb)
}

/// `polyshade render ARGS` as RGB.
fn render(dir: &Path, name: &str, args: &[&str]) -> Vec<u8> {
    let out = dir.join(format!("{name}.png"));
    let st = Command::new(env!("CARGO_BIN_EXE_polyshade"))
        .arg("render")
        .args(args)
        .arg("-o")
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        st.status.success(),
        "render {args:?}: {}",
        String::from_utf8_lossy(&st.stderr)
    );
    let img = polyshade::Image::from_png(&std::fs::read(&out).unwrap()).unwrap();
    assert_eq!((img.width, img.height), (640, 480));
    img.data
        .chunks_exact(4)
        .flat_map(|p| {
            assert_eq!(p[3], 255, "an opaque render");
            [p[0], p[1], p[2]]
        })
        .collect()
}

/// Captures until the window shows an image for which `done` holds.
fn wait_for(display: &str, window: &str, what: &str, done: impl Fn(&[u8]) -> bool) -> Vec<u8> {
    let start = Instant::now();
    loop {
        let (w, h, rgb) = capture(display, window);
        if (w, h) == (640, 480) && done(&rgb) {
            return rgb;
        }
        if start.elapsed() > PATIENCE {
            let differ = rgb.len();
            panic!("the window never showed {what} ({w}x{h}, {differ} bytes captured)");
        }
        std::thread::sleep(Duration::from_millis(100));
    }
}

#[test]
fn the_window_shows_what_render_renders_and_follows_the_keys() {
    if !(have("Xvfb") && have("xdotool") && have("xwd")) {
        println!("SKIPPED: needs Xvfb and xdotool (and xwd, from x11-apps)");
        assert!(
            std::env::var("POLYSHADE_REQUIRE_X").as_deref() != Ok("1"),
            "POLYSHADE_REQUIRE_X=1 but Xvfb, xdotool or xwd is missing"
        );
        return;
    }
    let dir = temp_dir();
    let (_x, display) = xvfb();
    let state = [
        "uv_sphere:24x12",
        "--size",
        "640x480",
        "--background",
        "0.1,0.12,0.15",
    ];
    let child = Command::new(env!("CARGO_BIN_EXE_polyshade"))
        .arg("view")
        .args(state)
        .arg("--no-hud")
        .env("DISPLAY", &display)
        .env_remove("WAYLAND_DISPLAY")
        .current_dir(&dir)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut view = Guard(child);
    // what the view prints, read as it comes
    let printed = Arc::new(Mutex::new(String::new()));
    {
        let printed = printed.clone();
        let mut out = view.0.stdout.take().unwrap();
        std::thread::spawn(move || {
            let mut buf = [0u8; 4096];
            while let Ok(n) = out.read(&mut buf) {
                if n == 0 {
                    break;
                }
                printed
                    .lock()
                    .unwrap()
                    .push_str(&String::from_utf8_lossy(&buf[..n]));
            }
        });
    }
    let found = xdotool(&display, &["search", "--sync", "--name", "^polyshade view"]);
    let window = found.lines().next().expect("the window").trim().to_string();
    xdotool(&display, &["mousemove", "--window", &window, "320", "240"]);
    xdotool(&display, &["windowfocus", "--sync", &window]);

    let rest = render(&dir, "rest", &state);
    wait_for(&display, &window, "the render of the starting state", |c| {
        c == rest
    });

    let steps: [(&str, &[&str]); 3] = [
        ("3", &["--shading", "gouraud"]),
        ("b", &["--shading", "gouraud", "--specular", "phong"]),
        (
            "s",
            &[
                "--shading",
                "gouraud",
                "--specular",
                "phong",
                "--specular-color",
                "0,0,0",
            ],
        ),
    ];
    let mut shown = rest.clone();
    for (key, extra) in steps {
        let args: Vec<&str> = state.iter().chain(extra.iter()).copied().collect();
        let want = render(&dir, &format!("key-{key}"), &args);
        assert_ne!(want, shown, "key {key} changes the render");
        xdotool(&display, &["key", key]);
        shown = wait_for(
            &display,
            &window,
            &format!("the render after key {key}"),
            |c| c == want,
        );
    }

    // a drag orbits the camera; r puts it back
    xdotool(
        &display,
        &[
            "mousemove",
            "--window",
            &window,
            "300",
            "240",
            "mousedown",
            "1",
        ],
    );
    for x in [320, 340, 360, 380] {
        xdotool(
            &display,
            &["mousemove", "--window", &window, &x.to_string(), "250"],
        );
    }
    xdotool(&display, &["mouseup", "1"]);
    wait_for(&display, &window, "a changed image after a drag", |c| {
        c != shown
    });
    xdotool(&display, &["key", "r"]);
    wait_for(
        &display,
        &window,
        "the image before the drag after r",
        |c| c == shown,
    );

    // g prints the state as a scene file, which renders to what is shown
    xdotool(&display, &["key", "g"]);
    let start = Instant::now();
    let text = loop {
        let t = printed.lock().unwrap().clone();
        if t.contains("draw object 0") {
            break t;
        }
        assert!(start.elapsed() < PATIENCE, "g printed no state: {t}");
        std::thread::sleep(Duration::from_millis(50));
    };
    let toml = text.split("/* polyshade view").next().unwrap().to_string();
    assert!(toml.contains("[[objects]]"), "{toml}");
    std::fs::write(dir.join("state.toml"), toml).unwrap();
    let from_file = render(&dir, "state", &[dir.join("state.toml").to_str().unwrap()]);
    assert!(
        from_file == shown,
        "the printed scene file renders to the window's image"
    );

    xdotool(&display, &["key", "q"]);
    let start = Instant::now();
    let status = loop {
        if let Some(s) = view.0.try_wait().unwrap() {
            break s;
        }
        assert!(start.elapsed() < PATIENCE, "q did not close the window");
        std::thread::sleep(Duration::from_millis(20));
    };
    let mut err = String::new();
    if let Some(mut e) = view.0.stderr.take() {
        let _ = e.read_to_string(&mut err);
    }
    assert!(status.success(), "q exits 0, got {status}: {err}");
    let _ = std::fs::remove_dir_all(&dir);
}

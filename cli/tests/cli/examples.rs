//! Every example scene in `examples/scenes` renders with the command (not only
//! parses): its generators, materials and lights all resolve.

use std::path::Path;
use std::process::Command;

#[test]
fn every_example_scene_renders() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap();
    let out_dir = std::env::temp_dir().join(format!("polyshade-examples-{}", std::process::id()));
    std::fs::create_dir_all(&out_dir).unwrap();
    let mut count = 0;
    for entry in std::fs::read_dir(root.join("examples/scenes")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "toml") {
            continue;
        }
        let out = out_dir.join(format!(
            "{}.png",
            path.file_stem().unwrap().to_string_lossy()
        ));
        let result = Command::new(env!("CARGO_BIN_EXE_polyshade"))
            .args([
                "render",
                path.to_str().unwrap(),
                "--size",
                "96x64",
                "--aa",
                "1",
                "-o",
            ])
            .arg(&out)
            .output()
            .unwrap();
        assert!(
            result.status.success(),
            "{}: {}",
            path.display(),
            String::from_utf8_lossy(&result.stderr)
        );
        let img = polyshade::Image::from_png(&std::fs::read(&out).unwrap()).unwrap();
        assert_eq!((img.width, img.height), (96, 64));
        // something was drawn: not every pixel is the background
        let first = img.pixel(0, 0);
        assert!(
            (0..64).any(|y| (0..96).any(|x| img.pixel(x, y) != first)),
            "{}: blank image",
            path.display()
        );
        count += 1;
    }
    assert!(count >= 3, "only {count} example scenes");
    let _ = std::fs::remove_dir_all(out_dir);
}

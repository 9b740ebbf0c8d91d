//! A triangle limit checked before a mesh file is read whole, so that one giant file
//! (a 10 GB scan in a folder of thumbnails) is refused with a reason instead of
//! taking the memory of a batch machine.
//!
//! What is read to decide, per format, before the loader reads the file:
//!
//! - binary STL: the 84-byte header (the triangle count at byte 80);
//! - PLY: the header (`element face N`);
//! - glTF and GLB: the JSON (for GLB only its first chunk), summing the triangles
//!   that the accessors of the drawn primitives declare, once per node using them;
//! - OBJ and ASCII STL, which declare no counts: the file streamed through a small
//!   buffer counting faces (`f` lines, STL `vertex` lines), stopping at the limit;
//!   skipped where the file is too small to hold that many (a text triangle takes at
//!   least 2 bytes).
//!
//! Whatever the header says, the loaded model's triangles are checked again after
//! loading (PLY `tristrips`, polygons split into several triangles).

use std::io::Read;
use std::path::Path;

use super::LoadError;

/// The default limit of the command line's `--max-triangles` and of the Python
/// package: 20 million triangles (a 1 GB binary STL), which renders in a few GiB.
pub const DEFAULT_MAX_TRIANGLES: u64 = 20_000_000;

/// Limits the loaders check (see [`super::load_model_with`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct LoadOptions {
    /// The most triangles a file may have; `None` for no limit.
    pub max_triangles: Option<u64>,
}

fn too_large(file: &str, what: String, limit: u64) -> LoadError {
    LoadError::TooLarge {
        file: file.to_owned(),
        message: format!("{what}, more than the limit of {limit}"),
    }
}

/// Refuses `path` when its header (or, for text formats, a streamed count) says it
/// holds more than `limit` triangles. Files that cannot be read or parsed here pass:
/// the loader reports them with its own, better, message.
pub fn check(path: &Path, limit: u64) -> Result<(), LoadError> {
    let file = path.display().to_string();
    let Ok(meta) = std::fs::metadata(path) else {
        return Ok(());
    };
    let size = meta.len();
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    let text_may_exceed = size / 2 > limit;
    match ext.as_str() {
        "stl" => {
            let head = read_head(path, 84);
            let declared = head
                .get(80..84)
                .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as u64);
            if let Some(n) = declared {
                // a binary file's count, where the file is long enough to hold it
                if n > limit && size >= 84 + 50 * n {
                    return Err(too_large(
                        &file,
                        format!("the binary STL header declares {n} triangles"),
                        limit,
                    ));
                }
            }
            let ascii = head
                .iter()
                .position(|b| !b.is_ascii_whitespace())
                .and_then(|i| head.get(i..i + 5))
                .is_some_and(|w| w.eq_ignore_ascii_case(b"solid"));
            if ascii && text_may_exceed {
                let n = count_text(path, limit, Format::Stl);
                if n > limit {
                    return Err(too_large(
                        &file,
                        format!("it has more than {limit} triangles (counted before loading)"),
                        limit,
                    ));
                }
            }
        }
        "obj" if text_may_exceed => {
            let n = count_text(path, limit, Format::Obj);
            if n > limit {
                return Err(too_large(
                    &file,
                    format!("it has more than {limit} triangles (counted before loading)"),
                    limit,
                ));
            }
        }
        "ply" => {
            let head = read_head(path, 64 * 1024);
            let text = String::from_utf8_lossy(&head);
            for line in text.lines().take_while(|l| l.trim() != "end_header") {
                let words: Vec<&str> = line.split_whitespace().collect();
                if let ["element", "face", n] = words[..] {
                    if let Ok(n) = n.parse::<u64>() {
                        if n > limit {
                            return Err(too_large(
                                &file,
                                format!("the PLY header declares {n} faces"),
                                limit,
                            ));
                        }
                    }
                }
            }
        }
        "glb" | "gltf" => {
            if let Some(n) = gltf_triangles(path, &ext) {
                if n > limit {
                    return Err(too_large(
                        &file,
                        format!("its primitives declare {n} triangles"),
                        limit,
                    ));
                }
            }
        }
        _ => {}
    }
    Ok(())
}

/// The loaded model's check: `triangles` against `limit`.
pub fn check_loaded(file: &str, triangles: u64, limit: u64) -> Result<(), LoadError> {
    if triangles > limit {
        return Err(too_large(
            file,
            format!("it has {triangles} triangles"),
            limit,
        ));
    }
    Ok(())
}

/// Up to `n` bytes from the start of the file (fewer when it is shorter or
/// unreadable).
fn read_head(path: &Path, n: u64) -> Vec<u8> {
    let mut head = Vec::new();
    if let Ok(f) = std::fs::File::open(path) {
        let _ = f.take(n).read_to_end(&mut head);
    }
    head
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Format {
    Obj,
    Stl,
}

/// Counts a text file's triangles through a 64 KiB buffer, stopping once past
/// `limit`: OBJ `f` lines give their references less two, ASCII STL `vertex` lines
/// one each less two per `facet`.
fn count_text(path: &Path, limit: u64, format: Format) -> u64 {
    let Ok(f) = std::fs::File::open(path) else {
        return 0;
    };
    let mut reader = std::io::BufReader::with_capacity(64 * 1024, f);
    let mut total: i64 = 0;
    let mut line = Vec::with_capacity(256);
    loop {
        line.clear();
        // a line is read through the buffer up to 4 KiB at a time: only its first
        // token and its number of tokens matter
        match read_line_capped(&mut reader, &mut line) {
            Ok(None) => break,
            Ok(Some(tokens_after)) => {
                let mut words = line
                    .split(|b| b.is_ascii_whitespace())
                    .filter(|w| !w.is_empty());
                let first = words.next().unwrap_or(b"");
                let tokens = words.count() as i64 + tokens_after;
                match format {
                    Format::Obj if first == b"f" => total += (tokens - 2).max(0),
                    Format::Stl if first.eq_ignore_ascii_case(b"vertex") => total += 1,
                    Format::Stl if first.eq_ignore_ascii_case(b"facet") => total -= 2,
                    _ => {}
                }
            }
            Err(_) => break,
        }
        if total > limit as i64 {
            break;
        }
    }
    total.max(0) as u64
}

/// Reads one line: its first 4 KiB into `line`, the rest only counted (the tokens
/// that start past the first 4 KiB, returned). `None` at the end of the file.
fn read_line_capped(
    reader: &mut impl std::io::BufRead,
    line: &mut Vec<u8>,
) -> std::io::Result<Option<i64>> {
    const CAP: usize = 4096;
    let mut extra_tokens = 0i64;
    let mut in_token = false;
    let mut any = false;
    loop {
        let buf = reader.fill_buf()?;
        if buf.is_empty() {
            return Ok(any.then_some(extra_tokens));
        }
        any = true;
        let end = buf.iter().position(|&b| b == b'\n');
        let chunk = &buf[..end.unwrap_or(buf.len())];
        for &b in chunk {
            if line.len() < CAP {
                line.push(b);
                in_token = !b.is_ascii_whitespace();
            } else {
                let starts = !b.is_ascii_whitespace() && !in_token;
                extra_tokens += starts as i64;
                in_token = !b.is_ascii_whitespace();
            }
        }
        let used = chunk.len() + end.is_some() as usize;
        reader.consume(used);
        if end.is_some() {
            return Ok(Some(extra_tokens));
        }
    }
}

/// The triangles a glTF's drawn primitives declare (counted once per node that
/// uses the mesh), from the JSON alone; `None` where it cannot be read here.
fn gltf_triangles(path: &Path, ext: &str) -> Option<u64> {
    let json: Vec<u8> = if ext == "glb" {
        let head = read_head(path, 20);
        if head.len() < 20 || !head.starts_with(b"glTF") {
            return None;
        }
        let len = u32::from_le_bytes([head[12], head[13], head[14], head[15]]) as u64;
        let mut f = std::fs::File::open(path).ok()?;
        std::io::Seek::seek(&mut f, std::io::SeekFrom::Start(20)).ok()?;
        let mut json = Vec::new();
        f.take(len).read_to_end(&mut json).ok()?;
        json
    } else {
        std::fs::read(path).ok()?
    };
    let root: serde_json::Value = serde_json::from_slice(&json).ok()?;
    let accessors = root.get("accessors")?.as_array()?;
    let count = |i: &serde_json::Value| -> u64 {
        i.as_u64()
            .and_then(|i| accessors.get(i as usize))
            .and_then(|a| a.get("count"))
            .and_then(|c| c.as_u64())
            .unwrap_or(0)
    };
    let meshes = root.get("meshes")?.as_array()?;
    let per_mesh: Vec<u64> = meshes
        .iter()
        .map(|m| {
            let prims = m.get("primitives").and_then(|p| p.as_array());
            prims.map_or(0, |prims| {
                prims
                    .iter()
                    .map(|p| {
                        let n = match p.get("indices") {
                            Some(i) => count(i),
                            None => p
                                .get("attributes")
                                .and_then(|a| a.get("POSITION"))
                                .map_or(0, count),
                        };
                        match p.get("mode").and_then(|m| m.as_u64()).unwrap_or(4) {
                            4 => n / 3,
                            5 | 6 => n.saturating_sub(2),
                            _ => 0,
                        }
                    })
                    .fold(0u64, u64::saturating_add)
            })
        })
        .collect();
    let nodes = root.get("nodes").and_then(|n| n.as_array());
    let total = match nodes {
        Some(nodes) => nodes
            .iter()
            .filter_map(|n| n.get("mesh").and_then(|m| m.as_u64()))
            .map(|m| per_mesh.get(m as usize).copied().unwrap_or(0))
            .fold(0u64, u64::saturating_add),
        None => per_mesh.iter().fold(0u64, |a, &b| a.saturating_add(b)),
    };
    Some(total)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp(name: &str, bytes: &[u8]) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("polyshade-limit-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join(name);
        std::fs::write(&p, bytes).unwrap();
        p
    }

    #[test]
    fn a_binary_stl_header_over_the_limit_is_refused_before_loading() {
        let mut bytes = vec![0u8; 80];
        bytes.extend_from_slice(&3u32.to_le_bytes());
        bytes.extend(std::iter::repeat_n(0u8, 150));
        let p = temp("three.stl", &bytes);
        let e = check(&p, 2).unwrap_err().to_string();
        assert!(
            e.contains("three.stl") && e.contains("declares 3 triangles"),
            "{e}"
        );
        assert!(e.contains("limit of 2"), "{e}");
        check(&p, 3).unwrap();
    }

    #[test]
    fn text_formats_are_counted_and_ply_headers_read() {
        let obj = temp(
            "quad.obj",
            b"v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\nf 1 2 3\n",
        );
        // 3 triangles: 2 of the quad, 1 of the triangle
        assert!(check(&obj, 2).is_err());
        check(&obj, 3).unwrap();
        let stl = temp(
            "a.stl",
            b"solid a\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid\n",
        );
        assert!(check(&stl, 0).is_err());
        check(&stl, 1).unwrap();
        let ply = temp(
            "p.ply",
            b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 7\nproperty list uchar int vertex_indices\nend_header\n",
        );
        let e = check(&ply, 6).unwrap_err().to_string();
        assert!(e.contains("p.ply") && e.contains("declares 7 faces"), "{e}");
    }

    #[test]
    fn gltf_primitives_count_per_node() {
        let g = temp(
            "m.gltf",
            br#"{"asset":{"version":"2.0"},"accessors":[{"count":30}],"meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],"nodes":[{"mesh":0},{"mesh":0}]}"#,
        );
        assert!(check(&g, 19).is_err());
        check(&g, 20).unwrap();
    }

    #[test]
    fn a_long_line_is_counted_without_holding_it() {
        let mut text = b"f".to_vec();
        for i in 0..5000 {
            text.extend_from_slice(format!(" {i}").as_bytes());
        }
        text.push(b'\n');
        let p = temp("long.obj", &text);
        assert_eq!(count_text(&p, u64::MAX, Format::Obj), 4998);
    }
}

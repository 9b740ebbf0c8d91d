//! Writing output: the image format an output path's extension names, and writing
//! files whole or not at all.
//!
//! A regular file (or a path that does not exist yet) is replaced atomically: the
//! bytes go to a temporary file in the same directory, which is synced and then
//! renamed over the target; a failure at any step removes the temporary file and
//! leaves an existing target untouched. A symbolic link is followed and its target
//! replaced the same way (the link stays a link). Anything else that exists and is
//! not a directory (a device such as /dev/null, a FIFO, a socket) is opened and
//! written through, never replaced. `-` is standard output.

use polyshade::Image;
use std::fs::{self, File, OpenOptions};
use std::io::{self, Write};
use std::path::{Path, PathBuf};

/// The image formats `-o` writes, by extension.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Format {
    Png,
    Jpeg,
    Bmp,
    Tga,
    /// Binary PPM (P6), RGB.
    Ppm,
}

/// The extensions `-o` accepts, for messages.
pub const EXTENSIONS: &str = ".png, .jpg, .jpeg, .bmp, .tga, .ppm, .pnm";

impl Format {
    /// The format `path`'s extension names (any case); `-` is PNG. An unknown or
    /// missing extension is an error naming the known ones.
    pub fn for_path(path: &Path) -> Result<Format, String> {
        if path.as_os_str() == "-" {
            return Ok(Format::Png);
        }
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(|e| e.to_ascii_lowercase());
        match ext.as_deref() {
            Some("png") => Ok(Format::Png),
            Some("jpg") | Some("jpeg") => Ok(Format::Jpeg),
            Some("bmp") => Ok(Format::Bmp),
            Some("tga") => Ok(Format::Tga),
            Some("ppm") | Some("pnm") => Ok(Format::Ppm),
            Some(e) => Err(format!(
                "{}: cannot write images of type .{e} (known: {EXTENSIONS})",
                path.display()
            )),
            // a device or FIFO (/dev/stdout, a named pipe) takes the default, PNG
            None if fs::metadata(path).is_ok_and(|m| !m.is_file() && !m.is_dir()) => {
                Ok(Format::Png)
            }
            None => Err(format!(
                "{}: the output needs an extension naming its format ({EXTENSIONS}), or - for a PNG on standard output",
                path.display()
            )),
        }
    }

    /// Encodes `img` (straight alpha). Formats without alpha get the image
    /// composited over `under` (the background's color).
    pub fn encode(self, img: &Image, under: [u8; 3]) -> Result<Vec<u8>, String> {
        use image::ImageEncoder;
        if self == Format::Png {
            return img.to_png().map_err(|e| e.to_string());
        }
        let mut out = Vec::new();
        let (w, h) = (img.width, img.height);
        let rgba = image::ExtendedColorType::Rgba8;
        let rgb_data;
        let result = match self {
            Format::Png => unreachable!("handled above"),
            Format::Bmp => {
                image::codecs::bmp::BmpEncoder::new(&mut out).write_image(&img.data, w, h, rgba)
            }
            Format::Tga => {
                image::codecs::tga::TgaEncoder::new(&mut out).write_image(&img.data, w, h, rgba)
            }
            Format::Jpeg | Format::Ppm => {
                rgb_data = flatten(img, under);
                let rgb = image::ExtendedColorType::Rgb8;
                if self == Format::Jpeg {
                    image::codecs::jpeg::JpegEncoder::new_with_quality(&mut out, 92)
                        .write_image(&rgb_data, w, h, rgb)
                } else {
                    image::codecs::pnm::PnmEncoder::new(&mut out)
                        .with_subtype(image::codecs::pnm::PnmSubtype::Pixmap(
                            image::codecs::pnm::SampleEncoding::Binary,
                        ))
                        .write_image(&rgb_data, w, h, rgb)
                }
            }
        };
        result.map_err(|e| format!("cannot encode the image: {e}"))?;
        Ok(out)
    }
}

/// RGB of a straight-alpha image composited over one color, rounded.
fn flatten(img: &Image, under: [u8; 3]) -> Vec<u8> {
    img.data
        .chunks_exact(4)
        .flat_map(|p| {
            let a = p[3] as u32;
            let mix = |c: u8, u: u8| ((c as u32 * a + u as u32 * (255 - a) + 127) / 255) as u8;
            [
                mix(p[0], under[0]),
                mix(p[1], under[1]),
                mix(p[2], under[2]),
            ]
        })
        .collect()
}

/// The most symbolic links followed before giving up (as Linux's ELOOP).
const MAX_LINKS: usize = 40;

/// Writes `bytes` to `path` (see the module documentation); `-` writes them to
/// standard output.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> io::Result<()> {
    if path.as_os_str() == "-" {
        let mut out = io::stdout().lock();
        out.write_all(bytes)?;
        return out.flush();
    }
    let mut target = path.to_path_buf();
    for _ in 0..MAX_LINKS {
        match fs::symlink_metadata(&target) {
            Err(e) if e.kind() == io::ErrorKind::NotFound => return replace(&target, bytes),
            Err(e) => return Err(e),
            Ok(m) if m.file_type().is_symlink() => {
                let link = fs::read_link(&target)?;
                target = match target.parent() {
                    Some(dir) if link.is_relative() => dir.join(link),
                    _ => link,
                };
            }
            Ok(m) if m.is_dir() => {
                return Err(io::Error::new(
                    io::ErrorKind::InvalidInput,
                    "the output path is a directory",
                ))
            }
            Ok(m) if m.is_file() => return replace(&target, bytes),
            // a device, FIFO or socket: write through it, never replace it
            Ok(_) => {
                let mut f = OpenOptions::new().write(true).open(&target)?;
                f.write_all(bytes)?;
                return f.flush();
            }
        }
    }
    Err(io::Error::new(
        io::ErrorKind::InvalidInput,
        format!("more than {MAX_LINKS} symbolic links"),
    ))
}

/// Replaces (or creates) the regular file `path` atomically, keeping an existing
/// file's permissions.
fn replace(path: &Path, bytes: &[u8]) -> io::Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = path.file_name().ok_or_else(|| {
        io::Error::new(io::ErrorKind::InvalidInput, "the output path names no file")
    })?;
    let tmp = dir.join(format!(
        ".{}.tmp{}",
        name.to_string_lossy(),
        std::process::id()
    ));
    let permissions = fs::metadata(path).ok().map(|m| m.permissions());
    let result = (|| {
        let mut f = File::create(&tmp)?;
        f.write_all(bytes)?;
        if let Some(p) = permissions {
            f.set_permissions(p)?;
        }
        f.sync_all()?;
        drop(f);
        fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp_dir(tag: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("polyshade-out-{tag}-{}", std::process::id()));
        let _ = fs::remove_dir_all(&d);
        fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn writes_whole_files_and_leaves_no_temporary() {
        let d = temp_dir("ok");
        let p = d.join("a.png");
        write_atomic(&p, b"first").unwrap();
        write_atomic(&p, b"second").unwrap();
        assert_eq!(fs::read(&p).unwrap(), b"second");
        assert_eq!(fs::read_dir(&d).unwrap().count(), 1);
        fs::remove_dir_all(d).unwrap();
    }

    #[test]
    fn a_failed_write_leaves_the_target_untouched() {
        let d = temp_dir("fail");
        let missing = d.join("no-such-dir").join("a.png");
        assert!(write_atomic(&missing, b"x").is_err());
        let dir_target = d.join("sub");
        fs::create_dir(&dir_target).unwrap();
        assert!(write_atomic(&dir_target, b"x").is_err());
        assert!(dir_target.is_dir());
        assert_eq!(fs::read_dir(&d).unwrap().count(), 1);
        fs::remove_dir_all(d).unwrap();
    }

    #[cfg(unix)]
    #[test]
    fn a_symlink_stays_a_link_and_its_target_is_replaced() {
        let d = temp_dir("link");
        let real = d.join("real.png");
        fs::write(&real, b"old").unwrap();
        let link = d.join("link.png");
        std::os::unix::fs::symlink("real.png", &link).unwrap();
        write_atomic(&link, b"new").unwrap();
        assert!(fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink());
        assert_eq!(fs::read(&real).unwrap(), b"new");
        // a dangling link: its target is created
        let dangling = d.join("dangling.png");
        std::os::unix::fs::symlink("made.png", &dangling).unwrap();
        write_atomic(&dangling, b"made").unwrap();
        assert_eq!(fs::read(d.join("made.png")).unwrap(), b"made");
        assert_eq!(fs::read_dir(&d).unwrap().count(), 4);
        fs::remove_dir_all(d).unwrap();
    }

    #[cfg(unix)]
    #[test]
    fn a_device_is_written_through_not_replaced() {
        let null = Path::new("/dev/null");
        write_atomic(null, b"into the void").unwrap();
        assert!(!fs::metadata(null).unwrap().is_file());
    }

    #[test]
    fn formats_by_extension() {
        assert_eq!(Format::for_path(Path::new("a.PNG")), Ok(Format::Png));
        assert_eq!(Format::for_path(Path::new("a.jpeg")), Ok(Format::Jpeg));
        assert_eq!(Format::for_path(Path::new("-")), Ok(Format::Png));
        assert!(Format::for_path(Path::new("a.gif")).is_err());
        assert!(Format::for_path(Path::new("a")).is_err());
        #[cfg(unix)]
        assert_eq!(Format::for_path(Path::new("/dev/null")), Ok(Format::Png));
        let img = Image::filled(2, 2, [255, 0, 0, 128]);
        let jpg = Format::Jpeg.encode(&img, [0, 0, 0]).unwrap();
        assert_eq!(&jpg[..2], &[0xFF, 0xD8]);
        let bmp = Format::Bmp.encode(&img, [0, 0, 0]).unwrap();
        assert_eq!(&bmp[..2], b"BM");
        let ppm = Format::Ppm.encode(&img, [0, 0, 255]).unwrap();
        assert!(ppm.starts_with(b"P6"));
        // red at half alpha over blue
        assert_eq!(&ppm[ppm.len() - 3..], &[128, 0, 127]);
    }
}

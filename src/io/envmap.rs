//! Environment maps from PNG files: an equirectangular image of any PNG color type
//! and bit depth (palette, gray, gray with alpha, RGB, RGBA; 1 to 16 bits), read as
//! RGBA8 for [`EnvMap::Equirect`](crate::environment::EnvMap::Equirect). 16-bit
//! channels keep their high byte; gray is copied to red, green and blue; a missing
//! alpha is 255.

use std::path::Path;

use crate::image::Image;

/// Why an environment map could not be loaded. `Display` starts with the file.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum EnvMapError {
    /// The file could not be read.
    #[error("{file}: cannot read: {source}")]
    Io {
        file: String,
        source: std::io::Error,
    },
    /// The bytes are not a PNG the decoder can read (or it is larger than its limits).
    #[error("{file}: not a readable PNG: {message}")]
    Png { file: String, message: String },
}

/// Reads and decodes an environment map PNG.
pub fn load_png(path: &Path) -> Result<Image, EnvMapError> {
    let file = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|source| EnvMapError::Io {
        file: file.clone(),
        source,
    })?;
    decode_png(&bytes, &file)
}

/// Decodes PNG bytes into RGBA8; `file` names them in errors.
pub fn decode_png(bytes: &[u8], file: &str) -> Result<Image, EnvMapError> {
    let bad = |e: png::DecodingError| EnvMapError::Png {
        file: file.to_string(),
        message: e.to_string(),
    };
    let mut decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    // palettes and low bit depths expanded, 16 bits cut to 8: the output is 8-bit
    // gray, gray-alpha, RGB or RGBA
    decoder.set_transformations(png::Transformations::EXPAND | png::Transformations::STRIP_16);
    let mut reader = decoder.read_info().map_err(bad)?;
    let mut buf = vec![0; reader.output_buffer_size()];
    let frame = reader.next_frame(&mut buf).map_err(bad)?;
    buf.truncate(frame.buffer_size());
    let data: Vec<u8> = match frame.color_type {
        png::ColorType::Rgba => buf,
        png::ColorType::Rgb => buf
            .chunks_exact(3)
            .flat_map(|c| [c[0], c[1], c[2], 255])
            .collect(),
        png::ColorType::GrayscaleAlpha => buf
            .chunks_exact(2)
            .flat_map(|c| [c[0], c[0], c[0], c[1]])
            .collect(),
        png::ColorType::Grayscale => buf.iter().flat_map(|&g| [g, g, g, 255]).collect(),
        png::ColorType::Indexed => {
            return Err(EnvMapError::Png {
                file: file.to_string(),
                message: "a palette the decoder did not expand".into(),
            })
        }
    };
    let image = Image {
        width: frame.width,
        height: frame.height,
        data,
    };
    if image.data.len() != image.width as usize * image.height as usize * 4 {
        return Err(EnvMapError::Png {
            file: file.to_string(),
            message: "the decoded pixels do not fill the image".into(),
        });
    }
    Ok(image)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn encode(color: png::ColorType, depth: png::BitDepth, w: u32, h: u32, data: &[u8]) -> Vec<u8> {
        let mut out = Vec::new();
        {
            let mut enc = png::Encoder::new(&mut out, w, h);
            enc.set_color(color);
            enc.set_depth(depth);
            if color == png::ColorType::Indexed {
                enc.set_palette(vec![255, 0, 0, 0, 0, 255]);
            }
            let mut writer = enc.write_header().unwrap();
            writer.write_image_data(data).unwrap();
        }
        out
    }

    #[test]
    fn every_color_type_becomes_rgba8() {
        use png::{BitDepth, ColorType};
        let rgba = encode(ColorType::Rgba, BitDepth::Eight, 1, 1, &[1, 2, 3, 4]);
        assert_eq!(decode_png(&rgba, "e.png").unwrap().data, [1, 2, 3, 4]);
        let rgb = encode(ColorType::Rgb, BitDepth::Eight, 2, 1, &[1, 2, 3, 4, 5, 6]);
        let i = decode_png(&rgb, "e.png").unwrap();
        assert_eq!((i.width, i.height), (2, 1));
        assert_eq!(i.data, [1, 2, 3, 255, 4, 5, 6, 255]);
        let ga = encode(ColorType::GrayscaleAlpha, BitDepth::Eight, 1, 1, &[9, 7]);
        assert_eq!(decode_png(&ga, "e.png").unwrap().data, [9, 9, 9, 7]);
        let g16 = encode(ColorType::Grayscale, BitDepth::Sixteen, 1, 1, &[0xAB, 0xCD]);
        assert_eq!(
            decode_png(&g16, "e.png").unwrap().data,
            [0xAB, 0xAB, 0xAB, 255]
        );
        // a 1-bit palette image, 3 pixels in one byte: red, blue, red
        let p = encode(ColorType::Indexed, BitDepth::One, 3, 1, &[0b0100_0000]);
        assert_eq!(
            decode_png(&p, "e.png").unwrap().data,
            [255, 0, 0, 255, 0, 0, 255, 255, 255, 0, 0, 255]
        );
    }

    #[test]
    fn errors_name_the_file() {
        let e = decode_png(b"not a png", "sky.png").unwrap_err();
        assert!(matches!(e, EnvMapError::Png { .. }));
        assert!(
            e.to_string().starts_with("sky.png: not a readable PNG"),
            "{e}"
        );
        let rgb = encode(png::ColorType::Rgb, png::BitDepth::Eight, 2, 2, &[0; 12]);
        assert!(decode_png(&rgb[..rgb.len() - 20], "cut.png").is_err());
        let e = load_png(Path::new("/nonexistent/sky.png")).unwrap_err();
        assert!(matches!(e, EnvMapError::Io { .. }));
        assert!(
            e.to_string()
                .starts_with("/nonexistent/sky.png: cannot read"),
            "{e}"
        );
    }
}

//! RGBA8 images, top row first, and their PNG encoding (in memory: writing files is
//! the caller's business).

/// An 8-bit RGBA image, rows top to bottom, 4 bytes per pixel.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Image {
    pub width: u32,
    pub height: u32,
    pub data: Vec<u8>,
}

/// A PNG that could not be decoded or encoded.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct PngError(pub String);

impl Image {
    /// A `width x height` image filled with one color.
    pub fn filled(width: u32, height: u32, rgba: [u8; 4]) -> Image {
        Image {
            width,
            height,
            data: rgba.repeat(width as usize * height as usize),
        }
    }

    /// The pixel at column `x`, row `y` (row 0 at the top).
    pub fn pixel(&self, x: u32, y: u32) -> [u8; 4] {
        let i = (y as usize * self.width as usize + x as usize) * 4;
        [
            self.data[i],
            self.data[i + 1],
            self.data[i + 2],
            self.data[i + 3],
        ]
    }

    /// Sets the pixel at column `x`, row `y`.
    pub fn set_pixel(&mut self, x: u32, y: u32, rgba: [u8; 4]) {
        let i = (y as usize * self.width as usize + x as usize) * 4;
        self.data[i..i + 4].copy_from_slice(&rgba);
    }

    /// Encodes as an 8-bit RGBA PNG.
    pub fn to_png(&self) -> Result<Vec<u8>, PngError> {
        let mut out = Vec::new();
        {
            let mut enc = png::Encoder::new(&mut out, self.width, self.height);
            enc.set_color(png::ColorType::Rgba);
            enc.set_depth(png::BitDepth::Eight);
            enc.set_compression(png::Compression::Fast);
            let mut w = enc
                .write_header()
                .map_err(|e| PngError(format!("cannot encode PNG: {e}")))?;
            w.write_image_data(&self.data)
                .map_err(|e| PngError(format!("cannot encode PNG: {e}")))?;
        }
        Ok(out)
    }

    /// Decodes a PNG; only 8-bit RGBA is accepted (what the conformance tools write
    /// and compare).
    pub fn from_png(bytes: &[u8]) -> Result<Image, PngError> {
        let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
        let mut reader = decoder
            .read_info()
            .map_err(|e| PngError(format!("not a readable PNG: {e}")))?;
        let info = reader.info();
        if info.color_type != png::ColorType::Rgba || info.bit_depth != png::BitDepth::Eight {
            return Err(PngError(format!(
                "expected an 8-bit RGBA PNG, got {:?} {:?}",
                info.color_type, info.bit_depth
            )));
        }
        let (width, height) = (info.width, info.height);
        let mut data = vec![0; reader.output_buffer_size()];
        let frame = reader
            .next_frame(&mut data)
            .map_err(|e| PngError(format!("not a readable PNG: {e}")))?;
        data.truncate(frame.buffer_size());
        Ok(Image {
            width,
            height,
            data,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn png_round_trips() {
        let mut img = Image::filled(3, 2, [1, 2, 3, 4]);
        img.set_pixel(2, 1, [200, 100, 50, 0]);
        let back = Image::from_png(&img.to_png().unwrap()).unwrap();
        assert_eq!(back, img);
        assert_eq!(back.pixel(2, 1), [200, 100, 50, 0]);
    }

    #[test]
    fn garbage_is_an_error() {
        assert!(Image::from_png(b"not a png").is_err());
    }
}

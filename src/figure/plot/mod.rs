//! The lecture's plots (`polyshade figure refraction|lobes|mach`): diagrams and
//! curves drawn with `plotters`, from the same library functions the renderer uses
//! ([`crate::optics`], [`crate::brdf`], a render of the surface), as PNG or SVG, and
//! the data behind each as CSV text.
//!
//! Text is DejaVu Sans, the figures' embedded font, registered with plotters'
//! `ab_glyph` font table under [`FONT`] (and `sans-serif`, its default), so a PNG's
//! bytes are the same on every machine; an SVG names the family and leaves the
//! glyphs to the viewer. Colors are the Okabe-Ito palette, which readers with any
//! common color-vision deficiency can tell apart. Nothing here touches files.

pub mod lobes;
pub mod mach;
pub mod refraction;

use crate::image::Image;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::fmt::Write as _;

/// The font family every label is drawn in.
pub const FONT: &str = "DejaVu Sans";

/// Okabe & Ito (2008), "Color Universal Design": eight colors distinguishable under
/// protanopia, deuteranopia and tritanopia.
pub mod okabe_ito {
    use plotters::style::RGBColor;
    pub const BLACK: RGBColor = RGBColor(0, 0, 0);
    pub const ORANGE: RGBColor = RGBColor(230, 159, 0);
    pub const SKY_BLUE: RGBColor = RGBColor(86, 180, 233);
    pub const BLUISH_GREEN: RGBColor = RGBColor(0, 158, 115);
    pub const YELLOW: RGBColor = RGBColor(240, 228, 66);
    pub const BLUE: RGBColor = RGBColor(0, 114, 178);
    pub const VERMILLION: RGBColor = RGBColor(213, 94, 0);
    pub const REDDISH_PURPLE: RGBColor = RGBColor(204, 121, 167);
    /// The seven colors for data series, in the order series take them (yellow
    /// last: it is faint on white).
    pub const SERIES: [RGBColor; 7] = [
        BLUE,
        VERMILLION,
        BLUISH_GREEN,
        REDDISH_PURPLE,
        ORANGE,
        SKY_BLUE,
        YELLOW,
    ];
}

/// Dark gray for axes and labels.
pub const INK: RGBColor = RGBColor(28, 28, 30);

/// A text style in [`FONT`] at `px` pixels, in [`INK`].
pub fn font(px: f64) -> TextStyle<'static> {
    TextStyle::from((FONT, px).into_font()).color(&INK)
}

/// Registers the embedded font with plotters (once per process; plotters keeps
/// its font table in a global). On wasm32 plotters has no font table: it measures
/// and draws text with the browser's fonts.
fn register_font() {
    #[cfg(not(target_arch = "wasm32"))]
    {
        static ONCE: std::sync::Once = std::sync::Once::new();
        ONCE.call_once(|| {
            for name in [FONT, "sans-serif"] {
                // the bytes are fixed at build time and `text`'s tests parse them
                if plotters::style::register_font(
                    name,
                    plotters::style::FontStyle::Normal,
                    super::text::DEJAVU_SANS,
                )
                .is_err()
                {
                    unreachable!("the embedded DejaVu Sans parses");
                }
            }
        });
    }
}

/// The file format of a plot.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Format {
    Png,
    Svg,
}

impl Format {
    /// The format an output path's extension names (`.png`, `.svg`, any case).
    pub fn from_path(path: &std::path::Path) -> Option<Format> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "png" => Some(Format::Png),
            "svg" => Some(Format::Svg),
            _ => None,
        }
    }
}

/// Why a plot could not be drawn.
#[derive(Debug, thiserror::Error, PartialEq)]
#[non_exhaustive]
pub enum PlotError {
    #[error("drawing the plot: {0}")]
    Draw(String),
    #[error("encoding the plot: {0}")]
    Encode(String),
    #[error("{0}")]
    Invalid(String),
}

/// A raster image placed on a plot at `(x, y)` (its top left corner, in the plot's
/// pixels): a render shown beside the curves.
#[derive(Clone, Debug)]
pub struct Inset {
    pub x: i32,
    pub y: i32,
    pub image: Image,
}

/// Result of drawing on one backend.
pub type DrawResult<T, DB> = Result<T, DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

/// A plot: its size and how to draw it on any plotters backend.
pub trait Plot {
    /// Width and height in pixels.
    fn size(&self) -> (u32, u32);
    /// Draws on `root` (already filled white); returns the images to place over it.
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>)
        -> DrawResult<Vec<Inset>, DB>;
}

fn draw_error<E: std::fmt::Debug>(e: E) -> PlotError {
    PlotError::Draw(format!("{e:?}"))
}

/// Draws `plot` as PNG or SVG bytes.
pub fn encode(plot: &impl Plot, format: Format) -> Result<Vec<u8>, PlotError> {
    register_font();
    let (w, h) = plot.size();
    match format {
        Format::Png => Ok(raster(plot)?.to_png().map_err(|e| PlotError::Encode(e.0))?),
        Format::Svg => {
            let mut svg = String::new();
            let insets = {
                let root = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
                root.fill(&WHITE).map_err(draw_error)?;
                let insets = plot.draw(&root).map_err(draw_error)?;
                root.present().map_err(draw_error)?;
                insets
            };
            let mut images = String::new();
            for inset in &insets {
                let png = inset.image.to_png().map_err(|e| PlotError::Encode(e.0))?;
                let _ = writeln!(
                    images,
                    r#"<image x="{}" y="{}" width="{}" height="{}" href="data:image/png;base64,{}"/>"#,
                    inset.x,
                    inset.y,
                    inset.image.width,
                    inset.image.height,
                    base64::encode(&png)
                );
            }
            let end = svg.rfind("</svg>").unwrap_or(svg.len());
            svg.insert_str(end, &images);
            Ok(svg.into_bytes())
        }
    }
}

/// Draws `plot` into an opaque RGBA image, insets composited over it.
pub fn raster(plot: &impl Plot) -> Result<Image, PlotError> {
    register_font();
    let (w, h) = plot.size();
    let mut rgb = vec![255u8; w as usize * h as usize * 3];
    let insets = {
        let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_error)?;
        let insets = plot.draw(&root).map_err(draw_error)?;
        root.present().map_err(draw_error)?;
        insets
    };
    let mut image = Image::filled(w, h, [255, 255, 255, 255]);
    for (dst, src) in image.data.chunks_exact_mut(4).zip(rgb.chunks_exact(3)) {
        dst[..3].copy_from_slice(src);
    }
    for inset in &insets {
        blit(&mut image, inset);
    }
    Ok(image)
}

/// Composites `inset` over `image` (source-over with the inset's alpha), clipped.
fn blit(image: &mut Image, inset: &Inset) {
    let src = &inset.image;
    for y in 0..src.height {
        for x in 0..src.width {
            let (dx, dy) = (inset.x + x as i32, inset.y + y as i32);
            if dx < 0 || dy < 0 || dx >= image.width as i32 || dy >= image.height as i32 {
                continue;
            }
            let s = src.pixel(x, y);
            let d = image.pixel(dx as u32, dy as u32);
            let a = s[3] as u32;
            let mix = |s: u8, d: u8| ((s as u32 * a + d as u32 * (255 - a) + 127) / 255) as u8;
            image.set_pixel(
                dx as u32,
                dy as u32,
                [mix(s[0], d[0]), mix(s[1], d[1]), mix(s[2], d[2]), 255],
            );
        }
    }
}

/// A CSV field: quoted when it holds a comma, quote or line break.
pub fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// A number for CSV: shortest round-trip form; empty for `None`.
pub fn csv_number(v: Option<f64>) -> String {
    v.map(|v| format!("{v}")).unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn format_follows_the_extension() {
        use std::path::Path;
        assert_eq!(Format::from_path(Path::new("a/b.PNG")), Some(Format::Png));
        assert_eq!(Format::from_path(Path::new("b.svg")), Some(Format::Svg));
        assert_eq!(Format::from_path(Path::new("b.jpg")), None);
        assert_eq!(Format::from_path(Path::new("b")), None);
    }

    #[test]
    fn csv_fields_are_quoted_when_needed() {
        assert_eq!(csv_field("Phong"), "Phong");
        assert_eq!(csv_field("Ward, x"), "\"Ward, x\"");
        assert_eq!(csv_number(None), "");
        assert_eq!(csv_number(Some(0.5)), "0.5");
    }
}

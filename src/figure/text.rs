//! Labels: text in DejaVu Sans, embedded in the binary (`assets/fonts/`), rasterized
//! by `ab_glyph`, so a figure's bytes are the same on every machine (no system fonts).

use crate::image::Image;
use ab_glyph::{point, Font, FontRef, Glyph, PxScale, ScaleFont};

/// DejaVu Sans 2.37 (Bitstream Vera license, `assets/fonts/DejaVuSans.LICENSE`).
pub(crate) static DEJAVU_SANS: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// The embedded font.
fn font() -> FontRef<'static> {
    // the bytes are fixed at build time and a test parses them
    FontRef::try_from_slice(DEJAVU_SANS).expect("the embedded DejaVu Sans parses")
}

/// A line of text laid out at `px` pixels: glyphs positioned from the line's top
/// left corner (x to the right, y down to the baseline at `ascent`).
struct Line {
    glyphs: Vec<Glyph>,
    width: f32,
}

fn layout(text: &str, px: f32) -> Line {
    let font = font();
    let scaled = font.as_scaled(PxScale::from(px));
    let mut glyphs = Vec::with_capacity(text.len());
    let mut x = 0.0f32;
    let mut previous = None;
    for c in text.chars() {
        let id = scaled.glyph_id(c);
        if let Some(p) = previous {
            x += scaled.kern(p, id);
        }
        glyphs.push(id.with_scale_and_position(px, point(x, scaled.ascent())));
        x += scaled.h_advance(id);
        previous = Some(id);
    }
    Line { glyphs, width: x }
}

/// The width of `text` at `px` pixels, rounded up to whole pixels.
pub fn text_width(text: &str, px: f32) -> u32 {
    layout(text, px).width.ceil() as u32
}

/// The height of a line at `px` pixels (ascent to descent), rounded up.
pub fn line_height(px: f32) -> u32 {
    let font = font();
    let scaled = font.as_scaled(PxScale::from(px));
    (scaled.ascent() - scaled.descent()).ceil() as u32
}

/// Draws `text` at `px` pixels with its line's top left corner at (`x`, `y`), in
/// `color` (RGB) blended over the image by the glyphs' coverage; what falls outside
/// the image is clipped.
pub fn draw_text(image: &mut Image, x: i32, y: i32, text: &str, px: f32, color: [u8; 3]) {
    let font = font();
    for glyph in layout(text, px).glyphs {
        let Some(outline) = font.outline_glyph(glyph) else {
            continue; // a space
        };
        let bounds = outline.px_bounds();
        let (x0, y0) = (x + bounds.min.x as i32, y + bounds.min.y as i32);
        outline.draw(|gx, gy, coverage| {
            let (px, py) = (x0 + gx as i32, y0 + gy as i32);
            if px >= 0 && py >= 0 && (px as u32) < image.width && (py as u32) < image.height {
                blend(image, px as u32, py as u32, color, coverage);
            }
        });
    }
}

/// `color` over the pixel at (`x`, `y`) with opacity `alpha` in [0, 1].
pub fn blend(image: &mut Image, x: u32, y: u32, color: [u8; 3], alpha: f32) {
    let a = alpha.clamp(0.0, 1.0);
    let under = image.pixel(x, y);
    let mix = |c: u8, u: u8| (c as f32 * a + u as f32 * (1.0 - a)).round() as u8;
    image.set_pixel(
        x,
        y,
        [
            mix(color[0], under[0]),
            mix(color[1], under[1]),
            mix(color[2], under[2]),
            under[3].max((a * 255.0).round() as u8),
        ],
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_embedded_font_draws_greek_and_latin() {
        let f = font();
        for c in ['A', 'g', 'α', '·', '|', '−'] {
            assert_ne!(f.glyph_id(c).0, 0, "{c} has no glyph");
        }
        assert!(text_width("Blinn-Phong", 20.0) > text_width("Phong", 20.0));
        assert!(line_height(20.0) >= 20);
    }

    #[test]
    fn text_darkens_pixels_inside_its_box_only() {
        let mut img = Image::filled(120, 40, [255; 4]);
        draw_text(&mut img, 4, 4, "α = 20", 20.0, [0, 0, 0]);
        let w = text_width("α = 20", 20.0);
        let h = line_height(20.0);
        let mut dark = 0;
        for y in 0..40 {
            for x in 0..120 {
                if img.pixel(x, y)[0] < 128 {
                    dark += 1;
                    assert!(x >= 4 && x < 4 + w + 1 && y >= 4 && y < 4 + h + 1);
                }
            }
        }
        assert!(dark > 30, "{dark}");
    }
}

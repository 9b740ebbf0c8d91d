//! Layout of a [`Figure`] into one image: a title, rows of panels each with its
//! label above it and the row's label to its left, the caption, and a color bar
//! when the figure has heat maps. White sheet, dark text, panels over a neutral
//! gray backdrop (a panel's transparent background shows it).

use super::heat;
use super::text::{draw_text, line_height, text_width};
use super::{ColorBar, Figure};
use crate::image::Image;

/// Sizes (pixels) and colors of the layout.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Style {
    pub margin: u32,
    pub gap: u32,
    pub title_px: f32,
    pub label_px: f32,
    pub caption_px: f32,
    pub sheet: [u8; 3],
    pub ink: [u8; 3],
    pub caption_ink: [u8; 3],
    /// Behind each panel: what its transparent pixels show.
    pub backdrop: [u8; 3],
}

impl Default for Style {
    fn default() -> Self {
        Style {
            margin: 22,
            gap: 14,
            title_px: 26.0,
            label_px: 18.0,
            caption_px: 16.0,
            sheet: [255, 255, 255],
            ink: [28, 28, 30],
            caption_ink: [85, 85, 90],
            backdrop: [200, 200, 200],
        }
    }
}

/// The width and height of the color bar's gradient.
const BAR: (u32, u32) = (360, 16);

/// Lays `figure` out with `style`.
pub fn compose(figure: &Figure, style: &Style) -> Image {
    let s = style;
    let cols = figure
        .rows
        .iter()
        .map(|r| r.panels.len())
        .max()
        .unwrap_or(0) as u32;
    let cell_w = figure
        .panels()
        .map(|p| p.image.width)
        .max()
        .unwrap_or(0)
        .max(1);
    let row_h: Vec<u32> = figure
        .rows
        .iter()
        .map(|r| r.panels.iter().map(|p| p.image.height).max().unwrap_or(0))
        .collect();
    let row_label_w = figure
        .rows
        .iter()
        .filter_map(|r| r.label.as_deref())
        .map(|l| text_width(l, s.label_px) + s.gap)
        .max()
        .unwrap_or(0);
    let grid_w = cols * cell_w + cols.saturating_sub(1) * s.gap;
    let title_h = line_height(s.title_px);
    let label_h = line_height(s.label_px);
    let caption_h = line_height(s.caption_px);
    let bar_block = figure
        .color_bar
        .as_ref()
        .map(|b| {
            let w = text_width(&b.title, s.label_px) + s.gap + BAR.0 + s.gap;
            (w, s.gap + label_h.max(BAR.1) + 4 + caption_h)
        })
        .unwrap_or((0, 0));
    let width = (row_label_w + grid_w)
        .max(text_width(&figure.title, s.title_px))
        .max(text_width(&figure.caption, s.caption_px))
        .max(bar_block.0)
        + 2 * s.margin;
    let rows_h: u32 = row_h.iter().map(|h| label_h + 4 + h + s.gap).sum();
    let height = s.margin + title_h + s.gap + rows_h + caption_h + bar_block.1 + s.margin;
    let mut img = Image::filled(width, height, [s.sheet[0], s.sheet[1], s.sheet[2], 255]);

    let left = s.margin as i32;
    let mut y = s.margin as i32;
    draw_text(&mut img, left, y, &figure.title, s.title_px, s.ink);
    y += (title_h + s.gap) as i32;
    let grid_x = left + row_label_w as i32;
    for (row, &h) in figure.rows.iter().zip(&row_h) {
        let top = y + (label_h + 4) as i32;
        if let Some(l) = &row.label {
            let ly = top + h as i32 / 2 - label_h as i32 / 2;
            draw_text(&mut img, left, ly, l, s.label_px, s.ink);
        }
        for (c, panel) in row.panels.iter().enumerate() {
            let x = grid_x + (c as u32 * (cell_w + s.gap)) as i32;
            let w = text_width(&panel.label, s.label_px) as i32;
            let lx = x + ((cell_w as i32 - w) / 2).max(0);
            draw_text(&mut img, lx, y, &panel.label, s.label_px, s.ink);
            let px = x + (cell_w - panel.image.width) as i32 / 2;
            paste(&mut img, &panel.image, px as u32, top as u32, s.backdrop);
        }
        y = top + (h + s.gap) as i32;
    }
    draw_text(
        &mut img,
        left,
        y,
        &figure.caption,
        s.caption_px,
        s.caption_ink,
    );
    y += caption_h as i32;
    if let Some(bar) = &figure.color_bar {
        draw_color_bar(&mut img, left, y + s.gap as i32, bar, s);
    }
    img
}

/// Copies `panel` onto `sheet` at (`x`, `y`) over `backdrop`. The renderer's
/// pixels over a transparent clear are premultiplied by their coverage (the
/// supersampled average of the object's color and a zero background), so the
/// backdrop shows through by `1 - alpha`.
fn paste(sheet: &mut Image, panel: &Image, x: u32, y: u32, backdrop: [u8; 3]) {
    for py in 0..panel.height.min(sheet.height.saturating_sub(y)) {
        for px in 0..panel.width.min(sheet.width.saturating_sub(x)) {
            let p = panel.pixel(px, py);
            let through = 1.0 - p[3] as f32 / 255.0;
            let c = |i: usize| {
                (p[i] as f32 + backdrop[i] as f32 * through)
                    .round()
                    .min(255.0) as u8
            };
            sheet.set_pixel(x + px, y + py, [c(0), c(1), c(2), 255]);
        }
    }
}

/// The bar's title, then the gradient with ticks and their values under it.
fn draw_color_bar(img: &mut Image, x: i32, y: i32, bar: &ColorBar, s: &Style) {
    let label_h = line_height(s.label_px) as i32;
    draw_text(
        img,
        x,
        y + (BAR.1 as i32 - label_h) / 2,
        &bar.title,
        s.label_px,
        s.ink,
    );
    let bx = x + (text_width(&bar.title, s.label_px) + s.gap) as i32;
    for i in 0..BAR.0 {
        let c = heat::color(i as f32 / (BAR.0 - 1) as f32);
        for j in 0..BAR.1 {
            put(img, bx + i as i32, y + j as i32, c);
        }
    }
    const TICKS: u32 = 4;
    for t in 0..=TICKS {
        let tx = bx + (t * (BAR.0 - 1) / TICKS) as i32;
        for j in 0..4 {
            put(img, tx, y + (BAR.1 + j) as i32, s.ink);
        }
        let value = super::number((bar.max * t as f32 / TICKS as f32 * 10.0).round() / 10.0);
        let w = text_width(&value, s.caption_px) as i32;
        let lx = (tx - w / 2).clamp(bx, bx + BAR.0 as i32 - w);
        draw_text(img, lx, y + BAR.1 as i32 + 4, &value, s.caption_px, s.ink);
    }
}

fn put(img: &mut Image, x: i32, y: i32, c: [u8; 3]) {
    if x >= 0 && y >= 0 && (x as u32) < img.width && (y as u32) < img.height {
        img.set_pixel(x as u32, y as u32, [c[0], c[1], c[2], 255]);
    }
}

#[cfg(test)]
mod tests {
    use super::super::{Panel, Row};
    use super::*;

    fn panel(w: u32, h: u32, rgba: [u8; 4]) -> Panel {
        Panel {
            label: "p".into(),
            name: "p".into(),
            image: Image::filled(w, h, rgba),
        }
    }

    #[test]
    fn panels_are_pasted_whole_in_a_grid() {
        let figure = Figure {
            title: "Title".into(),
            rows: vec![
                Row {
                    label: Some("row one".into()),
                    panels: vec![
                        panel(40, 30, [255, 0, 0, 255]),
                        panel(40, 30, [0, 255, 0, 255]),
                    ],
                },
                Row {
                    label: None,
                    panels: vec![panel(40, 30, [0, 0, 0, 0])],
                },
            ],
            caption: "caption".into(),
            color_bar: None,
        };
        let s = Style::default();
        let img = compose(&figure, &s);
        let count = |c: [u8; 4]| img.data.chunks(4).filter(|p| *p == c).count();
        assert_eq!(count([255, 0, 0, 255]), 40 * 30);
        assert_eq!(count([0, 255, 0, 255]), 40 * 30);
        // a transparent panel shows the backdrop
        let b = s.backdrop;
        assert_eq!(count([b[0], b[1], b[2], 255]), 40 * 30);
        assert!(img.width >= 2 * 40 + s.gap + 2 * s.margin);
    }
}

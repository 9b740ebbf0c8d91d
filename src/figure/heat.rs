//! Heat maps of the difference between two renders, in the viridis color map
//! (perceptually uniform and readable by color-blind viewers; from `colorous`).

use crate::image::Image;

/// The color of `t` in [0, 1] (clamped).
pub fn color(t: f32) -> [u8; 3] {
    let c = colorous::VIRIDIS.eval_continuous(t.clamp(0.0, 1.0) as f64);
    [c.r, c.g, c.b]
}

/// The per-pixel difference of two images of one size: the largest of the RGB
/// channels' |a − b| in levels of 255, and whether either image covers the pixel
/// (alpha above zero). `None` when the sizes differ.
pub fn difference(a: &Image, b: &Image) -> Option<Vec<Option<u8>>> {
    if (a.width, a.height) != (b.width, b.height) {
        return None;
    }
    Some(
        a.data
            .chunks_exact(4)
            .zip(b.data.chunks_exact(4))
            .map(|(p, q)| {
                (p[3] > 0 || q[3] > 0)
                    .then(|| (0..3).map(|i| p[i].abs_diff(q[i])).max().unwrap_or(0))
            })
            .collect(),
    )
}

/// A heat map of `diff` (from [`difference`], `width` x `height`) with `max` at
/// the top of the scale; uncovered pixels are transparent.
pub fn heat_map(diff: &[Option<u8>], width: u32, height: u32, max: f32) -> Image {
    let mut img = Image::filled(width, height, [0; 4]);
    for (i, d) in diff.iter().enumerate() {
        if let Some(d) = d {
            let c = color(*d as f32 / max.max(1.0));
            img.data[i * 4..i * 4 + 4].copy_from_slice(&[c[0], c[1], c[2], 255]);
        }
    }
    img
}

/// The mean of the covered pixels' differences (0 when none is covered).
pub fn mean(diff: &[Option<u8>]) -> f64 {
    let (sum, n) = diff
        .iter()
        .flatten()
        .fold((0u64, 0u64), |(s, n), &d| (s + d as u64, n + 1));
    if n == 0 {
        0.0
    } else {
        sum as f64 / n as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn difference_takes_the_largest_channel_where_covered() {
        let mut a = Image::filled(2, 1, [0; 4]);
        let mut b = Image::filled(2, 1, [0; 4]);
        a.set_pixel(0, 0, [10, 50, 0, 255]);
        b.set_pixel(0, 0, [30, 40, 0, 255]);
        let d = difference(&a, &b).unwrap();
        assert_eq!(d, vec![Some(20), None]);
        assert_eq!(mean(&d), 20.0);
        let h = heat_map(&d, 2, 1, 20.0);
        assert_eq!(&h.data[0..3], &color(1.0));
        assert_eq!(h.pixel(1, 0)[3], 0);
        assert!(difference(&a, &Image::filled(1, 1, [0; 4])).is_none());
        assert_ne!(color(0.0), color(1.0));
    }
}

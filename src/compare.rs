//! Image comparison with the conformance suite's metrics (its README, "Comparing"):
//! coverage mismatch, interior pixels, max / p99.9 / mean difference and within-1.

use crate::image::Image;

/// The metrics of one comparison.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Metrics {
    pub width: u32,
    pub height: u32,
    /// Pixels whose coverage (alpha >= 128) differs.
    pub coverage_mismatch: u64,
    pub coverage_mismatch_fraction: f64,
    /// Pixels covered in both images whose whole 3x3 neighbourhood is covered in both.
    pub interior: u64,
    /// Over interior pixels, the largest channel difference (RGB), in 8-bit levels.
    pub max_diff: u32,
    pub p999_diff: u32,
    pub mean_diff: f64,
    /// Fraction of interior pixels whose every channel is within 1 level.
    pub within1: f64,
    /// Fraction of interior pixels whose every channel is equal (no bar; what a
    /// pixel-for-pixel match reaches).
    pub exact: f64,
}

/// The pass bars (compare.py's defaults by [`Bars::default`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bars {
    pub max_diff: u32,
    pub min_within1: f64,
    pub max_coverage: f64,
}

impl Default for Bars {
    fn default() -> Self {
        Bars {
            max_diff: 3,
            min_within1: 0.995,
            max_coverage: 0.002,
        }
    }
}

impl Metrics {
    /// True when every bar is met.
    pub fn passes(&self, bars: &Bars) -> bool {
        self.coverage_mismatch_fraction <= bars.max_coverage
            && self.within1 >= bars.min_within1
            && self.max_diff <= bars.max_diff
    }
}

impl std::fmt::Display for Metrics {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "coverage_mismatch {} ({:.4}%) interior {} max_diff {} p999_diff {} mean_diff {:.4} within1 {:.4}% exact {:.4}%",
            self.coverage_mismatch,
            self.coverage_mismatch_fraction * 100.0,
            self.interior,
            self.max_diff,
            self.p999_diff,
            self.mean_diff,
            self.within1 * 100.0,
            self.exact * 100.0
        )
    }
}

/// Why two images cannot be compared.
#[derive(Debug, thiserror::Error, PartialEq, Eq)]
#[error("size mismatch: expected image is {0}x{1}, rendered image is {2}x{3}")]
pub struct SizeMismatch(pub u32, pub u32, pub u32, pub u32);

fn covered(img: &Image, i: usize) -> bool {
    img.data[i * 4 + 3] >= 128
}

/// Per-pixel result of a comparison, for the difference image.
pub struct Comparison {
    pub metrics: Metrics,
    /// Largest RGB channel difference per pixel.
    pub diff: Vec<u8>,
    pub mismatch: Vec<bool>,
    pub both: Vec<bool>,
}

/// Compares `got` with `expected`.
pub fn compare(expected: &Image, got: &Image) -> Result<Comparison, SizeMismatch> {
    if expected.width != got.width || expected.height != got.height {
        return Err(SizeMismatch(
            expected.width,
            expected.height,
            got.width,
            got.height,
        ));
    }
    let (w, h) = (expected.width as usize, expected.height as usize);
    let n = w * h;
    let both: Vec<bool> = (0..n)
        .map(|i| covered(expected, i) && covered(got, i))
        .collect();
    let mismatch: Vec<bool> = (0..n)
        .map(|i| covered(expected, i) != covered(got, i))
        .collect();
    let diff: Vec<u8> = (0..n)
        .map(|i| {
            (0..3)
                .map(|c| expected.data[i * 4 + c].abs_diff(got.data[i * 4 + c]))
                .max()
                .unwrap_or(0)
        })
        .collect();
    let mut interior_diffs = Vec::new();
    for y in 0..h {
        for x in 0..w {
            let inside = (-1i64..=1).all(|dy| {
                (-1i64..=1).all(|dx| {
                    let (xx, yy) = (x as i64 + dx, y as i64 + dy);
                    xx >= 0
                        && yy >= 0
                        && (xx as usize) < w
                        && (yy as usize) < h
                        && both[yy as usize * w + xx as usize]
                })
            });
            if inside {
                interior_diffs.push(diff[y * w + x] as u32);
            }
        }
    }
    let count = interior_diffs.len();
    let mismatches = mismatch.iter().filter(|&&m| m).count() as u64;
    let (max_diff, p999, mean, within1, exact) = if count == 0 {
        (0, 0, 0.0, 1.0, 1.0)
    } else {
        let mut sorted = interior_diffs.clone();
        sorted.sort_unstable();
        // numpy's percentile(method="higher"): the element at ceil((n - 1) q)
        let rank = ((count - 1) as f64 * 0.999).ceil() as usize;
        let sum: u64 = sorted.iter().map(|&d| d as u64).sum();
        let ok = sorted.iter().filter(|&&d| d <= 1).count();
        let equal = sorted.iter().filter(|&&d| d == 0).count();
        (
            sorted[count - 1],
            sorted[rank.min(count - 1)],
            sum as f64 / count as f64,
            ok as f64 / count as f64,
            equal as f64 / count as f64,
        )
    };
    Ok(Comparison {
        metrics: Metrics {
            width: expected.width,
            height: expected.height,
            coverage_mismatch: mismatches,
            coverage_mismatch_fraction: mismatches as f64 / n as f64,
            interior: count as u64,
            max_diff,
            p999_diff: p999,
            mean_diff: mean,
            within1,
            exact,
        },
        diff,
        mismatch,
        both,
    })
}

impl Comparison {
    /// compare.py's difference image: the expected image dimmed where the two agree;
    /// where they differ, the difference times `amplify` in grey with green at least
    /// 128; magenta where coverage differs.
    pub fn diff_image(&self, expected: &Image, amplify: u32) -> Image {
        let mut out = Image::filled(expected.width, expected.height, [0, 0, 0, 255]);
        for i in 0..self.diff.len() {
            let px = if self.mismatch[i] {
                [255, 0, 255, 255]
            } else if self.both[i] && self.diff[i] > 0 {
                let v = (self.diff[i] as u32 * amplify).min(255) as u8;
                [v, v.max(128), v, 255]
            } else {
                let e = &expected.data[i * 4..i * 4 + 3];
                [e[0] / 4, e[1] / 4, e[2] / 4, 255]
            };
            out.data[i * 4..i * 4 + 4].copy_from_slice(&px);
        }
        out
    }
}

/// Places images side by side (for expected | diff | actual triptychs).
pub fn side_by_side(images: &[&Image]) -> Image {
    let h = images.iter().map(|i| i.height).max().unwrap_or(0);
    let w: u32 = images.iter().map(|i| i.width).sum();
    let mut out = Image::filled(w, h, [0, 0, 0, 255]);
    let mut x0 = 0;
    for img in images {
        for y in 0..img.height {
            for x in 0..img.width {
                out.set_pixel(x0 + x, y, img.pixel(x, y));
            }
        }
        x0 += img.width;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identical_images_have_zero_difference() {
        let a = Image::filled(5, 5, [10, 20, 30, 255]);
        let m = compare(&a, &a).unwrap().metrics;
        assert_eq!(m.coverage_mismatch, 0);
        assert_eq!(m.interior, 9);
        assert_eq!(m.max_diff, 0);
        assert_eq!(m.within1, 1.0);
        assert_eq!(m.exact, 1.0);
        assert!(m.passes(&Bars::default()));
    }

    #[test]
    fn differences_and_coverage_are_counted() {
        let a = Image::filled(5, 5, [10, 20, 30, 255]);
        let mut b = a.clone();
        b.set_pixel(2, 2, [10, 25, 30, 255]);
        b.set_pixel(0, 0, [10, 20, 30, 0]);
        let m = compare(&a, &b).unwrap().metrics;
        assert_eq!(m.coverage_mismatch, 1);
        // (1, 1) lost its interior status because (0, 0) is not covered in b
        assert_eq!(m.interior, 8);
        assert_eq!(m.max_diff, 5);
        assert_eq!(m.exact, 7.0 / 8.0);
        assert!(!m.passes(&Bars::default()));
    }

    #[test]
    fn size_mismatch_is_an_error() {
        let a = Image::filled(5, 5, [0; 4]);
        let b = Image::filled(5, 4, [0; 4]);
        assert!(compare(&a, &b).is_err());
    }
}

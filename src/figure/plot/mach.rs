//! `polyshade figure mach`: Mach bands, the bright and dark stripes a viewer sees
//! where Gouraud shading's intensity changes slope at polygon edges. Top: a strip of
//! bands (flat, ramp, flat, ...) rendered by the library under Gouraud shading, the
//! sampled scanline marked. Below, along that scanline: the rendered intensity, its
//! derivative (constant in each polygon, jumping at its edges) and the brightness a
//! viewer perceives, modelled as lateral inhibition: the intensity filtered by a
//! difference of Gaussians, centre `w / 4` and surround `w` pixels (`w` =
//! `--kernel-width`), `perceived = C + 3 (C - S)`. Where a ramp meets a flat band the
//! perceived curve overshoots on the bright side and undershoots on the dark side,
//! while the rendered intensity is monotone there.
//!
//! The strip is a plane facing the camera (orthographic, so interpolation is linear
//! in x): `facets` bands of equal width, and each column of vertices has a normal
//! tilted so that the light straight from the viewer gives it one of a few
//! levels; two columns of a flat band share a level, a ramp goes from one level to
//! the next.

use super::okabe_ito as oi;
use super::{font, DrawResult, Inset, Plot, PlotError, INK};
use crate::image::Image;
use crate::lighting::{Light, Material};
use crate::mesh::Mesh;
use crate::scene::{Object, Projection, Scene, Shading};
use glam::{DMat4, DVec3, DVec4, Vec2, Vec3, Vec4};
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use std::fmt::Write as _;
use std::sync::Arc;

/// Bands of the strip when `--facets` is not given.
pub const FACETS: u32 = 7;
/// `--kernel-width` when not given: the surround's sigma in pixels.
pub const KERNEL_WIDTH: f64 = 16.0;
/// The rendered strip's width and height in pixels.
pub const STRIP: (u32, u32) = (1080, 200);
/// The intensity levels of the flat bands span this range (of 255), each a whole
/// number so that no flat band sits on a rounding tie of the 8-bit output.
const LEVELS: (f64, f64) = (40.0, 220.0);

/// The strip's vertex columns' x in object space (`-1..1`) and their levels.
fn columns(facets: u32) -> Vec<(f64, f64)> {
    let flats = facets / 2 + 1;
    (0..=facets)
        .map(|c| {
            let x = -1.0 + 2.0 * c as f64 / facets as f64;
            let k = (c / 2) as f64 / (flats - 1).max(1) as f64;
            (x, (LEVELS.0 + (LEVELS.1 - LEVELS.0) * k).round() / 255.0)
        })
        .collect()
}

/// The strip's scene: `facets` bands, Gouraud, a white diffuse material and a
/// directional light along the view (or `lights`), orthographic camera on +z.
pub fn strip_scene(facets: u32, lights: &[Light]) -> Result<Scene, PlotError> {
    if !(2..=40).contains(&facets) {
        return Err(PlotError::Invalid(format!(
            "facets {facets}: the strip has 2 to 40 bands"
        )));
    }
    let mut mesh = Mesh::default();
    for (x, level) in columns(facets) {
        // n.l = level for l = +z
        let theta = level.acos();
        let n = Vec3::new(theta.sin() as f32, 0.0, theta.cos() as f32);
        for y in [-1.0f32, 1.0] {
            mesh.positions.push(Vec3::new(x as f32, y, 0.0));
            mesh.normals.push(n);
            mesh.texcoords
                .push(Vec2::new((x as f32 + 1.0) / 2.0, (y + 1.0) / 2.0));
        }
    }
    for c in 0..facets {
        let (a, b, d, e) = (2 * c, 2 * c + 1, 2 * c + 2, 2 * c + 3);
        mesh.triangles.push([a, d, e]);
        mesh.triangles.push([a, e, b]);
    }
    let material = Material {
        ambient: Vec4::new(0.0, 0.0, 0.0, 1.0),
        diffuse: Vec4::ONE,
        specular: Vec4::new(0.0, 0.0, 0.0, 1.0),
        emission: Vec4::new(0.0, 0.0, 0.0, 1.0),
        shininess: 0.0,
    };
    let (w, h) = STRIP;
    let mut scene = crate::autoframe::framed_scene(
        vec![(Arc::new(mesh), Some(material))],
        w,
        h,
        Shading::Gouraud,
        &crate::autoframe::Orbit {
            azimuth_deg: 0.0,
            elevation_deg: 0.0,
            distance: None,
        },
        30.0,
    );
    let aspect = h as f64 / w as f64;
    scene.camera = crate::scene::Camera {
        eye: DVec3::new(0.0, 0.0, 5.0),
        center: DVec3::ZERO,
        up: DVec3::Y,
        projection: Projection::Ortho {
            left: -1.0,
            right: 1.0,
            bottom: -aspect,
            top: aspect,
            near: 1.0,
            far: 10.0,
        },
    };
    scene.objects = vec![Object::new(
        scene.objects[0].mesh.clone(),
        material,
        Shading::Gouraud,
    )];
    scene.light_model.ambient = Vec4::new(0.0, 0.0, 0.0, 1.0);
    scene.lights = if lights.is_empty() {
        let view = scene.camera.view();
        let l = (view.inverse() * DVec4::new(0.0, 0.0, 1.0, 0.0))
            .truncate()
            .as_vec3();
        vec![Light::directional(l, Vec3::ONE)]
    } else {
        lights.to_vec()
    };
    scene.clear_color = Vec4::new(1.0, 1.0, 1.0, 1.0);
    Ok(scene)
}

/// Where the polygon edges of `scene`'s strip fall on the screen: the x (in pixels,
/// continuous: pixel `i` covers `[i, i + 1)`) of each inner column of vertices.
pub fn edge_positions(scene: &Scene, facets: u32) -> Vec<f64> {
    let clip: DMat4 = scene.projection_matrix() * scene.camera.view();
    columns(facets)[1..facets as usize]
        .iter()
        .map(|&(x, _)| {
            let p = clip * DVec4::new(x, 0.0, 0.0, 1.0);
            (p.x / p.w + 1.0) / 2.0 * scene.width as f64
        })
        .collect()
}

/// A normalized Gaussian of standard deviation `sigma` (pixels), truncated at 4
/// sigma.
fn gaussian(sigma: f64) -> Vec<f64> {
    let r = (4.0 * sigma).ceil() as i64;
    let k: Vec<f64> = (-r..=r)
        .map(|i| (-(i * i) as f64 / (2.0 * sigma * sigma)).exp())
        .collect();
    let sum: f64 = k.iter().sum();
    k.into_iter().map(|v| v / sum).collect()
}

/// `signal` convolved with the odd-length `kernel`, the ends extended.
fn convolve(signal: &[f64], kernel: &[f64]) -> Vec<f64> {
    let r = (kernel.len() / 2) as i64;
    let n = signal.len() as i64;
    (0..n)
        .map(|i| {
            kernel
                .iter()
                .enumerate()
                .map(|(k, w)| w * signal[(i + k as i64 - r).clamp(0, n - 1) as usize])
                .sum()
        })
        .collect()
}

/// The strength of the inhibition: how much of the centre-surround difference the
/// perceived brightness adds (chosen so the bands read on a 0..255 axis).
pub const INHIBITION: f64 = 3.0;

/// Lateral inhibition: centre `C = I * G(w / 4)`, surround `S = I * G(w)`,
/// perceived `C + INHIBITION (C - S)` (a difference-of-Gaussians filter whose
/// weights sum to 1, so flat regions and linear ramps are seen as they are).
pub fn perceived(intensity: &[f64], kernel_width: f64) -> Vec<f64> {
    let c = convolve(intensity, &gaussian(kernel_width / 4.0));
    let s = convolve(intensity, &gaussian(kernel_width));
    c.iter()
        .zip(&s)
        .map(|(c, s)| c + INHIBITION * (c - s))
        .collect()
}

/// The derivative of `v` per pixel, a central difference over `2 h` pixels (wide
/// enough to average out the 8-bit steps of a shallow ramp).
pub fn derivative(v: &[f64], h: usize) -> Vec<f64> {
    let n = v.len();
    (0..n)
        .map(|i| {
            let (a, b) = (i.saturating_sub(h), (i + h).min(n - 1));
            (v[b] - v[a]) / (b - a).max(1) as f64
        })
        .collect()
}

/// A Mach band the perceived curve shows at a slope break.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Band {
    /// The edge's x (pixels).
    pub edge: f64,
    /// True where the ramp meets the brighter flat band (an overshoot).
    pub bright: bool,
    /// The perceived curve's extremum near the edge: x (pixel) and value.
    pub x: usize,
    pub value: f64,
    /// The flat band's rendered intensity beside it.
    pub flat: f64,
}

/// The whole figure.
pub struct Mach {
    pub facets: u32,
    pub kernel_width: f64,
    /// The rendered strip (the scanline drawn over it in the plot only).
    pub image: Image,
    pub row: u32,
    /// Along the scanline, per pixel, 0..255.
    pub intensity: Vec<f64>,
    pub derivative: Vec<f64>,
    pub perceived: Vec<f64>,
    pub edges: Vec<f64>,
    pub bands: Vec<Band>,
}

impl Mach {
    /// Renders the strip of `facets` bands with `renders` (its supersampling
    /// ignored: one sample a pixel keeps the edges sharp), samples the middle row.
    pub fn new(
        facets: u32,
        kernel_width: f64,
        lights: &[Light],
        renders: &super::super::Renders,
    ) -> Result<Mach, PlotError> {
        if !(2.0..=100.0).contains(&kernel_width) {
            return Err(PlotError::Invalid(format!(
                "kernel width {kernel_width} px: must be in [2, 100]"
            )));
        }
        let scene = strip_scene(facets, lights)?;
        let one = super::super::Renders { aa: 1, ..*renders };
        let image = one
            .render(&scene, "strip")
            .map_err(|e| PlotError::Invalid(e.to_string()))?;
        let row = image.height / 2;
        let intensity: Vec<f64> = (0..image.width)
            .map(|x| image.pixel(x, row)[0] as f64)
            .collect();
        let edges = edge_positions(&scene, facets);
        let perceived = perceived(&intensity, kernel_width);
        let bands = bands(&intensity, &perceived, &edges, kernel_width);
        Ok(Mach {
            facets,
            kernel_width,
            derivative: derivative(&intensity, 6),
            image,
            row,
            intensity,
            perceived,
            edges,
            bands,
        })
    }

    /// `x,intensity,derivative,perceived,edge` a pixel a row (`edge` is 1 on the
    /// pixel an edge falls in), then `# edges` and the edges' x.
    pub fn to_csv(&self) -> String {
        let mut s = String::from("x,intensity,derivative,perceived,edge\n");
        for x in 0..self.intensity.len() {
            let edge = self.edges.iter().any(|&e| e.floor() as usize == x);
            let _ = writeln!(
                s,
                "{x},{},{},{},{}",
                self.intensity[x], self.derivative[x], self.perceived[x], edge as u8
            );
        }
        s.push_str("# polygon edges (x in pixels)\n");
        for e in &self.edges {
            let _ = writeln!(s, "# {e}");
        }
        s
    }

    /// Each band's over- or undershoot, a line each.
    pub fn report(&self) -> String {
        let mut s = format!(
            "{} bands, kernel width {} px, scanline y = {}\n",
            self.facets, self.kernel_width, self.row
        );
        for b in &self.bands {
            let _ = writeln!(
                s,
                "edge at x = {:.1}: {} {:+.1} (perceived {:.1} at x = {}, flat band {:.0})",
                b.edge,
                if b.bright { "overshoot " } else { "undershoot" },
                b.value - b.flat,
                b.value,
                b.x,
                b.flat
            );
        }
        s
    }
}

/// The Mach bands at the edges where a ramp meets a flat band: the perceived
/// extremum within a kernel width on the flat side.
fn bands(intensity: &[f64], perceived: &[f64], edges: &[f64], w: f64) -> Vec<Band> {
    let n = intensity.len();
    let at = |x: f64| intensity[(x.round() as usize).min(n - 1)];
    let mut out = Vec::new();
    for &e in edges {
        let (left, right) = (at(e - 6.0), at(e + 6.0));
        let (l2, r2) = (at(e - 12.0), at(e + 12.0));
        let left_flat = (left - l2).abs() < 0.75;
        let right_flat = (right - r2).abs() < 0.75;
        if left_flat == right_flat {
            continue;
        }
        let flat = if left_flat { left } else { right };
        let other = if left_flat { right } else { left };
        let bright = flat > other;
        // search on the flat side, up to the kernel width from the edge
        let (lo, hi) = if left_flat {
            ((e - 1.5 * w).max(0.0), e + 2.0)
        } else {
            (e - 2.0, (e + 1.5 * w).min(n as f64 - 1.0))
        };
        let range = (lo.round() as usize)..=(hi.round() as usize).min(n - 1);
        let pick = range
            .map(|x| (x, perceived[x]))
            .fold(None, |best: Option<(usize, f64)>, c| match best {
                Some(b) if (bright && b.1 >= c.1) || (!bright && b.1 <= c.1) => Some(b),
                _ => Some(c),
            });
        if let Some((x, value)) = pick {
            out.push(Band {
                edge: e,
                bright,
                x,
                value,
                flat,
            });
        }
    }
    out
}

const WIDTH: u32 = 1200;
const LEFT: u32 = 90;
const TITLE_H: u32 = 84;
const CHART_H: u32 = 330;
const SLOPE_H: u32 = 200;

impl Plot for Mach {
    fn size(&self) -> (u32, u32) {
        (WIDTH, TITLE_H + self.image.height + 30 + CHART_H + SLOPE_H)
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> DrawResult<Vec<Inset>, DB> {
        root.draw(&Text::new(
            "Mach bands at the edges of Gouraud-shaded polygons".to_string(),
            (20, 12),
            font(28.0),
        ))?;
        root.draw(&Text::new(
            format!(
                "{} bands rendered by polyshade (Gouraud, one light); the eye's lateral inhibition (difference of Gaussians, {} px) sees stripes the pixels do not have",
                self.facets, self.kernel_width
            ),
            (20, 50),
            font(16.0).color(&RGBColor(85, 85, 90)),
        ))?;
        // the strip, its scanline marked
        let mut image = self.image.clone();
        for x in 0..image.width {
            if (x / 8) % 2 == 0 {
                for dy in [0, 1] {
                    image.set_pixel(x, self.row + dy, [213, 94, 0, 255]);
                }
            }
        }
        let y_image = TITLE_H as i32;
        let w = self.image.width as i32;
        root.draw(&Text::new(
            "scanline".to_string(),
            (14, y_image + self.row as i32 - 18),
            font(14.0).color(&oi::VERMILLION),
        ))?;
        root.draw(&Text::new(
            format!("y = {}", self.row),
            (14, y_image + self.row as i32 + 2),
            font(14.0).color(&oi::VERMILLION),
        ))?;
        for &e in &self.edges {
            let x = LEFT as i32 + e.round() as i32;
            root.draw(&PathElement::new(
                vec![
                    (x, y_image + self.image.height as i32),
                    (x, y_image + self.image.height as i32 + 8),
                ],
                INK.stroke_width(2),
            ))?;
        }
        let top = TITLE_H + self.image.height + 14;
        let (_, rest) = root.split_vertically(top);
        let (upper, lower) = rest.split_vertically(CHART_H);
        let n = self.intensity.len() as f64;
        let mut chart = ChartBuilder::on(&upper)
            .margin_left(LEFT as i32 - 70)
            .margin_right(WIDTH as i32 - LEFT as i32 - w)
            .margin_top(10)
            .x_label_area_size(0)
            .y_label_area_size(70)
            .build_cartesian_2d(0f64..n, 0f64..255f64)?;
        // the whole 0..255 range: the bands are small against it, as they are on
        // the screen
        chart
            .configure_mesh()
            .disable_x_mesh()
            .y_desc("intensity (0..255)")
            .y_label_formatter(&|y| format!("{y:.0}"))
            .label_style(font(14.0))
            .axis_desc_style(font(15.0))
            .light_line_style(RGBColor(240, 240, 240))
            .bold_line_style(RGBColor(220, 220, 220))
            .draw()?;
        for &e in &self.edges {
            chart.draw_series([DashedPathElement::new(
                vec![(e, 0.0), (e, 255.0)],
                3,
                4,
                RGBColor(150, 150, 150).stroke_width(1),
            )])?;
        }
        let xs = |v: &[f64]| -> Vec<(f64, f64)> {
            v.iter()
                .enumerate()
                .map(|(x, &y)| (x as f64 + 0.5, y))
                .collect()
        };
        chart
            .draw_series(LineSeries::new(
                xs(&self.intensity),
                oi::BLACK.stroke_width(2),
            ))?
            .label("rendered intensity (the pixels)")
            .legend(|(x, y)| {
                PathElement::new(vec![(x, y), (x + 24, y)], oi::BLACK.stroke_width(2))
            });
        chart
            .draw_series(LineSeries::new(
                xs(&self.perceived),
                oi::VERMILLION.stroke_width(2),
            ))?
            .label("perceived brightness (lateral inhibition)")
            .legend(|(x, y)| {
                PathElement::new(vec![(x, y), (x + 24, y)], oi::VERMILLION.stroke_width(2))
            });
        chart
            .draw_series(
                self.bands.iter().filter(|b| b.bright).map(|b| {
                    TriangleMarker::new((b.x as f64 + 0.5, b.value), 7, oi::BLUE.filled())
                }),
            )?
            .label("overshoot (bright band)")
            .legend(|(x, y)| TriangleMarker::new((x + 12, y), 6, oi::BLUE.filled()));
        chart
            .draw_series(
                self.bands.iter().filter(|b| !b.bright).map(|b| {
                    Circle::new((b.x as f64 + 0.5, b.value), 5, oi::BLUISH_GREEN.filled())
                }),
            )?
            .label("undershoot (dark band)")
            .legend(|(x, y)| Circle::new((x + 12, y), 5, oi::BLUISH_GREEN.filled()));
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .label_font(font(14.0))
            .background_style(WHITE.mix(0.9))
            .border_style(RGBColor(190, 190, 190))
            .draw()?;
        let top_slope = self.derivative.iter().fold(0.5f64, |a, &d| a.max(d.abs()));
        let mut slope = ChartBuilder::on(&lower)
            .margin_left(LEFT as i32 - 70)
            .margin_right(WIDTH as i32 - LEFT as i32 - w)
            .margin_top(6)
            .margin_bottom(8)
            .x_label_area_size(44)
            .y_label_area_size(70)
            .build_cartesian_2d(0f64..n, -0.15 * top_slope..top_slope * 1.8)?;
        slope
            .configure_mesh()
            .disable_x_mesh()
            .x_desc("x along the scanline (pixels); dashed: polygon edges")
            .y_desc("slope (levels per pixel)")
            .x_label_formatter(&|x| format!("{x:.0}"))
            .y_label_formatter(&|y| format!("{y:.1}"))
            .label_style(font(14.0))
            .axis_desc_style(font(15.0))
            .light_line_style(RGBColor(240, 240, 240))
            .bold_line_style(RGBColor(220, 220, 220))
            .draw()?;
        for &e in &self.edges {
            slope.draw_series([DashedPathElement::new(
                vec![(e, -0.15 * top_slope), (e, top_slope * 1.8)],
                3,
                4,
                RGBColor(150, 150, 150).stroke_width(1),
            )])?;
        }
        slope
            .draw_series(LineSeries::new(
                xs(&self.derivative),
                oi::BLUE.stroke_width(2),
            ))?
            .label("derivative of the intensity: constant per polygon, jumps at its edges")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], oi::BLUE.stroke_width(2)));
        slope
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .label_font(font(14.0))
            .background_style(WHITE.mix(0.9))
            .border_style(RGBColor(190, 190, 190))
            .draw()?;
        Ok(vec![Inset {
            x: LEFT as i32,
            y: y_image,
            image,
        }])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn renders() -> crate::figure::Renders {
        crate::figure::Renders {
            aa: 1,
            options: crate::render::RenderOptions {
                threads: Some(1),
                ..crate::render::RenderOptions::default()
            },
        }
    }

    fn mach() -> Mach {
        Mach::new(FACETS, KERNEL_WIDTH, &[], &renders()).unwrap()
    }

    /// The least-squares line through `(x, v[x])` for x in `range`.
    fn fit(v: &[f64], range: std::ops::Range<usize>) -> (f64, f64) {
        let n = range.len() as f64;
        let (mut sx, mut sy, mut sxx, mut sxy) = (0.0, 0.0, 0.0, 0.0);
        for x in range {
            let (xf, y) = (x as f64 + 0.5, v[x]);
            sx += xf;
            sy += y;
            sxx += xf * xf;
            sxy += xf * y;
        }
        let slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
        (slope, (sy - slope * sx) / n)
    }

    #[test]
    fn the_slope_breaks_exactly_at_the_polygon_edges() {
        let m = mach();
        assert_eq!(m.edges.len(), FACETS as usize - 1);
        let mut bounds = vec![0.0];
        bounds.extend(&m.edges);
        bounds.push(m.intensity.len() as f64);
        // a line through each polygon's pixels (away from its edges)
        let lines: Vec<(f64, f64)> = bounds
            .windows(2)
            .map(|w| fit(&m.intensity, (w[0] as usize + 4)..(w[1] as usize - 4)))
            .collect();
        for (k, &e) in m.edges.iter().enumerate() {
            let ((s0, c0), (s1, c1)) = (lines[k], lines[k + 1]);
            assert!((s0 - s1).abs() > 0.1, "edge {k}: no slope change {s0} {s1}");
            let meet = (c1 - c0) / (s0 - s1);
            assert!(
                (meet - e).abs() <= 1.0,
                "edge {k} at {e}: lines meet at {meet}"
            );
        }
    }

    #[test]
    fn perceived_overshoots_on_the_bright_side_and_undershoots_on_the_dark_side() {
        let m = mach();
        // every edge is a ramp meeting a flat band: one band each
        assert_eq!(m.bands.len(), m.edges.len());
        for b in &m.bands {
            let lo = (b.edge - KERNEL_WIDTH * 1.5).max(0.0) as usize;
            let hi = ((b.edge + KERNEL_WIDTH * 1.5) as usize).min(m.intensity.len() - 1);
            let window = &m.intensity[lo..=hi];
            if b.bright {
                assert!(b.value > b.flat + 2.0, "{b:?}");
                // the pixels never exceed the bright flat band
                assert!(window.iter().all(|&v| v <= b.flat), "{b:?}");
            } else {
                assert!(b.value < b.flat - 2.0, "{b:?}");
                assert!(window.iter().all(|&v| v >= b.flat), "{b:?}");
            }
        }
        assert!(m.bands.iter().any(|b| b.bright) && m.bands.iter().any(|b| !b.bright));
    }

    #[test]
    fn a_linear_ramp_is_perceived_as_it_is_away_from_the_ends() {
        let ramp: Vec<f64> = (0..200).map(|x| x as f64).collect();
        let p = perceived(&ramp, 10.0);
        for x in 50..150 {
            assert!((p[x] - ramp[x]).abs() < 1e-9, "{x}: {}", p[x]);
        }
    }

    #[test]
    fn csv_has_a_row_per_pixel_and_the_edges() {
        let m = mach();
        let csv = m.to_csv();
        assert!(csv.starts_with("x,intensity,derivative,perceived,edge\n"));
        let rows = csv.lines().filter(|l| !l.starts_with('#')).count();
        assert_eq!(rows, 1 + STRIP.0 as usize);
        assert_eq!(
            csv.lines().filter(|l| l.starts_with("# ")).count(),
            m.edges.len() + 1
        );
    }

    #[test]
    fn bad_parameters_are_refused() {
        let r = renders();
        assert!(Mach::new(1, KERNEL_WIDTH, &[], &r).is_err());
        assert!(Mach::new(FACETS, f64::NAN, &[], &r).is_err());
        assert!(Mach::new(FACETS, 0.5, &[], &r).is_err());
    }
}

//! `polyshade figure refraction`: what happens to a ray at a smooth interface. Two
//! rows, one per direction (n1 into n2, then back from n2 into n1): a Snell diagram
//! of rays at several angles of incidence, each split into a reflected and a
//! transmitted ray whose width and opacity are their Fresnel share (or totally
//! internally reflected beyond the critical angle, which is marked), and beside it
//! the reflectances R_s, R_p, their mean R and Schlick's approximation against the
//! angle of incidence. Every value comes from [`crate::optics`].

use super::okabe_ito::{self as oi, SERIES};
use super::{font, DrawResult, Inset, Plot, PlotError, INK};
use crate::optics;
use glam::DVec3;
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::fmt::Write as _;

/// The angles of incidence (degrees) of the diagram's rays.
pub const RAY_ANGLES: [f64; 6] = [10.0, 25.0, 40.0, 55.0, 70.0, 85.0];

/// The sweep's step in degrees.
pub const STEP_DEG: f64 = 0.25;

/// One angle of incidence from `n1` into `n2`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FresnelRow {
    pub angle_deg: f64,
    pub rs: f64,
    pub rp: f64,
    /// Unpolarized reflectance, `(R_s + R_p) / 2`.
    pub r: f64,
    pub schlick: f64,
    /// The transmitted angle, `None` under total internal reflection.
    pub transmitted_deg: Option<f64>,
}

/// The reflectances and the transmitted angle at `angle_deg` from `n1` into `n2`.
pub fn row(angle_deg: f64, n1: f64, n2: f64) -> FresnelRow {
    let cos_i = angle_deg.to_radians().cos();
    let (rs, rp) = optics::fresnel_polarized(cos_i, n1, n2);
    FresnelRow {
        angle_deg,
        rs,
        rp,
        r: optics::fresnel_dielectric(cos_i, n1, n2),
        schlick: optics::fresnel_schlick(cos_i, n1, n2),
        transmitted_deg: optics::transmitted_cos(cos_i, n1, n2).map(|c| c.acos().to_degrees()),
    }
}

/// One direction of travel: the media, the critical and Brewster angles, and the
/// sweep from 0 to 90 degrees (with the critical angle itself as a row).
#[derive(Clone, Debug, PartialEq)]
pub struct Direction {
    pub n1: f64,
    pub n2: f64,
    pub critical_deg: Option<f64>,
    pub brewster_deg: f64,
    pub rows: Vec<FresnelRow>,
}

impl Direction {
    pub fn new(n1: f64, n2: f64) -> Direction {
        let critical_deg = optics::critical_angle(n1, n2).map(f64::to_degrees);
        let steps = (90.0 / STEP_DEG).round() as u32;
        let mut angles: Vec<f64> = (0..=steps).map(|k| k as f64 * STEP_DEG).collect();
        if let Some(c) = critical_deg {
            angles.push(c);
            angles.sort_by(f64::total_cmp);
            angles.dedup();
        }
        Direction {
            n1,
            n2,
            critical_deg,
            brewster_deg: optics::brewster_angle(n1, n2).to_degrees(),
            rows: angles.into_iter().map(|a| row(a, n1, n2)).collect(),
        }
    }
}

/// The whole figure: both directions through the interface between `n1` and `n2`.
#[derive(Clone, Debug, PartialEq)]
pub struct Refraction {
    pub forward: Direction,
    pub backward: Direction,
}

impl Refraction {
    /// The figure for media `n1` (where the light starts) and `n2`, both finite and
    /// in [1, 10].
    pub fn new(n1: f64, n2: f64) -> Result<Refraction, PlotError> {
        for (name, n) in [("n1", n1), ("n2", n2)] {
            if !(1.0..=10.0).contains(&n) {
                return Err(PlotError::Invalid(format!(
                    "refractive index {name} = {n}: must be in [1, 10]"
                )));
            }
        }
        Ok(Refraction {
            forward: Direction::new(n1, n2),
            backward: Direction::new(n2, n1),
        })
    }

    /// The data as CSV: `n1,n2,angle_deg,R_s,R_p,R,schlick,transmitted_deg`, both
    /// directions; the transmitted angle is empty under total internal reflection.
    pub fn to_csv(&self) -> String {
        let mut s = String::from("n1,n2,angle_deg,R_s,R_p,R,schlick,transmitted_deg\n");
        for d in [&self.forward, &self.backward] {
            for r in &d.rows {
                let _ = writeln!(
                    s,
                    "{},{},{},{},{},{},{},{}",
                    d.n1,
                    d.n2,
                    r.angle_deg,
                    r.rs,
                    r.rp,
                    r.r,
                    r.schlick,
                    super::csv_number(r.transmitted_deg)
                );
            }
        }
        s
    }

    /// A few numbers for the terminal: R0, the Brewster and critical angles, and
    /// Schlick's worst error, per direction.
    pub fn report(&self) -> String {
        let mut s = String::new();
        for d in [&self.forward, &self.backward] {
            let worst = d
                .rows
                .iter()
                .map(|r| ((r.schlick - r.r).abs(), r.angle_deg))
                .fold((0.0, 0.0), |a, b| if b.0 > a.0 { b } else { a });
            let _ = writeln!(
                s,
                "{} -> {}: R(0) = {:.4}, Brewster {:.2} deg, critical {}, Schlick max error {:.4} at {:.2} deg",
                d.n1,
                d.n2,
                d.rows[0].r,
                d.brewster_deg,
                d.critical_deg
                    .map(|c| format!("{c:.4} deg"))
                    .unwrap_or_else(|| "none".into()),
                worst.0,
                worst.1
            );
        }
        s
    }
}

/// The name of a medium of index `n` for the diagram.
fn medium_name(n: f64) -> String {
    let known = [
        (optics::IOR_AIR, "air"),
        (optics::IOR_WATER, "water"),
        (optics::IOR_GLASS, "glass"),
    ];
    match known.iter().find(|(k, _)| (k - n).abs() < 1e-9) {
        Some((_, name)) => format!("n = {n} ({name})"),
        None => format!("n = {n}"),
    }
}

/// The fill of a medium: denser media a deeper blue.
fn medium_fill(n: f64, lo: f64, hi: f64) -> RGBColor {
    let t = if hi > lo { (n - lo) / (hi - lo) } else { 0.0 };
    let mix = |a: f64, b: f64| (a + (b - a) * t).round() as u8;
    RGBColor(mix(250.0, 205.0), mix(250.0, 228.0), mix(250.0, 245.0))
}

const WIDTH: u32 = 1400;
const ROW_H: u32 = 500;
const TITLE_H: u32 = 56;

impl Plot for Refraction {
    fn size(&self) -> (u32, u32) {
        (WIDTH, TITLE_H + 2 * ROW_H)
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> DrawResult<Vec<Inset>, DB> {
        let (title, body) = root.split_vertically(TITLE_H);
        title.draw(&Text::new(
            "Reflection and refraction at a smooth interface (Snell, Fresnel)",
            (20, 14),
            font(28.0),
        ))?;
        let (top, bottom) = body.split_vertically(ROW_H);
        for (area, d) in [(top, &self.forward), (bottom, &self.backward)] {
            let (left, right) = area.split_horizontally(ROW_H);
            diagram(&left, d)?;
            curves(&right, d)?;
        }
        Ok(Vec::new())
    }
}

/// Stroke width and opacity for a ray carrying `share` of the incident light.
fn ray_style(color: RGBColor, share: f64) -> ShapeStyle {
    let share = share.clamp(0.0, 1.0);
    color
        .mix(0.2 + 0.8 * share)
        .stroke_width(1 + (5.0 * share).round() as u32)
}

/// The Snell diagram of `d`: the interface along y = 0, medium n1 above.
fn diagram<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, d: &Direction) -> DrawResult<(), DB> {
    let area = area.margin(10, 10, 20, 10);
    let mut chart = ChartBuilder::on(&area)
        .caption(
            format!("rays from n1 = {} into n2 = {}", d.n1, d.n2),
            font(20.0),
        )
        .build_cartesian_2d(-1.15f64..1.15f64, -1.15f64..1.15f64)?;
    let (lo, hi) = (d.n1.min(d.n2), d.n1.max(d.n2));
    chart.draw_series([
        Rectangle::new(
            [(-1.15, 0.0), (1.15, 1.15)],
            medium_fill(d.n1, lo, hi).filled(),
        ),
        Rectangle::new(
            [(-1.15, -1.15), (1.15, 0.0)],
            medium_fill(d.n2, lo, hi).filled(),
        ),
    ])?;
    chart.draw_series([PathElement::new(
        vec![(-1.15, 0.0), (1.15, 0.0)],
        INK.stroke_width(2),
    )])?;
    chart.draw_series([DashedPathElement::new(
        vec![(0.0, 1.1), (0.0, -1.1)],
        6,
        5,
        RGBColor(120, 120, 120).stroke_width(1),
    )])?;
    let label = font(15.0);
    chart.draw_series([
        Text::new(
            format!("n1: {}", medium_name(d.n1)),
            (-1.1, 1.08),
            label.clone(),
        ),
        Text::new(
            format!("n2: {}", medium_name(d.n2)),
            (-1.1, -0.98),
            label.clone(),
        ),
        Text::new("normal".to_string(), (0.03, 1.14), font(13.0)),
    ])?;
    let n = DVec3::Y;
    for (k, &deg) in RAY_ANGLES.iter().enumerate() {
        let color = SERIES[k % SERIES.len()];
        let theta = deg.to_radians();
        let s = DVec3::new(-theta.sin(), theta.cos(), 0.0);
        let r = optics::reflect(s, n);
        let cos_i = s.dot(n);
        let refl = optics::fresnel_dielectric(cos_i, d.n1, d.n2);
        // incident: from s towards the origin, with an arrowhead halfway
        chart.draw_series([PathElement::new(
            vec![(s.x, s.y), (0.0, 0.0)],
            color.stroke_width(3),
        )])?;
        let (mx, my) = (s.x * 0.5, s.y * 0.5);
        let (ux, uy) = (-s.x * 0.06, -s.y * 0.06);
        chart.draw_series([Polygon::new(
            vec![
                (mx + ux, my + uy),
                (mx - ux - uy * 0.6, my - uy + ux * 0.6),
                (mx - ux + uy * 0.6, my - uy - ux * 0.6),
            ],
            color.filled(),
        )])?;
        chart.draw_series([Text::new(
            format!("{deg:.0}°"),
            (s.x * 1.04 - 0.07, s.y * 1.04 + 0.06),
            font(14.0).color(&color),
        )])?;
        chart.draw_series([PathElement::new(
            vec![(0.0, 0.0), (r.x, r.y)],
            ray_style(color, refl),
        )])?;
        let tir = optics::refract(s, n, d.n1, d.n2);
        let reflected_label = if tir.is_total_internal_reflection() {
            "TIR 100%".to_string()
        } else {
            format!("{:.0}%", refl * 100.0)
        };
        chart.draw_series([Text::new(
            reflected_label,
            (r.x * 1.02 + 0.01, r.y * 1.02 + 0.05),
            font(13.0).color(&color),
        )])?;
        if let Some(t) = tir.direction() {
            chart.draw_series([PathElement::new(
                vec![(0.0, 0.0), (t.x, t.y)],
                ray_style(color, 1.0 - refl),
            )])?;
            chart.draw_series([Text::new(
                format!("{:.0}°", t.x.asin().to_degrees()),
                (t.x * 1.03 + 0.01, t.y * 1.03),
                font(13.0).color(&color),
            )])?;
        }
    }
    if let Some(c) = d.critical_deg {
        let theta = c.to_radians();
        let (x, y) = (-theta.sin(), theta.cos());
        chart.draw_series([DashedPathElement::new(
            vec![(x * 1.1, y * 1.1), (0.0, 0.0), (1.1, 0.0)],
            4,
            4,
            INK.stroke_width(2),
        )])?;
        chart.draw_series([Text::new(
            format!("dashed: critical angle θc = {c:.1}°"),
            (-1.1, -0.12),
            font(14.0),
        )])?;
    }
    chart.draw_series([Text::new(
        "width and opacity: Fresnel share of the light".to_string(),
        (-1.1, -1.1),
        font(12.0).color(&RGBColor(90, 90, 95)),
    )])?;
    Ok(())
}

/// R_s, R_p, R and Schlick's approximation of `d` against the angle of incidence.
fn curves<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, d: &Direction) -> DrawResult<(), DB> {
    let area = area.margin(10, 20, 10, 40);
    let mut chart = ChartBuilder::on(&area)
        .caption(
            format!("Fresnel reflectance from n1 = {} into n2 = {}", d.n1, d.n2),
            font(20.0),
        )
        .x_label_area_size(48)
        .y_label_area_size(64)
        .build_cartesian_2d(0f64..90f64, 0f64..1.02f64)?;
    chart
        .configure_mesh()
        .x_desc("angle of incidence θi (degrees)")
        .y_desc("reflectance (fraction of the incident power)")
        .x_labels(10)
        .y_labels(6)
        .x_label_formatter(&|x| format!("{x:.0}"))
        .y_label_formatter(&|y| format!("{y:.1}"))
        .label_style(font(15.0))
        .axis_desc_style(font(16.0))
        .light_line_style(RGBColor(235, 235, 235))
        .bold_line_style(RGBColor(215, 215, 215))
        .draw()?;
    let pts = |f: fn(&FresnelRow) -> f64| d.rows.iter().map(move |r| (r.angle_deg, f(r)));
    chart
        .draw_series(LineSeries::new(pts(|r| r.rs), oi::BLUE.stroke_width(2)))?
        .label("R_s (s-polarized)")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], oi::BLUE.stroke_width(2)));
    chart
        .draw_series(LineSeries::new(
            pts(|r| r.rp),
            oi::VERMILLION.stroke_width(2),
        ))?
        .label("R_p (p-polarized)")
        .legend(|(x, y)| {
            PathElement::new(vec![(x, y), (x + 24, y)], oi::VERMILLION.stroke_width(2))
        });
    chart
        .draw_series(LineSeries::new(pts(|r| r.r), oi::BLACK.stroke_width(3)))?
        .label("R = (R_s + R_p) / 2, unpolarized")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], oi::BLACK.stroke_width(3)));
    let schlick = oi::BLUISH_GREEN.stroke_width(3);
    chart
        .draw_series(DashedLineSeries::new(pts(|r| r.schlick), 8, 5, schlick))?
        .label("Schlick: R0 + (1 - R0)(1 - cos)^5")
        .legend(move |(x, y)| DashedPathElement::new(vec![(x, y), (x + 24, y)], 6, 3, schlick));
    let marker = RGBColor(90, 90, 95);
    if d.brewster_deg < 90.0 {
        let b = d.brewster_deg;
        chart.draw_series([DashedPathElement::new(
            vec![(b, 0.0), (b, 0.6)],
            4,
            4,
            marker.stroke_width(1),
        )])?;
        // left of its line when the critical angle's steep rise is to the right
        let (x, anchor) = if d.critical_deg.is_some() {
            (b - 0.8, Pos::new(HPos::Right, VPos::Top))
        } else {
            (b + 0.8, Pos::new(HPos::Left, VPos::Top))
        };
        chart.draw_series([Text::new(
            format!("Brewster {b:.1}°: R_p = 0"),
            (x, 0.62),
            font(14.0).color(&oi::VERMILLION).pos(anchor),
        )])?;
    }
    if let Some(c) = d.critical_deg {
        chart.draw_series([DashedPathElement::new(
            vec![(c, 0.0), (c, 1.0)],
            4,
            4,
            INK.stroke_width(2),
        )])?;
        chart.draw_series([Text::new(
            format!("θc = {c:.2}°: total internal reflection, R = 1"),
            (c + 0.8, 0.92),
            font(14.0),
        )])?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::Coordinate(20, 30))
        .label_font(font(15.0))
        .background_style(WHITE.mix(0.9))
        .border_style(RGBColor(190, 190, 190))
        .draw()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_critical_angle_is_asin_n2_over_n1_and_beyond_it_everything_reflects() {
        let f = Refraction::new(1.0, 1.5).unwrap();
        assert_eq!(f.forward.critical_deg, None);
        assert!(f.forward.rows.iter().all(|r| r.transmitted_deg.is_some()));
        let back = &f.backward;
        let c = back.critical_deg.unwrap();
        let exact = (1.0f64 / 1.5).asin().to_degrees();
        assert!((c - exact).abs() < 1e-6, "{c} vs {exact}");
        // the sweep changes over from transmitted to totally reflected at c, to 1e-6 deg
        let below = row(c - 1e-6, 1.5, 1.0);
        let above = row(c + 1e-6, 1.5, 1.0);
        assert!(below.transmitted_deg.is_some() && below.r < 1.0);
        assert_eq!(above.transmitted_deg, None);
        for r in &back.rows {
            if r.angle_deg > c {
                assert_eq!(r.transmitted_deg, None, "{}", r.angle_deg);
                assert_eq!((r.rs, r.rp, r.r, r.schlick), (1.0, 1.0, 1.0, 1.0));
            } else if r.angle_deg < c - 1e-9 {
                assert!(r.transmitted_deg.is_some(), "{}", r.angle_deg);
                assert!(r.r < 1.0);
            }
        }
        assert!(back.rows.iter().any(|r| r.angle_deg == c));
    }

    #[test]
    fn schlick_is_within_its_known_error_and_snell_holds() {
        // optics' own bound for Schlick: under 0.04 for glass both ways, under 0.01
        // where the cosine it uses is at least cos 45 deg
        for (n1, n2) in [(1.0, 1.5), (1.5, 1.0)] {
            let d = Direction::new(n1, n2);
            for r in &d.rows {
                assert!((r.schlick - r.r).abs() < 0.04, "{n1}->{n2} {r:?}");
                let c_eff = if n1 > n2 {
                    r.transmitted_deg
                } else {
                    Some(r.angle_deg)
                };
                if c_eff.is_some_and(|a| a <= 45.0) {
                    assert!((r.schlick - r.r).abs() < 0.01, "{n1}->{n2} {r:?}");
                }
                if let Some(t) = r.transmitted_deg {
                    let (si, st) = (r.angle_deg.to_radians().sin(), t.to_radians().sin());
                    assert!((n1 * si - n2 * st).abs() < 1e-9, "{r:?}");
                }
            }
            // normal incidence: R0 = 4 percent, no polarization difference
            assert!((d.rows[0].r - 0.04).abs() < 1e-12 && d.rows[0].rs == d.rows[0].rp);
        }
    }

    #[test]
    fn csv_has_a_row_per_angle_and_empty_transmitted_angles_under_tir() {
        let f = Refraction::new(1.0, 1.5).unwrap();
        let csv = f.to_csv();
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(
            lines[0],
            "n1,n2,angle_deg,R_s,R_p,R,schlick,transmitted_deg"
        );
        assert_eq!(
            lines.len(),
            1 + f.forward.rows.len() + f.backward.rows.len()
        );
        assert!(lines.iter().all(|l| l.split(',').count() == 8));
        let last = lines.last().unwrap();
        assert!(
            last.starts_with("1.5,1,90,1,1,1,1,") && last.ends_with(','),
            "{last}"
        );
    }

    #[test]
    fn bad_indices_are_refused() {
        assert!(Refraction::new(0.5, 1.5).is_err());
        assert!(Refraction::new(1.0, f64::NAN).is_err());
    }

    #[test]
    fn the_plot_draws_as_png_and_svg() {
        let f = Refraction::new(1.0, 1.5).unwrap();
        let image = super::super::raster(&f).unwrap();
        assert_eq!((image.width, image.height), f.size());
        // not blank: the diagram's rays and the curves' ink
        let dark = image.data.chunks_exact(4).filter(|p| p[0] < 100).count();
        assert!(dark > 5000, "{dark}");
        let svg = super::super::encode(&f, super::super::Format::Svg).unwrap();
        let svg = String::from_utf8(svg).unwrap();
        assert!(svg.contains("DejaVu Sans") && svg.contains("Brewster"));
    }
}

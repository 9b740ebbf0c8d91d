//! `shading`: flat, GL_FLAT, Gouraud and Phong shading of the same mesh, and
//! optionally a row of heat maps of each one's difference from Phong.

use super::heat::{difference, heat_map};
use super::{
    describe, require_objects, shading_name, ColorBar, Figure, FigureError, Panel, Renders, Row,
};
use crate::scene::{Scene, Shading};

/// The panels, left to right.
pub const MODES: [Shading; 4] = [
    Shading::Flat,
    Shading::FlatProvoking,
    Shading::Gouraud,
    Shading::Phong,
];

/// `scene` with every object under `shading`.
pub fn with_shading(scene: &Scene, shading: Shading) -> Scene {
    let mut s = scene.clone();
    for o in &mut s.objects {
        o.shading = shading;
    }
    s
}

/// The four modes in a row; with `diff`, a second row of heat maps of
/// max-channel |mode − Phong| with a color bar, scaled to the largest difference.
pub fn figure(base: &Scene, renders: &Renders, diff: bool) -> Result<Figure, FigureError> {
    require_objects(base)?;
    let panels = MODES
        .iter()
        .map(|&m| renders.panel(&with_shading(base, m), None, shading_name(m)))
        .collect::<Result<Vec<_>, _>>()?;
    let mut rows = vec![Row {
        label: None,
        panels,
    }];
    let mut color_bar = None;
    if diff {
        let phong = &rows[0].panels[3].image;
        let diffs: Vec<_> = rows[0].panels[..3]
            .iter()
            .map(|p| difference(&p.image, phong).unwrap_or_default())
            .collect();
        let max = diffs
            .iter()
            .flatten()
            .flatten()
            .copied()
            .max()
            .unwrap_or(0)
            .max(1)
            .div_ceil(8)
            * 8;
        // (a multiple of 8: the color bar's four ticks fall on whole levels)
        let max = max as f32;
        let maps = rows[0].panels[..3]
            .iter()
            .zip(&diffs)
            .map(|(p, d)| Panel {
                label: format!("|{} − Phong|", p.label),
                name: format!("diff-{}", p.name),
                image: heat_map(d, phong.width, phong.height, max),
            })
            .collect();
        rows.push(Row {
            label: None,
            panels: maps,
        });
        color_bar = Some(ColorBar {
            title: "largest channel difference (of 255)".into(),
            max,
        });
    }
    Ok(Figure {
        title: "Flat, GL_FLAT, Gouraud and Phong shading of one mesh".into(),
        rows,
        caption: format!(
            "{}; flat: face normal at the centroid, flat-gl: the last vertex's color, Gouraud: vertex colors interpolated, Phong: normals interpolated",
            describe(base)
        ),
        color_bar,
    })
}

/// The mean over covered pixels of each mode's largest-channel |mode − Phong|,
/// of 255, a line per mode, from the figure's first row.
pub fn format_report(figure: &Figure) -> String {
    let Some(row) = figure.rows.first() else {
        return String::new();
    };
    let Some(phong) = row.panels.last() else {
        return String::new();
    };
    let mut s = String::from("mode      mean|mode-phong|  max|mode-phong|\n");
    for p in &row.panels[..row.panels.len() - 1] {
        let d = difference(&p.image, &phong.image).unwrap_or_default();
        let max = d.iter().flatten().max().copied().unwrap_or(0);
        s += &format!(
            "{:<8}  {:>16.3}  {:>15}\n",
            p.name,
            super::heat::mean(&d),
            max
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::super::test_scene::{renders, sphere};
    use super::*;

    #[test]
    fn the_diff_row_is_zero_nowhere_but_grows_from_phong() {
        let base = sphere(10, 5, 48);
        let f = figure(&base, &renders(1), true).unwrap();
        let names: Vec<&str> = f.panels().map(|p| p.name.as_str()).collect();
        assert_eq!(
            names,
            [
                "flat",
                "flat-gl",
                "gouraud",
                "phong",
                "diff-flat",
                "diff-flat-gl",
                "diff-gouraud"
            ]
        );
        let bar = f.color_bar.as_ref().unwrap();
        assert!(bar.max > 8.0, "{}", bar.max);
        // flat differs from Phong more than Gouraud does
        let phong = &f.rows[0].panels[3].image;
        let mean = |i: usize| {
            super::super::heat::mean(&difference(&f.rows[0].panels[i].image, phong).unwrap())
        };
        assert!(mean(0) > mean(2), "{} {}", mean(0), mean(2));
        assert!(figure(&base, &renders(1), false)
            .unwrap()
            .color_bar
            .is_none());
    }
}

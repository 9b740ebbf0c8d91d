//! `wireframe`: a render with its triangle edges drawn over it, depth-tested
//! against the image ([`super::overlay`]).

use super::overlay::{draw_lines, edges};
use super::{describe, require_objects, Figure, FigureError, Panel, Renders, Row};
use crate::scene::Scene;

/// The edges' color: near black, readable over any shading.
pub const EDGE_COLOR: [u8; 3] = [20, 20, 24];

/// One panel: the render and its edges, one pixel wide.
pub fn figure(base: &Scene, renders: &Renders) -> Result<Figure, FigureError> {
    require_objects(base)?;
    let mut image = renders.render(base, "wireframe")?;
    draw_lines(&mut image, base, renders.aa, &edges(base, EDGE_COLOR), 1.0);
    Ok(Figure {
        title: "The triangles behind the shading".into(),
        rows: vec![Row {
            label: None,
            panels: vec![Panel {
                label: "wireframe".into(),
                name: "wireframe".into(),
                image,
            }],
        }],
        caption: format!("{}; edges depth-tested against the image", describe(base)),
        color_bar: None,
    })
}

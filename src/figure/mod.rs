//! The lecture's figures: sheets of labelled panels, each panel a render of one
//! state of a scene (the same image `polyshade render` gives for that state), laid
//! out in rows and columns with titles and a caption that names the model and its
//! parameters.
//!
//! A figure kind is a function from a base [`Scene`] (what the user's input and
//! options resolve to) to a [`Figure`]: it varies one thing across the panels (the
//! lighting terms, the shading mode, the specular model and exponent, the
//! tessellation) and renders each state with [`Renders`]. [`sheet::compose`] lays a
//! figure out into one image. Nothing here touches files: the command line writes
//! the sheet and the panels.
//!
//! A new kind (a plot, say) is one more module that returns a [`Figure`]; a panel is
//! any [`Image`], so a plot drawn by another crate is a panel like a render.

pub mod heat;
pub mod highlight;
pub mod normals;
pub mod overlay;
pub mod plot;
pub mod shading;
pub mod sheet;
pub mod specular;
pub mod terms;
pub mod tessellation;
pub mod text;
pub mod wireframe;

use crate::image::Image;
use crate::lighting::Specular;
use crate::render::{render_supersampled, RenderError, RenderOptions};
use crate::scene::{Scene, Shading};

/// One labelled image of a figure.
#[derive(Clone, Debug)]
pub struct Panel {
    /// The title drawn above the panel.
    pub label: String,
    /// The file stem the panel is written under (`--panels DIR`): the row's and the
    /// panel's labels, [`slug`]ged.
    pub name: String,
    pub image: Image,
}

/// A row of panels with an optional label drawn to its left.
#[derive(Clone, Debug, Default)]
pub struct Row {
    pub label: Option<String>,
    pub panels: Vec<Panel>,
}

/// A color scale drawn under the panels: what a heat map's colors mean.
#[derive(Clone, Debug, PartialEq)]
pub struct ColorBar {
    /// What the scale measures, e.g. `|difference| (of 255)`.
    pub title: String,
    /// The value at the scale's top end (the bottom is 0).
    pub max: f32,
}

/// A whole figure before layout.
#[derive(Clone, Debug, Default)]
pub struct Figure {
    pub title: String,
    pub rows: Vec<Row>,
    /// The line under the panels: the model and its parameters.
    pub caption: String,
    pub color_bar: Option<ColorBar>,
}

impl Figure {
    /// Every panel, row by row.
    pub fn panels(&self) -> impl Iterator<Item = &Panel> {
        self.rows.iter().flat_map(|r| r.panels.iter())
    }
}

/// Why a figure could not be made.
#[derive(Debug, thiserror::Error, PartialEq)]
#[non_exhaustive]
pub enum FigureError {
    #[error("panel '{panel}': {source}")]
    Render {
        panel: String,
        #[source]
        source: RenderError,
    },
    #[error("the scene has no objects to show")]
    NoObjects,
    #[error("{0}")]
    Invalid(String),
}

/// How panels are rendered: supersampling factor and render options (thread
/// count, SIMD width), none of which changes a pixel but the factor.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Renders {
    pub aa: u32,
    pub options: RenderOptions,
}

impl Renders {
    /// Renders one panel's scene, as `polyshade render` would with `--aa` `aa`.
    pub fn render(&self, scene: &Scene, panel: &str) -> Result<Image, FigureError> {
        render_supersampled(scene, self.aa, &self.options)
            .map(|r| r.image)
            .map_err(|source| FigureError::Render {
                panel: panel.to_string(),
                source,
            })
    }

    /// A labelled panel of `scene`; `row` (if any) goes into its file name.
    pub fn panel(
        &self,
        scene: &Scene,
        row: Option<&str>,
        label: &str,
    ) -> Result<Panel, FigureError> {
        Ok(Panel {
            label: label.to_string(),
            name: panel_name(row, label),
            image: self.render(scene, label)?,
        })
    }
}

/// The file stem of a panel: its row's and its own label, [`slug`]ged.
pub fn panel_name(row: Option<&str>, label: &str) -> String {
    match row {
        Some(r) => format!("{}-{}", slug(r), slug(label)),
        None => slug(label),
    }
}

/// A label as a file stem: lower-case ASCII letters and digits, runs of anything
/// else one `-` (Greek α spelled `a`), e.g. `Blinn-Phong (n·h)^4α` → `blinn-phong-n-h-4a`.
pub fn slug(label: &str) -> String {
    let mut s = String::new();
    for c in label.chars() {
        let c = match c {
            'α' => 'a',
            c => c.to_ascii_lowercase(),
        };
        if c.is_ascii_alphanumeric() || c == '.' && s.ends_with(|p: char| p.is_ascii_digit()) {
            s.push(c);
        } else if !s.is_empty() && !s.ends_with('-') {
            s.push('-');
        }
    }
    while s.ends_with('-') || s.ends_with('.') {
        s.pop();
    }
    if s.is_empty() {
        s.push_str("panel");
    }
    s
}

/// The model's name as the lecture writes it.
pub fn specular_name(s: Specular) -> &'static str {
    match s {
        Specular::BlinnPhong => "Blinn-Phong",
        Specular::Phong => "Phong",
    }
}

/// The shading mode's name as a label.
pub fn shading_name(s: Shading) -> &'static str {
    match s {
        Shading::Flat => "flat",
        Shading::FlatProvoking => "flat-gl",
        Shading::Gouraud => "Gouraud",
        Shading::Phong => "Phong",
    }
}

/// A number as a label writes it: integers without a fraction, else up to 3 digits.
pub fn number(v: f32) -> String {
    if v.fract() == 0.0 && v.abs() < 1e7 {
        format!("{}", v as i64)
    } else {
        let s = format!("{v:.3}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    }
}

/// The caption's description of a scene's model: `Blinn-Phong, s = 20, 2 lights`
/// (the first object's shininess), and the triangle count when there is one object.
pub fn describe(scene: &Scene) -> String {
    let mut parts = vec![specular_name(scene.specular).to_string()];
    if let Some(o) = scene.objects.first() {
        parts.push(format!("s = {}", number(o.material.shininess)));
    }
    let n = scene.lights.len();
    parts.push(format!("{n} light{}", if n == 1 { "" } else { "s" }));
    if let [o] = scene.objects.as_slice() {
        parts.push(format!("{} triangles", o.mesh.triangle_count()));
    }
    parts.join(", ")
}

/// Checks that a figure has something to vary.
pub(crate) fn require_objects(scene: &Scene) -> Result<(), FigureError> {
    if scene.objects.is_empty() {
        return Err(FigureError::NoObjects);
    }
    Ok(())
}

#[cfg(test)]
pub(crate) mod test_scene {
    //! A small scene for the figure tests: a uv sphere under two lights.
    use crate::autoframe::Orbit;
    use crate::render::RenderOptions;
    use crate::scene::Scene;

    pub fn sphere(slices: u32, stacks: u32, size: u32) -> Scene {
        super::defaults::sphere_scene(slices, stacks, size, size, &Orbit::default(), 35.0).unwrap()
    }

    pub fn renders(threads: usize) -> super::Renders {
        super::Renders {
            aa: 1,
            options: RenderOptions {
                threads: Some(threads),
                ..RenderOptions::default()
            },
        }
    }
}

pub mod defaults;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slugs_are_file_stems() {
        assert_eq!(slug("Blinn-Phong (n·h)^4α"), "blinn-phong-n-h-4a");
        assert_eq!(slug("α = 5"), "a-5");
        assert_eq!(slug("α = 0.5"), "a-0.5");
        assert_eq!(slug("flat-gl"), "flat-gl");
        assert_eq!(slug("  "), "panel");
        assert_eq!(panel_name(Some("Phong"), "α = 20"), "phong-a-20");
    }

    #[test]
    fn captions_name_the_model() {
        let s = test_scene::sphere(8, 4, 16);
        assert_eq!(describe(&s), "Blinn-Phong, s = 20, 2 lights, 48 triangles");
    }
}

//! Named material presets: the classic OpenGL material table.
//!
//! The metals, the gems, black plastic and black rubber are Table 7 ("Parameters for
//! Common Materials") of McReynolds & Blythe, *Advanced Graphics Programming Using
//! OpenGL* (also the SIGGRAPH course notes of the same name), which gives
//! GL_SHININESS directly in GL units and an alpha for the gems. The coloured plastics
//! and rubbers are the table of Mark J. Kilgard's `teapots.c` demo (SGI, 1994), which
//! gives shininess as a fraction of 128: GL shininess = table value * 128 (0.25 -> 32,
//! 0.078125 -> 10). Both tables agree on black plastic and black rubber.
//!
//! Neither table has a blue plastic or rubber: `blue_plastic` and `blue_rubber` are
//! derived here from `red_plastic` and `red_rubber` by exchanging the red and blue
//! channels, and are marked as such in [`preset_names`]'s documentation.
//!
//! Emission is GL's default (0, 0, 0, 1) throughout. `default` is OpenGL's default
//! material ([`Material::default`]); `matte` is the same values under a descriptive
//! name (GL's default material has no specular term, so it is already matte).

use crate::lighting::Material;
use glam::Vec4;

/// One row of the table: ambient, diffuse, specular (RGB), alpha, GL shininess.
type Row = (&'static str, [f32; 3], [f32; 3], [f32; 3], f32, f32);

#[rustfmt::skip]
const TABLE: &[Row] = &[
    // McReynolds & Blythe, Table 7 (shininess in GL units).
    ("brass", [0.329412, 0.223529, 0.027451], [0.780392, 0.568627, 0.113725], [0.992157, 0.941176, 0.807843], 1.0, 27.8974),
    ("bronze", [0.2125, 0.1275, 0.054], [0.714, 0.4284, 0.18144], [0.393548, 0.271906, 0.166721], 1.0, 25.6),
    ("polished_bronze", [0.25, 0.148, 0.06475], [0.4, 0.2368, 0.1036], [0.774597, 0.458561, 0.200621], 1.0, 76.8),
    ("chrome", [0.25, 0.25, 0.25], [0.4, 0.4, 0.4], [0.774597, 0.774597, 0.774597], 1.0, 76.8),
    ("copper", [0.19125, 0.0735, 0.0225], [0.7038, 0.27048, 0.0828], [0.256777, 0.137622, 0.086014], 1.0, 12.8),
    ("polished_copper", [0.2295, 0.08825, 0.0275], [0.5508, 0.2118, 0.066], [0.580594, 0.223257, 0.0695701], 1.0, 51.2),
    ("gold", [0.24725, 0.1995, 0.0745], [0.75164, 0.60648, 0.22648], [0.628281, 0.555802, 0.366065], 1.0, 51.2),
    ("polished_gold", [0.24725, 0.2245, 0.0645], [0.34615, 0.3143, 0.0903], [0.797357, 0.723991, 0.208006], 1.0, 83.2),
    ("pewter", [0.105882, 0.058824, 0.113725], [0.427451, 0.470588, 0.541176], [0.333333, 0.333333, 0.521569], 1.0, 9.84615),
    ("silver", [0.19225, 0.19225, 0.19225], [0.50754, 0.50754, 0.50754], [0.508273, 0.508273, 0.508273], 1.0, 51.2),
    ("polished_silver", [0.23125, 0.23125, 0.23125], [0.2775, 0.2775, 0.2775], [0.773911, 0.773911, 0.773911], 1.0, 89.6),
    ("emerald", [0.0215, 0.1745, 0.0215], [0.07568, 0.61424, 0.07568], [0.633, 0.727811, 0.633], 0.55, 76.8),
    ("jade", [0.135, 0.2225, 0.1575], [0.54, 0.89, 0.63], [0.316228, 0.316228, 0.316228], 0.95, 12.8),
    ("obsidian", [0.05375, 0.05, 0.06625], [0.18275, 0.17, 0.22525], [0.332741, 0.328634, 0.346435], 0.82, 38.4),
    ("pearl", [0.25, 0.20725, 0.20725], [1.0, 0.829, 0.829], [0.296648, 0.296648, 0.296648], 0.922, 11.264),
    ("ruby", [0.1745, 0.01175, 0.01175], [0.61424, 0.04136, 0.04136], [0.727811, 0.626959, 0.626959], 0.55, 76.8),
    ("turquoise", [0.1, 0.18725, 0.1745], [0.396, 0.74151, 0.69102], [0.297254, 0.30829, 0.306678], 0.8, 12.8),
    ("black_plastic", [0.0, 0.0, 0.0], [0.01, 0.01, 0.01], [0.5, 0.5, 0.5], 1.0, 32.0),
    ("black_rubber", [0.02, 0.02, 0.02], [0.01, 0.01, 0.01], [0.4, 0.4, 0.4], 1.0, 10.0),
    // Kilgard's teapots.c (shininess 0.25 * 128 and 0.078125 * 128).
    ("cyan_plastic", [0.0, 0.1, 0.06], [0.0, 0.509_803_9, 0.509_803_9], [0.501_960_8, 0.501_960_8, 0.501_960_8], 1.0, 32.0),
    ("green_plastic", [0.0, 0.0, 0.0], [0.1, 0.35, 0.1], [0.45, 0.55, 0.45], 1.0, 32.0),
    ("red_plastic", [0.0, 0.0, 0.0], [0.5, 0.0, 0.0], [0.7, 0.6, 0.6], 1.0, 32.0),
    ("white_plastic", [0.0, 0.0, 0.0], [0.55, 0.55, 0.55], [0.7, 0.7, 0.7], 1.0, 32.0),
    ("yellow_plastic", [0.0, 0.0, 0.0], [0.5, 0.5, 0.0], [0.6, 0.6, 0.5], 1.0, 32.0),
    ("cyan_rubber", [0.0, 0.05, 0.05], [0.4, 0.5, 0.5], [0.04, 0.7, 0.7], 1.0, 10.0),
    ("green_rubber", [0.0, 0.05, 0.0], [0.4, 0.5, 0.4], [0.04, 0.7, 0.04], 1.0, 10.0),
    ("red_rubber", [0.05, 0.0, 0.0], [0.5, 0.4, 0.4], [0.7, 0.04, 0.04], 1.0, 10.0),
    ("white_rubber", [0.05, 0.05, 0.05], [0.5, 0.5, 0.5], [0.7, 0.7, 0.7], 1.0, 10.0),
    ("yellow_rubber", [0.05, 0.05, 0.0], [0.5, 0.5, 0.4], [0.7, 0.7, 0.04], 1.0, 10.0),
    // Not in either table: red_plastic / red_rubber with red and blue exchanged.
    ("blue_plastic", [0.0, 0.0, 0.0], [0.0, 0.0, 0.5], [0.6, 0.6, 0.7], 1.0, 32.0),
    ("blue_rubber", [0.0, 0.0, 0.05], [0.4, 0.4, 0.5], [0.04, 0.04, 0.7], 1.0, 10.0),
];

const NAMES: &[&str] = &[
    "brass",
    "bronze",
    "polished_bronze",
    "chrome",
    "copper",
    "polished_copper",
    "gold",
    "polished_gold",
    "pewter",
    "silver",
    "polished_silver",
    "emerald",
    "jade",
    "obsidian",
    "pearl",
    "ruby",
    "turquoise",
    "black_plastic",
    "black_rubber",
    "cyan_plastic",
    "green_plastic",
    "red_plastic",
    "white_plastic",
    "yellow_plastic",
    "cyan_rubber",
    "green_rubber",
    "red_rubber",
    "white_rubber",
    "yellow_rubber",
    "blue_plastic",
    "blue_rubber",
    "matte",
    "default",
];

/// The material named `name` (lower case, words joined by `_`: `"red_plastic"`,
/// `"polished_gold"`), or `None` for a name not in [`preset_names`].
pub fn preset(name: &str) -> Option<Material> {
    if name == "default" || name == "matte" {
        return Some(Material::default());
    }
    let &(_, ambient, diffuse, specular, alpha, shininess) =
        TABLE.iter().find(|row| row.0 == name)?;
    let rgba = |c: [f32; 3]| Vec4::new(c[0], c[1], c[2], alpha);
    Some(Material {
        ambient: rgba(ambient),
        diffuse: rgba(diffuse),
        specular: rgba(specular),
        emission: Vec4::new(0.0, 0.0, 0.0, 1.0),
        shininess,
    })
}

/// Every name [`preset`] knows, in table order, `matte` and `default` last.
///
/// `blue_plastic` and `blue_rubber` are not in the published tables (see the module
/// documentation).
pub fn preset_names() -> &'static [&'static str] {
    NAMES
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_name_resolves_and_every_row_is_named() {
        for name in preset_names() {
            assert!(preset(name).is_some(), "{name}");
        }
        for row in TABLE {
            assert!(preset_names().contains(&row.0), "{}", row.0);
        }
        assert_eq!(preset_names().len(), TABLE.len() + 2);
        assert!(preset("Gold").is_none());
        assert!(preset("unobtainium").is_none());
    }

    #[test]
    fn names_are_unique() {
        let mut names = preset_names().to_vec();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), preset_names().len());
    }

    #[test]
    fn shininess_and_colors_are_in_range() {
        for name in preset_names() {
            let m = preset(name).unwrap();
            assert!(
                (0.0..=128.0).contains(&m.shininess),
                "{name}: {}",
                m.shininess
            );
            for c in [m.ambient, m.diffuse, m.specular, m.emission] {
                for i in 0..4 {
                    assert!((0.0..=1.0).contains(&c[i]), "{name}: {c}");
                }
            }
        }
    }

    #[test]
    fn table_values_are_converted_to_gl_units() {
        let gold = preset("gold").unwrap();
        assert_eq!(gold.shininess, 0.4 * 128.0);
        assert_eq!(gold.diffuse, Vec4::new(0.75164, 0.60648, 0.22648, 1.0));
        assert_eq!(preset("red_plastic").unwrap().shininess, 0.25 * 128.0);
        assert_eq!(preset("red_rubber").unwrap().shininess, 0.078125 * 128.0);
        // McReynolds & Blythe's alpha for the translucent gems.
        assert_eq!(preset("emerald").unwrap().diffuse.w, 0.55);
        assert_eq!(preset("chrome").unwrap().shininess, 0.6 * 128.0);
    }

    #[test]
    fn default_and_matte_are_gl_defaults() {
        assert_eq!(preset("default"), Some(Material::default()));
        assert_eq!(preset("matte"), Some(Material::default()));
    }
}

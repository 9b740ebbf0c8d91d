//! The command line's changes to a scene: camera, lights, material, GL state and the
//! optics beyond OpenGL.

use super::args::{CullArg, RenderArgs, ShadingArg, SpecularArg, TangentArg};
use super::inputs::load_environment_png;
use super::usage;
use anyhow::{Context, Result};
use glam::DVec3;
use polyshade::autoframe::{self, Orbit};
use polyshade::scene::{Cull, Projection, Scene, Shading};
use polyshade::Specular;
use std::path::Path;
use std::sync::Arc;

pub fn shading_of(s: ShadingArg) -> Shading {
    match s {
        ShadingArg::Flat => Shading::Flat,
        ShadingArg::FlatGl => Shading::FlatProvoking,
        ShadingArg::Gouraud => Shading::Gouraud,
        ShadingArg::Phong => Shading::Phong,
    }
}

/// `--environment`, `--reflectivity`, `--ior`, `--anisotropy`, `--tangent`: the
/// optics beyond OpenGL, for every object.
fn apply_optics(scene: &mut Scene, args: &RenderArgs) -> Result<()> {
    use polyshade::environment::{EnvMap, Environment};
    use polyshade::scene::{Anisotropy, TangentSource};
    if let Some(e) = &args.environment {
        let map = match e.as_str() {
            "gradient" => EnvMap::default_gradient(),
            "checker" => checker_for(scene),
            path => EnvMap::Equirect(Arc::new(
                load_environment_png(Path::new(path)).context("--environment")?,
            )),
        };
        scene.environment = Some(Environment {
            map,
            background: true,
        });
    }
    if args.reflectivity.is_none() && args.ior.is_none() && args.anisotropy.is_none() {
        if args.tangent.is_some() {
            return Err(usage!("--tangent applies to --anisotropy"));
        }
        return Ok(());
    }
    for o in &mut scene.objects {
        let mut optics = o.optics.unwrap_or_default();
        if let Some(ior) = args.ior {
            if ior.from.is_some() {
                return Err(usage!(
                    "--ior N1,N2 is for figure refraction; an object takes one index, --ior N"
                ));
            }
            let n = ior.index;
            // a refractive object shows the environment unless told otherwise
            if args.reflectivity.is_none() && optics.ior.is_none() {
                optics.reflectivity = 1.0;
            }
            optics.ior = Some(n);
        }
        if let Some(w) = args.reflectivity {
            optics.reflectivity = w;
        }
        if let Some((alpha_t, alpha_b)) = args.anisotropy {
            let has_uv = o.mesh.texcoords.len() == o.mesh.positions.len();
            let tangent = match args.tangent {
                Some(TangentArg::Texcoords) => TangentSource::FromTexcoords,
                Some(TangentArg::Radial) => TangentSource::Radial,
                Some(TangentArg::Direction(d)) => TangentSource::Direction(d.as_dvec3()),
                None if has_uv => TangentSource::FromTexcoords,
                None => TangentSource::Radial,
            };
            optics.anisotropy = Some(Anisotropy {
                alpha_t,
                alpha_b,
                tangent,
            });
        } else if args.tangent.is_some() {
            return Err(usage!("--tangent applies to --anisotropy"));
        }
        o.optics = Some(optics);
    }
    Ok(())
}

/// Applies the command line's camera, light, material and state options to a scene.
/// `bare` is true for a bare mesh, whose camera was framed automatically (so orbit
/// options re-frame it).
pub fn apply_overrides(scene: &mut Scene, args: &RenderArgs, bare: bool) -> Result<()> {
    if let Some((w, h)) = args.size {
        scene.width = w;
        scene.height = h;
    }
    if let Some(s) = args.shading {
        for o in &mut scene.objects {
            o.shading = shading_of(s);
        }
    }
    if let Some(s) = args.specular {
        scene.specular = match s {
            SpecularArg::Blinn => Specular::BlinnPhong,
            SpecularArg::Phong => Specular::Phong,
        };
    }
    if !bare && (args.azimuth.is_some() || args.elevation.is_some() || args.distance.is_some()) {
        let (center, radius) =
            autoframe::bounding_sphere(&scene.objects).unwrap_or((DVec3::ZERO, 1.0));
        let fov = args.fov.unwrap_or(35.0);
        let orbit = Orbit {
            azimuth_deg: args.azimuth.unwrap_or(35.0),
            elevation_deg: args.elevation.unwrap_or(25.0),
            distance: args.distance,
        };
        scene.camera = autoframe::orbit_camera(
            center,
            radius,
            &orbit,
            fov,
            scene.width as f64 / scene.height as f64,
        );
    }
    if args.eye.is_some() || args.center.is_some() || args.up.is_some() {
        if let Some(e) = args.eye {
            scene.camera.eye = e.as_dvec3();
        }
        if let Some(c) = args.center {
            scene.camera.center = c.as_dvec3();
        }
        if let Some(u) = args.up {
            scene.camera.up = u.as_dvec3();
        }
        let c = &scene.camera;
        if let Err(e) = polyshade::gl_state::look_at(c.eye, c.center, c.up) {
            return Err(usage!("--eye, --center, --up: {e}"));
        }
        // keep the whole scene between near and far
        if let (Some((c, r)), Projection::Perspective { fovy_deg, .. }) = (
            autoframe::bounding_sphere(&scene.objects),
            scene.camera.projection,
        ) {
            let d = (c - scene.camera.eye).length();
            scene.camera.projection = Projection::Perspective {
                fovy_deg,
                near: (d - r * 1.5).max(d.max(r) * 1e-3),
                far: d + r * 1.5,
            };
        }
    }
    if let Some(fov) = args.fov {
        // (in range: `args::parse_fov` checked it)
        if let Projection::Perspective { near, far, .. } = scene.camera.projection {
            scene.camera.projection = Projection::Perspective {
                fovy_deg: fov,
                near,
                far,
            };
        }
    }
    if let Err(e) = polyshade::gl_state::light_count(args.lights.len()) {
        return Err(usage!("--light: {e}"));
    }
    if !args.lights.is_empty() {
        let view = scene.camera.view();
        let (center, radius) =
            autoframe::bounding_sphere(&scene.objects).unwrap_or((DVec3::ZERO, 1.0));
        scene.lights = args
            .lights
            .iter()
            .map(|l| l.resolve(view, center, radius))
            .collect();
    }
    let named = match &args.material {
        Some(name) => Some(material_preset(name)?),
        None => None,
    };
    let any_field = args.ambient.is_some()
        || args.diffuse.is_some()
        || args.specular_color.is_some()
        || args.emission.is_some()
        || args.shininess.is_some();
    if named.is_some() || any_field {
        for o in &mut scene.objects {
            let mut m = named.unwrap_or(o.material);
            if let Some(c) = args.ambient {
                m.ambient = c;
            }
            if let Some(c) = args.diffuse {
                m.diffuse = c;
            }
            if let Some(c) = args.specular_color {
                m.specular = c;
            }
            if let Some(c) = args.emission {
                m.emission = c;
            }
            if let Some(s) = args.shininess {
                m.shininess = s;
            }
            o.material = m;
            o.back_material = m;
        }
    }
    if let Some(bg) = args.background {
        scene.clear_color = bg;
    }
    if args.two_sided {
        scene.light_model.two_side = true;
    }
    if args.one_sided {
        scene.light_model.two_side = false;
    }
    if args.local_viewer {
        scene.light_model.local_viewer = true;
    }
    if let Some(c) = args.cull {
        for o in &mut scene.objects {
            o.cull = match c {
                CullArg::None => Cull::None,
                CullArg::Back => Cull::Back,
                CullArg::Front => Cull::Front,
            };
        }
    }
    apply_optics(scene, args)
}

/// A preset by name, any case; an unknown name is a usage error that suggests the
/// nearest names.
pub fn material_preset(name: &str) -> Result<polyshade::Material> {
    let lower = name.to_ascii_lowercase();
    if let Some(m) = polyshade::materials::preset(&lower) {
        return Ok(m);
    }
    let names = polyshade::materials::preset_names();
    let mut near: Vec<(usize, &str)> = names
        .iter()
        .map(|n| (strsim::levenshtein(&lower, n), *n))
        .filter(|(d, n)| *d <= 2.max(n.len() / 4) || n.contains(lower.as_str()))
        .collect();
    near.sort();
    let hint = match near.as_slice() {
        [] => String::new(),
        [(_, one)] => format!("did you mean '{one}'? "),
        many => format!(
            "did you mean {}? ",
            many.iter()
                .take(3)
                .map(|(_, n)| format!("'{n}'"))
                .collect::<Vec<_>>()
                .join(" or ")
        ),
    };
    Err(usage!(
        "unknown material '{name}': {hint}(known: {})",
        names.join(", ")
    ))
}

/// `--environment checker` scaled to the scene: the ground at the bottom of the
/// bounding sphere, squares one bounding radius on a side. The checker is a map of
/// directions with its ground one unit below the viewer, so both are expressed in
/// units of the eye's height above that ground.
fn checker_for(scene: &Scene) -> polyshade::environment::EnvMap {
    use polyshade::environment::EnvMap;
    let mut map = EnvMap::default_checker();
    if let (Some((c, r)), EnvMap::Checker { square, .. }) =
        (autoframe::bounding_sphere(&scene.objects), &mut map)
    {
        let height = (scene.camera.eye.y - (c.y - r)).max(r);
        let s = r / height;
        if s.is_finite() && s > 0.0 {
            *square = s as f32;
        }
    }
    map
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn material_names_are_case_insensitive_with_suggestions() {
        assert_eq!(
            material_preset("Gold").unwrap(),
            polyshade::materials::preset("gold").unwrap()
        );
        let e = material_preset("golld").unwrap_err();
        assert_eq!(super::super::exit_status(&e), 2);
        assert!(e.to_string().contains("did you mean 'gold'?"), "{e}");
        let e = material_preset("xyzzy").unwrap_err().to_string();
        assert!(!e.contains("did you mean"), "{e}");
    }
}

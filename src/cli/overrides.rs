//! The command line's changes to a scene: camera, lights, material, GL state and the
//! optics beyond OpenGL.

use super::args::{CullArg, RenderArgs, ShadingArg, SpecularArg, TangentArg};
use super::inputs::load_environment_png;
use anyhow::{anyhow, bail, Context, Result};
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
            "checker" => EnvMap::default_checker(),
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
            bail!("--tangent applies to --anisotropy");
        }
        return Ok(());
    }
    for o in &mut scene.objects {
        let mut optics = o.optics.unwrap_or_default();
        if let Some(n) = args.ior {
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
            bail!("--tangent applies to --anisotropy");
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
        let f = scene.camera.center - scene.camera.eye;
        if f.length() == 0.0 {
            bail!("--eye and --center must differ");
        }
        if f.normalize()
            .cross(scene.camera.up.normalize_or_zero())
            .length()
            < 1e-9
        {
            bail!("--up must not be parallel to the view direction");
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
        if !(fov > 0.0 && fov < 180.0) {
            bail!("--fov must be in (0, 180), got {fov}");
        }
        if let Projection::Perspective { near, far, .. } = scene.camera.projection {
            scene.camera.projection = Projection::Perspective {
                fovy_deg: fov,
                near,
                far,
            };
        }
    }
    if !args.lights.is_empty() {
        scene.lights = args.lights.clone();
    }
    let named = match &args.material {
        Some(name) => Some(polyshade::materials::preset(name).ok_or_else(|| {
            anyhow!(
                "unknown material '{name}' (known: {})",
                polyshade::materials::preset_names().join(", ")
            )
        })?),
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

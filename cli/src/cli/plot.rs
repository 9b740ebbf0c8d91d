//! The plot kinds of `polyshade figure` (`refraction`, `lobes`, `mach`): the library
//! draws each (`polyshade::figure::plot`) as PNG or SVG, chosen by the extension of
//! `-o`; this file checks the options, writes the plot and, with `--csv FILE`, the
//! data behind it, each file whole or not at all.

use super::figure::{FigureArgs, FigureKind};
use anyhow::{anyhow, Context, Result};
use polyshade::figure::plot::{self, Format};
use std::io::IsTerminal;
use std::process::ExitCode;
use std::time::Instant;

/// A usage error: the message and exit status 2.
fn usage(message: &str) -> ExitCode {
    eprintln!("polyshade: error: {message}");
    ExitCode::from(2)
}

/// Runs a plot kind.
pub fn run(kind: FigureKind, args: &FigureArgs) -> Result<ExitCode> {
    let r = &args.render;
    let Some(output) = r.output.clone() else {
        return Ok(usage(
            "-o/--output is required: the plot's image (.png or .svg)",
        ));
    };
    let Some(format) = Format::from_path(&output) else {
        return Ok(usage(&format!(
            "{}: a plot is written as .png or .svg",
            output.display()
        )));
    };
    if r.input.is_some() {
        return Ok(usage(&format!(
            "figure {} takes no input file",
            kind.name()
        )));
    }
    if args.panels.is_some() || args.diff {
        return Ok(usage("--panels and --diff apply to the render figures"));
    }
    let only = |set: bool, flag: &str, owner: FigureKind| {
        (set && kind != owner).then(|| format!("{flag} applies to the {} figure", owner.name()))
    };
    let misplaced = [
        only(
            args.ior_from.is_some() || r.ior.is_some(),
            "--ior/--ior-from",
            FigureKind::Refraction,
        ),
        only(args.incidence.is_some(), "--incidence", FigureKind::Lobes),
        only(args.roughness.is_some(), "--roughness", FigureKind::Lobes),
        only(!args.exponents.is_empty(), "--exponents", FigureKind::Lobes),
        only(args.facets.is_some(), "--facets", FigureKind::Mach),
        only(
            args.kernel_width.is_some(),
            "--kernel-width",
            FigureKind::Mach,
        ),
        only(!r.lights.is_empty(), "--light", FigureKind::Mach),
    ];
    if let Some(m) = misplaced.into_iter().flatten().next() {
        return Ok(usage(&m));
    }
    let started = Instant::now();
    let err = |e: plot::PlotError| anyhow!("{e}");
    let (bytes, csv, report) = match kind {
        FigureKind::Refraction => {
            // the decimal the user typed, not the f32 nearest it (1.333, not 1.33299994)
            let decimal = |v: f32| format!("{v}").parse::<f64>().unwrap_or(v as f64);
            if args.ior_from.is_some() && r.ior.is_some_and(|i| i.from.is_some()) {
                return Ok(usage("give N1 once: --ior N1,N2 or --ior-from N1 --ior N2"));
            }
            let n1 = args
                .ior_from
                .or(r.ior.and_then(|i| i.from))
                .map_or(polyshade::optics::IOR_AIR, decimal);
            let n2 = r
                .ior
                .map_or(polyshade::optics::IOR_GLASS, |i| decimal(i.index));
            let f = match plot::refraction::Refraction::new(n1, n2) {
                Ok(f) => f,
                Err(e) => return Ok(usage(&e.to_string())),
            };
            (
                plot::encode(&f, format).map_err(err)?,
                f.to_csv(),
                f.report(),
            )
        }
        FigureKind::Lobes => {
            use plot::lobes;
            let exponents: Vec<f64> = if args.exponents.is_empty() {
                lobes::EXPONENTS.to_vec()
            } else {
                args.exponents.iter().map(|&a| a as f64).collect()
            };
            let roughness = args
                .roughness
                .map(|(x, y)| (x as f64, y as f64))
                .unwrap_or(lobes::ROUGHNESS);
            let f = match lobes::Lobes::new(args.incidence.unwrap_or(45.0), &exponents, roughness) {
                Ok(f) => f,
                Err(e) => return Ok(usage(&e.to_string())),
            };
            // the spheres at the middle exponent of the plots
            let alpha = exponents[exponents.len() / 2];
            let renders = polyshade::figure::Renders {
                aa: r.aa.unwrap_or(2),
                options: super::options(r.threads),
            };
            let mut spheres = Vec::new();
            for (label, model) in lobes::sphere_models(alpha, roughness) {
                let image =
                    lobes::render_sphere(model, 170, &renders).map_err(|e| anyhow!("{e}"))?;
                spheres.push((label, image));
            }
            let f = f.with_spheres(spheres);
            (
                plot::encode(&f, format).map_err(err)?,
                f.to_csv(),
                f.report(),
            )
        }
        FigureKind::Mach => {
            use plot::mach;
            let renders = polyshade::figure::Renders {
                aa: 1,
                options: super::options(r.threads),
            };
            if r.lights
                .iter()
                .any(|l| l.space != super::lights::Space::World)
            {
                return Ok(usage(
                    "the mach figure's --light is in world space (no space=eye or @)",
                ));
            }
            let lights: Vec<polyshade::Light> = r.lights.iter().map(|l| l.light).collect();
            let f = match mach::Mach::new(
                args.facets.unwrap_or(mach::FACETS),
                args.kernel_width.unwrap_or(mach::KERNEL_WIDTH),
                &lights,
                &renders,
            ) {
                Ok(f) => f,
                Err(e) => return Ok(usage(&e.to_string())),
            };
            (
                plot::encode(&f, format).map_err(err)?,
                f.to_csv(),
                f.report(),
            )
        }
        _ => unreachable!("figure::run sends only plot kinds here"),
    };
    if let Some(path) = &args.csv {
        super::output::write_atomic(path, csv.as_bytes())
            .with_context(|| format!("cannot write {}", path.display()))?;
    }
    super::output::write_atomic(&output, &bytes)
        .with_context(|| format!("cannot write {}", output.display()))?;
    if args.report {
        super::print_out(&report)?;
    }
    if std::io::stderr().is_terminal() {
        eprintln!(
            "polyshade: figure {} in {:.0} ms -> {}",
            kind.name(),
            started.elapsed().as_secs_f64() * 1e3,
            output.display()
        );
    }
    Ok(ExitCode::SUCCESS)
}

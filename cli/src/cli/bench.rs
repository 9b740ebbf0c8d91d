//! `polyshade bench`: time the rendering of a conformance case.

use super::args::BenchArgs;
use super::options;
use anyhow::{anyhow, Result};
use polyshade::case::load_case_file;
use polyshade::render::RenderOptions;
use std::sync::Arc;
use std::time::Instant;

pub fn bench_command(args: BenchArgs) -> Result<()> {
    let (case, mesh) = load_case_file(&args.case).map_err(|e| anyhow!("{e}"))?;
    let triangles = mesh.triangle_count();
    let scene = case.scene(Arc::new(mesh));
    let opts = RenderOptions {
        scalar_only: args.scalar,
        max_lanes: args.lanes.map(|n| n as usize),
        ..options(args.threads)
    };
    let mut times = Vec::with_capacity(args.frames as usize);
    let mut stages = Vec::with_capacity(args.frames as usize);
    let mut pixels = 0;
    // one renderer for all frames, as a GL context keeps its buffers
    let mut renderer = polyshade::render::Renderer::new();
    for i in 0..args.frames + 2 {
        let t = Instant::now();
        let stats = renderer.render(&scene, &opts)?;
        let ms = t.elapsed().as_secs_f64() * 1e3;
        pixels = stats.pixels_shaded;
        if i >= 2 {
            times.push(ms);
            stages.push(renderer.stage_times());
        }
    }
    let n = times.len();
    let median = |mut v: Vec<f64>| {
        v.sort_by(|a, b| a.total_cmp(b));
        if n % 2 == 1 {
            v[n / 2]
        } else {
            (v[n / 2 - 1] + v[n / 2]) / 2.0
        }
    };
    let stage_ms = |f: fn(&polyshade::render::StageTimes) -> std::time::Duration| {
        median(stages.iter().map(|s| f(s).as_secs_f64() * 1e3).collect())
    };
    let mut out = String::new();
    let min = times.iter().copied().fold(f64::INFINITY, f64::min);
    let median_ms = median(times);
    out.push_str(&format!("case: {}\n", case.name));
    out.push_str(&format!("frames: {}\n", n));
    out.push_str(&format!("median_ms: {median_ms:.2}\n"));
    out.push_str(&format!("min_ms: {min:.2}\n"));
    out.push_str(&format!("triangles: {triangles}\n"));
    out.push_str(&format!("pixels_shaded: {pixels}\n"));
    out.push_str(&format!("threads: {}\n", opts.effective_threads()));
    // the median of each stage on its own (they need not sum to median_ms)
    out.push_str(&format!("clear_ms: {:.2}\n", stage_ms(|s| s.clear)));
    out.push_str(&format!("vertex_ms: {:.2}\n", stage_ms(|s| s.vertex)));
    out.push_str(&format!("primitive_ms: {:.2}\n", stage_ms(|s| s.primitive)));
    out.push_str(&format!("raster_ms: {:.2}\n", stage_ms(|s| s.raster)));
    super::print_out(&out)?;
    Ok(())
}

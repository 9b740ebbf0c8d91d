//! `polyshade render IN... -o TEMPLATE`: many inputs in one process.
//!
//! The inputs are files as given, directories walked recursively (mesh extensions
//! only, entries in name order) and `-`, paths on standard input one a line. Each is
//! named by a key: the path relative to the directory argument it was found in, or
//! the path as given. `--shard K/N` keeps the inputs whose key's FNV-1a hash is K
//! modulo N, so a shard holds the same inputs whatever their order.
//!
//! `--jobs` workers take inputs in turn; each keeps one [`Renderer`] (buffers and
//! thread pool, the cores split between the workers) and runs load, render, encode
//! and write for its input, so that those stages of different inputs overlap. A
//! failing input (a bad file, a panic) is reported and the run goes on; the
//! outcome of each is a line of the `--report` (JSON Lines) as it finishes, the
//! exit status is 1 when any failed, with a summary line on standard error.

use super::args::{BatchArgs, RenderArgs};
use super::inputs::input_kind;
use super::output::{write_atomic, Format};
use super::render::{finish, prepare, render_kept};
use super::usage;
use anyhow::{anyhow, Context, Result};
use polyshade::render::Renderer;
use std::collections::HashMap;
use std::io::{BufRead, IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc;
use std::time::Instant;

/// The extensions a directory walk picks up (any case).
pub const MESH_EXTENSIONS: [&str; 5] = ["obj", "ply", "stl", "gltf", "glb"];

/// True when the command line asks for a batch: several inputs, a directory, `-`,
/// a template in `-o`, or one of the batch options.
pub fn is_batch(args: &RenderArgs, batch: &BatchArgs) -> bool {
    let first_is_batch = args
        .input
        .as_deref()
        .is_some_and(|p| p.as_os_str() == "-" || p.is_dir());
    let template = args
        .output
        .as_deref()
        .and_then(|o| o.to_str())
        .is_some_and(|o| o.contains('{'));
    !args.more_inputs.is_empty()
        || first_is_batch
        || template
        || batch.jobs.is_some()
        || batch.shard.is_some()
        || batch.report.is_some()
        || batch.skip_existing
}

/// One input of a batch.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Item {
    pub path: PathBuf,
    /// The path relative to its directory argument, or as given: the shard key.
    pub key: String,
    /// `{dir}`: the key's directory, `.` when it has none.
    pub dir: String,
    /// `{index}`: the position in the whole input list (before --shard).
    pub index: usize,
}

/// 64-bit FNV-1a: small, stable across platforms and releases (the standard
/// library's hasher promises neither), so shards stay the same everywhere.
pub fn fnv1a(s: &str) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in s.bytes() {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

fn is_mesh(p: &Path) -> bool {
    p.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| MESH_EXTENSIONS.iter().any(|m| e.eq_ignore_ascii_case(m)))
}

fn slash(p: &Path) -> String {
    p.to_string_lossy().replace('\\', "/")
}

fn push_item(items: &mut Vec<Item>, path: PathBuf, key: String) {
    let dir = match key.rfind('/') {
        Some(i) if i > 0 => key[..i].to_string(),
        Some(_) => "/".to_string(),
        None => ".".to_string(),
    };
    let index = items.len();
    items.push(Item {
        path,
        key,
        dir,
        index,
    });
}

/// Walks `root` recursively in name order, adding its mesh files (symbolic links to
/// files are followed, to directories not, so a link loop cannot trap the walk).
fn walk(root: &Path, dir: &Path, items: &mut Vec<Item>, errors: &mut Vec<String>) {
    let entries = match std::fs::read_dir(dir) {
        Ok(e) => e,
        Err(e) => {
            errors.push(format!("{}: cannot read the directory: {e}", dir.display()));
            return;
        }
    };
    let mut paths: Vec<PathBuf> = entries.filter_map(|e| e.ok().map(|e| e.path())).collect();
    paths.sort();
    for p in paths {
        let real_dir = std::fs::symlink_metadata(&p).is_ok_and(|m| m.is_dir());
        if real_dir {
            walk(root, &p, items, errors);
        } else if is_mesh(&p) && p.is_file() {
            let key = slash(p.strip_prefix(root).unwrap_or(&p));
            push_item(items, p, key);
        }
    }
}

/// Expands the inputs: files as given, directories walked, `-` read from `stdin`.
pub fn collect(inputs: &[PathBuf], stdin: &mut dyn BufRead) -> Result<(Vec<Item>, Vec<String>)> {
    let mut items = Vec::new();
    let mut errors = Vec::new();
    let add = |p: PathBuf, items: &mut Vec<Item>, errors: &mut Vec<String>| {
        if std::fs::symlink_metadata(&p).is_ok_and(|m| m.is_dir()) || p.is_dir() {
            let (before, errors_before) = (items.len(), errors.len());
            walk(&p, &p, items, errors);
            // a directory given to render with nothing to render in it is a mistake
            // (a mesh's name on a directory, the wrong folder), not an empty success
            if items.len() == before && errors.len() == errors_before {
                errors.push(format!(
                    "{}: is a directory with no mesh files (.{}) in it",
                    p.display(),
                    MESH_EXTENSIONS.join(", .")
                ));
            }
        } else {
            let key = slash(&p);
            push_item(items, p, key);
        }
    };
    let mut read_stdin = false;
    for p in inputs {
        if p.as_os_str() == "-" {
            if read_stdin {
                continue;
            }
            read_stdin = true;
            for line in stdin.lines() {
                let line = line.context("cannot read the input paths from standard input")?;
                let line = line.trim_end_matches('\r');
                if !line.is_empty() {
                    add(PathBuf::from(line), &mut items, &mut errors);
                }
            }
        } else {
            add(p.clone(), &mut items, &mut errors);
        }
    }
    Ok((items, errors))
}

/// A parsed `-o` template.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Template {
    parts: Vec<Part>,
}

#[derive(Clone, Debug, PartialEq, Eq)]
enum Part {
    Text(String),
    Stem,
    Name,
    Ext,
    Dir,
    Index,
}

impl Template {
    pub fn parse(s: &str) -> Result<Template, String> {
        let mut parts = Vec::new();
        let mut rest = s;
        while let Some(open) = rest.find('{') {
            if open > 0 {
                parts.push(Part::Text(rest[..open].to_string()));
            }
            let close = rest[open..]
                .find('}')
                .ok_or_else(|| format!("'{s}': a '{{' without its '}}'"))?;
            let name = &rest[open + 1..open + close];
            parts.push(match name {
                "stem" => Part::Stem,
                "name" => Part::Name,
                "ext" => Part::Ext,
                "dir" => Part::Dir,
                "index" => Part::Index,
                _ => {
                    return Err(format!(
                        "'{s}': unknown placeholder {{{name}}} (known: {{stem}} {{name}} {{ext}} {{dir}} {{index}})"
                    ))
                }
            });
            rest = &rest[open + close + 1..];
        }
        if rest.contains('}') {
            return Err(format!("'{s}': a '}}' without its '{{'"));
        }
        if !rest.is_empty() {
            parts.push(Part::Text(rest.to_string()));
        }
        Ok(Template { parts })
    }

    /// True when the template names something of the input (else every input
    /// would get the same output).
    pub fn varies(&self) -> bool {
        self.parts.iter().any(|p| !matches!(p, Part::Text(_)))
    }

    pub fn expand(&self, item: &Item) -> PathBuf {
        let name = item
            .path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let stem = item
            .path
            .file_stem()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let ext = item
            .path
            .extension()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let mut out = String::new();
        for p in &self.parts {
            match p {
                Part::Text(t) => out.push_str(t),
                Part::Stem => out.push_str(&stem),
                Part::Name => out.push_str(&name),
                Part::Ext => out.push_str(&ext),
                Part::Dir => out.push_str(&item.dir),
                Part::Index => out.push_str(&item.index.to_string()),
            }
        }
        PathBuf::from(out)
    }
}

/// What became of one input.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    Ok,
    Skipped,
    Failed,
}

impl Status {
    fn name(self) -> &'static str {
        match self {
            Status::Ok => "ok",
            Status::Skipped => "skipped",
            Status::Failed => "failed",
        }
    }
}

struct Outcome {
    item: Item,
    output: PathBuf,
    status: Status,
    message: String,
    ms: f64,
    triangles: u64,
}

/// True when `output` exists and was modified no earlier than `input`.
fn up_to_date(input: &Path, output: &Path) -> bool {
    let modified = |p: &Path| std::fs::metadata(p).and_then(|m| m.modified()).ok();
    match (modified(input), modified(output)) {
        (Some(i), Some(o)) => o >= i,
        _ => false,
    }
}

/// Renders one input into `output`: the triangles drawn and the warnings.
fn render_one(
    item: &Item,
    output: &Path,
    args: &RenderArgs,
    renderer: &mut Renderer,
    threads: usize,
) -> Result<(u64, Vec<String>)> {
    let format = Format::for_path(output).map_err(|e| anyhow!("{e}"))?;
    let mut warnings = Vec::new();
    let input = input_kind(Some(&item.path))?;
    let prepared = prepare(input, args, &mut |w| warnings.push(w.to_string()))?;
    let options = polyshade::render::RenderOptions {
        threads: Some(threads),
        ..Default::default()
    };
    let done = finish(
        prepared,
        args,
        format,
        &mut |scene, aa| render_kept(renderer, scene, aa, &options),
        &mut |w| warnings.push(w.to_string()),
    )?;
    if let Some(parent) = output.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent)
            .with_context(|| format!("cannot create {}", parent.display()))?;
    }
    write_atomic(output, &done.bytes)
        .with_context(|| format!("cannot write {}", output.display()))?;
    Ok((done.stats.triangles, warnings))
}

fn run_item(
    item: Item,
    output: PathBuf,
    args: &RenderArgs,
    skip_existing: bool,
    renderer: &mut Renderer,
    threads: usize,
) -> Outcome {
    let start = Instant::now();
    let (status, message, triangles) = if skip_existing && up_to_date(&item.path, &output) {
        (
            Status::Skipped,
            "the output is newer than the input".to_string(),
            0,
        )
    } else {
        let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            render_one(&item, &output, args, renderer, threads)
        }));
        match result {
            Ok(Ok((triangles, warnings))) => (Status::Ok, warnings.join("; "), triangles),
            Ok(Err(e)) => (Status::Failed, format!("{e:#}"), 0),
            Err(_) => {
                // a bug, not the input's fault: the renderer's state is suspect
                *renderer = Renderer::new();
                (
                    Status::Failed,
                    "internal error (panic) while rendering this input".to_string(),
                    0,
                )
            }
        }
    };
    Outcome {
        item,
        output,
        status,
        message,
        ms: start.elapsed().as_secs_f64() * 1e3,
        triangles,
    }
}

fn report_line(o: &Outcome) -> String {
    let mut line = serde_json::json!({
        "path": o.item.path.to_string_lossy(),
        "output": o.output.to_string_lossy(),
        "status": o.status.name(),
        "message": o.message,
        "ms": (o.ms * 10.0).round() / 10.0,
        "triangles": o.triangles,
    })
    .to_string();
    line.push('\n');
    line
}

/// The default of --jobs: one per core (measured fastest for small meshes on the
/// 2-core machine: see BENCHMARKS.md).
/// `--jobs`' default: two inputs per core, each on one thread. Small meshes spend a
/// good part of their time outside the parallel stages (loading, normals, PNG
/// encoding, the file write), which a second job per core fills: 1,000 small meshes
/// took 3.4 to 4.0 s at 4 jobs against 5.2 to 5.7 s at 2 on 2 cores (BENCHMARKS.md).
pub fn default_jobs() -> usize {
    2 * cores()
}

/// The cores this process may use.
fn cores() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

pub fn run(args: RenderArgs, batch: BatchArgs) -> Result<ExitCode> {
    if args.list_materials || args.list_shapes {
        return Err(usage!("--list-materials and --list-shapes take no inputs"));
    }
    let output = args
        .output
        .clone()
        .ok_or_else(|| usage!("-o/--output TEMPLATE is required, e.g. -o 'thumbs/{{stem}}.png'"))?;
    let template_text = output
        .to_str()
        .ok_or_else(|| usage!("{}: the -o template must be UTF-8", output.display()))?;
    if template_text == "-" {
        return Err(usage!(
            "-o - (standard output) takes one input, not a batch"
        ));
    }
    let template = Template::parse(template_text).map_err(|e| usage!("{e}"))?;
    let mut inputs: Vec<PathBuf> = args.input.iter().cloned().collect();
    inputs.extend(args.more_inputs.iter().cloned());
    if inputs.is_empty() {
        return Err(usage!(
            "a batch needs inputs (files, directories or - for paths on standard input)"
        ));
    }
    let (all, walk_errors) = collect(&inputs, &mut std::io::stdin().lock())?;
    // an unreadable or empty directory argument fails the run (exit 1), after the
    // inputs that were found are rendered
    for e in &walk_errors {
        let _ = writeln!(std::io::stderr(), "polyshade: error: {e}");
    }
    if all.len() > 1 && !template.varies() {
        return Err(usage!(
            "{} inputs would all write {template_text}: name each output with {{stem}}, {{name}}, {{dir}} or {{index}}",
            all.len()
        ));
    }
    // every input's output, and no two the same
    let mut seen: HashMap<PathBuf, &Item> = HashMap::new();
    for item in &all {
        let out = template.expand(item);
        if let Some(first) = seen.insert(out.clone(), item) {
            return Err(usage!(
                "{} and {} would both write {} (add {{dir}} or {{index}} to the template)",
                first.path.display(),
                item.path.display(),
                out.display()
            ));
        }
    }
    let items: Vec<Item> = match batch.shard {
        Some((k, n)) => all
            .iter()
            .filter(|i| fnv1a(&i.key) % n == k)
            .cloned()
            .collect(),
        None => all.clone(),
    };
    let mut report = match &batch.report {
        Some(p) => Some(
            std::fs::File::create(p)
                .map(std::io::BufWriter::new)
                .with_context(|| format!("cannot create the report {}", p.display()))?,
        ),
        None => None,
    };
    let cores = cores();
    let jobs = batch
        .jobs
        .map_or(default_jobs(), |j| j as usize)
        .clamp(1, items.len().max(1));
    let threads = args.threads.map_or((cores / jobs).max(1), |t| t as usize);
    let progress = std::io::stderr().is_terminal().then(|| {
        let bar = indicatif::ProgressBar::new(items.len() as u64);
        bar.set_style(
            indicatif::ProgressStyle::with_template(
                "{bar:40} {pos}/{len} {per_sec} eta {eta} {wide_msg}",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        bar
    });
    let started = Instant::now();
    let next = AtomicUsize::new(0);
    let (tx, rx) = mpsc::channel::<Outcome>();
    let mut counts = [0usize; 3];
    let mut first_failure: Option<String> = None;
    let mut report_error: Option<anyhow::Error> = None;
    std::thread::scope(|scope| {
        for _ in 0..jobs {
            let tx = tx.clone();
            let (items, next, args, template) = (&items, &next, &args, &template);
            scope.spawn(move || {
                let mut renderer = Renderer::new();
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some(item) = items.get(i) else { break };
                    let output = template.expand(item);
                    let outcome = run_item(
                        item.clone(),
                        output,
                        args,
                        batch.skip_existing,
                        &mut renderer,
                        threads,
                    );
                    if tx.send(outcome).is_err() {
                        break;
                    }
                }
            });
        }
        drop(tx);
        for o in rx {
            counts[o.status as usize] += 1;
            let say = |line: String| match &progress {
                Some(bar) => bar.println(line),
                None => {
                    let _ = writeln!(std::io::stderr(), "{line}");
                }
            };
            match o.status {
                Status::Failed => {
                    let line =
                        format!("polyshade: error: {}: {}", o.item.path.display(), o.message);
                    first_failure.get_or_insert_with(|| line.clone());
                    say(line);
                }
                Status::Ok if !o.message.is_empty() => {
                    say(format!("polyshade: warning: {}", o.message));
                }
                _ => {}
            }
            if let Some(r) = report.as_mut() {
                let written = r
                    .write_all(report_line(&o).as_bytes())
                    .and_then(|()| r.flush());
                if let Err(e) = written {
                    report_error.get_or_insert_with(|| anyhow!("cannot write the report: {e}"));
                }
            }
            if let Some(bar) = &progress {
                bar.set_message(o.item.key.clone());
                bar.inc(1);
            }
        }
    });
    if let Some(bar) = &progress {
        bar.finish_and_clear();
    }
    let [ok, skipped, failed] = counts;
    let shard = batch.shard.map_or(String::new(), |(k, n)| {
        format!(" (shard {k}/{n} of {})", all.len())
    });
    let summary = format!(
        "polyshade: {} inputs{shard}: {ok} rendered, {skipped} skipped, {failed} failed in {:.1} s ({jobs} jobs x {threads} threads)",
        items.len(),
        started.elapsed().as_secs_f64()
    );
    let summary = match walk_errors.len() {
        0 => summary,
        1 => format!("{summary}; 1 directory argument unreadable or without meshes"),
        n => format!("{summary}; {n} directory arguments unreadable or without meshes"),
    };
    let _ = writeln!(std::io::stderr(), "{summary}");
    if let Some(e) = report_error {
        return Err(e);
    }
    Ok(if failed > 0 || !walk_errors.is_empty() {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn item(path: &str, key: &str, index: usize) -> Item {
        let mut v = Vec::new();
        push_item(&mut v, PathBuf::from(path), key.to_string());
        Item {
            index,
            ..v.remove(0)
        }
    }

    #[test]
    fn fnv1a_is_the_published_function() {
        // the test vectors of the FNV reference
        assert_eq!(fnv1a(""), 0xcbf29ce484222325);
        assert_eq!(fnv1a("a"), 0xaf63dc4c8601ec8c);
        assert_eq!(fnv1a("foobar"), 0x85944171f73967e8);
    }

    #[test]
    fn templates_expand_each_placeholder_and_refuse_unknown_ones() {
        let t = Template::parse("out/{dir}/{stem}-{index}.{ext}.png").unwrap();
        let i = item("lib/parts/gear.STL", "parts/gear.STL", 7);
        assert_eq!(t.expand(&i), PathBuf::from("out/parts/gear-7.STL.png"));
        let t = Template::parse("{name}.png").unwrap();
        assert_eq!(
            t.expand(&item("a.obj", "a.obj", 0)),
            PathBuf::from("a.obj.png")
        );
        assert_eq!(item("a.obj", "a.obj", 0).dir, ".");
        assert!(Template::parse("{size}.png").is_err());
        assert!(Template::parse("{stem.png").is_err());
        assert!(Template::parse("stem}.png").is_err());
        assert!(!Template::parse("one.png").unwrap().varies());
    }

    #[test]
    fn shards_partition_the_inputs_whatever_their_order() {
        let keys: Vec<String> = (0..200).map(|i| format!("dir/mesh{i}.stl")).collect();
        let shard_of = |k: &str| fnv1a(k) % 4;
        let mut counts = [0; 4];
        for k in &keys {
            counts[shard_of(k) as usize] += 1;
        }
        // every shard gets some, and the shard is a function of the key alone
        assert!(counts.iter().all(|&c| c > 20), "{counts:?}");
        let mut reversed = keys.clone();
        reversed.reverse();
        for k in &reversed {
            assert_eq!(shard_of(k), fnv1a(k) % 4);
        }
    }
}

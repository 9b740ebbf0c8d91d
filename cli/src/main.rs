//! The `polyshade` command: a thin layer over the library. It parses arguments and
//! hands them to the subcommand (`cli::render`, `cli::bench`, `cli::compare`), which
//! reads inputs through the loaders, resolves everything into a `Scene`, renders it and
//! writes the image atomically. Exit status (the rule is `cli::exit_status`): 0 on
//! success or when standard output is closed early, 1 when the work failed, 2 for bad
//! usage.

mod cli;

use anyhow::Result;
use clap::Parser;
use cli::args::{BrdfCommand, Cli, Command};
use std::io::Write;
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            // --help and --version are not errors
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return ExitCode::from(code);
        }
    };
    match run(cli) {
        Ok(code) => code,
        // the reader of standard output went away (`| head`): nothing left to do
        Err(e) if cli::is_broken_pipe(&e) => ExitCode::SUCCESS,
        Err(e) => {
            let _ = writeln!(std::io::stderr(), "polyshade: error: {e:#}");
            ExitCode::from(cli::exit_status(&e))
        }
    }
}

fn run(cli: Cli) -> Result<ExitCode> {
    match cli.command {
        Command::Render(args) => cli::render::run(*args),
        Command::Thumbnail(args) => cli::thumbnail::run(args).map(|()| ExitCode::SUCCESS),
        Command::Bench(args) => cli::bench::bench_command(args).map(|()| ExitCode::SUCCESS),
        Command::Compare(args) => cli::compare::compare_command(args),
        Command::Figure(args) => cli::figure::run(*args),
        Command::View(args) => cli::view::view_command(*args),
        Command::Brdf {
            command: BrdfCommand::Check { samples, seed },
        } => {
            let rows = polyshade::brdf_check::check_table(samples.max(100), seed);
            cli::print_out(&polyshade::brdf_check::format_table(&rows))?;
            Ok(ExitCode::SUCCESS)
        }
    }
}

//! The command line's own pieces: arguments, the subcommands, the scene each input
//! resolves to, the command line's overrides and atomic output.
//!
//! Exit status: 0 on success (and when standard output is closed early, as by
//! `| head`: the reader asked for no more, so the rest is dropped quietly), 1 when
//! the work failed, 2 for a usage error. Usage errors are [`UsageError`]s anywhere
//! in an error's chain; `main` is the one place that turns errors into a status.

pub mod args;
pub mod batch;
pub mod bench;
pub mod checks;
pub mod compare;
pub mod figure;
pub mod inputs;
pub mod lights;
pub mod output;
pub mod overrides;
pub mod plot;
pub mod render;
pub mod shapes;
pub mod thumbnail;
pub mod view;

use polyshade::render::RenderOptions;
use std::io::Write;

/// Something the user typed that cannot be done as asked (exit status 2), as opposed
/// to work that failed (a file that does not parse, a write that failed: status 1).
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct UsageError(pub String);

/// `usage!("...", args)`: an `anyhow::Error` holding a [`UsageError`].
macro_rules! usage {
    ($($t:tt)*) => {
        anyhow::Error::new($crate::cli::UsageError(format!($($t)*)))
    };
}
pub(crate) use usage;

/// The exit status for an error: 2 when a [`UsageError`] is in its chain, else 1.
pub fn exit_status(e: &anyhow::Error) -> u8 {
    if e.chain().any(|c| c.is::<UsageError>()) {
        2
    } else {
        1
    }
}

/// True when the error is a write to a closed pipe (the reader went away).
pub fn is_broken_pipe(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        c.downcast_ref::<std::io::Error>()
            .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
    })
}

/// Writes a warning to standard error; a closed standard error is not worth a panic.
pub fn warn(message: &str) {
    let _ = writeln!(std::io::stderr(), "polyshade: warning: {message}");
}

/// Writes `text` to standard output, returning the error (a closed pipe among them)
/// instead of panicking as `print!` does.
pub fn print_out(text: &str) -> std::io::Result<()> {
    let mut out = std::io::stdout().lock();
    out.write_all(text.as_bytes())?;
    out.flush()
}

pub fn options(threads: Option<u32>) -> RenderOptions {
    RenderOptions {
        threads: threads.map(|t| t as usize),
        scalar_only: false,
        max_lanes: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn usage_errors_exit_2_wherever_they_are_in_the_chain() {
        let e = usage!("bad {}", 1);
        assert_eq!(exit_status(&e), 2);
        assert_eq!(exit_status(&e.context("while rendering")), 2);
        assert_eq!(exit_status(&anyhow::anyhow!("failed")), 1);
    }

    #[test]
    fn a_closed_pipe_is_recognised_through_context() {
        let io = std::io::Error::from(std::io::ErrorKind::BrokenPipe);
        let e = anyhow::Error::new(io).context("cannot write -");
        assert!(is_broken_pipe(&e));
        assert!(!is_broken_pipe(&anyhow::anyhow!("other")));
    }
}

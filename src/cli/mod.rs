//! The command line's own pieces: arguments, the subcommands, the scene each input
//! resolves to, the command line's overrides and atomic output.

pub mod args;
pub mod bench;
pub mod compare;
pub mod inputs;
pub mod output;
pub mod overrides;
pub mod render;

use polyshade::render::RenderOptions;

pub fn warn(message: &str) {
    eprintln!("polyshade: warning: {message}");
}

pub fn options(threads: Option<u32>) -> RenderOptions {
    RenderOptions {
        threads: threads.map(|t| t as usize),
        scalar_only: false,
        max_lanes: None,
    }
}

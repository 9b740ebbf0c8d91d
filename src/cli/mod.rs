//! The command line's own pieces: arguments and atomic output.

pub mod args;
pub mod figure;
pub mod output;
pub mod plot;

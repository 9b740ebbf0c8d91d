//! The `polyshade` command's tests: each module runs the built binary
//! (`CARGO_BIN_EXE_polyshade`) on inputs the tests write or keep in the repository's
//! `tests/` folder. One test crate, so that the suite links once.

mod bad_input;
mod batch;
mod cli;
mod codegen;
mod docs;
mod examples;
mod figure;
mod gl_ranges;
mod vertex_colors;
mod view;

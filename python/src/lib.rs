//! `polyshade._native`: the Rust half of the Python package. The Python half
//! (`python/polyshade/`) holds the public classes (`Scene`, `Material`, `Light`, ...)
//! and writes a state as a scene file's text; this half parses that text with the
//! library's own parser (`polyshade::scene_file`, so every check and message is the
//! command line's), resolves it the way `polyshade render` does, renders with the GIL
//! released and hands the pixels to numpy without a copy.
//!
//! Nothing here panics on what a user can pass: every entry point runs under
//! [`guard`], which turns a panic into `polyshade.InternalError`.

mod errors;
mod mesh;
mod state;
mod vectorized;

use pyo3::prelude::*;

/// Runs `f`, turning a Rust panic into `polyshade.InternalError` (a panic must not
/// reach Python as pyo3's `PanicException`, a `BaseException`).
pub(crate) fn guard<T>(f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(payload) => {
            let what = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            Err(errors::internal(&format!(
                "internal error (please report it): {what}"
            )))
        }
    }
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<mesh::PyMesh>()?;
    m.add_function(wrap_pyfunction!(state::render_state, m)?)?;
    m.add_function(wrap_pyfunction!(state::time_render, m)?)?;
    m.add_function(wrap_pyfunction!(state::render_case, m)?)?;
    m.add_function(wrap_pyfunction!(state::read_scene_file, m)?)?;
    m.add_function(wrap_pyfunction!(state::check_scene_text, m)?)?;
    m.add_function(wrap_pyfunction!(state::make_figure, m)?)?;
    m.add_function(wrap_pyfunction!(state::encode_png, m)?)?;
    m.add_function(wrap_pyfunction!(state::preset, m)?)?;
    m.add_function(wrap_pyfunction!(state::preset_names, m)?)?;
    m.add_function(wrap_pyfunction!(state::bare_mesh_material, m)?)?;
    vectorized::register(m)?;
    m.add("DEFAULT_CREASE_DEG", polyshade::mesh::DEFAULT_CREASE_DEG)?;
    m.add("MAX_IMAGE_SIDE", polyshade::scene::MAX_IMAGE_SIDE)?;
    Ok(())
}

//! The Python exceptions the library's errors become. The classes are defined in
//! `polyshade/errors.py` (each a subclass of `PolyshadeError` and of `ValueError` or
//! `OSError`, which pyo3's `create_exception!` cannot express: it takes one base).

use pyo3::prelude::*;

/// An instance of `polyshade.errors.NAME(message)`, or a `RuntimeError` saying why the
/// class could not be found (the Python half not importable: a broken install).
fn make(name: &str, message: &str) -> PyErr {
    Python::attach(|py| {
        let class = match py.import("polyshade.errors").and_then(|m| m.getattr(name)) {
            Ok(c) => c,
            Err(e) => return e,
        };
        match class.call1((message,)) {
            Ok(instance) => PyErr::from_value(instance),
            Err(e) => e,
        }
    })
}

/// A state that is not valid (a field out of range, an unknown name): `SceneError`,
/// a `ValueError`.
pub fn scene(message: &str) -> PyErr {
    make("SceneError", message)
}

/// A mesh that is not valid (a file's contents, arrays of the wrong shape, an index
/// out of range): `MeshError`, a `ValueError`.
pub fn mesh(message: &str) -> PyErr {
    make("MeshError", message)
}

/// A file that cannot be read or written: `FileError`, an `OSError`.
pub fn file(message: &str) -> PyErr {
    make("FileError", message)
}

/// A frame that cannot be rendered (its size past the limits): `RenderError`, a
/// `ValueError`.
pub fn render(message: &str) -> PyErr {
    make("RenderError", message)
}

/// A panic caught before it reached Python: `InternalError`, a `RuntimeError`.
pub fn internal(message: &str) -> PyErr {
    make("InternalError", message)
}

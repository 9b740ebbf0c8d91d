//! polyshade: polygon meshes under the classic local illumination model, rendered on
//! the CPU exactly as OpenGL's fixed-function pipeline lights them.
//!
//! The crate is layered (see ARCHITECTURE.md):
//!
//! - [`lighting`]: the illumination model as pure functions (no pixels);
//! - [`mesh`], [`generate`]: triangle meshes, vertex normals, procedural shapes;
//! - [`scene`]: what is drawn (camera, lights, objects);
//! - [`environment`]: what reflected and refracted rays see (beyond OpenGL);
//! - [`render`]: the GL-exact reference pipeline (transform, clip, rasterize, shade);
//! - [`image`], [`compare`]: RGBA8 images, PNG encoding, image metrics;
//! - [`gl_state`]: the ranges of the GL state every front end checks;
//! - [`case`]: the conformance case format (JSON);
//! - [`io`]: the loaders that touch files.

pub mod autoframe;
pub mod brdf;
pub mod brdf_check;
pub mod builtin;
pub mod case;
pub mod compare;
pub mod environment;
pub mod figure;
pub mod generate;
pub mod gl_state;
pub mod image;
pub mod io;
pub mod lanes;
pub mod lighting;
pub mod materials;
pub mod mesh;
pub mod optics;
pub mod render;
pub mod scene;
pub mod scene_file;
#[cfg(test)]
mod test_rng;

pub use image::Image;
pub use lighting::{Light, LightModel, Material, Specular};
pub use mesh::Mesh;
pub use scene::{Camera, Cull, Object, Projection, Scene, Shading};

//! Procedural meshes (placeholder until the generators land).

use crate::mesh::Mesh;
use glam::DVec3;

/// Error from a generator specification.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct GenerateError(pub String);

/// A generator (placeholder).
#[derive(Clone, Debug, PartialEq)]
pub enum Generator {}

impl Generator {
    pub fn from_json(_spec: &serde_json::Value, path: &str) -> Result<Generator, GenerateError> {
        Err(GenerateError(format!(
            "{path}: generators are not available yet"
        )))
    }
}

pub fn generate(g: &Generator) -> Result<Mesh, GenerateError> {
    match *g {}
}

/// Expands separately indexed positions and normals into vertices: a vertex is a
/// distinct (position, normal) index pair, numbered in order of first appearance.
pub fn expand(positions: &[DVec3], normals: &[DVec3], faces: &[[(u32, u32); 3]]) -> Mesh {
    let mut map = std::collections::HashMap::new();
    let mut mesh = Mesh::default();
    for f in faces {
        let mut t = [0u32; 3];
        for (k, &(p, n)) in f.iter().enumerate() {
            t[k] = *map.entry((p, n)).or_insert_with(|| {
                mesh.positions.push(positions[p as usize].as_vec3());
                mesh.normals.push(normals[n as usize].as_vec3());
                (mesh.positions.len() - 1) as u32
            });
        }
        mesh.triangles.push(t);
    }
    mesh
}

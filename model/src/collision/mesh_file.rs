//! Collision meshes read from files (STL, COLLADA, OBJ) as vertex clouds.
//!
//! The collision module treats a mesh as the convex hull of its vertices (what
//! [`super::Geometry::ConvexMesh`] builds), so only the vertices are kept: faces,
//! normals and materials are dropped. Parsing is done by `mesh-loader`, maintained
//! by the same group as `urdf-rs`. Errors are returned as text naming the file so
//! the caller can turn them into the "skipped" list of [`super::robot_collision`]
//! (a warning, never a crash). Invariant: every returned vertex is finite.

use nalgebra::Point3;
use std::path::Path;

/// Reads the vertices of every mesh in a file. The format is chosen from the
/// file's extension (`.stl`, `.dae`, `.obj`, case-insensitive).
pub fn read_mesh_vertices(path: &Path) -> Result<Vec<Point3<f64>>, String> {
    let bytes = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
    mesh_vertices_from_bytes(&bytes, path)
}

/// Parses mesh bytes already in memory; `path` only names the file and picks the
/// format by its extension.
pub fn mesh_vertices_from_bytes(bytes: &[u8], path: &Path) -> Result<Vec<Point3<f64>>, String> {
    let loader = mesh_loader::Loader::default();
    let scene = loader
        .load_from_slice(bytes, path)
        .map_err(|e| format!("{}: {e}", path.display()))?;
    let vertices: Vec<Point3<f64>> = scene
        .meshes
        .iter()
        .flat_map(|m| m.vertices.iter())
        .map(|v| Point3::new(f64::from(v[0]), f64::from(v[1]), f64::from(v[2])))
        .collect();
    if vertices.is_empty() {
        return Err(format!("{}: the mesh has no vertices", path.display()));
    }
    if vertices
        .iter()
        .any(|p| !p.coords.iter().all(|c| c.is_finite()))
    {
        return Err(format!(
            "{}: the mesh has a non-finite vertex",
            path.display()
        ));
    }
    Ok(vertices)
}

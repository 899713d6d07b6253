//! Wavefront OBJ surfaces (palate, bone outlines) into [`TriSurface`], units as in the file.
//!
//! Reads `v x y z [w]` and `f` with `v`, `v/vt`, `v/vt/vn` or `v//vn` corners, 1-based or
//! negative (relative) indices; polygons are fan-triangulated from their first corner. Texture
//! and normal data, groups, objects, materials and smoothing are skipped; any other statement is
//! an error naming file and line, as are bad numbers and out-of-range indices.
use super::ansys::parse_coord;
use crate::error::{GlossaError, Result};
use crate::speaker::mesh::TriSurface;
use nalgebra::Vector3;
use std::path::Path;

/// Reads an OBJ file.
pub fn read_obj(path: &Path) -> Result<TriSurface> {
    let text = super::ansys::read_text(path)?;
    parse_obj(&path.display().to_string(), &text)
}

/// Parses OBJ text; `file` names the source in errors.
pub fn parse_obj(file: &str, text: &str) -> Result<TriSurface> {
    let mut s = TriSurface::default();
    for (line, cols) in super::ansys::data_lines(text) {
        let err = |msg: String| GlossaError::input(file, line, msg);
        match cols[0] {
            c if c.starts_with('#') => {}
            "v" => {
                if !(4..=5).contains(&cols.len()) {
                    return Err(err(format!(
                        "vertex needs 3 coordinates (x y z [w]), found {}",
                        cols.len() - 1
                    )));
                }
                let mut p = [0.0; 3];
                for k in 0..3 {
                    p[k] = parse_coord(file, line, cols[k + 1])?;
                }
                s.vertices.push(Vector3::new(p[0], p[1], p[2]));
            }
            "f" => {
                if cols.len() < 4 {
                    return Err(err(format!(
                        "face needs at least 3 corners, found {}",
                        cols.len() - 1
                    )));
                }
                let mut idx = Vec::with_capacity(cols.len() - 1);
                for c in &cols[1..] {
                    idx.push(corner(c, s.vertices.len()).map_err(err)?);
                }
                for k in 1..idx.len() - 1 {
                    s.triangles.push([idx[0], idx[k], idx[k + 1]]);
                }
            }
            "vt" | "vn" | "vp" | "g" | "o" | "s" | "mtllib" | "usemtl" | "l" | "p" => {}
            other => return Err(err(format!("unsupported OBJ statement '{other}'"))),
        }
    }
    if s.triangles.is_empty() {
        return Err(GlossaError::input(file, 1, "no faces in OBJ file"));
    }
    Ok(s)
}

/// Vertex index (0-based) of a face corner `v`, `v/vt`, `v/vt/vn` or `v//vn`, given the number of
/// vertices read so far (negative indices count back from the last one).
fn corner(c: &str, n_vertices: usize) -> std::result::Result<usize, String> {
    let v = c.split('/').next().unwrap_or("");
    let i: i64 = v
        .parse()
        .map_err(|_| format!("face corner '{c}' has no vertex index"))?;
    let idx = if i > 0 { i - 1 } else { n_vertices as i64 + i };
    if i == 0 || idx < 0 || idx >= n_vertices as i64 {
        return Err(format!(
            "face corner '{c}' refers to vertex {i}, but {n_vertices} are defined"
        ));
    }
    Ok(idx as usize)
}

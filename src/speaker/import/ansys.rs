//! ANSYS `.node` / `.elem` readers (the format ArtiSynth's tongue ships in).
//!
//! `.node`: one node per line, `id x y z` (exactly four columns, coordinates in the file's units).
//! `.elem`: one hexahedron per line, `I J K L M N O P`, then attribute columns (ANSYS writes
//! MAT TYPE REAL SECNUM ESYS), and the element number last; every line has the same number of
//! columns (at least nine). Node order I..P is ANSYS's hex8 order, which is the order of
//! [`HexMesh`]: bottom face I-J-K-L, top face M-N-O-P. Blank lines are skipped; anything else that
//! is not clean numeric data is an error naming file and line, because a silently misread mesh
//! costs far more than a rejected one.
use crate::error::{GlossaError, Result};
use crate::speaker::mesh::HexMesh;
use nalgebra::Vector3;
use std::collections::HashMap;
use std::path::Path;

/// A mesh read from ANSYS files, with the file's numbering kept beside the dense indices.
#[derive(Debug, Clone, Default)]
pub struct AnsysMesh {
    /// Nodes and hexes in file order, coordinates exactly as in the file (file frame).
    pub mesh: HexMesh,
    /// `node_ids[i]` is the file id of dense node `i`.
    pub node_ids: Vec<usize>,
    /// `elem_ids[e]` is the file's element number of hex `e`.
    pub elem_ids: Vec<usize>,
}

impl AnsysMesh {
    /// Dense index of a file node id, if present.
    pub fn node_index(&self, id: usize) -> Option<usize> {
        self.node_ids.iter().position(|&n| n == id)
    }

    /// Map from file node id to dense index (built once by callers that look up many ids).
    pub fn node_map(&self) -> HashMap<usize, usize> {
        self.node_ids
            .iter()
            .enumerate()
            .map(|(i, &id)| (id, i))
            .collect()
    }

    /// Map from file element number to dense hex index.
    pub fn elem_map(&self) -> HashMap<usize, usize> {
        self.elem_ids
            .iter()
            .enumerate()
            .map(|(i, &id)| (id, i))
            .collect()
    }
}

/// Reads a `.node` / `.elem` pair into a [`HexMesh`] (file frame and units, dense indices).
pub fn read_node_elem(node_path: &Path, elem_path: &Path) -> Result<HexMesh> {
    Ok(read_ansys(node_path, elem_path)?.mesh)
}

/// Reads a `.node` / `.elem` pair, keeping the file's node ids and element numbers.
pub fn read_ansys(node_path: &Path, elem_path: &Path) -> Result<AnsysMesh> {
    let node_text = read_text(node_path)?;
    let elem_text = read_text(elem_path)?;
    parse_ansys(
        &node_path.display().to_string(),
        &node_text,
        &elem_path.display().to_string(),
        &elem_text,
    )
}

/// Reads a file as text; bytes that are not UTF-8 are taken as Latin-1 (ANSYS macros often are).
pub(crate) fn read_text(path: &Path) -> Result<String> {
    let bytes = std::fs::read(path).map_err(|e| GlossaError::io(path.display().to_string(), e))?;
    Ok(match String::from_utf8(bytes) {
        Ok(s) => s,
        Err(e) => e.into_bytes().iter().map(|&b| b as char).collect(),
    })
}

/// Parses node and element text; `node_file` / `elem_file` name the sources in errors.
pub fn parse_ansys(
    node_file: &str,
    node_text: &str,
    elem_file: &str,
    elem_text: &str,
) -> Result<AnsysMesh> {
    let (node_ids, nodes) = parse_nodes(node_file, node_text)?;
    let index: HashMap<usize, usize> = node_ids
        .iter()
        .enumerate()
        .map(|(i, &id)| (id, i))
        .collect();
    let (elem_ids, hexes) = parse_elems(elem_file, elem_text, &index)?;
    Ok(AnsysMesh {
        mesh: HexMesh { nodes, hexes },
        node_ids,
        elem_ids,
    })
}

fn parse_nodes(file: &str, text: &str) -> Result<(Vec<usize>, Vec<Vector3<f64>>)> {
    let mut ids = Vec::new();
    let mut nodes = Vec::new();
    let mut seen: HashMap<usize, usize> = HashMap::new();
    for (lineno, cols) in data_lines(text) {
        if cols.len() != 4 {
            return Err(GlossaError::input(
                file,
                lineno,
                format!("expected 4 columns (id x y z), found {}", cols.len()),
            ));
        }
        let id = parse_id(file, lineno, cols[0], "node id")?;
        if let Some(first) = seen.insert(id, lineno) {
            return Err(GlossaError::input(
                file,
                lineno,
                format!("duplicate node id {id} (first on line {first})"),
            ));
        }
        let mut p = [0.0; 3];
        for (k, c) in cols[1..].iter().enumerate() {
            p[k] = parse_coord(file, lineno, c)?;
        }
        ids.push(id);
        nodes.push(Vector3::new(p[0], p[1], p[2]));
    }
    if nodes.is_empty() {
        return Err(GlossaError::input(file, 1, "empty file: no node lines"));
    }
    Ok((ids, nodes))
}

fn parse_elems(
    file: &str,
    text: &str,
    index: &HashMap<usize, usize>,
) -> Result<(Vec<usize>, Vec<[usize; 8]>)> {
    let mut ids = Vec::new();
    let mut hexes = Vec::new();
    let mut ncols: Option<usize> = None;
    let mut seen: HashMap<usize, usize> = HashMap::new();
    for (lineno, cols) in data_lines(text) {
        let want = *ncols.get_or_insert(cols.len());
        if cols.len() < 9 || cols.len() != want {
            let msg = if cols.len() < 9 {
                format!("expected 8 node ids, attributes and an element number (>= 9 columns), found {}", cols.len())
            } else {
                format!(
                    "expected {want} columns like the first element line, found {}",
                    cols.len()
                )
            };
            return Err(GlossaError::input(file, lineno, msg));
        }
        let mut hex = [0usize; 8];
        let mut file_ids = [0usize; 8];
        for k in 0..8 {
            let id = parse_id(file, lineno, cols[k], "node id")?;
            if let Some(j) = file_ids[..k].iter().position(|&p| p == id) {
                return Err(GlossaError::input(
                    file,
                    lineno,
                    format!(
                        "node {id} repeated in element (corners {} and {})",
                        j + 1,
                        k + 1
                    ),
                ));
            }
            file_ids[k] = id;
            hex[k] = *index.get(&id).ok_or_else(|| {
                GlossaError::input(
                    file,
                    lineno,
                    format!("element references missing node {id}"),
                )
            })?;
        }
        for c in &cols[8..cols.len() - 1] {
            c.parse::<i64>().map_err(|_| {
                GlossaError::input(file, lineno, format!("attribute '{c}' is not an integer"))
            })?;
        }
        let num = parse_id(file, lineno, cols[cols.len() - 1], "element number")?;
        if let Some(first) = seen.insert(num, lineno) {
            return Err(GlossaError::input(
                file,
                lineno,
                format!("duplicate element number {num} (first on line {first})"),
            ));
        }
        ids.push(num);
        hexes.push(hex);
    }
    if hexes.is_empty() {
        return Err(GlossaError::input(file, 1, "empty file: no element lines"));
    }
    Ok((ids, hexes))
}

/// Non-blank lines as (1-based line number, whitespace-separated columns).
pub(crate) fn data_lines(text: &str) -> impl Iterator<Item = (usize, Vec<&str>)> {
    text.lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.split_whitespace().collect::<Vec<_>>()))
        .filter(|(_, c)| !c.is_empty())
}

/// A positive integer id (ANSYS numbers from 1).
pub(crate) fn parse_id(file: &str, line: usize, s: &str, what: &str) -> Result<usize> {
    match s.parse::<usize>() {
        Ok(v) if v > 0 => Ok(v),
        _ => Err(GlossaError::input(
            file,
            line,
            format!("{what} '{s}' is not a positive integer"),
        )),
    }
}

/// A finite floating-point number.
pub(crate) fn parse_coord(file: &str, line: usize, s: &str) -> Result<f64> {
    let v: f64 = s
        .parse()
        .map_err(|_| GlossaError::input(file, line, format!("coordinate '{s}' is not a number")))?;
    if !v.is_finite() {
        return Err(GlossaError::input(
            file,
            line,
            format!("coordinate '{s}' is not finite"),
        ));
    }
    Ok(v)
}

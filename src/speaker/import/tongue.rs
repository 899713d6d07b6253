//! The whole ArtiSynth tongue folder as one [`ImportedTongue`] in glossa's frame.
use super::ansys::{data_lines, parse_id, read_ansys, read_text};
use super::fibres::{assign_units, bundle_fmax, parse_macros, parse_max_force};
use super::frame::{mirror_plane, FrameMap};
use super::obj::read_obj;
use crate::error::{GlossaError, Result};
use crate::speaker::mesh::{HexMesh, TriSurface};
use nalgebra::Vector3;
use std::collections::HashMap;
use std::path::Path;

/// File node ids around the two wedge voids the ArtiSynth authors left by deleting two inverted
/// elements: left side (file y < 0), then its mirror image. The README's lists (411 288 412 291
/// 287 293 / 824 701 825 710 700 706) are not mirror images of each other (291 ↔ 704 and
/// 297 ↔ 710 are the mirror pairs; ArtiSynth's own `fillHole` uses 297 and 710), so each side
/// here is the union of both, completed by symmetry.
pub const ARTISYNTH_VOID_NODES: [[usize; 7]; 2] = [
    [287, 288, 291, 293, 297, 411, 412],
    [700, 701, 704, 706, 710, 824, 825],
];

/// Largest mirror mismatch accepted before the midsagittal plane is declared unknown (0.1 mm).
const SYMMETRY_TOL_M: f64 = 1e-4;

/// One fibre: a chain of mesh nodes along which its bundle pulls.
#[derive(Debug, Clone, PartialEq)]
pub struct ImportedFibre {
    /// Bundle name as in the macros (`GGP_L`, …, `SL`).
    pub bundle: String,
    /// glossa control unit driving this fibre (`None` if the muscle has no unit).
    pub unit: Option<&'static str>,
    /// Dense node indices into [`ImportedTongue::mesh`], in macro order.
    pub nodes: Vec<usize>,
    /// Maximum force of this fibre, newtons: its bundle's force shared equally over the bundle's
    /// fibres (chains pull in parallel, the segments of a chain in series carry the same force).
    pub fmax_n: f64,
    /// File ids of fibre ends that are not mesh nodes (the styloid process for STY), dropped
    /// from `nodes`; a consumer can pin these ends to bone.
    pub external_ids: Vec<usize>,
}

/// The ArtiSynth tongue in glossa's frame (metres; x anterior, y up, z left, z = 0 midsagittal).
#[derive(Debug, Clone)]
pub struct ImportedTongue {
    /// The hex mesh in glossa's frame, dense node and element numbering.
    pub mesh: HexMesh,
    /// File id of each dense node.
    pub node_ids: Vec<usize>,
    /// File element number of each hex.
    pub elem_ids: Vec<usize>,
    /// The map applied to the file's coordinates.
    pub frame: FrameMap,
    /// Largest distance of a node's mirror image from the nearest node, metres (symmetry check).
    pub mirror_error_m: f64,
    /// The muscle fibres of `CreateMuscles.mac`.
    pub fibres: Vec<ImportedFibre>,
    /// Element sets of `CreateMuscles.mac` (bundle name, dense hex indices).
    pub bundle_elements: Vec<(String, Vec<usize>)>,
    /// Dense indices of the nodes attached to the jaw (`jawAttachments.txt`).
    pub jaw_nodes: Vec<usize>,
    /// Dense indices of the nodes attached to the hyoid (`hyoidAttachments.txt`).
    pub hyoid_nodes: Vec<usize>,
    /// Dense indices of the midsagittal contour nodes (`tongueContourNodes.txt`).
    pub contour_nodes: Vec<usize>,
    /// `palate1.obj` in the same frame, if the file is there.
    pub palate: Option<TriSurface>,
}

impl ImportedTongue {
    /// Maximum force per control unit (sum over its fibres), in [`super::CONTROL_UNITS`] order;
    /// units without fibres (JO, JC) are left out.
    pub fn unit_fmax(&self) -> Vec<(&'static str, f64)> {
        super::CONTROL_UNITS
            .iter()
            .filter_map(|&u| {
                let mut fs = self.fibres.iter().filter(|f| f.unit == Some(u)).peekable();
                fs.peek()?;
                Some((u, fs.map(|f| f.fmax_n).sum()))
            })
            .collect()
    }

    /// Bundle names with their fibre counts, in macro order.
    pub fn fibre_counts(&self) -> Vec<(String, usize)> {
        let mut out: Vec<(String, usize)> = Vec::new();
        for f in &self.fibres {
            match out.last_mut() {
                Some((b, n)) if *b == f.bundle => *n += 1,
                _ => out.push((f.bundle.clone(), 1)),
            }
        }
        out
    }

    /// Dense indices of the void nodes ([`ARTISYNTH_VOID_NODES`]) present in this mesh.
    pub fn void_nodes(&self) -> Vec<usize> {
        let ids: Vec<usize> = ARTISYNTH_VOID_NODES.iter().flatten().copied().collect();
        (0..self.node_ids.len())
            .filter(|&i| ids.contains(&self.node_ids[i]))
            .collect()
    }

    /// Hexes that touch a wedge void: those sharing at least an edge (2 nodes) with its rim.
    pub fn void_neighbours(&self) -> Vec<usize> {
        let v = self.void_nodes();
        (0..self.mesh.hexes.len())
            .filter(|&e| self.mesh.hexes[e].iter().filter(|n| v.contains(n)).count() >= 2)
            .collect()
    }
}

/// Loads `tongue.node`, `tongue.elem`, `CreateMuscles.mac`, `Fibers.mac`, `MuscleMaxForce.txt`,
/// `jawAttachments.txt`, `hyoidAttachments.txt`, `tongueContourNodes.txt` and (optional)
/// `palate1.obj` from `dir`, checks the anatomy against the expected frame and maps it into
/// glossa's (see [`super::frame`]).
pub fn load_artisynth_tongue(dir: &Path) -> Result<ImportedTongue> {
    let file = |name: &str| dir.join(name);
    let ansys = read_ansys(&file("tongue.node"), &file("tongue.elem"))?;
    let nmap = ansys.node_map();
    let (y_mid, mirror_error_m) = mirror_plane(&ansys.mesh.nodes, 1);
    if mirror_error_m > SYMMETRY_TOL_M {
        return Err(GlossaError::Invalid(format!(
            "{}: mesh is not left-right symmetric about y = {y_mid} (mirror error {:.2} mm), cannot place the midsagittal plane",
            file("tongue.node").display(),
            mirror_error_m * 1e3
        )));
    }
    let frame = FrameMap::artisynth(y_mid);
    let mut mesh = ansys.mesh.clone();
    frame.apply_hex(&mut mesh);

    let macros = parse_macros(
        &file("Fibers.mac").display().to_string(),
        &read_text(&file("Fibers.mac"))?,
        &file("CreateMuscles.mac").display().to_string(),
        &read_text(&file("CreateMuscles.mac"))?,
    )?;
    let force_path = file("MuscleMaxForce.txt");
    let force_file = force_path.display().to_string();
    let forces = parse_max_force(&force_file, &read_text(&force_path)?)?;
    let mut fibres = Vec::new();
    for (name, list) in macros.names.iter().zip(&macros.fibres) {
        let fmax = bundle_fmax(name, &forces, &force_file)? / list.len().max(1) as f64;
        let mut chains = Vec::with_capacity(list.len());
        for f in list {
            chains.push(dense_chain(
                &macros.fibers_file,
                name,
                &f.ids,
                &f.lines,
                &nmap,
            )?);
        }
        let anterior: Vec<f64> = chains
            .iter()
            .map(|(n, _)| centroid(&mesh.nodes, n).x)
            .collect();
        let units = assign_units(name, &anterior);
        for ((nodes, external_ids), unit) in chains.into_iter().zip(units) {
            fibres.push(ImportedFibre {
                bundle: name.clone(),
                unit,
                nodes,
                fmax_n: fmax,
                external_ids,
            });
        }
    }
    let emap = ansys.elem_map();
    let bundle_elements = macros
        .components
        .iter()
        .map(|(name, elems)| {
            let dense = elems.iter().map(|e| {
                emap.get(e).copied().ok_or_else(|| {
                    GlossaError::Invalid(format!("CreateMuscles.mac: component {name} names element {e}, which tongue.elem lacks"))
                })
            });
            Ok((name.clone(), dense.collect::<Result<Vec<_>>>()?))
        })
        .collect::<Result<Vec<_>>>()?;

    let jaw_nodes = read_id_list(&file("jawAttachments.txt"), &nmap)?;
    let hyoid_nodes = read_id_list(&file("hyoidAttachments.txt"), &nmap)?;
    let contour_nodes = read_id_list(&file("tongueContourNodes.txt"), &nmap)?;
    let palate = match file("palate1.obj") {
        p if p.exists() => {
            let mut s = read_obj(&p)?;
            let mut f = frame.clone();
            f.scale = guess_scale(&s.vertices, &ansys.mesh.nodes);
            f.origin *= 1.0 / f.scale; // the midsagittal offset is in metres, the OBJ in its units
            f.apply_tri(&mut s);
            Some(s)
        }
        _ => None,
    };
    let t = ImportedTongue {
        mesh,
        node_ids: ansys.node_ids,
        elem_ids: ansys.elem_ids,
        frame,
        mirror_error_m,
        fibres,
        bundle_elements,
        jaw_nodes,
        hyoid_nodes,
        contour_nodes,
        palate,
    };
    check_anatomy(&t)?;
    Ok(t)
}

/// File ids of a fibre → dense indices; ends outside the mesh are set aside, gaps are errors.
fn dense_chain(
    file: &str,
    bundle: &str,
    ids: &[usize],
    lines: &[usize],
    nmap: &HashMap<usize, usize>,
) -> Result<(Vec<usize>, Vec<usize>)> {
    let mut nodes = Vec::with_capacity(ids.len());
    let mut external = Vec::new();
    for (k, (&id, &line)) in ids.iter().zip(lines).enumerate() {
        match nmap.get(&id) {
            Some(&i) => nodes.push(i),
            None if k == 0 || k + 1 == ids.len() => external.push(id),
            None => {
                return Err(GlossaError::input(
                    file,
                    line,
                    format!("{bundle}: fibre node {id} is not in the mesh"),
                ));
            }
        }
    }
    if nodes.len() < 2 {
        return Err(GlossaError::input(
            file,
            lines[0],
            format!("{bundle}: fibre has fewer than 2 mesh nodes"),
        ));
    }
    Ok((nodes, external))
}

/// Whitespace-separated node ids (any number per line) → dense indices.
fn read_id_list(path: &Path, nmap: &HashMap<usize, usize>) -> Result<Vec<usize>> {
    let f = path.display().to_string();
    let text = read_text(path)?;
    let mut out = Vec::new();
    for (line, cols) in data_lines(&text) {
        for c in cols {
            let id = parse_id(&f, line, c, "node id")?;
            let i = *nmap.get(&id).ok_or_else(|| {
                GlossaError::input(&f, line, format!("node {id} is not in the mesh"))
            })?;
            if out.contains(&i) {
                return Err(GlossaError::input(
                    &f,
                    line,
                    format!("node {id} listed twice"),
                ));
            }
            out.push(i);
        }
    }
    if out.is_empty() {
        return Err(GlossaError::input(&f, 1, "empty file: no node ids"));
    }
    Ok(out)
}

pub(crate) fn centroid(nodes: &[Vector3<f64>], idx: &[usize]) -> Vector3<f64> {
    idx.iter().map(|&i| nodes[i]).sum::<Vector3<f64>>() / idx.len().max(1) as f64
}

/// File units of a surface relative to a mesh in metres: 1, 1e-2 or 1e-3, whichever makes the
/// surface's bounding-box diagonal closest (in ratio) to the mesh's. Palate and tongue are of
/// the same anatomical size, so a factor of ten is unambiguous.
fn guess_scale(surface: &[Vector3<f64>], mesh_m: &[Vector3<f64>]) -> f64 {
    let diag = |p: &[Vector3<f64>]| {
        let lo = p
            .iter()
            .fold(Vector3::repeat(f64::INFINITY), |a, b| a.inf(b));
        let hi = p
            .iter()
            .fold(Vector3::repeat(f64::NEG_INFINITY), |a, b| a.sup(b));
        (hi - lo).norm()
    };
    let (s, m) = (diag(surface), diag(mesh_m));
    [1.0, 1e-2, 1e-3]
        .into_iter()
        .min_by(|a, b| ((a * s / m).ln().abs()).total_cmp(&(b * s / m).ln().abs()))
        .unwrap_or(1.0)
}

/// Refuses data that contradicts the frame we assume (e.g. a differently oriented export):
/// jaw attachments anterior of the hyoid ones, both below the centroid, `_L` bundles at z > 0.
fn check_anatomy(t: &ImportedTongue) -> Result<()> {
    let c = centroid(&t.mesh.nodes, &(0..t.mesh.nodes.len()).collect::<Vec<_>>());
    let jaw = centroid(&t.mesh.nodes, &t.jaw_nodes);
    let hyoid = centroid(&t.mesh.nodes, &t.hyoid_nodes);
    let left: Vec<usize> = t
        .fibres
        .iter()
        .filter(|f| f.bundle.ends_with("_L"))
        .flat_map(|f| f.nodes.clone())
        .collect();
    let left_z = if left.is_empty() {
        1.0
    } else {
        centroid(&t.mesh.nodes, &left).z
    };
    if jaw.x <= hyoid.x || jaw.y >= c.y || hyoid.y >= c.y || left_z <= 0.0 {
        return Err(GlossaError::Invalid(format!(
            "ArtiSynth tongue: anatomy does not match the expected file frame (jaw {jaw:?}, hyoid {hyoid:?}, centroid {c:?}, left bundles z {left_z})"
        )));
    }
    Ok(())
}

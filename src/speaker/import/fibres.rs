//! Muscle bundles of the ArtiSynth tongue: fibre node chains (`Fibers.mac`), bundle names and
//! element sets (`CreateMuscles.mac`), maximum forces (`MuscleMaxForce.txt`), and the mapping of
//! bundles onto glossa's control units.
//!
//! `Fibers.mac` fills three arrays: `NB_FIBERS(m)` fibres in muscle `m`,
//! `NB_NODES_FIBER(f,m)` nodes in fibre `f`, and `FIBER(n,f,m)` the file id of its `n`-th node.
//! The muscle index `m` follows `muscleName(m)` of `CreateMuscles.mac` (GGP_L, GGP_R, …, SL); the
//! `_L` bundles lie at negative file y, which is how the lateral axis sign is fixed (see
//! [`super::frame`]). Entries beyond the declared counts, or missing ones, are errors.
use super::apdl::{self, Macro, Value};
use crate::error::{GlossaError, Result};

/// glossa's 18 control units (JO and JC, jaw opener and closer, have no tongue fibres).
pub const CONTROL_UNITS: [&str; 18] = [
    "GGa", "GGm", "GGp", "SG", "HG", "GH", "MH", "IL", "SLa", "SLp", "Va", "Vm", "Vp", "Ta", "Tm",
    "Tp", "JO", "JC",
];

/// One fibre as the macro states it: file node ids, with the line of each `FIBER` assignment.
#[derive(Debug, Clone)]
pub struct MacroFibre {
    /// File node ids along the fibre.
    pub ids: Vec<usize>,
    /// Macro line of each id's assignment.
    pub lines: Vec<usize>,
}

/// What the two macros define, in the macros' numbering.
#[derive(Debug, Clone)]
pub struct MuscleMacros {
    /// File name of `Fibers.mac` (for error messages).
    pub fibers_file: String,
    /// Bundle names, `muscleName(1..)`.
    pub names: Vec<String>,
    /// `fibres[m]`: fibres of bundle `m` in macro order.
    pub fibres: Vec<Vec<MacroFibre>>,
    /// Element components of `CreateMuscles.mac`: name and file element numbers.
    pub components: Vec<(String, Vec<usize>)>,
}

/// Parses `Fibers.mac` (`fibers_text`) and `CreateMuscles.mac` (`muscles_text`).
pub fn parse_macros(
    fibers_file: &str,
    fibers_text: &str,
    muscles_file: &str,
    muscles_text: &str,
) -> Result<MuscleMacros> {
    let fib = apdl::parse(fibers_file, fibers_text)?;
    let cm = apdl::parse(muscles_file, muscles_text)?;
    let n_muscles = fib
        .dims("NB_FIBERS")
        .ok_or_else(|| GlossaError::Invalid(format!("{fibers_file}: no *DIM of NB_FIBERS")))?[0];
    let names = muscle_names(&cm, n_muscles)?;
    let mut fibres = Vec::with_capacity(n_muscles);
    let mut declared = 0usize;
    for m in 1..=n_muscles {
        let (nf, _) = fib.get_int("NB_FIBERS", [m, 1, 1])?;
        let mut list = Vec::with_capacity(nf);
        for f in 1..=nf {
            let (nn, line) = fib.get_int("NB_NODES_FIBER", [f, m, 1])?;
            if nn < 2 {
                return Err(GlossaError::input(
                    fibers_file,
                    line,
                    format!("fibre {f} of {} has {nn} nodes", names[m - 1]),
                ));
            }
            let mut fibre = MacroFibre {
                ids: Vec::with_capacity(nn),
                lines: Vec::with_capacity(nn),
            };
            for n in 1..=nn {
                let (id, line) = fib.get_int("FIBER", [n, f, m])?;
                fibre.ids.push(id);
                fibre.lines.push(line);
            }
            declared += nn;
            list.push(fibre);
        }
        fibres.push(list);
    }
    check_no_extra(&fib, &fibres, declared)?;
    Ok(MuscleMacros {
        fibers_file: fibers_file.to_string(),
        names,
        fibres,
        components: cm.components,
    })
}

/// Every `FIBER` entry must belong to a declared fibre, else the counts and the data disagree.
fn check_no_extra(fib: &Macro, fibres: &[Vec<MacroFibre>], declared: usize) -> Result<()> {
    let arr = fib
        .arrays
        .get("FIBER")
        .ok_or_else(|| GlossaError::Invalid(format!("{}: no FIBER array", fib.file)))?;
    if arr.values.len() == declared {
        return Ok(());
    }
    let (idx, (_, line)) = arr
        .values
        .iter()
        .filter(|(k, _)| {
            fibres
                .get(k[2] - 1)
                .and_then(|m| m.get(k[1] - 1))
                .is_none_or(|f| k[0] > f.ids.len())
        })
        .min_by_key(|(_, (_, l))| *l)
        .expect("more values than declared implies an extra one");
    Err(GlossaError::input(
        &fib.file,
        *line,
        format!(
            "FIBER({},{},{}) lies outside the counts NB_FIBERS / NB_NODES_FIBER declare",
            idx[0], idx[1], idx[2]
        ),
    ))
}

fn muscle_names(cm: &Macro, n: usize) -> Result<Vec<String>> {
    (1..=n)
        .map(|m| match cm.get("muscleName", [m, 1, 1]) {
            Some((Value::Str(s), _)) => Ok(s.trim().to_string()),
            Some((v, line)) => Err(GlossaError::input(
                &cm.file,
                *line,
                format!("muscleName({m}) = {v:?} is not a name"),
            )),
            None => Err(GlossaError::Invalid(format!(
                "{}: muscleName({m}) is never set",
                cm.file
            ))),
        })
        .collect()
}

/// `MuscleMaxForce.txt`: `NAME newtons` per line (names without side, e.g. `GGP 37`).
pub fn parse_max_force(file: &str, text: &str) -> Result<Vec<(String, f64)>> {
    let mut out: Vec<(String, f64)> = Vec::new();
    for (line, cols) in super::ansys::data_lines(text) {
        if cols.len() != 2 {
            return Err(GlossaError::input(
                file,
                line,
                format!("expected 'NAME newtons', found {} columns", cols.len()),
            ));
        }
        let f: f64 = cols[1]
            .parse()
            .ok()
            .filter(|v: &f64| v.is_finite() && *v >= 0.0)
            .ok_or_else(|| {
                GlossaError::input(
                    file,
                    line,
                    format!("force '{}' is not a non-negative number", cols[1]),
                )
            })?;
        if out.iter().any(|(n, _)| n.eq_ignore_ascii_case(cols[0])) {
            return Err(GlossaError::input(
                file,
                line,
                format!("muscle {} listed twice", cols[0]),
            ));
        }
        out.push((cols[0].to_ascii_uppercase(), f));
    }
    if out.is_empty() {
        return Err(GlossaError::input(file, 1, "empty file: no forces"));
    }
    Ok(out)
}

/// The muscle a bundle belongs to: `GGP_L` → `GGP`, `SL` → `SL`.
pub fn muscle_of(bundle: &str) -> &str {
    bundle
        .strip_suffix("_L")
        .or_else(|| bundle.strip_suffix("_R"))
        .unwrap_or(bundle)
}

/// The one control unit of a muscle that maps whole; `None` for the split ones (SL, VERT, TRANS)
/// and for unknown muscles.
pub fn whole_unit(muscle: &str) -> Option<&'static str> {
    Some(match muscle {
        "GGA" => "GGa",
        "GGM" => "GGm",
        "GGP" => "GGp",
        "STY" => "SG",
        "HG" => "HG",
        "GH" => "GH",
        "MH" => "MH",
        "IL" => "IL",
        _ => return None,
    })
}

/// Units of muscles split front to back, anterior first.
pub fn split_units(muscle: &str) -> Option<&'static [&'static str]> {
    match muscle {
        "SL" => Some(&["SLa", "SLp"]),
        "VERT" => Some(&["Va", "Vm", "Vp"]),
        "TRANS" => Some(&["Ta", "Tm", "Tp"]),
        _ => None,
    }
}

/// Assigns units to the fibres of one bundle given each fibre's anterior coordinate (glossa x).
///
/// Whole muscles give every fibre the same unit. Split muscles rank the bundle's fibres by the
/// anterior coordinate of their centroid and cut the ranking into equal counts (halves for SL,
/// thirds for VERT and TRANS; ties keep macro order), so each unit gets fibres and left and right
/// bundles split identically. Counts, not lengths: the bundles are sheets of near-parallel fibres
/// and equal counts keep the units' forces comparable.
pub fn assign_units(bundle: &str, anterior: &[f64]) -> Vec<Option<&'static str>> {
    let muscle = muscle_of(bundle);
    if let Some(u) = whole_unit(muscle) {
        return vec![Some(u); anterior.len()];
    }
    let Some(units) = split_units(muscle) else {
        return vec![None; anterior.len()];
    };
    let mut order: Vec<usize> = (0..anterior.len()).collect();
    order.sort_by(|&a, &b| anterior[b].total_cmp(&anterior[a])); // stable: most anterior first
    let mut out = vec![None; anterior.len()];
    let n = anterior.len();
    for (rank, &i) in order.iter().enumerate() {
        out[i] = Some(units[rank * units.len() / n.max(1)]);
    }
    out
}

/// Maximum force of one bundle: bilateral muscles (`_L`/`_R`) get half the file's value each, as
/// ArtiSynth does; the unpaired SL gets all of it. Errors if the muscle has no force listed.
pub fn bundle_fmax(bundle: &str, forces: &[(String, f64)], file: &str) -> Result<f64> {
    let muscle = muscle_of(bundle);
    let f = forces
        .iter()
        .find(|(n, _)| n.eq_ignore_ascii_case(muscle))
        .map(|(_, f)| *f)
        .ok_or_else(|| {
            GlossaError::Invalid(format!("{file}: no maximum force for muscle {muscle}"))
        })?;
    Ok(if muscle.len() < bundle.len() {
        f / 2.0
    } else {
        f
    })
}

//! A small reader for the subset of ANSYS APDL the ArtiSynth tongue macros use.
//!
//! Not an interpreter: it records scalar parameters (`nb = 21`), `*DIM` arrays and their element
//! assignments (`FIBER(3,2,1)=135`, `muscleName(1) = 'GGP_L'`), and element-selection commands
//! (`ESEL`, `CM`, `CMGRP`) into named element components. `!` starts a comment, `/` commands
//! (`/NOPR`) are ignored, names are case-insensitive. Anything else is an error naming the line,
//! so that a macro using a construct we do not understand is rejected rather than half-read.
use crate::error::{GlossaError, Result};
use std::collections::HashMap;

/// A parameter value: APDL numbers are doubles, CHAR values are quoted strings.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// A number.
    Num(f64),
    /// A quoted string.
    Str(String),
}

/// A `*DIM` array: up to three 1-based dimensions, sparse values with the line that set them.
#[derive(Debug, Clone, Default)]
pub struct Array {
    /// The declared dimensions (1 for unused ones).
    pub dims: [usize; 3],
    /// Assigned values by 1-based index, each with the line that set it.
    pub values: HashMap<[usize; 3], (Value, usize)>,
}

/// What a macro defines.
#[derive(Debug, Clone, Default)]
pub struct Macro {
    /// The macro's file name, for error messages.
    pub file: String,
    /// Scalar parameters by lower-case name.
    pub scalars: HashMap<String, Value>,
    /// `*DIM` arrays by lower-case name.
    pub arrays: HashMap<String, Array>,
    /// Element components (`CM,name,ELEM`) in definition order: name and sorted element numbers.
    pub components: Vec<(String, Vec<usize>)>,
}

impl Macro {
    /// The value of `name(i,j,k)` (unused trailing indices are 1) and the line that set it.
    pub fn get(&self, name: &str, idx: [usize; 3]) -> Option<&(Value, usize)> {
        self.arrays
            .get(&name.to_ascii_uppercase())?
            .values
            .get(&idx)
    }

    /// An integer array entry; errors name the macro and what is missing or wrong.
    pub fn get_int(&self, name: &str, idx: [usize; 3]) -> Result<(usize, usize)> {
        match self.get(name, idx) {
            Some((Value::Num(v), line)) if *v >= 0.0 && v.fract() == 0.0 => {
                Ok((*v as usize, *line))
            }
            Some((v, line)) => Err(GlossaError::input(
                &self.file,
                *line,
                format!("{name}{idx:?} = {v:?} is not a non-negative integer"),
            )),
            None => Err(GlossaError::Invalid(format!(
                "{}: {name}{} is never set",
                self.file,
                fmt_idx(idx)
            ))),
        }
    }

    /// Dimensions of an array, if declared.
    pub fn dims(&self, name: &str) -> Option<[usize; 3]> {
        self.arrays.get(&name.to_ascii_uppercase()).map(|a| a.dims)
    }
}

fn fmt_idx(idx: [usize; 3]) -> String {
    format!("({},{},{})", idx[0], idx[1], idx[2])
}

/// Parses macro text (`file` names it in errors).
pub fn parse(file: &str, text: &str) -> Result<Macro> {
    let mut m = Macro {
        file: file.to_string(),
        ..Default::default()
    };
    let mut selection: Vec<usize> = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        let stmt = raw.split('!').next().unwrap_or("").trim();
        if stmt.is_empty() || stmt.starts_with('/') {
            continue;
        }
        let err = |msg: String| GlossaError::input(file, line, msg);
        let upper = stmt.to_ascii_uppercase();
        if upper.starts_with("*DIM") {
            let f: Vec<&str> = stmt.split(',').map(str::trim).collect();
            if f.len() < 4 {
                return Err(err(format!(
                    "*DIM needs a name, a type and a size: '{stmt}'"
                )));
            }
            let name = f[1].to_ascii_uppercase();
            let ty = f[2].to_ascii_uppercase();
            if !matches!(ty.as_str(), "" | "ARRAY" | "CHAR") {
                return Err(err(format!("*DIM type '{}' not supported", f[2])));
            }
            let mut dims = [1usize; 3];
            // A size naming an undefined parameter (CreateMuscles.mac ends with one) leaves the
            // array unusable rather than failing the macro: 0 rejects any later assignment.
            for (k, s) in f[3..].iter().take(3).enumerate() {
                dims[k] = resolve_int(&m, s).unwrap_or(0);
            }
            m.arrays.insert(
                name,
                Array {
                    dims,
                    values: HashMap::new(),
                },
            );
        } else if let Some(eq) = stmt.find('=') {
            let lhs = stmt[..eq].trim();
            let value = parse_value(stmt[eq + 1..].trim())
                .ok_or_else(|| err(format!("bad value in '{stmt}'")))?;
            if let Some(open) = lhs.find('(') {
                let name = lhs[..open].trim().to_ascii_uppercase();
                let inner = lhs[open + 1..]
                    .strip_suffix(')')
                    .ok_or_else(|| err(format!("bad subscript in '{lhs}'")))?;
                let mut idx = [1usize; 3];
                let parts: Vec<&str> = inner.split(',').map(str::trim).collect();
                if parts.len() > 3 {
                    return Err(err(format!("more than 3 subscripts in '{lhs}'")));
                }
                for (k, s) in parts.iter().enumerate() {
                    idx[k] = resolve_int(&m, s)
                        .ok_or_else(|| err(format!("subscript '{s}' is not a known integer")))?;
                }
                let arr = m
                    .arrays
                    .get_mut(&name)
                    .ok_or_else(|| err(format!("array {name} used before *DIM")))?;
                if idx.iter().zip(arr.dims).any(|(&i, d)| i == 0 || i > d) {
                    return Err(err(format!(
                        "{name}{} outside *DIM {:?}",
                        fmt_idx(idx),
                        arr.dims
                    )));
                }
                if arr.values.insert(idx, (value, line)).is_some() {
                    return Err(err(format!("{name}{} assigned twice", fmt_idx(idx))));
                }
            } else {
                m.scalars.insert(lhs.to_ascii_uppercase(), value);
            }
        } else {
            let f: Vec<String> = upper.split(',').map(|s| s.trim().to_string()).collect();
            match f[0].as_str() {
                "ESEL" => esel(&f, &mut selection).map_err(err)?,
                "CM" => {
                    if f.len() < 3 || f[2] != "ELEM" || f[1].is_empty() {
                        return Err(err(format!("only 'CM,name,ELEM' is supported: '{stmt}'")));
                    }
                    let mut set = selection.clone();
                    set.sort_unstable();
                    set.dedup();
                    m.components.push((f[1].clone(), set));
                }
                "CMGRP" => {} // groups of components: the parts are already recorded
                _ => return Err(err(format!("unsupported APDL statement '{stmt}'"))),
            }
        }
    }
    Ok(m)
}

/// `ESEL,type,ELEM,,vmin[,vmax[,vinc]]` with type S (new), A (add), U (unselect) or NONE.
fn esel(f: &[String], sel: &mut Vec<usize>) -> std::result::Result<(), String> {
    let kind = f.get(1).map(String::as_str).unwrap_or("");
    if kind == "NONE" {
        sel.clear();
        return Ok(());
    }
    if f.get(2).map(String::as_str) != Some("ELEM") {
        return Err(format!("only ESEL on ELEM is supported: '{}'", f.join(",")));
    }
    let num = |k: usize| -> std::result::Result<Option<usize>, String> {
        match f.get(k).map(String::as_str) {
            None | Some("") => Ok(None),
            Some(s) => s
                .parse()
                .map(Some)
                .map_err(|_| format!("ESEL value '{s}' is not an integer")),
        }
    };
    let lo = num(4)?.ok_or("ESEL without a value")?;
    let hi = num(5)?.unwrap_or(lo);
    let step = num(6)?.unwrap_or(1).max(1);
    let range: Vec<usize> = (lo..=hi).step_by(step).collect();
    match kind {
        "S" => *sel = range,
        "A" => sel.extend(range),
        "U" => sel.retain(|e| !range.contains(e)),
        _ => return Err(format!("ESEL type '{kind}' not supported")),
    }
    Ok(())
}

fn parse_value(s: &str) -> Option<Value> {
    if let Some(inner) = s.strip_prefix('\'') {
        return inner.strip_suffix('\'').map(|v| Value::Str(v.to_string()));
    }
    s.parse::<f64>()
        .ok()
        .filter(|v| v.is_finite())
        .map(Value::Num)
}

/// An integer literal or the name of an integer scalar parameter.
fn resolve_int(m: &Macro, s: &str) -> Option<usize> {
    if let Ok(v) = s.parse::<usize>() {
        return Some(v);
    }
    match m.scalars.get(&s.to_ascii_uppercase())? {
        Value::Num(v) if *v >= 0.0 && v.fract() == 0.0 => Some(*v as usize),
        _ => None,
    }
}

//! Reader for `length_cm,area_cm2` area-function CSV files (glottis first). Strict: every error
//! names `file:line` and what is wrong, so a bad row from the 3D extraction is found at once.
use super::area::{AreaFunction, Section};
use crate::error::{GlossaError, Result};
use crate::table::{last_line, rows};
use std::path::Path;

/// Reads an area-function CSV from disk; see [`parse_area_csv`] for the format.
pub fn read_area_csv(path: &Path) -> Result<AreaFunction> {
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| GlossaError::io(&name, e))?;
    parse_area_csv(&text, &name)
}

/// Parses `length_cm,area_cm2` rows ([`crate::table::rows`]: blank lines and `#` comments,
/// whole-line or trailing, are ignored; the first non-comment row may be a header). Lengths must be > 0;
/// areas ≥ 0 (areas below [`super::AREA_FLOOR_CM2`] are floored, negative ones are rejected).
pub fn parse_area_csv(text: &str, file: &str) -> Result<AreaFunction> {
    let mut sections = Vec::new();
    for row in rows(text, file) {
        row.expect_fields(2, "length_cm,area_cm2")?;
        let length = row.number(0, "length_cm")?;
        let area = row.number(1, "area_cm2")?;
        if length <= 0.0 {
            return Err(row.error(format!("length_cm must be > 0, got {length}")));
        }
        if area < 0.0 {
            return Err(row.error(format!("area_cm2 must be ≥ 0, got {area}")));
        }
        sections.push(Section::from_cm(length, area));
    }
    let last = last_line(text);
    if sections.is_empty() {
        return Err(GlossaError::input(
            file,
            last,
            "no sections: expected rows `length_cm,area_cm2`",
        ));
    }
    AreaFunction::new(sections).map_err(|e| GlossaError::input(file, last, e.to_string()))
}

/// One vowel's `(length_cm, area_cm2)` sections from a table of measured tracts with rows
/// `vowel,section,length_cm,area_cm2` in order glottis to lips (Fant 1960 in ../shared/reference,
/// Story et al. in data/area-functions); `#` lines and the header are skipped. A malformed row
/// of that vowel names `file:line`; a vowel with no rows is an error.
pub fn read_vowel_tract(path: &Path, vowel: &str) -> Result<Vec<(f64, f64)>> {
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| GlossaError::io(&name, e))?;
    let mut out = Vec::new();
    for row in rows(&text, &name).filter(|r| r.fields.first() == Some(&vowel)) {
        row.expect_fields(4, "vowel,section,length_cm,area_cm2")?;
        let (l, a) = (row.number(2, "length_cm")?, row.number(3, "area_cm2")?);
        if l <= 0.0 || a < 0.0 {
            return Err(row.error("expected length_cm > 0, area_cm2 ≥ 0"));
        }
        out.push((l, a));
    }
    if out.is_empty() {
        return Err(GlossaError::input(
            &name,
            last_line(&text),
            format!("no rows for vowel `{vowel}`"),
        ));
    }
    Ok(out)
}

/// The tract with the sections whose centre lies within 0.5 cm of `fraction` of its length
/// closed (area 0): a 1 cm closure at a place of articulation.
pub fn with_closure(mut tract: Vec<(f64, f64)>, fraction: f64) -> Vec<(f64, f64)> {
    let total: f64 = tract.iter().map(|s| s.0).sum();
    let mut at = 0.0;
    for s in &mut tract {
        if (at + 0.5 * s.0 - fraction * total).abs() <= 0.5 {
            s.1 = 0.0;
        }
        at += s.0;
    }
    tract
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_comments_and_floor() {
        let t = "# tract\nlength_cm,area_cm2\n0.5, 2.0 # glottis\n\n0.5,0.001\n";
        let af = parse_area_csv(t, "x.csv").unwrap();
        assert_eq!(af.sections.len(), 2);
        assert!(
            (af.sections[1].area_m2 - 1e-6).abs() < 1e-15,
            "floored to 0.01 cm²"
        );
    }

    #[test]
    fn errors_name_file_and_line() {
        let cases = [
            (
                "0.5,1\n0.5,abc\n",
                "x.csv:2: area_cm2 `abc` is not a number",
            ),
            ("0.5,1\n0,1\n", "x.csv:2: length_cm must be > 0, got 0"),
            ("0.5,1\n\n0.5,-2\n", "x.csv:3: area_cm2 must be ≥ 0, got -2"),
            ("0.5,NaN\n", "x.csv:1: area_cm2 `NaN` is not finite"),
            (
                "0.5,1,3\n",
                "x.csv:1: expected 2 fields `length_cm,area_cm2`, found 3",
            ),
            (
                "# nothing\n",
                "x.csv:1: no sections: expected rows `length_cm,area_cm2`",
            ),
            (
                "length_cm,area_cm2\nlength_cm,area_cm2\n",
                "x.csv:2: length_cm `length_cm` is not a number",
            ),
        ];
        for (text, want) in cases {
            let got = parse_area_csv(text, "x.csv").unwrap_err().to_string();
            assert_eq!(got, want);
            assert!(!got.contains('\n'));
        }
    }

    #[test]
    fn vowel_tables_read_one_vowel_and_name_a_bad_row() {
        let path = std::env::temp_dir().join(format!("glossa-vowels-{}.csv", std::process::id()));
        std::fs::write(&path, "# t\nvowel,section,length_cm,area_cm2\na,1,0.5,1.0\ni,1,0.5,2.0\na,2,0.5,0.0\ni,2,x,1\n").unwrap();
        assert_eq!(
            read_vowel_tract(&path, "a").unwrap(),
            vec![(0.5, 1.0), (0.5, 0.0)]
        );
        let e = read_vowel_tract(&path, "i").unwrap_err().to_string();
        assert!(e.contains(":6"), "{e}");
        assert!(read_vowel_tract(&path, "u").is_err());
        let closed = with_closure(vec![(0.25, 1.0); 8], 0.5);
        assert_eq!(closed.iter().filter(|s| s.1 == 0.0).count(), 4);
        std::fs::remove_file(&path).ok();
    }
}

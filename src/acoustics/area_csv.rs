//! Reader for `length_cm,area_cm2` area-function CSV files (glottis first). Strict: every error
//! names `file:line` and what is wrong, so a bad row from the 3D extraction is found at once.
use super::area::{AreaFunction, Section};
use crate::error::{GlossaError, Result};
use std::path::Path;

/// Reads an area-function CSV from disk; see [`parse_area_csv`] for the format.
pub fn read_area_csv(path: &Path) -> Result<AreaFunction> {
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| GlossaError::io(&name, e))?;
    parse_area_csv(&text, &name)
}

/// Parses `length_cm,area_cm2` rows. Blank lines and `#` comments (whole-line or trailing) are
/// ignored; the first non-comment row may be a header (no numeric field). Lengths must be > 0;
/// areas ≥ 0 (areas below [`super::AREA_FLOOR_CM2`] are floored, negative ones are rejected).
pub fn parse_area_csv(text: &str, file: &str) -> Result<AreaFunction> {
    let mut sections = Vec::new();
    let mut seen_row = false;
    let mut last_line = 1;
    for (i, raw) in text.lines().enumerate() {
        let line_no = i + 1;
        last_line = line_no;
        let line = raw.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        let first_row = !seen_row;
        seen_row = true;
        if first_row && fields.iter().all(|f| f.parse::<f64>().is_err()) {
            continue; // header, e.g. `length_cm,area_cm2`
        }
        if fields.len() != 2 {
            return Err(GlossaError::input(
                file,
                line_no,
                format!(
                    "expected 2 fields `length_cm,area_cm2`, found {}",
                    fields.len()
                ),
            ));
        }
        let length = number(fields[0], "length_cm", file, line_no)?;
        let area = number(fields[1], "area_cm2", file, line_no)?;
        if length <= 0.0 {
            return Err(GlossaError::input(
                file,
                line_no,
                format!("length_cm must be > 0, got {length}"),
            ));
        }
        if area < 0.0 {
            return Err(GlossaError::input(
                file,
                line_no,
                format!("area_cm2 must be ≥ 0, got {area}"),
            ));
        }
        sections.push(Section::from_cm(length, area));
    }
    if sections.is_empty() {
        return Err(GlossaError::input(
            file,
            last_line,
            "no sections: expected rows `length_cm,area_cm2`",
        ));
    }
    AreaFunction::new(sections).map_err(|e| GlossaError::input(file, last_line, e.to_string()))
}

fn number(field: &str, what: &str, file: &str, line: usize) -> Result<f64> {
    let v: f64 = field
        .parse()
        .map_err(|_| GlossaError::input(file, line, format!("{what} `{field}` is not a number")))?;
    if !v.is_finite() {
        return Err(GlossaError::input(
            file,
            line,
            format!("{what} `{field}` is not finite"),
        ));
    }
    Ok(v)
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
}

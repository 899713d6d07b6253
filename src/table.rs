#![warn(missing_docs)]
//! One reader for the project's comma-separated tables (area functions, posture targets, tables
//! of measured tracts, corpus rows): blank lines and `#` comments (whole-line or trailing) are
//! skipped, a first row with no numeric field is a header, fields are trimmed, and every error
//! names `file:line`, so a bad row is found at once.
use crate::error::{GlossaError, Result};

/// One data row of a table.
#[derive(Debug, Clone)]
pub struct Row<'a> {
    /// The file's name as errors show it.
    pub file: &'a str,
    /// Its line number (1-based).
    pub line: usize,
    /// The comma-separated fields, trimmed.
    pub fields: Vec<&'a str>,
}

impl<'a> Row<'a> {
    /// The row `text` at line `line` of `file` (no comment or header handling: a corpus chunk
    /// is read line by line at known line numbers).
    pub fn split(file: &'a str, line: usize, text: &'a str) -> Row<'a> {
        Row {
            file,
            line,
            fields: text.split(',').map(str::trim).collect(),
        }
    }

    /// An input error at this row.
    pub fn error(&self, msg: impl Into<String>) -> GlossaError {
        GlossaError::input(self.file, self.line, msg)
    }

    /// Exactly `n` fields (`names` says which, in the message), or an error.
    pub fn expect_fields(&self, n: usize, names: &str) -> Result<()> {
        if self.fields.len() == n {
            return Ok(());
        }
        Err(self.error(format!(
            "expected {n} fields `{names}`, found {}",
            self.fields.len()
        )))
    }

    /// Field `k` as a finite number; `what` names it in the message.
    pub fn number(&self, k: usize, what: &str) -> Result<f64> {
        let field = self.fields.get(k).copied().unwrap_or("");
        let v: f64 = field
            .parse()
            .map_err(|_| self.error(format!("{what} `{field}` is not a number")))?;
        if !v.is_finite() {
            return Err(self.error(format!("{what} `{field}` is not finite")));
        }
        Ok(v)
    }

    /// Field `k` as a non-negative integer; `what` names it in the message.
    pub fn integer<T: std::str::FromStr>(&self, k: usize, what: &str) -> Result<T> {
        let field = self.fields.get(k).copied().unwrap_or("");
        field
            .parse()
            .map_err(|_| self.error(format!("{what} `{field}` is not an integer")))
    }
}

/// The data rows of `text`, the contents of `file`: comments, blank lines and a header skipped.
pub fn rows<'a>(text: &'a str, file: &'a str) -> impl Iterator<Item = Row<'a>> {
    let mut first = true;
    text.lines().enumerate().filter_map(move |(i, raw)| {
        let body = raw.split('#').next().unwrap_or("").trim();
        if body.is_empty() {
            return None;
        }
        let row = Row::split(file, i + 1, body);
        let header = first && row.fields.iter().all(|f| f.parse::<f64>().is_err());
        first = false;
        (!header).then_some(row)
    })
}

/// The number of the last line of `text` (1 when empty): where an error about the table as a
/// whole (too few rows) points.
pub fn last_line(text: &str) -> usize {
    text.lines().count().max(1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_skip_comments_blank_lines_and_one_header() {
        let text = "# a table\nx_cm,y_cm\n\n1, 2 # trailing\n3,4\n";
        let r: Vec<Row> = rows(text, "t.csv").collect();
        assert_eq!(r.len(), 2);
        assert_eq!((r[0].line, r[0].fields.clone()), (4, vec!["1", "2"]));
        assert_eq!(r[1].number(1, "y_cm").unwrap(), 4.0);
        // Only the first row can be a header.
        assert_eq!(rows("1,2\na,b\n", "t.csv").count(), 2);
        assert_eq!(last_line(text), 5);
    }

    #[test]
    fn errors_name_file_line_and_field() {
        let r = rows("1,abc\n2,NaN\n1,2,3\n", "t.csv").collect::<Vec<_>>();
        let e = r[0].number(1, "y_cm").unwrap_err().to_string();
        assert_eq!(e, "t.csv:1: y_cm `abc` is not a number");
        let e = r[1].number(1, "y_cm").unwrap_err().to_string();
        assert_eq!(e, "t.csv:2: y_cm `NaN` is not finite");
        let e = r[2].expect_fields(2, "x_cm,y_cm").unwrap_err().to_string();
        assert_eq!(e, "t.csv:3: expected 2 fields `x_cm,y_cm`, found 3");
        assert!(r[2].integer::<u64>(0, "index").is_ok());
        let e = r[0].integer::<u64>(1, "index").unwrap_err().to_string();
        assert_eq!(e, "t.csv:1: index `abc` is not an integer");
    }
}

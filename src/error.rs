//! One error type for the library; the CLI prints it on one line and exits with status 2.
#![warn(missing_docs)]
use thiserror::Error;

/// Every error the library returns.
#[derive(Debug, Error)]
pub enum GlossaError {
    /// Bad input from a user-supplied file: names file, line and what is wrong.
    #[error("{file}:{line}: {msg}")]
    Input {
        /// The file, as the user named it.
        file: String,
        /// 1-based line (0: the whole file).
        line: usize,
        /// What is wrong.
        msg: String,
    },
    /// Bad value on the command line or in a call.
    #[error("{0}")]
    Invalid(String),
    /// A solver that could not go on (never a NaN result).
    #[error("solver: {0}")]
    Solver(String),
    /// A file that could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file's path.
        path: String,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
}

/// The library's result type.
pub type Result<T> = std::result::Result<T, GlossaError>;

impl GlossaError {
    /// A [`GlossaError::Input`]: `msg` about line `line` of `file`.
    pub fn input(file: impl Into<String>, line: usize, msg: impl Into<String>) -> Self {
        GlossaError::Input {
            file: file.into(),
            line,
            msg: msg.into(),
        }
    }
    /// `text`, the contents of `file`, parsed as TOML; an error names the file and the line.
    pub fn parse_toml<T: serde::de::DeserializeOwned>(text: &str, file: &str) -> Result<T> {
        toml::from_str(text).map_err(|e| {
            let line = e
                .span()
                .map(|s| crate::speaker::anatomy::line_of(text, s.start))
                .unwrap_or(0);
            GlossaError::input(file, line, e.message().replace('\n', " "))
        })
    }
    /// A [`GlossaError::Io`] on `path`.
    pub fn io(path: impl Into<String>, source: std::io::Error) -> Self {
        GlossaError::Io {
            path: path.into(),
            source,
        }
    }
}

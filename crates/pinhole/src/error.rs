//! The library's one error type, grouped by who is at fault.
//!
//! Produced by every fallible stage (loaders, camera construction, render
//! settings); consumed by the CLI, which prints it as one line and exits, and
//! later by the Python bindings, which raise it.

use std::path::PathBuf;

/// Everything that can go wrong in pinhole. The library never panics on user
/// input and never exits the process: it returns one of these.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A file could not be opened or read.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file that failed.
        path: PathBuf,
        /// The operating system's reason.
        #[source]
        source: std::io::Error,
    },
    /// A file was read but its content is malformed.
    #[error("{}{}: {message}", file.display(), line.map(|l| format!(":{l}")).unwrap_or_default())]
    Parse {
        /// The file being parsed.
        file: PathBuf,
        /// The 1-based line, where the format has lines and it is known.
        line: Option<usize>,
        /// What is wrong, in words a user understands.
        message: String,
    },
    /// A file was read but its content is malformed at a known line and
    /// column (scene description files, whose parser tracks both).
    #[error("{}:{line}:{column}: {message}", file.display())]
    ParseAt {
        /// The file being parsed.
        file: PathBuf,
        /// The 1-based line.
        line: usize,
        /// The 1-based column, in characters.
        column: usize,
        /// What is wrong, in words a user understands.
        message: String,
    },
    /// A parameter (camera, size, setting) is impossible or out of range.
    #[error("{0}")]
    InvalidParameter(String),
    /// A request exceeds a documented limit (image size, triangle count).
    #[error("{0}")]
    Limits(String),
    /// A valid request for something pinhole does not do.
    #[error("unsupported: {0}")]
    Unsupported(String),
}

/// Shorthand for `Result<T, pinhole::Error>`.
pub type Result<T, E = Error> = std::result::Result<T, E>;

impl Error {
    /// A parse error without a line number.
    pub fn parse(file: impl Into<PathBuf>, message: impl Into<String>) -> Self {
        Error::Parse {
            file: file.into(),
            line: None,
            message: message.into(),
        }
    }

    /// An invalid-parameter error.
    pub fn invalid(message: impl Into<String>) -> Self {
        Error::InvalidParameter(message.into())
    }
}

//! The library's one error type, grouped by who is at fault.
//!
//! Produced by every fallible stage (loaders, camera construction, render
//! settings, writers); consumed by the CLI, which prints it as one line and
//! exits with its group's status, and by the Python bindings, which raise
//! the group's exception class. Messages speak the library's terms (a
//! setting's name, a file's path), never a front end's flag.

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
    /// An output file could not be created or written.
    #[error("{}: {source}", path.display())]
    Output {
        /// The file that could not be written.
        path: PathBuf,
        /// The operating system's reason.
        #[source]
        source: std::io::Error,
    },
}

/// The groups errors fall into, by what the user must fix. Each front end
/// maps a group to its own form: the CLI to an exit status, Python to an
/// exception class.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ErrorGroup {
    /// An input file does not exist.
    MissingInput,
    /// An input file exists but cannot be read (permissions, a folder).
    Unreadable,
    /// An input file's content is malformed or uses what pinhole does not do.
    BadData,
    /// A setting or parameter is impossible or out of range.
    Settings,
    /// A request exceeds a documented limit (image size, triangle count).
    Limits,
    /// An output file could not be created or written.
    Output,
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

    /// The output error for `path`.
    pub fn output(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Output {
            path: path.into(),
            source,
        }
    }

    /// The group this error belongs to.
    pub fn group(&self) -> ErrorGroup {
        match self {
            Error::Io { source, .. } if source.kind() == std::io::ErrorKind::NotFound => {
                ErrorGroup::MissingInput
            }
            Error::Io { .. } => ErrorGroup::Unreadable,
            Error::Parse { .. } | Error::ParseAt { .. } | Error::Unsupported(_) => {
                ErrorGroup::BadData
            }
            Error::InvalidParameter(_) => ErrorGroup::Settings,
            Error::Limits(_) => ErrorGroup::Limits,
            Error::Output { .. } => ErrorGroup::Output,
        }
    }
}

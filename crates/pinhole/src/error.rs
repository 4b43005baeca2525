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
    /// A render setting (a name of `render::settings::SETTINGS`) has an
    /// impossible value. Shown as "NAME: MESSAGE" ("max_depth: must be at
    /// least 1, got 0"); a front end shows the name its own way (the CLI as
    /// a flag).
    #[error("{name}: {message}")]
    Setting {
        /// The setting's name.
        name: &'static str,
        /// What is wrong ("must be at least 1, got 0").
        message: String,
    },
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

/// A closed set of named values: the words a setting accepts. Each enum
/// that a user names by a word implements it once, beside its definition;
/// its `FromStr`, its help text and the settings table's accepted values
/// all come from here (`crate::render::settings`).
pub trait Named: Copy + PartialEq + 'static {
    /// What one value is called in messages ("shading mode").
    const WHAT: &'static str;
    /// Every value, in the order help texts list them.
    fn all() -> &'static [Self];
    /// The value's word.
    fn word(self) -> &'static str;
}

/// The words of `T`, as a sentence's list: "a, b or c".
pub fn named_list<T: Named>() -> String {
    let words: Vec<&str> = T::all().iter().map(|v| v.word()).collect();
    match words.split_last() {
        Some((last, rest)) if !rest.is_empty() => format!("{} or {last}", rest.join(", ")),
        Some((only, _)) => (*only).to_string(),
        None => String::new(),
    }
}

/// The value of `T` that `s` names; otherwise "unknown shading mode 'x'
/// (expected flat, gouraud, … or depth)".
pub fn parse_named<T: Named>(s: &str) -> std::result::Result<T, String> {
    T::all()
        .iter()
        .copied()
        .find(|v| v.word() == s)
        .ok_or_else(|| format!("unknown {} '{s}' (expected {})", T::WHAT, named_list::<T>()))
}

/// Declares the words of an enum once: implements [`Named`], `FromStr`
/// (through [`parse_named`]) and `Display` (the word).
#[macro_export]
#[doc(hidden)]
macro_rules! named_words {
    (@unit $word:literal) => {
        ()
    };
    ($ty:ty, $what:literal, [$(($word:literal, $value:expr)),+ $(,)?]) => {
        impl $ty {
            /// Every value, in the order help texts list them.
            pub const ALL: [Self; <[()]>::len(&[$($crate::named_words!(@unit $word)),+])] =
                [$($value),+];

            /// The value's word (on the command line, in scene files and
            /// in Python).
            pub fn name(self) -> &'static str {
                $crate::error::Named::word(self)
            }
        }
        impl $crate::error::Named for $ty {
            const WHAT: &'static str = $what;
            fn all() -> &'static [Self] {
                &Self::ALL
            }
            fn word(self) -> &'static str {
                match self {
                    $(v if v == $value => $word,)+
                    _ => unreachable!("every value has a word"),
                }
            }
        }
        impl ::std::str::FromStr for $ty {
            type Err = String;
            fn from_str(s: &str) -> ::std::result::Result<Self, String> {
                $crate::error::parse_named(s)
            }
        }
        impl ::std::fmt::Display for $ty {
            fn fmt(&self, f: &mut ::std::fmt::Formatter<'_>) -> ::std::fmt::Result {
                f.write_str($crate::error::Named::word(*self))
            }
        }
    };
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

    /// A setting error: what is wrong with setting `name`.
    pub fn setting(name: &'static str, message: impl Into<String>) -> Self {
        Error::Setting {
            name,
            message: message.into(),
        }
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
            Error::InvalidParameter(_) | Error::Setting { .. } => ErrorGroup::Settings,
            Error::Limits(_) => ErrorGroup::Limits,
            Error::Output { .. } => ErrorGroup::Output,
        }
    }
}

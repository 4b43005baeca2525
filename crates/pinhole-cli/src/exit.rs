//! The exit statuses of `pinhole`, one per group of error (the README's
//! table): clap's usage errors, each `pinhole::ErrorGroup` by the BSD
//! sysexits codes, and a panic as an internal error. Used by `main`.

use std::panic::{self, AssertUnwindSafe};

use pinhole::ErrorGroup;

/// Success.
pub const OK: u8 = 0;
/// The command line does not parse (clap: an unknown flag, a bad value of
/// a closed list, a missing argument).
pub const USAGE: u8 = 2;
/// A setting is impossible or out of range (EX_USAGE).
pub const SETTINGS: u8 = 64;
/// An input file's content is malformed or unsupported (EX_DATAERR).
pub const BAD_DATA: u8 = 65;
/// An input file does not exist (EX_NOINPUT).
pub const MISSING_INPUT: u8 = 66;
/// A request exceeds a documented limit (EX_UNAVAILABLE: pinhole does not
/// offer that much; not EX_TEMPFAIL, 75, which tells scripts to retry).
pub const LIMITS: u8 = 69;
/// A bug: pinhole panicked (EX_SOFTWARE).
pub const INTERNAL: u8 = 70;
/// An output file cannot be created or written (EX_CANTCREAT).
pub const OUTPUT: u8 = 73;
/// An input file exists but cannot be read (EX_IOERR).
pub const UNREADABLE: u8 = 74;

/// The exit status of an error of `group`.
pub fn status(group: ErrorGroup) -> u8 {
    match group {
        ErrorGroup::MissingInput => MISSING_INPUT,
        ErrorGroup::Unreadable => UNREADABLE,
        ErrorGroup::BadData => BAD_DATA,
        ErrorGroup::Settings => SETTINGS,
        ErrorGroup::Limits => LIMITS,
        ErrorGroup::Output => OUTPUT,
    }
}

/// What a panic's line asks of the user.
pub const REPORT: &str =
    "this is a bug in pinhole: please report it with the command and its input files";

/// Runs a command and returns its exit status: its error printed as one
/// line with its group's status, a panic (a worker thread's too, which
/// rayon passes on) printed as one line "error: internal error: …" with
/// `INTERNAL`, without the default hook's backtrace note.
pub fn guarded(command: impl FnOnce() -> pinhole::Result<()>) -> u8 {
    panic::set_hook(Box::new(|info| {
        let message = info
            .payload()
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| info.payload().downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "a panic without a message".into());
        let place = info
            .location()
            .map(|l| format!(" (at {}:{})", l.file(), l.line()))
            .unwrap_or_default();
        // One line, even when the message has several.
        let message = message.lines().collect::<Vec<_>>().join(" ");
        eprintln!("error: internal error: {message}{place}; {REPORT}");
    }));
    match panic::catch_unwind(AssertUnwindSafe(command)) {
        Ok(Ok(())) => OK,
        Ok(Err(e)) => {
            eprintln!("error: {}", in_flags(&e));
            status(e.group())
        }
        Err(_) => INTERNAL,
    }
}

/// The camera parameters whose names the library's messages start with,
/// each the CLI's flag of the same name.
const CAMERA_WORDS: [&str; 6] = ["fov", "near", "far", "eye", "target", "up"];

/// The library's error in the CLI's words: a setting's or camera
/// parameter's name as its flag (`max_depth: …` as `--max-depth: …`,
/// `fov 200 is …` as `--fov 200 is …`).
pub fn in_flags(e: &pinhole::Error) -> String {
    match e {
        pinhole::Error::Setting { name, message } => {
            let flag = pinhole::render::settings::setting(name)
                .map_or_else(|| format!("--{}", name.replace('_', "-")), |s| s.flag());
            format!("{flag}: {message}")
        }
        pinhole::Error::InvalidParameter(m) => {
            match CAMERA_WORDS
                .iter()
                .find(|w| m.starts_with(&format!("{w} ")))
            {
                Some(_) => format!("--{m}"),
                None => m.clone(),
            }
        }
        pinhole::Error::Limits(m) if m.starts_with("max_memory: ") => {
            format!("--max-memory: {}", &m["max_memory: ".len()..])
        }
        other => other.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn library_names_become_flags() {
        let e = pinhole::Error::setting("max_depth", "must be at least 1, got 0");
        assert_eq!(in_flags(&e), "--max-depth: must be at least 1, got 0");
        let e = pinhole::Error::invalid("fov 200 is outside (0, 180) degrees");
        assert_eq!(in_flags(&e), "--fov 200 is outside (0, 180) degrees");
        let e = pinhole::Error::invalid("fovea is not a flag");
        assert_eq!(in_flags(&e), "fovea is not a flag");
    }

    #[test]
    fn a_panic_is_an_internal_error_and_groups_are_distinct() {
        assert_eq!(guarded(|| Ok(())), OK);
        assert_eq!(guarded(|| panic!("a bug")), INTERNAL);
        assert_eq!(
            guarded(|| Err(pinhole::Error::Limits("too big".into()))),
            LIMITS
        );
        let groups = [
            ErrorGroup::MissingInput,
            ErrorGroup::Unreadable,
            ErrorGroup::BadData,
            ErrorGroup::Settings,
            ErrorGroup::Limits,
            ErrorGroup::Output,
        ];
        let mut codes: Vec<u8> = groups.into_iter().map(status).collect();
        codes.extend([OK, USAGE, INTERNAL]);
        let n = codes.len();
        codes.sort_unstable();
        codes.dedup();
        assert_eq!(codes.len(), n, "two groups share a status");
    }
}

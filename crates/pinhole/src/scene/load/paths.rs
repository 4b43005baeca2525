//! Finding a file a model names when the name's letter case differs from
//! the file's on disk.
//!
//! Models made on Windows or macOS (case-insensitive file systems) often
//! name their textures in another case than the files have: Sponza's MTL
//! says `VRATA_KO.JPG` for `vrata_ko.JPG`. On Linux such a name is not
//! found. [`find`] tries the exact path first and, failing that, each
//! missing path component in turn against the entries of its folder
//! without regard to case (Unicode lower case), taking a match only when
//! it is the one such entry. Produced for the loaders (`obj` for MTL
//! textures, `gltf` for buffer and image URIs), which turn the outcome into
//! a warning.

use std::ffi::OsString;
use std::path::{Component, Path, PathBuf};

/// Where a path was found.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Found {
    /// The path exists as given.
    Exact(PathBuf),
    /// The path exists with the case of some components changed: the path
    /// on disk.
    Case(PathBuf),
    /// Neither the path nor a unique case-insensitive match exists: at the
    /// first component with no exact match, two entries of its folder
    /// match it without regard to case (the first two in byte order).
    Ambiguous(PathBuf, PathBuf),
    /// Nothing matches, even ignoring case.
    Missing,
}

impl Found {
    /// The path to use, if one was found.
    pub fn path(&self) -> Option<&Path> {
        match self {
            Found::Exact(p) | Found::Case(p) => Some(p),
            Found::Ambiguous(..) | Found::Missing => None,
        }
    }

    /// A sentence for the loader's warnings when the path was not found as
    /// given (`what` names the file's role, e.g. `texture VRATA_KO.JPG`):
    /// `None` for an exact or missing path (the loader reports a missing
    /// one in its own words).
    pub fn warning(&self, what: &str) -> Option<String> {
        match self {
            Found::Exact(_) | Found::Missing => None,
            Found::Case(p) => Some(format!(
                "{what} not found as written; using {}, which differs only in letter case",
                p.display()
            )),
            Found::Ambiguous(a, b) => Some(format!(
                "{what} not found as written, and {} and {} both match it ignoring letter case; neither is used",
                a.display(),
                b.display()
            )),
        }
    }
}

/// Looks for `path`: as written, else with each component that does not
/// exist replaced by the one entry of its folder equal to it ignoring
/// case. `.` and `..` components are kept as they are.
pub fn find(path: &Path) -> Found {
    if path.exists() {
        return Found::Exact(path.to_path_buf());
    }
    let mut at = PathBuf::new();
    let mut changed = false;
    for c in path.components() {
        let Component::Normal(name) = c else {
            at.push(c);
            continue;
        };
        let exact = at.join(name);
        if exact.symlink_metadata().is_ok() {
            at = exact;
            continue;
        }
        let Some(wanted) = name.to_str().map(str::to_lowercase) else {
            return Found::Missing;
        };
        let folder = if at.as_os_str().is_empty() {
            Path::new(".")
        } else {
            at.as_path()
        };
        let Ok(entries) = std::fs::read_dir(folder) else {
            return Found::Missing;
        };
        let mut matches: Vec<OsString> = entries
            .filter_map(|e| e.ok())
            .map(|e| e.file_name())
            .filter(|n| n.to_str().is_some_and(|n| n.to_lowercase() == wanted))
            .collect();
        matches.sort();
        match matches.len() {
            0 => return Found::Missing,
            1 => {
                at.push(&matches[0]);
                changed = true;
            }
            _ => return Found::Ambiguous(at.join(&matches[0]), at.join(&matches[1])),
        }
    }
    if changed && at.exists() {
        Found::Case(at)
    } else {
        Found::Missing
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A fresh folder under the system's temp folder.
    fn temp_dir(tag: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!(
            "pinhole-paths-{tag}-{}-{:?}",
            std::process::id(),
            std::thread::current().id()
        ));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    /// Whether `dir`'s file system ignores case (then the tests below say
    /// so and stop: there is nothing to resolve).
    fn ignores_case(dir: &Path) -> bool {
        std::fs::write(dir.join("probe.txt"), b"").unwrap();
        let yes = dir.join("PROBE.TXT").exists();
        std::fs::remove_file(dir.join("probe.txt")).unwrap();
        if yes {
            eprintln!(
                "skipped: {} is on a case-insensitive file system",
                dir.display()
            );
        }
        yes
    }

    #[test]
    fn exact_paths_are_taken_as_they_are() {
        let dir = temp_dir("exact");
        std::fs::write(dir.join("a.png"), b"x").unwrap();
        assert_eq!(find(&dir.join("a.png")), Found::Exact(dir.join("a.png")));
        assert_eq!(find(&dir.join("b.png")), Found::Missing);
        assert_eq!(Found::Exact(dir.join("a.png")).warning("texture"), None);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_unique_case_insensitive_match_is_found_in_every_component() {
        let dir = temp_dir("unique");
        if ignores_case(&dir) {
            return;
        }
        std::fs::create_dir_all(dir.join("Maps/Stone")).unwrap();
        std::fs::write(dir.join("Maps/Stone/vrata_ko.JPG"), b"x").unwrap();
        std::fs::write(dir.join("other.jpg"), b"x").unwrap();
        let found = find(&dir.join("maps/STONE/VRATA_KO.JPG"));
        assert_eq!(found, Found::Case(dir.join("Maps/Stone/vrata_ko.JPG")));
        let warning = found.warning("texture VRATA_KO.JPG").unwrap();
        assert!(warning.contains("vrata_ko.JPG"), "{warning}");
        assert!(warning.contains("letter case"), "{warning}");
        // A component that exists as written is kept, the rest resolved.
        assert_eq!(
            find(&dir.join("Maps/stone/Vrata_Ko.jpg")),
            Found::Case(dir.join("Maps/Stone/vrata_ko.JPG"))
        );
        // Relative paths with `.` and `..` work from the current folder's view.
        assert_eq!(
            find(&dir.join("Maps/./Stone/../STONE/VRATA_KO.jpg")),
            Found::Case(dir.join("Maps/./Stone/../Stone/vrata_ko.JPG"))
        );
        // No match at all, ignoring case or not.
        assert_eq!(find(&dir.join("maps/stone/missing.jpg")), Found::Missing);
        assert_eq!(find(&dir.join("nope/VRATA_KO.JPG")), Found::Missing);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn two_candidates_that_differ_by_case_are_both_refused() {
        let dir = temp_dir("ambiguous");
        if ignores_case(&dir) {
            return;
        }
        std::fs::write(dir.join("Wall.png"), b"1").unwrap();
        std::fs::write(dir.join("wall.PNG"), b"2").unwrap();
        let found = find(&dir.join("WALL.png"));
        assert_eq!(
            found,
            Found::Ambiguous(dir.join("Wall.png"), dir.join("wall.PNG"))
        );
        assert_eq!(found.path(), None);
        let warning = found.warning("texture WALL.png").unwrap();
        assert!(
            warning.contains("Wall.png") && warning.contains("wall.PNG"),
            "{warning}"
        );
        // Each one named exactly is still found.
        assert_eq!(
            find(&dir.join("wall.PNG")),
            Found::Exact(dir.join("wall.PNG"))
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

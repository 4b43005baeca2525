//! The model folder: the only files the server lists or reads. A name from
//! a request is a plain relative path (no `..`, no absolute path, no
//! backslash, no `%` left after the URL's own decoding, no NUL), joined to
//! the folder, canonicalised, and kept only when it still lies inside the
//! canonical folder (a symlink out of it is refused).

use std::path::{Component, Path, PathBuf};

/// The model files' extensions (what `pinhole::load` reads).
pub const MODEL_EXTENSIONS: [&str; 6] = ["obj", "ply", "stl", "gltf", "glb", "toml"];

/// At most this many files are listed.
pub const MAX_LISTED: usize = 10_000;

/// At most this deep below the folder.
const MAX_DEPTH: usize = 8;

/// Why a name was refused.
#[derive(Debug, PartialEq, Eq)]
pub enum Refused {
    /// Not a plain relative path (400).
    Malformed(String),
    /// Resolves outside the folder (403).
    Outside(String),
    /// No such file (404).
    Missing(String),
}

/// The model folder, canonicalised.
#[derive(Clone, Debug)]
pub struct ModelDir {
    root: PathBuf,
}

impl ModelDir {
    /// The folder `dir` (it must exist).
    pub fn new(dir: &Path) -> std::io::Result<ModelDir> {
        let root = dir.canonicalize()?;
        if !root.is_dir() {
            return Err(std::io::Error::other(format!(
                "{}: not a folder",
                dir.display()
            )));
        }
        Ok(ModelDir { root })
    }

    /// The canonical folder.
    pub fn root(&self) -> &Path {
        &self.root
    }

    /// The file `name` names inside the folder, canonical.
    pub fn resolve(&self, name: &str) -> Result<PathBuf, Refused> {
        let malformed = |why: &str| Refused::Malformed(format!("{name:?}: {why}"));
        if name.is_empty() {
            return Err(malformed("an empty name"));
        }
        if name.contains(['\\', '%', '\0']) {
            return Err(malformed("a name has no backslash, percent sign or NUL"));
        }
        let path = Path::new(name);
        for c in path.components() {
            match c {
                Component::Normal(_) => {}
                Component::CurDir => {}
                Component::ParentDir => return Err(malformed("'..' is refused")),
                Component::RootDir | Component::Prefix(_) => {
                    return Err(malformed("an absolute path is refused"))
                }
            }
        }
        let joined = self.root.join(path);
        let real = joined
            .canonicalize()
            .map_err(|_| Refused::Missing(format!("{name}: no such model")))?;
        if !real.starts_with(&self.root) {
            return Err(Refused::Outside(format!(
                "{name}: lies outside the model folder"
            )));
        }
        if !real.is_file() {
            return Err(Refused::Missing(format!("{name}: not a file")));
        }
        Ok(real)
    }

    /// The model files under the folder, relative, sorted (symlinks whose
    /// target lies outside are left out).
    pub fn list(&self) -> Vec<String> {
        let mut out = Vec::new();
        self.walk(&self.root, 0, &mut out);
        out.sort();
        out
    }

    fn walk(&self, dir: &Path, depth: usize, out: &mut Vec<String>) {
        if depth > MAX_DEPTH {
            return;
        }
        let Ok(entries) = std::fs::read_dir(dir) else {
            return;
        };
        let mut entries: Vec<_> = entries.flatten().map(|e| e.path()).collect();
        entries.sort();
        for path in entries {
            if out.len() >= MAX_LISTED {
                return;
            }
            let Ok(real) = path.canonicalize() else {
                continue;
            };
            if !real.starts_with(&self.root) {
                continue;
            }
            if real.is_dir() {
                // A link back up would loop: only real sub-folders.
                if real == path {
                    self.walk(&path, depth + 1, out);
                }
            } else if is_model(&path) {
                if let Ok(rel) = path.strip_prefix(&self.root) {
                    if let Some(s) = rel.to_str() {
                        out.push(s.replace(std::path::MAIN_SEPARATOR, "/"));
                    }
                }
            }
        }
    }
}

/// Whether `path` has a model file's extension.
pub fn is_model(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| MODEL_EXTENSIONS.contains(&e.to_ascii_lowercase().as_str()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refuses_every_spelling_of_leaving_the_folder() {
        let dir = std::env::temp_dir().join(format!("pinhole-serve-paths-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("sub")).unwrap();
        std::fs::write(dir.join("sub/a.obj"), "v 0 0 0\n").unwrap();
        let models = ModelDir::new(&dir).unwrap();
        assert!(models.resolve("sub/a.obj").is_ok());
        assert!(models.resolve("./sub/a.obj").is_ok());
        for bad in [
            "../x.obj",
            "sub/../../x.obj",
            "..",
            "sub\\..\\a.obj",
            "%2e%2e/x",
            "a\0b",
        ] {
            assert!(
                matches!(models.resolve(bad), Err(Refused::Malformed(_))),
                "{bad}"
            );
        }
        assert!(matches!(
            models.resolve("/etc/passwd"),
            Err(Refused::Malformed(_))
        ));
        #[cfg(unix)]
        {
            let _ = std::os::unix::fs::symlink("/etc/hostname", dir.join("out.obj"));
            assert!(matches!(
                models.resolve("out.obj"),
                Err(Refused::Outside(_))
            ));
            assert_eq!(models.list(), vec!["sub/a.obj".to_string()]);
        }
        assert!(matches!(
            models.resolve("nope.obj"),
            Err(Refused::Missing(_))
        ));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

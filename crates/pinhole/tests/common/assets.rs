//! How every test crate finds the shared assets (`../shared/assets` beside
//! the repository) and skips without them: a missing asset skips its
//! test, saying so on stderr, unless `PINHOLE_REQUIRE_ASSETS=1` (set by
//! `scripts/test`, the README's test command, and so by CI), when it
//! fails; `assets_present` fails listing what is missing either way.
//! Included by `crates/pinhole/tests/common` and, by path, by
//! `crates/pinhole-cli/tests/common`.

use std::path::{Path, PathBuf};

/// `../shared/assets` (both test crates sit two folders below the
/// repository).
pub fn assets_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/assets")
}

/// True when `PINHOLE_REQUIRE_ASSETS=1`: a missing asset fails its test.
pub fn require_assets() -> bool {
    std::env::var("PINHOLE_REQUIRE_ASSETS").is_ok_and(|v| v == "1")
}

/// True when `path` (an asset) is absent and the test should skip; panics
/// instead when assets are required.
pub fn absent(path: &Path) -> bool {
    if path.exists() {
        return false;
    }
    assert!(
        !require_assets(),
        "{} is absent and PINHOLE_REQUIRE_ASSETS=1",
        path.display()
    );
    eprintln!(
        "skipped: {} is absent (PINHOLE_REQUIRE_ASSETS=1 fails instead)",
        path.display()
    );
    true
}

/// The body of an `assets_present` test: fails listing the missing assets
/// (the tests that need them skip, or fail when they are required).
pub fn check_assets_present(assets: &[&str]) {
    let dir = assets_dir();
    let missing: Vec<&str> = assets
        .iter()
        .copied()
        .filter(|a| !dir.join(a).exists())
        .collect();
    if missing.is_empty() {
        return;
    }
    // The one visible trace of skipped tests: cargo hides a passing
    // test's output, so this test fails, listing what the others skipped.
    panic!(
        "missing under {}: {missing:?}; the tests that read them skipped{}",
        dir.display(),
        if require_assets() {
            " (and fail under PINHOLE_REQUIRE_ASSETS=1)"
        } else {
            ""
        }
    );
}

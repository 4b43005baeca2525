//! What the golden-image tests share: where the goldens live and the one
//! comparison (a pixel is bad when a channel differs by more than 2 codes;
//! more than 0.2 % bad pixels fails). Bless with `PINHOLE_BLESS=1`, then
//! look at every image before committing it.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Runs the `pinhole` binary with `args`.
pub fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pinhole"))
        .args(args)
        .output()
        .expect("the binary runs")
}

/// `tests/golden`.
pub fn golden_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/golden")
}

/// True when `PINHOLE_BLESS` is set: goldens are stored, not compared.
pub fn blessing() -> bool {
    std::env::var_os("PINHOLE_BLESS").is_some()
}

/// Compares the PNG `produced` with `golden_dir()/file` (or, blessing,
/// stores it there); returns the failure, if any.
pub fn check_png(produced: &Path, file: &str, bless: bool) -> Option<String> {
    let golden = golden_dir().join(file);
    if bless {
        std::fs::copy(produced, &golden).unwrap();
        return None;
    }
    let want = image::open(&golden)
        .unwrap_or_else(|e| panic!("{}: {e} (run with PINHOLE_BLESS=1)", golden.display()))
        .to_rgb8();
    let got = image::open(produced).unwrap().to_rgb8();
    assert_eq!(want.dimensions(), got.dimensions(), "{file}");
    let bad = want
        .pixels()
        .zip(got.pixels())
        .filter(|(a, b)| a.0.iter().zip(b.0).any(|(x, y)| x.abs_diff(y) > 2))
        .count();
    let limit = (want.width() * want.height()) as usize / 500;
    (bad > limit).then(|| {
        format!(
            "{file}: {bad} pixels differ (limit {limit}); see {}",
            produced.display()
        )
    })
}

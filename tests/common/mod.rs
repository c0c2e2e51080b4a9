//! Helpers shared by the integration tests: finding `../shared` (the real photos, the
//! independent renderer's scenes, the OpenCV fixtures) and listing its scenes.
//!
//! `../shared` is test data that is not ours to ship: a laptop may not have it. There a test that
//! needs it says so and passes; in CI (`CI` set) it fails, naming the path it looked for, so a
//! green run proves it ran.

#![allow(dead_code)]

pub mod courtcheck;

use std::path::{Path, PathBuf};

/// `../shared/<rel>` when it exists; None (with a note on stderr) when it does not and `CI` is
/// not set.
///
/// # Panics
/// When it is missing and `CI` is set.
pub fn shared(rel: &str) -> Option<PathBuf> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../shared")
        .join(rel);
    if path.exists() {
        return Some(path);
    }
    assert!(
        std::env::var_os("CI").is_none(),
        "{} is missing, and CI is set: the tests that need ../shared must run",
        path.display()
    );
    eprintln!("{} not present: skipped", path.display());
    None
}

/// The files of `dir` whose names end in `suffix`, sorted by name.
///
/// # Panics
/// When `dir` cannot be read.
pub fn files_ending(dir: &Path, suffix: &str) -> Vec<PathBuf> {
    let mut names: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", dir.display()))
        .filter_map(Result::ok)
        .map(|e| e.path())
        .filter(|p| p.to_string_lossy().ends_with(suffix))
        .collect();
    names.sort();
    names
}

/// The independent renderer's scenes (`../shared/scenes/synthetic/*.jpg`, each with its truth
/// beside it), sorted; None as for [`shared`].
pub fn synthetic_scenes() -> Option<Vec<PathBuf>> {
    shared("scenes/synthetic").map(|dir| files_ending(&dir, ".jpg"))
}

/// `../shared/scenes/real`; None as for [`shared`].
pub fn real_photos_dir() -> Option<PathBuf> {
    shared("scenes/real")
}

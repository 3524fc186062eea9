//! Helpers shared by the end-to-end tests: paths and running the binary.

use std::path::PathBuf;
use std::process::{Command, Output};

/// The workspace root.
pub(crate) fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Runs `pintwin ARGS` from the workspace root.
pub(crate) fn pintwin(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pintwin"))
        .args(args)
        .current_dir(root())
        .output()
        .expect("the pintwin binary runs")
}

/// Every scenario file in `scenarios/`.
pub(crate) fn scenario_files() -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(root().join("scenarios"))
        .expect("scenarios/ exists")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    v.sort();
    v
}

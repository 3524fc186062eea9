//! Helpers: training files in a temporary folder, and a run with a given thread count.

use std::path::{Path, PathBuf};

use pintwin_slm::{Progress, TrainConfig, TrainOptions, TrainOutcome};

/// The workspace's `scenarios/train` folder (training files there resolve `../nominal.toml`).
pub(crate) fn train_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/train")
}

/// A config parsed as if it lived in `scenarios/train/`.
pub(crate) fn config(text: &str) -> TrainConfig {
    TrainConfig::from_toml_str(&train_dir().join("test.toml"), text).expect("a valid training file")
}

/// Runs `config` with a factory on `threads` threads into `out`.
pub(crate) fn run<F: pintwin_slm::ArmFactory>(
    config: &TrainConfig,
    factory: &F,
    threads: usize,
    out: &Path,
    resume: bool,
) -> TrainOutcome {
    let options = TrainOptions {
        threads: Some(threads),
        out_dir: out.to_owned(),
        resume,
    };
    pintwin_slm::train(config, factory, &options, &mut |_: &Progress| {}).expect("a finished run")
}

/// A factory for phases that never build an arm.
pub(crate) fn no_arm(
    _: &pintwin_core::WorldTruth,
    _: &pintwin_episode::Scenario,
    q0: pintwin_core::Joints,
    _: u64,
) -> Result<pintwin_core::testing::MemoryArm, String> {
    Ok(pintwin_core::testing::MemoryArm::new(q0, 0.008))
}

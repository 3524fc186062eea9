//! The crate's error type: inputs the module cannot work with.

use pintwin_core::SpecError;

/// What can go wrong when setting up a goal proposer or the benchmark.
///
/// Failed insertions and un-insertable parts are not errors: they are [`crate::Proposal`]s
/// and benchmark figures.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PimError {
    /// A spec or a parameter is out of range (the message names the key).
    #[error(transparent)]
    Spec(#[from] SpecError),
    /// The defect list does not have one entry per pin.
    #[error("defects list {got} pins, the component has {expected}")]
    DefectCount {
        /// Entries given.
        got: usize,
        /// Pins of the component.
        expected: usize,
    },
    /// A benchmark setting is out of range.
    #[error("bench.{key} = {value} must be {expected}")]
    BenchSetting {
        /// The setting.
        key: &'static str,
        /// Its value.
        value: f64,
        /// The allowed range.
        expected: &'static str,
    },
    /// The defect prior cannot produce the defective, insertable parts the benchmark asks for.
    #[error("no defective, insertable part found in {attempts} draws from the defect prior")]
    NoBenchTask {
        /// Draws tried.
        attempts: usize,
    },
}

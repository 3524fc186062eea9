//! Errors of the agent: bad configuration and inputs that make no sense in the current state.

use pintwin_core::{SiaStateKind, SpecError};

/// What can go wrong when configuring or driving the agent.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SiaError {
    /// A parameter is out of its range.
    #[error(transparent)]
    Params(#[from] SpecError),
    /// An input arrived that the agent did not ask for in its current state.
    #[error("input {input} is unexpected in state {state}")]
    UnexpectedInput {
        /// The input's name.
        input: &'static str,
        /// The state.
        state: SiaStateKind,
    },
    /// A tick's time is not finite or earlier than the previous tick's.
    #[error("tick time {time_s} s is not finite or earlier than the previous {previous_s} s")]
    Time {
        /// The time given.
        time_s: f64,
        /// The previous tick's time.
        previous_s: f64,
    },
}

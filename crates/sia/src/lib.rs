#![doc = include_str!("../README.md")]

mod agent;
mod error;
mod io;
mod state;
mod stats;
#[cfg(test)]
mod tests;

pub use agent::{Sia, is_collision};
pub use error::SiaError;
pub use io::{Action, SiaInput, SiaOutput};
pub use state::{GiveUpReason, SiaOutcome, SiaState};
pub use stats::{AttemptRecord, AttemptResult, SiaStats};

//! Integration tests of the twin: insertion outcomes, pin compliance and damage, tracking, the
//! wrist sensor and determinism.

mod agreement;
mod common;
mod determinism;
mod insertion;
mod pins;
mod sensor;
mod tracking;

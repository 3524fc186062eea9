//! Integration tests of pintwin-cmaes: reference benchmarks, bounds, integers, determinism.

// Helpers outside #[test] fns unwrap too; a failed unwrap is a failed test.
#![allow(clippy::unwrap_used)]

mod bounds;
mod determinism;
mod reference;
mod usage;

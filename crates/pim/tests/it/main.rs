//! Integration tests of pintwin-pim: the oracle, the inference, the benchmark.

// Helpers outside #[test] fns unwrap too; a failed unwrap is a failed test.
#![allow(clippy::unwrap_used)]

mod benchmark;
mod inference;
mod oracle;

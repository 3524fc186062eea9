//! Integration tests of pintwin-viz: recordings written and read back with rerun's decoder.
#![allow(clippy::unwrap_used, clippy::expect_used)] // test helpers: a failure is the report

mod episode;
mod training;

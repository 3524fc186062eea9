//! Integration tests of pintwin-viz: recordings written and read back with rerun's decoder.

mod episode;
mod training;

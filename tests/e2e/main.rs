//! End-to-end tests of the `pintwin` binary over the files in `scenarios/` and `assets/`.

mod check;
mod common;
mod episodes;
mod record;
mod rtde;
mod train;

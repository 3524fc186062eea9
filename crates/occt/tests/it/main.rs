//! Integration tests of pintwin-occt: plans, joint trajectories and the tracker on the UR10.
#![allow(clippy::unwrap_used, clippy::expect_used)] // test helpers: a failure is the report

mod harness;
mod insertion;
mod planner;
mod tracker;

//! Integration tests of pintwin-occt: plans, joint trajectories and the tracker on the UR10.

mod harness;
mod insertion;
mod planner;
mod tracker;

#![doc = include_str!("../README.md")]

pub mod error;
pub mod report;
pub mod run;
pub mod scenario;
pub mod world;

pub use error::{EpisodeError, ScenarioError};
pub use report::{AttemptReport, BatchTotals, EpisodeReport, TracePoint};
pub use run::{EpisodeOptions, run_episode, start_joints};
pub use scenario::{
    BatchSpec, DefectSource, OcctSet, Params, SafetySpec, Scenario, TaskSite, WorldSpec,
};
pub use world::{derive_seed, sample_world};

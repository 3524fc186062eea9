#![doc = include_str!("../README.md")]

pub mod error;
pub mod scenario;
pub mod world;

pub use error::ScenarioError;
pub use scenario::{
    BatchSpec, DefectSource, OcctSet, Params, SafetySpec, Scenario, TaskSite, WorldSpec,
};
pub use world::{derive_seed, sample_world};

#![doc = include_str!("../README.md")]

mod bounds;
mod error;
mod normal;
mod options;
mod params;
mod strategy;

pub use bounds::Bounds;
pub use error::CmaesError;
pub use options::{CmaesOptions, StopCriteria, StopReason};
pub use strategy::{Cmaes, Evaluated};

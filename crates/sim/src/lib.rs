#![doc = include_str!("../README.md")]

mod arm;
mod board;
mod convert;
mod error;
mod pins;
mod servo;
mod settings;
mod urdf;
mod world;

pub use arm::{INSERTION_DEPTH_TOLERANCE_M, SimArm};
pub use board::HOLE_SEGMENTS;
pub use error::SimError;
pub use settings::PhysicsSettings;
pub use world::PIN_SIDES;

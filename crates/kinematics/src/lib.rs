#![doc = include_str!("../README.md")]

mod chain;
mod dh;
mod error;
mod ik;
mod limits;
mod ready;
mod types;
mod ur;

pub use chain::{FLANGE_LINK, TOOL_LINK};
pub use dh::DhParameters;
pub use error::KinematicsError;
pub use ik::{IkOptions, IkOutcome, Singularity};
pub use limits::JointLimits;
pub use ready::READY_Q_RAD;
pub use types::{Joints, Pose};
pub use ur::{UR10_URDF, UrKinematics};

#![doc = include_str!("../README.md")]

pub mod error;
pub mod plan;
pub mod qp;
pub mod reach;

pub use error::OcctError;
pub use plan::{CartesianPlan, CartesianState, Infeasibility, PlanOutcome, Planner};
pub use qp::{AxisSolution, AxisStart, QpLayout, QpOutcome, QpProblem, QpSolution, QpSolver};
pub use reach::{RestInterval, rest_interval};

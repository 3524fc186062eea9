//! Statistics the agent keeps about its attempts.

use pintwin_core::{AttemptOutcome, Pose};
use serde::{Deserialize, Serialize};

/// How one attempt ended, in more detail than [`AttemptOutcome`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "result")]
pub enum AttemptResult {
    /// Reached the insertion pose within tolerance without collision.
    Inserted,
    /// The wrist force passed the collision threshold.
    Collision {
        /// Measured tool pose when the collision was detected.
        collision_point: Pose,
    },
    /// The tracker finished the insertion motion but the measured pose is out of tolerance
    /// (the pins rest on the board below the collision threshold, or the XY error is too
    /// large).
    OutOfTolerance {
        /// Measured horizontal distance to x_hat* (m).
        xy_error_m: f64,
        /// Measured height above x_hat* (m), negative below.
        z_error_m: f64,
    },
    /// The tracker could not plan a motion of the attempt.
    Infeasible,
}

impl AttemptResult {
    /// The coarse outcome as events carry it. A pose out of tolerance means the socket is
    /// blocked by the board, so it is reported as a collision.
    pub fn outcome(&self) -> AttemptOutcome {
        match self {
            Self::Inserted => AttemptOutcome::Inserted,
            Self::Collision { .. } | Self::OutOfTolerance { .. } => AttemptOutcome::Collision,
            Self::Infeasible => AttemptOutcome::Infeasible,
        }
    }
}

/// One insertion attempt.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AttemptRecord {
    /// Attempt number, from 1.
    pub attempt: u32,
    /// The insertion goal x_hat*.
    pub goal: Pose,
    /// The proposer's success probability for `goal`.
    pub success_probability: f64,
    /// How it ended; `None` while running.
    pub result: Option<AttemptResult>,
    /// Largest finite wrist force seen from the start of the attempt until it was closed
    /// (for a collision: until the lift was reached) (N).
    pub peak_force_n: f64,
    /// When the proposal was accepted (s).
    pub start_time_s: f64,
    /// When the attempt was closed (s); `None` while running.
    pub end_time_s: Option<f64>,
    /// Time spent in the insertion state during this attempt (s).
    pub insertion_time_s: f64,
}

/// Everything the agent counted in one insertion.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct SiaStats {
    /// Attempts started.
    pub attempts: u32,
    /// Wrist force threshold crossings that started a safe lift.
    pub collisions: u32,
    /// Attempts that could not be planned.
    pub infeasible: u32,
    /// Largest finite wrist force seen in any tick (N).
    pub peak_force_n: f64,
    /// Per-attempt records, in order.
    pub records: Vec<AttemptRecord>,
}

impl SiaStats {
    /// Attempts that ended in anything but success.
    pub fn failed_attempts(&self) -> u32 {
        let failed = self
            .records
            .iter()
            .filter(|r| matches!(r.result, Some(res) if res != AttemptResult::Inserted))
            .count();
        u32::try_from(failed).unwrap_or(u32::MAX)
    }
}

//! The seam between goal proposers (the PIM, the random baseline) and the insertion agent.

use nalgebra::{Translation3, Vector2};
use pintwin_core::Pose;

/// One insertion attempt a proposer suggests.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Attempt {
    /// Socket XY offset from the perceived insertion pose, in that pose's frame (m).
    pub offset_xy_m: Vector2<f64>,
    /// The proposer's estimate that this attempt inserts given the failures so far, when it has
    /// one (the PIM does, the random baseline does not).
    pub success_probability: Option<f64>,
}

/// What a proposer answers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Proposal {
    /// Try this pose.
    Attempt(Attempt),
    /// The best attempt's success probability fell below the threshold: the part is judged
    /// un-insertable.
    Uninsertable {
        /// The best success probability found.
        best_success_probability: f64,
    },
}

impl Proposal {
    /// The attempt, unless the part was judged un-insertable.
    pub fn attempt(&self) -> Option<&Attempt> {
        match self {
            Self::Attempt(a) => Some(a),
            Self::Uninsertable { .. } => None,
        }
    }
}

/// Proposes insertion goals and learns from failed attempts. Implementations are seeded at
/// construction: the same seed and the same failures give the same proposals.
pub trait GoalProposer: Send {
    /// The next attempt (or the verdict that the part cannot be inserted).
    fn propose(&mut self) -> Proposal;

    /// The attempt at `offset_xy_m` (an offset from the perceived pose, m) failed.
    fn report_failure(&mut self, offset_xy_m: Vector2<f64>);

    /// Deterministic compute cost so far: geometric checks (one pin-in-hole distance test
    /// each) made by the proposer since construction. 0 for proposers that make none.
    fn compute_checks(&self) -> u64;
}

/// The insertion goal `world_from_tool` for a socket offset from the perceived pose:
/// `perceived_pose * Translation(offset_x, offset_y, 0)` (the offset is in the perceived
/// pose's frame, whose XY axes are the board's).
pub fn goal_pose(perceived_pose: &Pose, offset_xy_m: Vector2<f64>) -> Pose {
    perceived_pose * Translation3::new(offset_xy_m.x, offset_xy_m.y, 0.0)
}

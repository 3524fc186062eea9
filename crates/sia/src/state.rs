//! The agent's states and how an insertion ends.

use std::fmt;

use pintwin_core::SiaStateKind;
use serde::{Deserialize, Serialize};

/// A state of the safe insertion agent.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SiaState {
    /// Waiting for the first insertion pose from the proposer.
    Init,
    /// Moving to the alignment pose above the insertion pose (or, after a failure, to the new
    /// XY at the lifted height).
    Alignment,
    /// Moving down to the insertion pose x_hat*.
    Insertion,
    /// Lifting straight up from a collision point, then waiting for the next proposal.
    Safe,
    /// The socket is in; the gripper is being opened.
    Release,
    /// Finished; no more goals.
    Done(SiaOutcome),
}

impl SiaState {
    /// The state's name without its data, as in [`pintwin_core::Event::SiaTransition`].
    pub fn kind(&self) -> SiaStateKind {
        match self {
            Self::Init => SiaStateKind::Init,
            Self::Alignment => SiaStateKind::Alignment,
            Self::Insertion => SiaStateKind::Insertion,
            Self::Safe => SiaStateKind::Safe,
            Self::Release => SiaStateKind::Release,
            Self::Done(SiaOutcome::Inserted) => SiaStateKind::DoneInserted,
            Self::Done(SiaOutcome::GaveUp { .. }) => SiaStateKind::DoneGaveUp,
            Self::Done(SiaOutcome::Uninsertable { .. }) => SiaStateKind::DoneUninsertable,
        }
    }

    /// Short lower-case name ([`SiaStateKind::name`]).
    pub fn name(&self) -> &'static str {
        self.kind().name()
    }

    /// Whether the arm moves towards a goal in this state (collisions are watched).
    pub fn is_motion(&self) -> bool {
        matches!(self, Self::Alignment | Self::Insertion | Self::Safe)
    }
}

impl fmt::Display for SiaState {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// How an insertion ended.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "outcome")]
pub enum SiaOutcome {
    /// The socket reached the insertion pose within tolerance and was released.
    Inserted,
    /// The agent stopped trying.
    GaveUp {
        /// Why.
        reason: GiveUpReason,
    },
    /// The proposer's best success probability fell below the agent's threshold.
    Uninsertable {
        /// The success probability of the rejected proposal.
        probability: f64,
    },
}

/// Why the agent gave up.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GiveUpReason {
    /// `max_attempts` attempts failed.
    MaxAttempts,
    /// The proposer sent a pose or probability that is not finite.
    InvalidProposal,
    /// The tracker could not plan the lift away from a collision, so the agent stops where it
    /// is rather than move sideways in contact.
    LiftInfeasible,
}

impl fmt::Display for GiveUpReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::MaxAttempts => "maximum number of attempts failed",
            Self::InvalidProposal => "the proposer sent a non-finite proposal",
            Self::LiftInfeasible => "the lift away from a collision could not be planned",
        })
    }
}

//! How episodes, attempts and rollouts end, and the agent's state names: one typed vocabulary
//! for reports, checkpoints and recordings, serialized as the lower-case strings they have
//! always had (`"inserted"`, `"gave_up"`, `"inserted, 2 pins damaged"`, `"done_inserted"`).

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// A string that names no outcome or state of the vocabulary it was read as.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown {kind} `{text}`")]
pub struct UnknownName {
    /// What was being read (`episode outcome`, `rollout outcome`).
    pub kind: &'static str,
    /// The text given.
    pub text: String,
}

/// How an episode ended (`EpisodeReport::outcome`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum EpisodeOutcome {
    /// Every pin went through the board and the socket was released: `inserted`.
    Inserted,
    /// The socket went in but bent pins for good, so it is no success:
    /// `inserted, N pins damaged`.
    InsertedDamaged {
        /// Pins bent permanently (more than 0).
        pins: usize,
    },
    /// The proposer judged the part un-insertable: `uninsertable`.
    Uninsertable,
    /// The agent stopped trying (attempt budget, bad proposal, lift infeasible): `gave_up`.
    GaveUp,
    /// No verdict within the episode's time budget: `timeout`.
    Timeout,
}

impl EpisodeOutcome {
    /// Whether this outcome is an insertion that counts as a success.
    pub fn is_inserted(&self) -> bool {
        matches!(self, Self::Inserted)
    }
}

impl fmt::Display for EpisodeOutcome {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Inserted => f.write_str("inserted"),
            Self::InsertedDamaged { pins } => write!(f, "inserted, {pins} pins damaged"),
            Self::Uninsertable => f.write_str("uninsertable"),
            Self::GaveUp => f.write_str("gave_up"),
            Self::Timeout => f.write_str("timeout"),
        }
    }
}

impl FromStr for EpisodeOutcome {
    type Err = UnknownName;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let damaged = s
            .strip_prefix("inserted, ")
            .and_then(|rest| rest.strip_suffix(" pins damaged"))
            .and_then(|n| n.parse::<usize>().ok());
        match (s, damaged) {
            ("inserted", _) => Ok(Self::Inserted),
            ("uninsertable", _) => Ok(Self::Uninsertable),
            ("gave_up", _) => Ok(Self::GaveUp),
            ("timeout", _) => Ok(Self::Timeout),
            (_, Some(pins)) => Ok(Self::InsertedDamaged { pins }),
            _ => Err(UnknownName {
                kind: "episode outcome",
                text: s.to_owned(),
            }),
        }
    }
}

/// How one rollout of the learning module ended (`RolloutMetrics::outcome`): an episode's (or
/// PIM task's) outcome, or why it did not run to one. `Default` is [`RolloutOutcome::Error`]:
/// a rollout that measured nothing is not a success.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum RolloutOutcome {
    /// The episode (or PIM task) ended so.
    Episode(EpisodeOutcome),
    /// The PIM's modelled compute exceeded the rollout budget: `over_budget`.
    OverBudget,
    /// The rollout panicked: `panicked`.
    Panicked,
    /// The rollout's metrics were not finite: `nan`.
    Nan,
    /// The rollout could not be set up or run: `error`.
    #[default]
    Error,
}

impl From<EpisodeOutcome> for RolloutOutcome {
    fn from(o: EpisodeOutcome) -> Self {
        Self::Episode(o)
    }
}

impl fmt::Display for RolloutOutcome {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Episode(o) => o.fmt(f),
            Self::OverBudget => f.write_str("over_budget"),
            Self::Panicked => f.write_str("panicked"),
            Self::Nan => f.write_str("nan"),
            Self::Error => f.write_str("error"),
        }
    }
}

impl FromStr for RolloutOutcome {
    type Err = UnknownName;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "over_budget" => Ok(Self::OverBudget),
            "panicked" => Ok(Self::Panicked),
            "nan" => Ok(Self::Nan),
            "error" => Ok(Self::Error),
            _ => s.parse().map(Self::Episode).map_err(|_| UnknownName {
                kind: "rollout outcome",
                text: s.to_owned(),
            }),
        }
    }
}

/// Serde as the display string, for the outcomes whose strings carry a number.
macro_rules! serde_as_string {
    ($t:ty) => {
        impl Serialize for $t {
            fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                s.collect_str(self)
            }
        }

        impl<'de> Deserialize<'de> for $t {
            fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                let text = String::deserialize(d)?;
                text.parse().map_err(serde::de::Error::custom)
            }
        }
    };
}

serde_as_string!(EpisodeOutcome);
serde_as_string!(RolloutOutcome);

/// How one attempt stands in an episode report (`AttemptReport::outcome`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AttemptStatus {
    /// The episode stopped during the attempt: `open`.
    Open,
    /// The socket reached the insertion depth: `inserted`.
    Inserted,
    /// The wrist force passed the collision threshold: `collision`.
    Collision,
    /// The socket stopped short of the insertion pose without a collision:
    /// `out_of_tolerance`.
    OutOfTolerance,
    /// The tracker could not plan the attempt: `infeasible`.
    Infeasible,
}

impl AttemptStatus {
    /// The name as reports spell it.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Open => "open",
            Self::Inserted => "inserted",
            Self::Collision => "collision",
            Self::OutOfTolerance => "out_of_tolerance",
            Self::Infeasible => "infeasible",
        }
    }
}

impl fmt::Display for AttemptStatus {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A state of the safe insertion agent by name, without its data (the SIA crate's `SiaState`
/// carries the end's details): what transitions, traces and recordings name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SiaStateKind {
    /// Waiting for the first proposal: `init`.
    Init,
    /// Moving to the alignment pose: `alignment`.
    Alignment,
    /// Moving down to the insertion pose: `insertion`.
    Insertion,
    /// Lifting away from a collision: `safe`.
    Safe,
    /// Opening the gripper: `release`.
    Release,
    /// Finished, inserted: `done_inserted`.
    DoneInserted,
    /// Finished, gave up: `done_gave_up`.
    DoneGaveUp,
    /// Finished, judged un-insertable: `done_uninsertable`.
    DoneUninsertable,
}

impl SiaStateKind {
    /// Every state, in the order of their index on a recording's state plot.
    pub const ALL: [Self; 8] = [
        Self::Init,
        Self::Alignment,
        Self::Insertion,
        Self::Safe,
        Self::Release,
        Self::DoneInserted,
        Self::DoneGaveUp,
        Self::DoneUninsertable,
    ];

    /// Short lower-case name, as serialized.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Init => "init",
            Self::Alignment => "alignment",
            Self::Insertion => "insertion",
            Self::Safe => "safe",
            Self::Release => "release",
            Self::DoneInserted => "done_inserted",
            Self::DoneGaveUp => "done_gave_up",
            Self::DoneUninsertable => "done_uninsertable",
        }
    }

    /// Position in [`SiaStateKind::ALL`] (the state plot's value).
    pub fn index(&self) -> usize {
        *self as usize
    }
}

impl fmt::Display for SiaStateKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn round_trip<T>(value: T, text: &str)
    where
        T: Serialize + for<'de> Deserialize<'de> + PartialEq + fmt::Debug + fmt::Display,
    {
        let json = serde_json::to_string(&value).expect("serializes");
        assert_eq!(json, format!("\"{text}\""), "{value:?}");
        assert_eq!(value.to_string(), text);
        let back: T = serde_json::from_str(&json).expect("deserializes");
        assert_eq!(back, value);
    }

    #[test]
    fn every_episode_and_rollout_outcome_keeps_its_string() {
        let episode = [
            (EpisodeOutcome::Inserted, "inserted"),
            (
                EpisodeOutcome::InsertedDamaged { pins: 2 },
                "inserted, 2 pins damaged",
            ),
            (
                EpisodeOutcome::InsertedDamaged { pins: 13 },
                "inserted, 13 pins damaged",
            ),
            (EpisodeOutcome::Uninsertable, "uninsertable"),
            (EpisodeOutcome::GaveUp, "gave_up"),
            (EpisodeOutcome::Timeout, "timeout"),
        ];
        for (o, text) in episode {
            round_trip(o, text);
            round_trip(RolloutOutcome::Episode(o), text);
        }
        for (o, text) in [
            (RolloutOutcome::OverBudget, "over_budget"),
            (RolloutOutcome::Panicked, "panicked"),
            (RolloutOutcome::Nan, "nan"),
            (RolloutOutcome::Error, "error"),
        ] {
            round_trip(o, text);
        }
    }

    #[test]
    fn unknown_outcomes_are_errors() {
        for bad in [
            "",
            "Inserted",
            "inserted, x pins damaged",
            "inserted,2 pins damaged",
        ] {
            assert!(bad.parse::<EpisodeOutcome>().is_err(), "{bad}");
            assert!(serde_json::from_str::<RolloutOutcome>(&format!("\"{bad}\"")).is_err());
        }
        assert!(serde_json::from_str::<EpisodeOutcome>("\"panicked\"").is_err());
    }

    #[test]
    fn every_attempt_status_keeps_its_string() {
        for (s, text) in [
            (AttemptStatus::Open, "open"),
            (AttemptStatus::Inserted, "inserted"),
            (AttemptStatus::Collision, "collision"),
            (AttemptStatus::OutOfTolerance, "out_of_tolerance"),
            (AttemptStatus::Infeasible, "infeasible"),
        ] {
            round_trip(s, text);
        }
    }

    #[test]
    fn every_sia_state_keeps_its_string_and_plot_index() {
        let names = [
            "init",
            "alignment",
            "insertion",
            "safe",
            "release",
            "done_inserted",
            "done_gave_up",
            "done_uninsertable",
        ];
        for (i, (state, text)) in SiaStateKind::ALL.into_iter().zip(names).enumerate() {
            round_trip(state, text);
            assert_eq!(state.index(), i);
        }
    }
}

//! Entity paths of a recording, built once per episode prefix (see the crate README's table).

use crate::convert::path_part;

/// The simulated-time timeline (seconds of the arm's clock).
pub const SIM_TIME: &str = "sim_time";
/// The driver tick timeline.
pub const TICK: &str = "tick";
/// The learning iteration timeline.
pub const ITERATION: &str = "iteration";

/// Entity paths under one prefix; per-tick paths are precomputed.
#[derive(Debug, Clone)]
pub(crate) struct Paths {
    prefix: String,
    /// `world/robot/<link>` per drawn moving link.
    pub(crate) moving_links: Vec<String>,
    pub(crate) socket: String,
    pub(crate) force: String,
    pub(crate) threshold: String,
}

impl Paths {
    pub(crate) fn new(prefix: &str, moving_link_names: &[&str]) -> Self {
        let prefix = prefix.trim_matches('/').to_owned();
        let mut paths = Self {
            prefix,
            moving_links: Vec::new(),
            socket: String::new(),
            force: String::new(),
            threshold: String::new(),
        };
        paths.moving_links = moving_link_names
            .iter()
            .map(|n| paths.at(&format!("world/robot/{}", path_part(n))))
            .collect();
        paths.socket = paths.at("world/socket");
        paths.force = paths.at("plots/wrench/force");
        paths.threshold = paths.at("plots/wrench/threshold");
        paths
    }

    /// `rel` under the prefix.
    pub(crate) fn at(&self, rel: &str) -> String {
        if self.prefix.is_empty() {
            rel.to_owned()
        } else {
            format!("{}/{rel}", self.prefix)
        }
    }

    /// The prefix itself as an entity path origin (`/` when empty).
    pub(crate) fn origin(&self, rel: &str) -> String {
        format!("/{}", self.at(rel))
    }

    pub(crate) fn link(&self, name: &str) -> String {
        self.at(&format!("world/robot/{}", path_part(name)))
    }

    pub(crate) fn tool_path_segment(&self, index: usize) -> String {
        self.at(&format!("world/tool_path/segment_{index:04}"))
    }

    pub(crate) fn goal(&self, attempt: u32, kind: &str) -> String {
        self.at(&format!("world/goals/attempt_{attempt}/{kind}"))
    }

    pub(crate) fn proposal(&self, attempt: u32) -> String {
        self.at(&format!("pim/proposals/attempt_{attempt}"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn prefix_is_joined_once() {
        let p = Paths::new("/best_rollout/", &["upper_arm_link"]);
        assert_eq!(p.moving_links, ["best_rollout/world/robot/upper_arm_link"]);
        assert_eq!(
            p.goal(3, "insertion"),
            "best_rollout/world/goals/attempt_3/insertion"
        );
        assert_eq!(p.origin("world"), "/best_rollout/world");
        let q = Paths::new("", &[]);
        assert_eq!(q.force, "plots/wrench/force");
        assert_eq!(q.origin("plots"), "/plots");
    }
}

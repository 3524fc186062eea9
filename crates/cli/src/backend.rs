//! Building the arm a run drives: the twin or a UR controller over RTDE, wrapped in the safety
//! layers.

use anyhow::Context;
use pintwin_core::{
    Arm, ForceLimit, ForceTorqueSensor, JointLimits, JointLimitsSpec, Joints, Pose, ToolFk,
    Watchdog, WorkspaceBox, WorldTruth,
};
use pintwin_episode::Scenario;
use pintwin_kinematics::UrKinematics;
use pintwin_sim::SimArm;

/// Tool forward kinematics for the workspace box.
struct Fk(UrKinematics);

impl ToolFk for Fk {
    fn world_from_tool(&self, q_rad: &Joints) -> Pose {
        self.0.fk_tool(q_rad)
    }
}

/// The safety stack: `Watchdog<ForceLimit<WorkspaceBox<JointLimits<A>>>>`.
pub(crate) type Safe<A> = Watchdog<ForceLimit<WorkspaceBox<JointLimits<A>>>>;

/// Wraps `arm` in the scenario's safety layers.
pub(crate) fn wrap<A: Arm + ForceTorqueSensor>(
    arm: A,
    scenario: &Scenario,
    kinematics: &UrKinematics,
) -> Safe<A> {
    let s = &scenario.safety;
    let limits = JointLimits::new(arm, JointLimitsSpec::ur10());
    let boxed = WorkspaceBox::new(
        limits,
        Box::new(Fk(kinematics.clone())),
        s.workspace_min_m,
        s.workspace_max_m,
    );
    Watchdog::new(ForceLimit::new(boxed, s.max_force_n), s.watchdog_timeout_s)
}

/// The twin under the safety stack.
pub(crate) fn sim(
    truth: &WorldTruth,
    scenario: &Scenario,
    q0: Joints,
    seed: u64,
    kinematics: &UrKinematics,
) -> anyhow::Result<Safe<SimArm>> {
    let arm = SimArm::new(truth, &scenario.twin, q0, seed).context("building the twin")?;
    Ok(wrap(arm, scenario, kinematics))
}

/// The twin inside its safety layers.
pub(crate) fn sim_inner(arm: &Safe<SimArm>) -> &SimArm {
    arm.inner().inner().inner().inner()
}

/// A controller address with the RTDE port (30004) added when missing.
pub(crate) fn rtde_address(host: &str) -> String {
    if host.contains(':') {
        host.to_owned()
    } else {
        format!("{host}:30004")
    }
}

//! Between rollouts on the robot: back to the scenario's start pose on a lift-first path
//! (straight up to the lift height, then across at or above it), within the safety layer's
//! limits, and a check that the arm is still there before the next rollout starts.

use pintwin_core::{Arm, ArmCommand, ArmState, Joints, Pose};
use pintwin_kinematics::{IkOutcome, UrKinematics};

/// Tool speed of a transfer (m/s): a tenth of the UR10's default safety limit of 1 m/s.
pub(crate) const TRANSFER_TOOL_SPEED_M_S: f64 = 0.1;
/// Tool rotation speed of a transfer (rad/s).
pub(crate) const TRANSFER_TOOL_ROTATION_RAD_S: f64 = 0.5;
/// Joint speeds of a transfer stay under this fraction of the joint-limit layer's limits.
pub(crate) const TRANSFER_JOINT_SPEED_FRACTION: f64 = 0.5;
/// The arm is at the start when every joint is within this of the start joints (rad)...
pub(crate) const STILL_JOINT_ERROR_RAD: f64 = 1e-3;
/// ...and every joint slower than this (rad/s).
pub(crate) const STILL_JOINT_SPEED_RAD_S: f64 = 5e-3;
/// Time the arm is given to settle at the start after a transfer (s).
pub(crate) const SETTLE_TIMEOUT_S: f64 = 2.0;
/// The lift height a transfer keeps outside its vertical lift-off is this much below the start
/// pose's height (m): the transfer climbs to the start height and crosses at it, and the
/// servo's tracking overshoot on arrival stays within this allowance.
pub(crate) const LIFT_ALLOWANCE_M: f64 = 0.002;
/// Shortest segment of a transfer (s): a gentle arrival.
pub(crate) const MIN_SEGMENT_S: f64 = 0.25;

/// The height above the perceived insertion pose (m) below which a transfer moves only
/// straight up: the start height less [`LIFT_ALLOWANCE_M`].
pub(crate) fn lift_height_m(start_height_m: f64) -> f64 {
    start_height_m - LIFT_ALLOWANCE_M
}

/// What a transfer did.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Transfer {
    /// Controller periods it took, settling included.
    pub(crate) ticks: u64,
    /// Whether it moved at all (the arm may already stand at the start).
    pub(crate) moved: bool,
}

/// Whether `s` stands at `q0_rad` (joint error and speed under the documented bounds).
pub(crate) fn is_still_at(s: &ArmState, q0_rad: &Joints) -> bool {
    (0..6).all(|j| {
        (s.q_rad[j] - q0_rad[j]).abs() < STILL_JOINT_ERROR_RAD
            && s.qd_rad_s[j].abs() < STILL_JOINT_SPEED_RAD_S
    })
}

/// Moves the arm to `q0_rad`: straight up to the start pose's height (unless higher), then in
/// a straight line to the start pose, then holds until it is still there. Every state read is passed to `seen` (the tool path).
pub(crate) fn return_to_start<A: Arm + ?Sized>(
    arm: &mut A,
    kinematics: &UrKinematics,
    q0_rad: &Joints,
    seen: &mut dyn FnMut(&ArmState),
) -> anyhow::Result<Transfer> {
    let dt_s = arm.period_s();
    let mut s = arm.read_state()?;
    seen(&s);
    let mut ticks = 0u64;
    if is_still_at(&s, q0_rad) {
        return Ok(Transfer {
            ticks,
            moved: false,
        });
    }
    let start = kinematics.fk_tool(q0_rad);
    let here = s.world_from_tool;
    let lift_z_m = start.translation.z;
    let mut lifted = here;
    lifted.translation.z = here.translation.z.max(lift_z_m);
    let mut q = s.q_rad;
    for (from, to) in [(here, lifted), (lifted, start)] {
        let steps = segment_steps(kinematics, &from, &to, &q, dt_s)?;
        for k in 1..=steps {
            let x = k as f64 / steps as f64;
            // Cosine time scaling: zero speed at both ends.
            let u = 0.5 - 0.5 * (std::f64::consts::PI * x).cos();
            let pose = interpolate(&from, &to, u);
            let next = ik(kinematics, &pose, &q)?;
            let qd = std::array::from_fn(|j| (next[j] - q[j]) / dt_s);
            arm.command(&ArmCommand {
                q_rad: next,
                qd_rad_s: qd,
            })?;
            arm.wait_next_cycle()?;
            ticks += 1;
            s = arm.read_state()?;
            seen(&s);
            q = next;
        }
    }
    let settle_ticks = (SETTLE_TIMEOUT_S / dt_s).ceil() as u64;
    for _ in 0..settle_ticks {
        if is_still_at(&s, q0_rad) {
            return Ok(Transfer { ticks, moved: true });
        }
        arm.command(&ArmCommand::hold(*q0_rad))?;
        arm.wait_next_cycle()?;
        ticks += 1;
        s = arm.read_state()?;
        seen(&s);
    }
    anyhow::bail!(
        "the arm did not settle at the start pose within {SETTLE_TIMEOUT_S} s (joint error up \
         to {:.2e} rad, speed up to {:.2e} rad/s; bounds {STILL_JOINT_ERROR_RAD} rad, \
         {STILL_JOINT_SPEED_RAD_S} rad/s)",
        (0..6)
            .map(|j| (s.q_rad[j] - q0_rad[j]).abs())
            .fold(0.0, f64::max),
        s.qd_rad_s.iter().map(|v| v.abs()).fold(0.0, f64::max)
    )
}

fn interpolate(from: &Pose, to: &Pose, u: f64) -> Pose {
    let t = from.translation.vector.lerp(&to.translation.vector, u);
    let r = from.rotation.slerp(&to.rotation, u);
    Pose::from_parts(t.into(), r)
}

fn ik(kinematics: &UrKinematics, pose: &Pose, near: &Joints) -> anyhow::Result<Joints> {
    match kinematics.ik_nearest(pose, near) {
        IkOutcome::Solved(b) | IkOutcome::Singular { branches: b, .. } if !b.is_empty() => Ok(b[0]),
        other => anyhow::bail!(
            "no joint solution on the way back to the start at {:?}: {other:?}",
            pose.translation.vector.as_slice()
        ),
    }
}

/// Controller periods of one segment: its tool distance and rotation at the transfer speeds,
/// and its joint travel under the joint-speed fraction, with the cosine profile's peak speed
/// (pi/2 times the mean) taken into account.
fn segment_steps(
    kinematics: &UrKinematics,
    from: &Pose,
    to: &Pose,
    q: &Joints,
    dt_s: f64,
) -> anyhow::Result<u64> {
    let distance_m = (to.translation.vector - from.translation.vector).norm();
    let angle_rad = from.rotation.angle_to(&to.rotation);
    let q_end = ik(kinematics, to, q)?;
    let limits = kinematics.limits().safety_spec().velocity_rad_s;
    let joint_s = (0..6)
        .map(|j| (q_end[j] - q[j]).abs() / (limits[j] * TRANSFER_JOINT_SPEED_FRACTION))
        .fold(0.0, f64::max);
    let mean_s = (distance_m / TRANSFER_TOOL_SPEED_M_S)
        .max(angle_rad / TRANSFER_TOOL_ROTATION_RAD_S)
        .max(joint_s);
    let duration_s = (mean_s * std::f64::consts::FRAC_PI_2).max(MIN_SEGMENT_S);
    Ok(((duration_s / dt_s).ceil() as u64).max(1))
}

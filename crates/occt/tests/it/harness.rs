//! A perfectly tracking arm: the measured state is the FK of the last setpoint.

use pintwin_core::{ArmCommand, ArmState, Pose};
use pintwin_kinematics::{READY_Q_RAD, UrKinematics};
use pintwin_occt::{Tracker, TrackerOutput};

/// One step of a perfect-tracking episode at the driver rate.
pub(crate) struct Sample {
    pub(crate) time_s: f64,
    pub(crate) command: ArmCommand,
    /// The tracker's commanded Cartesian position (before IK).
    pub(crate) cartesian_m: nalgebra::Vector3<f64>,
}

pub(crate) fn ready_state(kin: &UrKinematics) -> ArmState {
    ArmState {
        time_s: 0.0,
        q_rad: READY_Q_RAD,
        qd_rad_s: [0.0; 6],
        world_from_tool: kin.fk_tool(&READY_Q_RAD),
    }
}

/// Runs the tracker at 10 Hz inside a 125 Hz driver loop until the motion is done or
/// `max_s` passes. Returns the driver-rate samples and the tracker outputs.
pub(crate) fn run(
    tracker: &mut Tracker,
    kin: &UrKinematics,
    start: ArmState,
    goal: &Pose,
    max_s: f64,
) -> (Vec<Sample>, Vec<TrackerOutput>) {
    let period = 1.0 / 125.0;
    let mut state = start;
    let mut samples = Vec::new();
    let mut outputs = Vec::new();
    let mut next_update_s = 0.0;
    let mut tick = 0u64;
    loop {
        let now = tick as f64 * period;
        if now > max_s {
            break;
        }
        if now + 1e-12 >= next_update_s {
            let out = tracker.update(now, goal, &state).expect("tracker update");
            let done = out.motion_done;
            outputs.push(out);
            if done {
                break;
            }
            next_update_s += 0.1;
        }
        let command = tracker.next_setpoint(now).expect("a setpoint");
        let cartesian_m = tracker
            .commanded_state(now + period)
            .map(|c| c.position_m)
            .unwrap_or(state.world_from_tool.translation.vector);
        tick += 1;
        state = ArmState {
            time_s: tick as f64 * period,
            q_rad: command.q_rad,
            qd_rad_s: command.qd_rad_s,
            world_from_tool: kin.fk_tool(&command.q_rad),
        };
        samples.push(Sample {
            time_s: state.time_s,
            command,
            cartesian_m,
        });
    }
    (samples, outputs)
}

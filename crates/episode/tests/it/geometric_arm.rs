//! An ideal position-controlled arm with a board contact from the geometric oracle: pins that
//! fit pass, pins that do not press on the board with a stiff spring.

use pintwin_core::{
    Arm, ArmCommand, ArmError, ArmState, ForceTorqueSensor, Joints, Tick, WorldTruth, Wrench,
};
use pintwin_kinematics::UrKinematics;
use pintwin_pim::GeometricOracle;

/// Contact stiffness of the board against the pin tips (N/m).
const BOARD_STIFFNESS_N_PER_M: f64 = 20_000.0;

pub(crate) struct GeometricArm {
    kin: UrKinematics,
    truth: WorldTruth,
    oracle: GeometricOracle,
    q: Joints,
    qd: Joints,
    pending: Option<ArmCommand>,
    tick: u64,
    pub(crate) commands: usize,
}

impl GeometricArm {
    pub(crate) fn new(truth: WorldTruth, q: Joints) -> Self {
        let oracle = GeometricOracle::from_truth(&truth).unwrap();
        Self {
            kin: UrKinematics::ur10(),
            truth,
            oracle,
            q,
            qd: [0.0; 6],
            pending: None,
            tick: 0,
            commands: 0,
        }
    }

    fn penetration_m(&self) -> f64 {
        let tool = self.kin.fk_tool(&self.q);
        let task = &self.truth.task;
        let board_top_z = task.world_from_board().translation.z;
        let tip_z = tool.translation.z - task.component.pin_length_m;
        let d = task.perceived_pose.inverse() * tool;
        let offset = nalgebra::Vector2::new(d.translation.x, d.translation.y);
        if tip_z < board_top_z && !self.oracle.inserts(offset) {
            board_top_z - tip_z
        } else {
            0.0
        }
    }
}

impl Arm for GeometricArm {
    fn read_state(&mut self) -> Result<ArmState, ArmError> {
        Ok(ArmState {
            time_s: self.tick as f64 * self.period_s(),
            q_rad: self.q,
            qd_rad_s: self.qd,
            world_from_tool: self.kin.fk_tool(&self.q),
        })
    }
    fn command(&mut self, cmd: &ArmCommand) -> Result<(), ArmError> {
        self.commands += 1;
        self.pending = Some(*cmd);
        Ok(())
    }
    fn wait_next_cycle(&mut self) -> Result<Tick, ArmError> {
        self.tick += 1;
        if let Some(c) = self.pending.take() {
            self.q = c.q_rad;
            self.qd = c.qd_rad_s;
        }
        Ok(Tick {
            index: self.tick,
            time_s: self.tick as f64 * self.period_s(),
        })
    }
    fn stop(&mut self) -> Result<(), ArmError> {
        self.pending = None;
        Ok(())
    }
    fn period_s(&self) -> f64 {
        1.0 / 125.0
    }
}

impl ForceTorqueSensor for GeometricArm {
    fn read_wrench(&mut self) -> Result<Wrench, ArmError> {
        let f = BOARD_STIFFNESS_N_PER_M * self.penetration_m();
        Ok(Wrench {
            force_n: nalgebra::Vector3::new(0.0, 0.0, f),
            torque_nm: nalgebra::Vector3::zeros(),
        })
    }
}

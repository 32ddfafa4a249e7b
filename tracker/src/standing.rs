//! The closed loop of whole-body controller and plant at the controller rate: each period the
//! plant's state is read, the controller computes its command, and the plant receives the
//! feed-forward torques plus a joint-level PD towards the controller's set-points (what the
//! paper's position–velocity–torque drive commands amount to).

use crate::plant::RobotPlant;
use crate::wbc::{WbcError, WbcReference, WholeBodyController};

/// Joint-drive PD gains applied around the controller's set-points.
#[derive(Debug, Clone, Copy)]
pub struct DriveGains {
    pub kp: f64,
    pub kd: f64,
}

impl Default for DriveGains {
    fn default() -> Self {
        DriveGains { kp: 20.0, kd: 1.0 }
    }
}

/// State buffers of the loop.
pub struct ClosedLoop {
    pub plant: RobotPlant,
    pub controller: WholeBodyController,
    pub drive: DriveGains,
    pub q: Vec<f64>,
    pub v: Vec<f64>,
    tau: Vec<f64>,
}

impl ClosedLoop {
    pub fn new(plant: RobotPlant, controller: WholeBodyController, nq: usize, nv: usize) -> Self {
        ClosedLoop {
            plant,
            controller,
            drive: DriveGains::default(),
            q: vec![0.0; nq],
            v: vec![0.0; nv],
            tau: vec![0.0; nv - 6],
        }
    }

    /// One controller period: read, control, actuate, simulate.
    pub fn step(&mut self, reference: &WbcReference) -> Result<(), WbcError> {
        self.plant.state(&mut self.q, &mut self.v);
        let cmd = self.controller.step(&self.q, &self.v, reference)?;
        for k in 0..self.tau.len() {
            self.tau[k] = cmd.tau[k]
                + self.drive.kp * (cmd.q_des[k] - self.q[7 + k])
                + self.drive.kd * (cmd.v_des[k] - self.v[6 + k]);
        }
        self.plant
            .set_joint_torques(&self.tau)
            .expect("torque vector sized from the model");
        self.plant.step();
        Ok(())
    }
}

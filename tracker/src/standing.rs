//! The closed loop of whole-body controller and plant at the controller rate: each period the
//! plant's state is read, the controller computes its command, and the plant receives the
//! feed-forward torques plus a joint-level PD towards the controller's set-points for that
//! instant (what the paper's position–velocity–torque drive commands amount to), its gains
//! capped per joint for stability at the engine step.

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
    gains: Vec<(f64, f64)>,
    /// Joint set-points (q, v) the last command predicted for the current step.
    setpoints: Vec<(f64, f64)>,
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
            gains: vec![(0.0, 0.0); nv - 6],
            setpoints: Vec::new(),
        }
    }

    /// One controller period: read, control, actuate, simulate.
    pub fn step(&mut self, reference: &WbcReference) -> Result<(), WbcError> {
        self.plant.state(&mut self.q, &mut self.v);
        self.controller.step(&self.q, &self.v, reference)?;
        // The drive PD is applied explicitly over each engine step h; gains above
        // kd < I/h, kp < I/h² (I: the joint's inertia, others held) make a light joint (a
        // wrist roll) ring and diverge, so each joint's gains are capped at half of those.
        let cfg = self.plant.config();
        let h = cfg.dt / cfg.substeps as f64;
        let (kp, kd) = (self.drive.kp, self.drive.kd);
        for (k, inertia) in self.controller.joint_inertias().enumerate() {
            self.gains[k] = (kp.min(0.5 * inertia / (h * h)), kd.min(0.5 * inertia / h));
        }
        // The PD compares the state now with the set-points the previous step predicted for
        // now. (Comparing with this step's set-points, one period ahead of the measured q,
        // would add kp·dt·v: positive velocity feedback that destabilises light joints.)
        if self.setpoints.is_empty() {
            self.setpoints = (0..self.tau.len())
                .map(|k| (self.q[7 + k], self.v[6 + k]))
                .collect();
        }
        let cmd = self.controller.last_command();
        for k in 0..self.tau.len() {
            let (kp, kd) = self.gains[k];
            let (q_des, v_des) = self.setpoints[k];
            self.tau[k] = cmd.tau[k] + kp * (q_des - self.q[7 + k]) + kd * (v_des - self.v[6 + k]);
            self.setpoints[k] = (cmd.q_des[k], cmd.v_des[k]);
        }
        self.plant
            .set_joint_torques(&self.tau)
            .expect("torque vector sized from the model");
        self.plant.step();
        Ok(())
    }
}

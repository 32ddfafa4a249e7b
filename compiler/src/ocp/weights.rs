//! Cost weights of a segment OCP (diagonal), integrated over the stage (`dt ·`) and at the
//! terminal node. Defaults scaled from OCS2's ANYmal `task.info` (formulation.md §3).

/// Cost weights (diagonal). Stage costs are integrated (`dt ·`), the terminal cost is not.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Weights {
    /// On `h̄ = (v_com, L/m)`, towards zero.
    pub momentum: [f64; 6],
    /// Base height towards the nominal height.
    pub base_height: f64,
    /// Base roll and pitch towards zero.
    pub base_tilt: f64,
    /// Joint positions towards the nominal posture.
    pub joints: f64,
    /// Base `(x, y)` tracking of the interpolated reference.
    pub base_xy: f64,
    /// Base yaw tracking.
    pub base_yaw: f64,
    /// Terminal base `(x, y)` tracking of the target.
    pub terminal_xy: f64,
    /// Terminal yaw tracking.
    pub terminal_yaw: f64,
    /// Terminal momentum towards zero.
    pub terminal_momentum: f64,
    /// Contact forces around the weight-compensating reference.
    pub force: f64,
    /// Contact torques (wrench contacts) towards zero.
    pub torque: f64,
    /// Joint velocities towards zero.
    pub joint_velocity: f64,
    /// Object coordinates tracking the interpolated object reference.
    #[serde(default = "default_object")]
    pub object: f64,
    /// Object velocities towards the reference rate.
    #[serde(default = "default_object_velocity")]
    pub object_velocity: f64,
    /// Terminal object coordinates towards the object target.
    #[serde(default = "default_terminal_object")]
    pub terminal_object: f64,
}

fn default_object() -> f64 {
    100.0
}
fn default_object_velocity() -> f64 {
    1.0
}
fn default_terminal_object() -> f64 {
    500.0
}

impl Default for Weights {
    /// Values scaled from OCS2's ANYmal `task.info` (formulation.md §3) to a cost per second.
    fn default() -> Self {
        Weights {
            momentum: [15.0, 15.0, 30.0, 5.0, 10.0, 10.0],
            base_height: 500.0,
            base_tilt: 200.0,
            joints: 20.0,
            base_xy: 100.0,
            base_yaw: 100.0,
            terminal_xy: 500.0,
            terminal_yaw: 200.0,
            terminal_momentum: 10.0,
            force: 1e-3,
            torque: 1e-2,
            joint_velocity: 0.5,
            object: default_object(),
            object_velocity: default_object_velocity(),
            terminal_object: default_terminal_object(),
        }
    }
}

//! Plan execution: a physics plant (rapier3d-f64) for the robot and a whole-body controller that
//! maps motion references to generalised accelerations, contact forces and joint torques.

pub mod plant;

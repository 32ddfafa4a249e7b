//! Plan execution: a physics plant (rapier3d-f64) for the robot and a whole-body controller that
//! maps motion references to generalised accelerations, contact forces and joint torques.
//!
//! Modules: [`plant`] (the simulated robot), [`objects`] (articulated objects in its world),
//! [`hqp`] (cascaded prioritised QPs, the only user of clarabel), [`dense_qp`] (the dense
//! active-set solver of its binding levels), [`wbc`] (the task hierarchy of the reactive
//! controller), [`standing`] (the closed loop of controller and plant used by tests, benches
//! and the tracker), [`reference`](mod@reference) (a plan as a continuous-time reference),
//! [`playback`] (a plan run in the plant), [`log`] (the tracking log), [`mpc`] (the centroidal
//! MPC layer on the planner's Riccati QP solver), [`task_objects`] (a compiled task's objects as
//! plant bodies).

pub mod dense_qp;
pub mod hqp;
pub mod log;
pub mod mpc;
pub mod mpc_ipm;
pub mod objects;
pub mod plant;
pub mod playback;
pub mod reference;
pub mod standing;
pub mod task_objects;
pub mod wbc;

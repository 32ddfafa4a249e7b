//! The weight-compensating input reference: each stance foot carries `m g / n_stance` along
//! the ground normal (+z), every other wrench and all joint velocities are zero (OCS2's
//! `u_ref`). Also the default initial guess of the inputs.

use crate::ocp::layout::Layout;

/// Write the reference into `u_ref` given which end effectors are in stance.
pub fn write(layout: &Layout, mass: f64, gravity: f64, stance: &[bool], u_ref: &mut [f64]) {
    u_ref.fill(0.0);
    let n = stance.iter().filter(|s| **s).count();
    if n == 0 {
        return;
    }
    let fz = mass * gravity / n as f64;
    for (e, s) in stance.iter().enumerate() {
        if *s {
            u_ref[layout.wrench(e) + 2] = fz;
        }
    }
}

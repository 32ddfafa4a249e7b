//! The structure of one contact-driven OCP as plain data: time grid, which contact terms are
//! active in which time phase, weights, nominal posture and the base reference.
//!
//! The types are the compiler's (`locoman_compiler::ocp`, issue 4 item 4): the compiler makes
//! the structure of every mode `(s_k, a_k)` from the problem IR, the planner evaluates it. This
//! module re-exports them under their planner paths and connects them to the planner's
//! [`Layout`] (which [`OcpStructure::validate`] checks a structure against) and [`OcpError`].

pub use locoman_compiler::ocp::{
    ObjectLoad, OcpStructure, Phase, PhaseKind, Se2, StructureError, Weights,
};

use super::OcpError;
use super::layout::{ContactKind, Layout};

impl locoman_compiler::ocp::LayoutShape for Layout {
    fn n_end_effectors(&self) -> usize {
        self.n_ee()
    }
    fn has_torque(&self, e: usize) -> bool {
        self.contacts.get(e) == Some(&ContactKind::Wrench)
    }
    fn n_joints(&self) -> usize {
        self.nj
    }
    fn n_object(&self) -> usize {
        self.no
    }
}

impl From<StructureError> for OcpError {
    fn from(e: StructureError) -> Self {
        OcpError::Structure(e.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use locoman_compiler::ocp::{LayoutShape, VariableLayout};

    #[test]
    fn the_compilers_layout_is_the_planners() {
        let kinds = vec![ContactKind::Point, ContactKind::Point, ContactKind::Wrench];
        let torques: Vec<bool> = kinds.iter().map(|k| *k == ContactKind::Wrench).collect();
        for no in [0, 1, 3] {
            let lay = Layout::with_object(7, kinds.clone(), no);
            let v = VariableLayout::new(7, &torques, no);
            assert_eq!((v.n_x, v.n_u), (lay.nx(), lay.nu()));
            assert_eq!(v.joint_positions.start, Layout::JOINTS);
            assert_eq!(v.base_position.start, Layout::BASE_POS);
            assert_eq!(v.base_euler.start, Layout::BASE_EULER);
            assert_eq!(v.momentum.start, Layout::H_LIN);
            assert_eq!(v.object_positions.start, lay.object_q());
            assert_eq!(v.object_velocities.start, lay.object_v());
            assert_eq!(v.joint_velocities.start, lay.joint_velocities());
            for (e, kind) in kinds.iter().enumerate() {
                assert_eq!(v.wrenches[e].start, lay.wrench(e));
                assert_eq!(v.wrenches[e].len(), kind.dim());
                assert_eq!(v.has_torque(e), lay.has_torque(e));
            }
        }
    }
}

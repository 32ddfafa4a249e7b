//! The variable layout of a segment OCP: where each quantity sits in the state `x` and the
//! input `u`, as serialisable data with explicit index ranges.
//!
//! `x = (h̄, q_b, q_j, q_o, v_o)`: `h̄ = [v_com; L/m]` (6), base pose `q_b = (p, e)` (position,
//! ZYX Euler yaw-pitch-roll; 6), joint positions `q_j` (`n_j`, model order), then, when the OCP
//! carries an object, its coordinates `q_o` and velocities `v_o` (`n_o` each).
//! `u = (w_1 … w_ne, v_j)`: one contact wrench per end effector in world axes — 3 entries
//! (force) for a point contact (nonprehensile end effector), 6 (force, torque) for a wrench
//! contact (prehensile end effector) — then the joint velocities.
//!
//! Invariant: [`VariableLayout::new`] is the only constructor, so the ranges always tile `x`
//! and `u` in the order above. The planner's `Layout` follows the same convention; both
//! implement [`LayoutShape`], which is what [`OcpStructure::validate`](super::OcpStructure::validate)
//! checks a structure against.

use serde::{Deserialize, Serialize};

/// A half-open index range `[start, end)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Range {
    /// First index.
    pub start: usize,
    /// One past the last index.
    pub end: usize,
}

impl Range {
    fn at(start: usize, len: usize) -> Range {
        Range {
            start,
            end: start + len,
        }
    }

    /// Number of entries.
    pub fn len(&self) -> usize {
        self.end - self.start
    }

    /// Whether the range is empty.
    pub fn is_empty(&self) -> bool {
        self.end == self.start
    }
}

/// What [`OcpStructure::validate`](super::OcpStructure::validate) needs of a layout.
pub trait LayoutShape {
    /// Number of end effectors.
    fn n_end_effectors(&self) -> usize;
    /// Whether end effector `e` has a 6-D wrench (force and torque) rather than a force.
    fn has_torque(&self, e: usize) -> bool;
    /// Number of actuated joints.
    fn n_joints(&self) -> usize;
    /// Number of carried object coordinates (0 without an object).
    fn n_object(&self) -> usize;
}

/// The layout of `x` and `u` for one choice of carried object.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct VariableLayout {
    /// State dimension.
    pub n_x: usize,
    /// Input dimension.
    pub n_u: usize,
    /// `h̄ = [v_com; L/m]` in `x`.
    pub momentum: Range,
    /// Base position in `x`.
    pub base_position: Range,
    /// Base ZYX Euler angles in `x`.
    pub base_euler: Range,
    /// Joint positions in `x`.
    pub joint_positions: Range,
    /// Carried object coordinates in `x` (empty without an object).
    pub object_positions: Range,
    /// Carried object velocities in `x`.
    pub object_velocities: Range,
    /// Per end effector, its wrench in `u` (3 or 6 entries).
    pub wrenches: Vec<Range>,
    /// Joint velocities in `u`.
    pub joint_velocities: Range,
}

impl VariableLayout {
    /// The layout for `n_joints` joints, end effectors with (`true`) or without a torque, and a
    /// carried object of `n_object` coordinates.
    pub fn new(n_joints: usize, torques: &[bool], n_object: usize) -> Self {
        let joint_positions = Range::at(12, n_joints);
        let object_positions = Range::at(joint_positions.end, n_object);
        let object_velocities = Range::at(object_positions.end, n_object);
        let mut wrenches = Vec::with_capacity(torques.len());
        let mut k = 0;
        for &t in torques {
            let len = if t { 6 } else { 3 };
            wrenches.push(Range::at(k, len));
            k += len;
        }
        let joint_velocities = Range::at(k, n_joints);
        VariableLayout {
            n_x: object_velocities.end,
            n_u: joint_velocities.end,
            momentum: Range::at(0, 6),
            base_position: Range::at(6, 3),
            base_euler: Range::at(9, 3),
            joint_positions,
            object_positions,
            object_velocities,
            wrenches,
            joint_velocities,
        }
    }
}

impl LayoutShape for VariableLayout {
    fn n_end_effectors(&self) -> usize {
        self.wrenches.len()
    }
    fn has_torque(&self, e: usize) -> bool {
        self.wrenches.get(e).is_some_and(|r| r.len() == 6)
    }
    fn n_joints(&self) -> usize {
        self.joint_positions.len()
    }
    fn n_object(&self) -> usize {
        self.object_positions.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_tile_state_and_input() {
        let l = VariableLayout::new(18, &[false, false, false, false, true], 1);
        assert_eq!((l.n_x, l.n_u), (12 + 18 + 2, 4 * 3 + 6 + 18));
        assert_eq!(l.object_positions, Range { start: 30, end: 31 });
        assert_eq!(l.object_velocities, Range { start: 31, end: 32 });
        assert_eq!(l.wrenches[4], Range { start: 12, end: 18 });
        assert_eq!(l.joint_velocities, Range { start: 18, end: 36 });
        assert!(l.has_torque(4) && !l.has_torque(0) && l.n_object() == 1);
    }
}

//! Plan assembly: the best path's segments, concatenated into a [`Plan`].
//!
//! Samples are the OCP grid nodes (rate `1 / dt`): each segment contributes its nodes
//! `0..N`, the last one also its terminal node. A node's wrenches are the input held over the
//! interval that starts there; the terminal node repeats the last interval's (zero-order
//! hold). Centroidal momentum is `m · h̄` (linear, then angular about the CoM); CoM and
//! end-effector positions come from forward kinematics of each node's configuration. An end
//! effector's contact is `ground` in a stance phase, the object contact's (catalog) name in an
//! object-contact phase (from an establishing switch on, until a release), and `none`
//! otherwise. The object the segment's OCP carried follows its trajectory (coordinates and
//! velocities); the others keep the segment's start coordinates, at rest.
//!
//! The path may be the searched one or its polished version ([`crate::polish`] cuts the long
//! trajectory back into segments of the same form).

use locoman_compiler::ir::ProblemIr;
use locoman_model::KinematicsData;
use locoman_model::nalgebra::Vector3;

use super::solver::{OcpModeSolver, TaskSegment};
use super::space::object_coordinate_names;
use crate::ocp::{ContactKind, Layout, PhaseKind, euler};
use crate::plan::{
    Action, EndEffectorSample, PLAN_FORMAT_VERSION, Plan, PlanStats, RobotHeader, Sample, Segment,
};
use crate::search::Edge;

/// What the plan records about the run besides the path.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PlanMeta {
    /// The task file's name.
    pub task: String,
    /// The planner's seed.
    pub seed: u64,
    /// Whether the plan ends in the goal and passed the consistency checks.
    pub solved: bool,
    /// Timings and costs.
    pub stats: PlanStats,
}

/// Offset of object `o`'s coordinates in the flat object vector.
fn object_offset(data: &locoman_compiler::ir::IrData, o: usize) -> usize {
    data.objects[..o]
        .iter()
        .map(|ob| ob.coordinates().len())
        .sum()
}

/// Concatenates `path` (root first) into a plan.
pub fn assemble_plan(
    ir: &ProblemIr,
    solver: &OcpModeSolver,
    path: &[&Edge<TaskSegment>],
    meta: PlanMeta,
) -> Plan {
    let data = ir.data();
    let model = solver.model();
    let robot = model.robot();
    let dt = solver.dt();
    let object_contacts: Vec<String> = data
        .objects
        .iter()
        .flat_map(|o| o.affordances.iter().map(|a| a.catalog_name.clone()))
        .collect();
    let mut segments = Vec::with_capacity(path.len());
    let mut samples = Vec::new();
    let mut kin = KinematicsData::new(robot);
    for (i, edge) in path.iter().enumerate() {
        let seg = &edge.segment;
        let tr = &seg.result.trajectory;
        let lay = solver.model_for(seg.object).layout();
        let n = tr.u.len();
        // `start_step` counts segment-grid steps; a polished segment's nodes are on the
        // plan's finer grid (its structure's `dt`).
        let t0 = seg.start_step as f64 * dt;
        let dt = seg.structure.dt;
        let (e, c) = edge.mode.action.to_paper();
        segments.push(Segment {
            t0,
            t1: t0 + n as f64 * dt,
            contacts: edge
                .mode
                .from_contacts
                .slots()
                .iter()
                .map(|&s| u16::from(s))
                .collect(),
            action: Action {
                end_effector: e as u16,
                contact: c as u16,
            },
        });
        let last = i + 1 == path.len();
        let nodes = if last { n + 1 } else { n };
        for k in 0..nodes {
            let x = &tr.x[k];
            let u = &tr.u[k.min(n - 1)];
            robot.forward_kinematics(&mut kin, &model.configuration(x.as_slice()));
            robot.centroidal_momentum_matrix(&mut kin);
            let e_base = Vector3::new(
                x[Layout::BASE_EULER],
                x[Layout::BASE_EULER + 1],
                x[Layout::BASE_EULER + 2],
            );
            let quat = euler::quaternion(&e_base);
            let m = model.mass();
            let end_effectors = model
                .end_effectors()
                .iter()
                .enumerate()
                .map(|(ee, info)| {
                    let o = lay.wrench(ee);
                    let torque = if lay.contacts[ee] == ContactKind::Wrench {
                        [u[o + 3], u[o + 4], u[o + 5]]
                    } else {
                        [0.0; 3]
                    };
                    let kind = seg.structure.phase(ee, k.min(n - 1)).kind;
                    let contact = match (kind.object_contact(), seg.object) {
                        (Some(a), Some(o)) => data.objects[o].affordances[a].catalog_name.clone(),
                        _ if matches!(kind, PhaseKind::Stance { .. }) => "ground".to_string(),
                        _ => "none".to_string(),
                    };
                    EndEffectorSample {
                        position: (*kin.frame_position(info.frame)).into(),
                        force: [u[o], u[o + 1], u[o + 2]],
                        torque,
                        contact,
                    }
                })
                .collect();
            let mut object_positions = seg.objects.clone();
            let mut object_velocities = vec![0.0; seg.objects.len()];
            if let Some(o) = seg.object {
                let at = object_offset(data, o);
                let no = lay.no;
                object_positions[at..at + no]
                    .copy_from_slice(&x.as_slice()[lay.object_q()..lay.object_q() + no]);
                object_velocities[at..at + no]
                    .copy_from_slice(&x.as_slice()[lay.object_v()..lay.object_v() + no]);
            }
            samples.push(Sample {
                t: t0 + k as f64 * dt,
                base_position: [
                    x[Layout::BASE_POS],
                    x[Layout::BASE_POS + 1],
                    x[Layout::BASE_POS + 2],
                ],
                base_quaternion: [quat.i, quat.j, quat.k, quat.w],
                joint_positions: x.as_slice()[Layout::JOINTS..Layout::JOINTS + lay.nj].to_vec(),
                centroidal_momentum: std::array::from_fn(|i| m * x[Layout::H_LIN + i]),
                com: (*kin.com()).into(),
                end_effectors,
                object_positions,
                object_velocities,
            });
        }
    }
    Plan {
        format_version: PLAN_FORMAT_VERSION,
        task: meta.task,
        variant: data.variant.clone().unwrap_or_default(),
        seed: meta.seed,
        solved: meta.solved,
        stats: meta.stats,
        robot: RobotHeader {
            name: data.robot.name.clone(),
            mass: model.mass(),
            joints: robot.joints.iter().map(|j| j.name.clone()).collect(),
            end_effectors: solver.end_effector_names(),
        },
        object_coordinates: object_coordinate_names(data),
        object_contacts,
        segments,
        sample_rate: 1.0 / path.first().map_or(dt, |e| e.segment.structure.dt),
        samples,
    }
}

//! [`OcpModeSolver`]: the search's inner level over the contact-driven segment OCP.
//!
//! For a mode (s, a) and reference r̃ it builds the [`OcpStructure`] from the compiler's
//! OCP data ([`OcpProblem`]: per end effector the contact phases of the mode — gait, stance,
//! free, closed contacts, establishing and breaking at the switch time — with the weights,
//! references and grid; see `locoman_compiler::ocp::mode`), solves it with a fresh
//! [`SegmentSolver`] (one per call, so parallel successors share nothing mutable) and accepts
//! only a converged solve.
//!
//! Objects: the OCP carries one object's state `(q_o, v_o)`: the object of the first contact
//! the mode touches (before or after the action), else the first object still moving (after a
//! release), else none — an untouched object at rest stays where it is (carrying it would let
//! passive loads such as a dishwasher door's weight push it against its range bound, which the
//! OCP imposes as a hard bound, not as a stop). The others keep their coordinates, at rest.
//! The carried object's start is the node's, its target the object coordinates of r̃.
//!
//! Collisions: the OCP carries collision rows against obstacles and objects ([`Avoidance`],
//! margins of the model crate: 5 cm to obstacles, 2 cm to objects). As a final guard a
//! converged segment whose nodes still penetrate an obstacle or object ([`SceneCheck`]) fails;
//! that check skips the object a mode touches.
//!
//! Choices (the mode's phases, nominal posture, friction, joint limits and grasp wrench
//! limits are the compiler's, `locoman_compiler::ocp::problem`):
//! - warm start: the parent's segment, moved rigidly in SE(2) so it starts at the new initial
//!   base pose, when its contact phases and object are those of the new segment (same gait
//!   phase and modes), falling back to the solver's default guess when that solve does not
//!   converge; otherwise the default guess. A solve depends only on its request.
//! - the reference yaw is unwrapped next to the initial yaw, so the base turns the short way.

use locoman_compiler::ContactType;
use locoman_compiler::ir::ProblemIr;
use locoman_compiler::ocp::OcpProblem;
use locoman_compiler::{ContactState, GatePositions, LimbCategory};
use locoman_model::nalgebra::{DVector, Quaternion, UnitQuaternion, Vector3};
use locoman_model::object::ObjectModel;
use locoman_model::{KinematicsData, RobotModel};

use super::TaskError;
use super::avoidance::Avoidance;
use super::collision::SceneCheck;
use super::settings::grid_intervals;
use crate::ocp::{
    CentroidalModel, ContactKind, Layout, OcpStructure, Se2, SegmentResult, SegmentSolver,
    SqpSettings, SqpStatus, Trajectory, euler,
};
use crate::search::space::wrap_angle;
use crate::search::{
    GoalRegion, ModeSolver, RefPoint, SegmentFailure, SegmentOutcome, SegmentRequest,
};

/// Largest distance (m) of a stance foot from the ground at the start state.
pub const START_GROUND_TOLERANCE: f64 = 0.01;

pub use locoman_compiler::ocp::{RELEASE_CLEARANCE, SWITCH_FRACTION, UNBOUNDED_TORQUE};

/// Object coordinate speed (rad/s or m/s) below which an untouched object is at rest and not
/// carried by the OCP.
pub const OBJECT_AT_REST: f64 = 1e-6;

/// The continuous state at a tree node.
#[derive(Clone, Debug, PartialEq)]
pub struct TaskState {
    /// The OCP state `x = (h̄, q_b, q_j)` (see [`Layout`]).
    pub x: DVector<f64>,
    /// Global grid step of this state (the plan's time is `step · dt`): fixes the gait phase.
    pub step: usize,
    /// Object coordinates, flat order.
    pub objects: Vec<f64>,
    /// Object coordinate velocities, flat order.
    pub object_velocities: Vec<f64>,
}

/// A solved segment as the tree keeps it.
#[derive(Clone, Debug)]
pub struct TaskSegment {
    /// Global grid step of the segment's first node.
    pub start_step: usize,
    /// The object whose state the OCP carried (index in the task's objects), if any: its
    /// coordinates and velocities are in the trajectory's states.
    pub object: Option<usize>,
    /// The OCP structure it was solved with (the contact phases the plan reports).
    pub structure: OcpStructure,
    /// The solve's result (trajectory, cost, merit, violation per term kind).
    pub result: SegmentResult,
    /// Object coordinates at the segment start (flat order); the carried object's then
    /// follow the trajectory, the others stay.
    pub objects: Vec<f64>,
}

/// Per end effector, what the solver needs.
#[derive(Clone, Debug)]
struct Limb {
    name: String,
    category: LimbCategory,
    radius: f64,
    limb_root_frame: usize,
}

/// Per catalog affordance: its object.
#[derive(Clone, Debug)]
struct CatalogAffordance {
    object: usize,
}

/// The segment OCP as a [`ModeSolver`].
pub struct OcpModeSolver {
    model: CentroidalModel,
    /// The model with each object's state (task object order).
    object_models: Vec<CentroidalModel>,
    /// Offset of each object's coordinates in the flat object vector.
    object_offsets: Vec<usize>,
    affordances: Vec<CatalogAffordance>,
    objects: Vec<ObjectModel>,
    limbs: Vec<Limb>,
    /// The compiler's OCP data: mode → structure.
    ocp: OcpProblem,
    dt: f64,
    intervals: usize,
    ground: f64,
    sqp: SqpSettings,
    start: TaskState,
    scene: SceneCheck,
    avoidance: Avoidance,
    collision_rows: bool,
    warm_start: bool,
}

/// The robot model with the task's joint position limits (scaled and overridden).
fn limited_robot(ir: &ProblemIr) -> RobotModel {
    let mut robot = ir.robot_model().clone();
    let limits = &ir.data().robot.joint_limits;
    for (j, joint) in robot.joints.iter_mut().enumerate() {
        if let Some([lo, hi]) = limits.position.get(j) {
            joint.limits.lower = *lo;
            joint.limits.upper = *hi;
        }
    }
    robot
}

impl OcpModeSolver {
    /// Sets the OCP up for a problem: robot model, gait on the grid, start state.
    pub fn new(ir: &ProblemIr, sqp: SqpSettings) -> Result<Self, TaskError> {
        let data = ir.data();
        let intervals = grid_intervals(&data.planner)?;
        let dt = data.planner.search_time_step;
        let ees: Vec<(&str, ContactKind)> = data
            .robot
            .end_effectors
            .iter()
            .map(|e| {
                let kind = match e.contact {
                    ContactType::Prehensile => ContactKind::Wrench,
                    ContactType::Nonprehensile => ContactKind::Point,
                };
                (e.frame.as_str(), kind)
            })
            .collect();
        let model = CentroidalModel::new(limited_robot(ir), &ees)
            .map_err(|e| TaskError::Robot(e.to_string()))?;
        let limbs: Vec<Limb> = data
            .robot
            .end_effectors
            .iter()
            .map(|e| Limb {
                name: e.name.clone(),
                category: e.category,
                radius: e.radius,
                limb_root_frame: e.limb_root_frame,
            })
            .collect();
        let ocp = OcpProblem::new(ir).map_err(|e| TaskError::Robot(e.to_string()))?;
        let ground = data.environment.ground_height;
        let x = start_state(&model, &data.start.q)?;
        let scene = SceneCheck::new(ir, model.robot()).map_err(TaskError::Robot)?;
        let avoidance = Avoidance::new(ir, model.robot()).map_err(TaskError::Robot)?;
        let object_models: Vec<CentroidalModel> = ir
            .object_models()
            .iter()
            .map(|om| model.clone().with_object(om.clone()))
            .collect();
        let mut object_offsets = Vec::new();
        let mut k0 = 0;
        for om in ir.object_models() {
            object_offsets.push(k0);
            k0 += om.nq();
        }
        let affordances = data
            .objects
            .iter()
            .enumerate()
            .flat_map(|(i, o)| {
                o.affordances
                    .iter()
                    .map(move |_| CatalogAffordance { object: i })
            })
            .collect();
        let solver = OcpModeSolver {
            object_models,
            object_offsets,
            affordances,
            scene,
            avoidance,
            collision_rows: true,
            warm_start: true,
            objects: ir.object_models().to_vec(),
            ocp,
            dt,
            intervals,
            ground,
            sqp,
            start: TaskState {
                x,
                step: 0,
                objects: data.start.objects.iter().flatten().copied().collect(),
                object_velocities: vec![0.0; data.start.objects.iter().map(Vec::len).sum()],
            },
            model,
            limbs,
        };
        solver.check_start()?;
        Ok(solver)
    }

    /// Whether segments are warm-started from their parent's (default true; see the module
    /// docs).
    pub fn with_warm_start(mut self, on: bool) -> Self {
        self.warm_start = on;
        self
    }

    /// Whether the segment OCPs carry collision rows ([`Avoidance`]; default true). Without
    /// them only the final check keeps segments out of obstacles.
    pub fn with_collision_rows(mut self, on: bool) -> Self {
        self.collision_rows = on;
        self
    }

    /// The start state x₀ (at rest, global step 0).
    pub fn start(&self) -> &TaskState {
        &self.start
    }

    /// The centroidal model the OCP uses.
    pub fn model(&self) -> &CentroidalModel {
        &self.model
    }

    /// The OCP grid step, s.
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Intervals per segment.
    pub fn intervals(&self) -> usize {
        self.intervals
    }

    /// End-effector names, in order.
    pub fn end_effector_names(&self) -> Vec<String> {
        self.limbs.iter().map(|l| l.name.clone()).collect()
    }

    /// Height of end effector `e`'s frame when it stands on the ground.
    fn stance_height(&self, e: usize) -> f64 {
        self.ground + self.limbs[e].radius
    }

    /// Feet that walk must start on the ground.
    fn check_start(&self) -> Result<(), TaskError> {
        let mut ws = self.model.workspace();
        let mut pos = vec![Vector3::zeros(); self.limbs.len()];
        self.model
            .end_effector_positions(&mut ws, self.start.x.as_slice(), &mut pos, None);
        for (e, l) in self.limbs.iter().enumerate() {
            if l.category != LimbCategory::Foot {
                continue;
            }
            let gap = pos[e].z - self.stance_height(e);
            if gap.abs() > START_GROUND_TOLERANCE {
                return Err(TaskError::Start(format!(
                    "foot `{}` is {gap:.3} m off the ground at the start (tolerance {START_GROUND_TOLERANCE} m)",
                    l.name
                )));
            }
        }
        Ok(())
    }

    /// The first collision of a trajectory's nodes with obstacles or objects. The carried
    /// `object`'s coordinates follow the trajectory; when the mode touches it (`touched`) its
    /// pairs are skipped (the contact touches by design).
    fn collision(
        &self,
        traj: &Trajectory,
        start_objects: &[f64],
        object: Option<usize>,
        touched: bool,
    ) -> Option<String> {
        if self.scene.is_empty() {
            return None;
        }
        let robot = self.model.robot();
        let mut kin = KinematicsData::new(robot);
        let lay = self.model_for(object).layout();
        let mut objects = start_objects.to_vec();
        let skip = object.filter(|_| touched);
        traj.x.iter().find_map(|x| {
            if let Some(i) = object {
                let o = self.object_offsets[i];
                objects[o..o + lay.no]
                    .copy_from_slice(&x.as_slice()[lay.object_q()..lay.object_q() + lay.no]);
            }
            let q = self.model.configuration(x.as_slice());
            self.scene.penetration(robot, &mut kin, &q, &objects, skip)
        })
    }

    /// The object the OCP carries for a mode: that of the first object contact on either
    /// side of the action, else the first object still moving at node `x` (see the module
    /// docs); none when the mode touches no object and all are at rest.
    fn segment_object(
        &self,
        x: &TaskState,
        from: &ContactState,
        to: &ContactState,
    ) -> Option<usize> {
        let touched = from
            .slots()
            .iter()
            .chain(to.slots())
            .find(|&&c| c > 0)
            .and_then(|&c| self.affordances.get(usize::from(c) - 1))
            .map(|a| a.object);
        touched.or_else(|| {
            (0..self.objects.len()).find(|&i| {
                let o = self.object_offsets[i];
                x.object_velocities[o..o + self.objects[i].nq()]
                    .iter()
                    .any(|v| v.abs() > OBJECT_AT_REST)
            })
        })
    }

    /// The switch time of an establishing or breaking action (on the grid).
    pub fn switch_time(&self) -> f64 {
        self.ocp.grid().switch_time()
    }

    /// The compiler's OCP data of the problem.
    pub fn ocp(&self) -> &OcpProblem {
        &self.ocp
    }

    /// The OCP model carrying `object` (the robot alone for `None`).
    pub fn model_for(&self, object: Option<usize>) -> &CentroidalModel {
        object.map_or(&self.model, |i| &self.object_models[i])
    }

    /// The OCP state of node state `x` with `object` appended (its coordinates, velocities).
    pub fn ocp_state(&self, x: &TaskState, object: Option<usize>) -> DVector<f64> {
        let Some(i) = object else {
            return x.x.clone();
        };
        let nq = self.objects[i].nq();
        let o = self.object_offsets[i];
        let mut out = DVector::zeros(x.x.len() + 2 * nq);
        out.rows_mut(0, x.x.len()).copy_from(&x.x);
        out.rows_mut(x.x.len(), nq)
            .copy_from_slice(&x.objects[o..o + nq]);
        out.rows_mut(x.x.len() + nq, nq)
            .copy_from_slice(&x.object_velocities[o..o + nq]);
        out
    }

    /// The segment OCP of a request, solved (warm-started as the module docs say), whatever
    /// its status: the structure, the carried object and the solver's result. A failure here
    /// means the OCP could not be built or broke down; [`ModeSolver::solve`] adds the
    /// acceptance checks (converged, collision-free).
    pub fn solve_segment(
        &self,
        request: &SegmentRequest<'_, TaskState, TaskSegment>,
    ) -> Result<(OcpStructure, Option<usize>, SegmentResult), SegmentFailure> {
        let mode = request.mode;
        let horizon = self.intervals as f64 * self.dt;
        if (request.horizon - horizon).abs() > 1e-9 {
            return Err(SegmentFailure::new(format!(
                "the search asks for a {} s segment but the OCP grid is {horizon} s",
                request.horizon
            )));
        }
        let from = request.from;
        let (structure, object) = self
            .structure(
                from,
                &mode.from_contacts,
                &mode.to_contacts,
                request.reference,
            )
            .map_err(|why| SegmentFailure::new(format!("unsupported mode: {why}")))?;
        let model = self.model_for(object);
        let x0 = self.ocp_state(from, object);
        let built = |e: crate::ocp::OcpError| {
            SegmentFailure::new(format!("segment OCP could not be built: {e}"))
        };
        let rows = if self.collision_rows {
            let touching: Vec<usize> = (0..self.limbs.len())
                .filter(|&e| {
                    [mode.from_contacts.slots()[e], mode.to_contacts.slots()[e]]
                        .iter()
                        .any(|&c| {
                            c > 0
                                && self
                                    .affordances
                                    .get(usize::from(c) - 1)
                                    .is_some_and(|a| Some(a.object) == object)
                        })
                })
                .collect();
            self.avoidance
                .terms(model, object, &touching, &from.objects)
                .map_err(built)?
        } else {
            None
        };
        let mut solver =
            SegmentSolver::with_collision(model, structure.clone(), self.sqp.clone(), rows)
                .map_err(built)?;
        let guess = request
            .warm_start
            .filter(|g| {
                self.warm_start && g.object == object && g.structure.contacts == structure.contacts
            })
            .map(|g| moved(&g.result.trajectory, model.layout(), &x0));
        let failed =
            |e: crate::ocp::OcpError| SegmentFailure::new(format!("segment OCP failed: {e}"));
        let mut result = solver.solve(&x0, guess.as_ref()).map_err(failed)?;
        if guess.is_some() && result.status != SqpStatus::Converged {
            // The moved parent can be a poor guess (the new reference turns away from it):
            // the solver's default guess decides then.
            result = solver.solve(&x0, None).map_err(failed)?;
        }
        Ok((structure, object, result))
    }

    /// The OCP structure of mode `from → to` from node `state` toward `reference`, and the
    /// object it carries; an error names why the mode cannot be expressed.
    pub fn structure(
        &self,
        state: &TaskState,
        from: &ContactState,
        to: &ContactState,
        reference: &RefPoint,
    ) -> Result<(OcpStructure, Option<usize>), String> {
        let mode = self
            .ocp
            .mode(state.step, from, to)
            .map_err(|e| e.to_string())?;
        let object = self.segment_object(state, from, to);
        let yaw0 = state.x[Layout::BASE_EULER];
        let target = Se2 {
            x: reference.base[0],
            y: reference.base[1],
            yaw: yaw0 + wrap_angle(reference.base[2] - yaw0),
        };
        let mut s = self.ocp.structure(&mode, target, Vec::new());
        if let Some(i) = object {
            let (o, nq) = (self.object_offsets[i], self.objects[i].nq());
            s.object_target = reference
                .objects
                .get(o..o + nq)
                .ok_or_else(|| {
                    format!(
                        "the reference has {} object coordinates, object {i} needs {}..{}",
                        reference.objects.len(),
                        o,
                        o + nq
                    )
                })?
                .to_vec();
        }
        Ok((s, object))
    }
}

/// The OCP state at rest of a model configuration `q` (base position, quaternion x y z w,
/// joints).
fn start_state(model: &CentroidalModel, q: &[f64]) -> Result<DVector<f64>, TaskError> {
    let nj = model.layout().nj;
    if q.len() != 7 + nj {
        return Err(TaskError::Start(format!(
            "the start configuration has {} entries for {} joints",
            q.len(),
            nj
        )));
    }
    let rot = UnitQuaternion::from_quaternion(Quaternion::new(q[6], q[3], q[4], q[5]));
    let e = euler::from_rotation(rot.to_rotation_matrix().matrix());
    if !euler::is_regular(&e) {
        return Err(TaskError::Start(
            "the start base pitch is at ±90°, where the OCP's Euler angles are singular".into(),
        ));
    }
    model
        .state_at_rest(Vector3::new(q[0], q[1], q[2]), e, &q[7..])
        .map_err(|e| TaskError::Start(e.to_string()))
}

/// `traj` moved rigidly in the plane so its first base pose is `to`'s (positions, yaw,
/// momenta and contact wrenches turned with it).
fn moved(traj: &Trajectory, lay: &Layout, to: &DVector<f64>) -> Trajectory {
    let from = &traj.x[0];
    let dpsi = to[Layout::BASE_EULER] - from[Layout::BASE_EULER];
    let (s, c) = dpsi.sin_cos();
    let turn = |v: &mut DVector<f64>, i: usize| {
        let (a, b) = (v[i], v[i + 1]);
        v[i] = c * a - s * b;
        v[i + 1] = s * a + c * b;
    };
    let (px, py) = (from[Layout::BASE_POS], from[Layout::BASE_POS + 1]);
    let mut out = traj.clone();
    for x in out.x.iter_mut() {
        x[Layout::BASE_POS] -= px;
        x[Layout::BASE_POS + 1] -= py;
        turn(x, Layout::BASE_POS);
        x[Layout::BASE_POS] += to[Layout::BASE_POS];
        x[Layout::BASE_POS + 1] += to[Layout::BASE_POS + 1];
        x[Layout::BASE_EULER] += dpsi;
        turn(x, Layout::H_LIN);
        turn(x, Layout::H_ANG);
    }
    for u in out.u.iter_mut() {
        for e in 0..lay.n_ee() {
            let o = lay.wrench(e);
            turn(u, o);
            if lay.contacts[e] == ContactKind::Wrench {
                turn(u, o + 3);
            }
        }
    }
    out
}

impl ModeSolver for OcpModeSolver {
    type State = TaskState;
    type Segment = TaskSegment;

    fn reference_point(&self, x: &TaskState) -> RefPoint {
        RefPoint::new(
            [
                x.x[Layout::BASE_POS],
                x.x[Layout::BASE_POS + 1],
                wrap_angle(x.x[Layout::BASE_EULER]),
            ],
            x.objects.clone(),
        )
    }

    fn gate(&self, x: &TaskState) -> Option<GatePositions> {
        let robot = self.model.robot();
        let mut kin = KinematicsData::new(robot);
        robot.forward_kinematics(&mut kin, &self.model.configuration(x.x.as_slice()));
        let limb_roots = self
            .limbs
            .iter()
            .map(|l| (*kin.frame_position(l.limb_root_frame)).into())
            .collect();
        let mut affordances = Vec::new();
        let mut k0 = 0;
        for om in &self.objects {
            let q = DVector::from_column_slice(&x.objects[k0..k0 + om.nq()]);
            k0 += om.nq();
            for k in 0..om.affordances().len() {
                affordances.push(om.affordance_pose(&q, k).translation.vector.into());
            }
        }
        Some(GatePositions {
            limb_roots,
            affordances,
        })
    }

    fn in_goal(&self, x: &TaskState, goal: &GoalRegion) -> bool {
        goal.contains(&self.reference_point(x))
    }

    fn solve(
        &self,
        request: SegmentRequest<'_, TaskState, TaskSegment>,
    ) -> Result<SegmentOutcome<TaskState, TaskSegment>, SegmentFailure> {
        let mode = request.mode;
        let from = request.from;
        let (structure, object, result) = self.solve_segment(&request)?;
        let model = self.model_for(object);
        if result.status != SqpStatus::Converged {
            return Err(SegmentFailure::new(format!(
                "segment OCP did not converge ({:?})",
                result.status
            )));
        }
        let touched = mode
            .from_contacts
            .slots()
            .iter()
            .chain(mode.to_contacts.slots())
            .any(|&c| c > 0);
        if let Some(hit) = self.collision(&result.trajectory, &from.objects, object, touched) {
            return Err(SegmentFailure::new(format!("segment collides: {hit}")));
        }
        let x_end = result
            .trajectory
            .x
            .last()
            .cloned()
            .ok_or_else(|| SegmentFailure::new("segment OCP returned an empty trajectory"))?;
        let nx_robot = from.x.len();
        let mut terminal = TaskState {
            x: x_end.rows(0, nx_robot).into_owned(),
            step: from.step + self.intervals,
            objects: from.objects.clone(),
            object_velocities: from.object_velocities.clone(),
        };
        if let Some(i) = object {
            let lay = model.layout();
            let o = self.object_offsets[i];
            terminal.objects[o..o + lay.no]
                .copy_from_slice(&x_end.as_slice()[lay.object_q()..lay.object_q() + lay.no]);
            terminal.object_velocities[o..o + lay.no]
                .copy_from_slice(&x_end.as_slice()[lay.object_v()..lay.object_v() + lay.no]);
        }
        Ok(SegmentOutcome {
            terminal,
            merit: result.merit.max(0.0),
            violation: result.max_violation(),
            segment: TaskSegment {
                start_step: from.step,
                object,
                structure,
                objects: from.objects.clone(),
                result,
            },
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn moving_a_trajectory_turns_positions_about_its_start() {
        let lay = Layout::new(0, vec![ContactKind::Point]);
        let mut a = DVector::zeros(12);
        a[Layout::BASE_POS] = 1.0;
        let mut b = a.clone();
        b[Layout::BASE_POS] = 2.0;
        b[Layout::H_LIN] = 1.0;
        let mut u = DVector::zeros(3);
        u[0] = 5.0;
        let traj = Trajectory {
            t: vec![0.0, 1.0],
            x: vec![a, b],
            u: vec![u],
        };
        let mut to = DVector::zeros(12);
        to[Layout::BASE_POS + 1] = 3.0;
        to[Layout::BASE_EULER] = PI / 2.0;
        let m = moved(&traj, &lay, &to);
        let end = &m.x[1];
        assert!((end[Layout::BASE_POS]).abs() < 1e-12);
        assert!((end[Layout::BASE_POS + 1] - 4.0).abs() < 1e-12);
        assert!((end[Layout::BASE_EULER] - PI / 2.0).abs() < 1e-12);
        assert!((end[Layout::H_LIN + 1] - 1.0).abs() < 1e-12);
        assert!((m.u[0][1] - 5.0).abs() < 1e-12 && m.u[0][0].abs() < 1e-12);
    }
}

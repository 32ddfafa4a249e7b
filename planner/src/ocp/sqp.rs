//! Direct multiple shooting and the Gauss–Newton SQP with a filter line search.
//!
//! Transcription: nodes `t_k = k·dt`, `k = 0..=N`; decision variables `x_1..x_N`, `u_0..u_{N−1}`
//! (`x_0` is the given initial state); defects `F(x_k, u_k) − x_{k+1}` with `F` one Runge–Kutta
//! interval ([`Shooting`]). Path terms act at nodes `k < N` on `(x_k, u_k)`, the terminal cost
//! and joint limits at `N`.
//!
//! Each iteration linearises everything into the stage-wise [`OcpQp`] in step variables
//! `(δx, δu)` — Gauss–Newton Hessian (exact for the diagonal quadratic costs, no constraint
//! curvature) plus a small diagonal regularisation — and solves it with the structured
//! interior-point method ([`IpmSolver`]). Equalities are linearised, the friction cones and
//! joint boxes are linear and enter exactly.
//!
//! Globalisation: the filter line search of OCS2 (formulation.md §4) on the pair
//! (cost `J`, violation `g = sqrt(Σ_k dt ‖violation_k‖²)`), with step lengths 1, ½, … ≥ `alpha_min`.
//! The [`progress`](super::progress) monitor switches to projection steps when the cost has
//! settled, the violation stalls or no step is accepted, and ends a mode whose projection
//! steps stall as `Infeasible`; so does a QP with a Farkas certificate (the structured IPM's,
//! or Clarabel's when the structured IPM breaks down on it). QPs at infeasible iterates are
//! solved to `qp_tol_infeasible`, those at feasible iterates to the QP settings' own
//! tolerances, and only a strict QP's step can end the solve by a settled cost.
//!
//! Invariant: the QP structure (stage dimensions, which rows and cones exist) is fixed by the
//! [`OcpStructure`] when the solver is built; every solve only overwrites values, and the
//! interior-point workspace is reused.

use std::time::Instant;

use nalgebra::{DMatrix, DVector, Vector3};

use super::centroidal::{CentroidalModel, Derivatives, GRAVITY, ModelWorkspace, ObjectLoad};
use super::cost::{
    Quadratic, base_tracking, force_reference, input_penalty, object_tracking, posture,
};
use super::integrator::Shooting;
use super::layout::Layout;
use super::progress::{COST_PROGRESS, Next, Progress};
use super::result::{IterationLog, SegmentResult, SqpStatus, TimeSplit, Trajectory};
use super::settings::SqpSettings;
use super::structure::{OcpStructure, PhaseKind, Se2};
use super::terms::collision::CollisionTerms;
use super::terms::object_contact::{self, AffordanceFrame};
use super::terms::swing::Swing;
use super::terms::{TermKind, friction_cone, grasp, joint_limits, stance, swing, workspace};
use super::{OcpError, euler, guess};
use crate::qp::clarabel_ref::{self, ReferenceSettings};
use crate::qp::{IpmSettings, IpmSolver, OcpQp, QpStatus, StageDims};
use locoman_model::object::{AffordanceKind, ObjectKind};

/// One block of equality rows at a node.
#[derive(Clone, Debug)]
struct EqItem {
    kind: TermKind,
    ee: usize,
    /// Affordance of object-contact rows.
    aff: usize,
    row: usize,
    rows: usize,
    swing: Option<Swing>,
}

/// One block of inequality rows `lo ≤ g ≤ hi` at a node (object-contact geometry).
#[derive(Clone, Debug)]
struct IneqItem {
    kind: TermKind,
    ee: usize,
    aff: usize,
    row: usize,
    /// Per row: component of `r` (0, 1, 2), lower and upper bound.
    rows: Vec<(usize, f64, f64)>,
}

/// What is active at one node `k < N`.
#[derive(Clone, Debug)]
struct NodePlan {
    t: f64,
    eq: Vec<EqItem>,
    n_eq: usize,
    cones: Vec<(usize, f64)>,
    stance: Vec<bool>,
    /// Object contacts `(end effector, affordance, μ)` with their cones.
    obj_cones: Vec<(usize, usize, f64)>,
    /// Active object contacts driving the object.
    loads: Vec<ObjectLoad>,
    ineq: Vec<IneqItem>,
    n_ineq: usize,
    /// Grasp wrench limits `(entry of u, bound)`: `|u_i| ≤ bound`.
    wrench_bounds: Vec<(usize, f64)>,
    /// Wrenches held at zero `(offset in u, dim)`: removed from the QP's inputs.
    zero: Vec<(usize, usize)>,
    /// Input entries the QP carries (all others are fixed at zero).
    active: Vec<usize>,
}

/// Values of the merit pieces at one trajectory.
#[derive(Clone, Debug)]
struct PointEval {
    cost: f64,
    g: f64,
    max_by_kind: [f64; TermKind::ALL.len()],
}

impl PointEval {
    fn max_violation(&self) -> f64 {
        self.max_by_kind.iter().copied().fold(0.0, f64::max)
    }
}

fn kind_index(k: TermKind) -> usize {
    TermKind::ALL
        .iter()
        .position(|x| *x == k)
        .expect("every kind is listed")
}

/// An accepted iterate, as [`SegmentSolver::solve_observed`] shows it.
#[derive(Clone, Copy, Debug)]
pub struct Iterate<'a> {
    /// SQP iteration that produced it (1-based).
    pub iteration: usize,
    /// The iterate.
    pub trajectory: &'a Trajectory,
    /// Its cost.
    pub cost: f64,
    /// Its largest constraint violation (∞-norm over every kind).
    pub max_violation: f64,
}

/// The segment solver for one OCP structure (a mode): build once, solve many times.
pub struct SegmentSolver<'m> {
    model: &'m CentroidalModel,
    structure: OcpStructure,
    settings: SqpSettings,
    n: usize,
    plans: Vec<NodePlan>,
    u_ref: Vec<DVector<f64>>,
    pos_limits: Vec<(f64, f64)>,
    vel_limits: Vec<(f64, f64)>,
    x_bounded: Vec<usize>,
    u_bounded: Vec<usize>,
    /// Workspace limits on the base x, y and the axes that have them (bound rows first).
    base_limits: [(f64, f64); 2],
    base_bounded: Vec<usize>,
    qp: OcpQp,
    ipm: IpmSolver,
    ws: ModelWorkspace,
    shoot: Shooting,
    quad: Quadratic,
    eq_val: DVector<f64>,
    cu_full: DMatrix<f64>,
    tu_full: DMatrix<f64>,
    next_pos: Vec<Vector3<f64>>,
    next_jac: Vec<DMatrix<f64>>,
    ground: f64,
    obj_start: Vec<f64>,
    n_pos_joints: usize,
    collision: Option<CollisionTerms>,
    col_val: Vec<f64>,
    col_jac: DMatrix<f64>,
}

impl<'m> SegmentSolver<'m> {
    /// Build the solver: validate the structure, fix the QP structure, allocate everything.
    pub fn new(
        model: &'m CentroidalModel,
        structure: OcpStructure,
        settings: SqpSettings,
    ) -> Result<Self, OcpError> {
        Self::with_collision(model, structure, settings, None)
    }

    /// [`Self::new`] with collision-avoidance rows `d − margin ≥ 0` at every node after the
    /// first ([`CollisionTerms`]).
    pub fn with_collision(
        model: &'m CentroidalModel,
        structure: OcpStructure,
        settings: SqpSettings,
        collision: Option<CollisionTerms>,
    ) -> Result<Self, OcpError> {
        let n_col = collision.as_ref().map_or(0, |c| c.rows());
        settings.validate()?;
        let lay = model.layout();
        structure.validate(lay)?;
        let n = structure.intervals();
        let (nx, nu) = (lay.nx(), lay.nu());
        check_object_phases(model, &structure)?;
        let mut plans = Vec::with_capacity(n);
        let mut ground = f64::INFINITY;
        for k in 0..n {
            let mut eq = Vec::new();
            let mut row = 0;
            let mut cones = Vec::new();
            let mut in_contact = vec![false; lay.n_ee()];
            let mut zero = Vec::new();
            let mut obj_cones = Vec::new();
            let mut loads = Vec::new();
            let mut ineq: Vec<IneqItem> = Vec::new();
            let mut n_ineq = 0;
            let mut wrench_bounds = Vec::new();
            for (e, in_stance) in in_contact.iter_mut().enumerate() {
                let ph = structure.phase(e, k);
                let first_node = (ph.t0 / structure.dt).round() as usize == k;
                let last_node = (ph.t1 / structure.dt).round() as usize == k + 1;
                let mut push_aff = |kind, aff, rows, swing| {
                    eq.push(EqItem {
                        kind,
                        ee: e,
                        aff,
                        row,
                        rows,
                        swing,
                    });
                    row += rows;
                };
                let mut push_ineq = |kind, aff, rows: Vec<(usize, f64, f64)>| {
                    let m = rows.len();
                    ineq.push(IneqItem {
                        kind,
                        ee: e,
                        aff,
                        row: n_ineq,
                        rows,
                    });
                    n_ineq += m;
                };
                match ph.kind {
                    PhaseKind::Stance { mu, ground_height } => {
                        push_aff(TermKind::StanceVelocity, 0, stance::ROWS, None);
                        cones.push((e, mu));
                        *in_stance = true;
                        ground = ground.min(ground_height);
                    }
                    PhaseKind::Swing {
                        liftoff_height,
                        touchdown_height,
                        start,
                        end,
                    } => {
                        zero.push((lay.wrench(e), 3));
                        let sw = Swing {
                            start,
                            end,
                            liftoff_height,
                            touchdown_height,
                        };
                        // The node before the touchdown lands the foot exactly
                        // (`swing::touchdown`) instead of tracking the profile's velocity. The
                        // phase is clipped to the horizon, so the touchdown is the swing's
                        // `end`: a swing running past the horizon keeps tracking its profile.
                        let lands = (end - structure.time(k + 1)).abs() < 0.5 * structure.dt;
                        let kind = if lands {
                            TermKind::Touchdown
                        } else {
                            TermKind::SwingHeight
                        };
                        push_aff(kind, 0, 1, Some(sw));
                        ground = ground.min(liftoff_height.min(touchdown_height));
                    }
                    PhaseKind::Free => zero.push((lay.wrench(e), lay.contacts[e].dim())),
                    PhaseKind::Release {
                        affordance,
                        clearance,
                    } => {
                        zero.push((lay.wrench(e), lay.contacts[e].dim()));
                        if last_node {
                            let rows = vec![(2, clearance, f64::INFINITY)];
                            push_ineq(TermKind::ReleaseClearance, affordance, rows);
                        }
                    }
                    PhaseKind::Prehensile {
                        affordance,
                        max_force,
                        max_torque,
                        establish,
                    } => {
                        push_aff(TermKind::ContactSticking, affordance, 3, None);
                        push_aff(TermKind::GraspRotation, affordance, 3, None);
                        if establish && first_node {
                            push_aff(TermKind::ContactEstablish, affordance, 3, None);
                            push_aff(TermKind::GraspOrientation, affordance, 3, None);
                        }
                        let o = lay.wrench(e);
                        for i in 0..6 {
                            wrench_bounds.push((o + i, if i < 3 { max_force } else { max_torque }));
                        }
                        loads.push(ObjectLoad { ee: e, affordance });
                    }
                    PhaseKind::Nonprehensile {
                        affordance,
                        mu,
                        establish,
                    } => {
                        if lay.contacts[e].dim() == 6 {
                            zero.push((lay.wrench(e) + 3, 3));
                        }
                        let surface = surface_extents(model, affordance);
                        push_aff(TermKind::ContactSticking, affordance, 3, None);
                        if establish && first_node {
                            let rows = if surface.is_some() { 1 } else { 3 };
                            push_aff(TermKind::ContactEstablish, affordance, rows, None);
                        }
                        if let Some([a, b]) = surface {
                            let rows = vec![(0, -a, a), (1, -b, b)];
                            push_ineq(TermKind::SurfaceBounds, affordance, rows);
                        }
                        obj_cones.push((e, affordance, mu));
                        loads.push(ObjectLoad { ee: e, affordance });
                    }
                }
                // A zero-force phase ends by landing on the ground or arriving on an object.
                if matches!(ph.kind, PhaseKind::Free | PhaseKind::Release { .. }) {
                    if let Some(sw) = landing(&structure, e, k, last_node) {
                        push_aff(TermKind::Touchdown, 0, 1, Some(sw));
                    }
                    if let Some(aff) = arrival(&structure, e, k, last_node) {
                        push_aff(TermKind::ContactArrival, aff, 3, None);
                    }
                }
            }
            let active = (0..nu)
                .filter(|&i| !zero.iter().any(|&(o, d)| i >= o && i < o + d))
                .collect();
            plans.push(NodePlan {
                t: structure.time(k),
                eq,
                n_eq: row,
                cones,
                stance: in_contact,
                obj_cones,
                loads,
                ineq,
                n_ineq,
                wrench_bounds,
                zero,
                active,
            });
        }
        if !ground.is_finite() {
            ground = 0.0;
        }
        let u_ref = vec![DVector::zeros(nu); n];
        let robot = model.robot();
        let (pos_limits, vel_limits) = if structure.joint_limits {
            (
                joint_limits::position_limits(robot),
                joint_limits::velocity_limits(robot),
            )
        } else {
            let free = vec![(f64::NEG_INFINITY, f64::INFINITY); lay.nj];
            (free.clone(), free)
        };
        let n_pos_joints = pos_limits.len();
        let mut pos_limits = pos_limits;
        pos_limits.extend(object_range(model));
        let x_bounded: Vec<usize> = (0..pos_limits.len())
            .filter(|&j| pos_limits[j].0.is_finite() || pos_limits[j].1.is_finite())
            .collect();
        let u_bounded: Vec<usize> = (0..lay.nj)
            .filter(|&j| vel_limits[j].0.is_finite() || vel_limits[j].1.is_finite())
            .collect();
        let base_limits = workspace::base_limits(&structure.workspace);
        let base_bounded = workspace::bounded_axes(&base_limits);
        // State indices with box bounds: the base position axes, then joints and objects.
        let x_rows: Vec<usize> = base_bounded
            .iter()
            .map(|a| Layout::BASE_POS + a)
            .chain(x_bounded.iter().map(|j| Layout::JOINTS + j))
            .collect();
        let mut dims = Vec::with_capacity(n + 1);
        for (k, p) in plans.iter().enumerate() {
            let pos = |i: usize| {
                p.active
                    .iter()
                    .position(|&a| a == i)
                    .expect("joint velocities and grasp wrenches are active")
            };
            dims.push(StageDims {
                nx,
                nu: p.active.len(),
                n_eq: p.n_eq,
                n_ineq: p.n_ineq + if k > 0 { n_col } else { 0 },
                x_bounded: if k == 0 { Vec::new() } else { x_rows.clone() },
                u_bounded: u_bounded
                    .iter()
                    .map(|j| pos(lay.joint_velocities() + j))
                    .chain(p.wrench_bounds.iter().map(|&(i, _)| pos(i)))
                    .collect(),
                cones: vec![friction_cone::DIM; p.cones.len() + p.obj_cones.len()],
            });
        }
        dims.push(StageDims {
            nx,
            nu: 0,
            n_eq: 0,
            n_ineq: n_col,
            x_bounded: x_rows,
            u_bounded: Vec::new(),
            cones: Vec::new(),
        });
        let qp =
            OcpQp::new(&dims).map_err(|e| OcpError::Structure(format!("QP structure: {e}")))?;
        let ipm = IpmSolver::new(&qp, settings.qp.clone())
            .map_err(|e| OcpError::Structure(format!("QP solver: {e}")))?;
        let max_eq = plans.iter().map(|p| p.n_eq).max().unwrap_or(0);
        Ok(SegmentSolver {
            model,
            structure,
            settings,
            n,
            plans,
            u_ref,
            pos_limits,
            vel_limits,
            x_bounded,
            u_bounded,
            base_limits,
            base_bounded,
            qp,
            ipm,
            ws: model.workspace(),
            shoot: Shooting::new(model),
            quad: Quadratic::new(nx, nu),
            eq_val: DVector::zeros(max_eq.max(6)),
            cu_full: DMatrix::zeros(max_eq, nu),
            tu_full: DMatrix::zeros(friction_cone::DIM, nu),
            next_pos: vec![Vector3::zeros(); lay.n_ee()],
            next_jac: vec![DMatrix::zeros(3, nx); lay.n_ee()],
            ground,
            obj_start: vec![0.0; lay.no],
            n_pos_joints,
            collision,
            col_val: vec![0.0; n_col],
            col_jac: DMatrix::zeros(n_col, nx),
        })
    }

    /// The structure this solver was built for.
    pub fn structure(&self) -> &OcpStructure {
        &self.structure
    }

    /// Change the target reference `r̃` (values only; the structure is unchanged).
    pub fn set_target(&mut self, target: Se2) {
        self.structure.target = target;
    }

    /// Number of intervals `N`.
    pub fn intervals(&self) -> usize {
        self.n
    }

    /// Set the force reference of every node from the CoM and foot positions at `x_init`.
    fn update_force_reference(&mut self, x_init: &DVector<f64>) {
        let model = self.model;
        let com = model.com(&mut self.ws, x_init.as_slice());
        model.end_effector_positions(&mut self.ws, x_init.as_slice(), &mut self.next_pos, None);
        for (k, p) in self.plans.iter().enumerate() {
            let lay = model.layout();
            force_reference::write(
                lay,
                model.mass(),
                GRAVITY,
                &p.stance,
                &com,
                &self.next_pos,
                self.u_ref[k].as_mut_slice(),
            );
        }
    }

    /// The default initial guess: every state at `x_init`, inputs at the weight-compensating
    /// reference, except that limbs establishing an object contact reach for it over their
    /// approach phase ([`guess`](super::guess), when [`SqpSettings::reach_guess`] is on).
    pub fn default_guess(&mut self, x_init: &DVector<f64>) -> Trajectory {
        self.update_force_reference(x_init);
        let mut traj = Trajectory {
            t: (0..=self.n).map(|k| self.structure.time(k)).collect(),
            x: vec![x_init.clone(); self.n + 1],
            u: self.u_ref.clone(),
        };
        if self.settings.reach_guess {
            let limits = &self.pos_limits[..self.n_pos_joints];
            guess::reach_for_contacts(self.model, &mut self.ws, &self.structure, limits, &mut traj);
        }
        traj
    }

    fn start_pose(x_init: &DVector<f64>) -> Se2 {
        Se2 {
            x: x_init[Layout::BASE_POS],
            y: x_init[Layout::BASE_POS + 1],
            yaw: x_init[Layout::BASE_EULER],
        }
    }

    /// Stage cost (into `self.quad`) at node `k < N`, or the terminal cost at `k = N`.
    fn cost(
        &mut self,
        start: &Se2,
        k: usize,
        x: &DVector<f64>,
        u: Option<&DVector<f64>>,
        derivatives: bool,
    ) {
        let s = &self.structure;
        let w = &s.weights;
        let dt = s.dt;
        let target_z = self.ground + s.nominal_height;
        self.quad.clear(derivatives);
        let h_ref = [
            (s.target.x - start.x) / s.horizon,
            (s.target.y - start.y) / s.horizon,
            0.0,
            0.0,
            0.0,
            0.0,
        ];
        posture::add(
            x.as_slice(),
            w,
            &s.nominal_joints,
            target_z,
            &h_ref,
            dt,
            &mut self.quad,
        );
        if k < self.n {
            let r = base_tracking::interpolate(start, &s.target, k as f64 / self.n as f64);
            base_tracking::add(
                x.as_slice(),
                &r,
                dt * w.base_xy,
                dt * w.base_yaw,
                &mut self.quad,
            );
            if s.object_target.len() == self.obj_start.len() {
                object_tracking::add_stage(
                    self.model.layout(),
                    x.as_slice(),
                    &self.obj_start,
                    &s.object_target,
                    k as f64 / self.n as f64,
                    s.horizon,
                    (dt * w.object, dt * w.object_velocity),
                    &mut self.quad,
                );
            }
            if let Some(u) = u {
                let lay = self.model.layout();
                let wu = (w.force, w.torque, w.joint_velocity);
                input_penalty::add(
                    lay,
                    u.as_slice(),
                    self.u_ref[k].as_slice(),
                    wu,
                    dt,
                    &mut self.quad,
                );
            }
        } else {
            base_tracking::add(
                x.as_slice(),
                &s.target,
                w.terminal_xy,
                w.terminal_yaw,
                &mut self.quad,
            );
            if s.object_target.len() == self.obj_start.len() {
                object_tracking::add_terminal(
                    self.model.layout(),
                    x.as_slice(),
                    &s.object_target,
                    w.terminal_object,
                    &mut self.quad,
                );
            }
            // At rest when the segment ends the plan (`terminal_at_rest`), else moving on at
            // the segment's mean velocity.
            let h_end = if s.terminal_at_rest { [0.0; 6] } else { h_ref };
            for (i, h) in h_end.iter().enumerate() {
                self.quad.add_x(
                    Layout::H_LIN + i,
                    w.terminal_momentum,
                    x[Layout::H_LIN + i] - h,
                );
            }
        }
    }

    /// Solve from `x_init`, warm-started from `guess` (the parent's trajectory) or from
    /// [`Self::default_guess`].
    pub fn solve(
        &mut self,
        x_init: &DVector<f64>,
        guess: Option<&Trajectory>,
    ) -> Result<SegmentResult, OcpError> {
        self.solve_observed(x_init, guess, &mut |_| true)
    }

    /// [`Self::solve`], showing every accepted iterate to `observe`; when it returns false the
    /// solve stops there with [`SqpStatus::IterationLimit`] (an anytime caller, such as
    /// long-horizon polishing, bounds its cost and keeps the best iterate it saw).
    pub fn solve_observed(
        &mut self,
        x_init: &DVector<f64>,
        guess: Option<&Trajectory>,
        observe: &mut dyn FnMut(&Iterate<'_>) -> bool,
    ) -> Result<SegmentResult, OcpError> {
        let t_start = Instant::now();
        let lay = self.model.layout().clone();
        let (nx, nu, n) = (lay.nx(), lay.nu(), self.n);
        if x_init.len() != nx {
            return Err(OcpError::Dimension {
                what: "initial state",
                expected: nx,
                found: x_init.len(),
            });
        }
        if x_init.iter().any(|v| !v.is_finite()) {
            return Err(OcpError::Numerical(
                "the initial state is not finite".into(),
            ));
        }
        self.update_force_reference(x_init);
        let oq = lay.object_q();
        self.obj_start = x_init.as_slice()[oq..oq + lay.no].to_vec();
        let mut traj = match guess {
            Some(g) => {
                if g.x.len() != n + 1 || g.u.len() != n {
                    return Err(OcpError::Dimension {
                        what: "warm-start nodes",
                        expected: n + 1,
                        found: g.x.len(),
                    });
                }
                if g.x.iter().any(|x| x.len() != nx) || g.u.iter().any(|u| u.len() != nu) {
                    return Err(OcpError::Structure(
                        "warm-start states or inputs have the wrong length".into(),
                    ));
                }
                let mut t = g.clone();
                t.t = (0..=n).map(|k| self.structure.time(k)).collect();
                t
            }
            None => self.default_guess(x_init),
        };
        traj.x[0].copy_from(x_init);
        // Wrenches the mode holds at zero are not QP variables: project the guess onto them.
        for (k, u) in traj.u.iter_mut().enumerate() {
            for &(o, d) in &self.plans[k].zero {
                u.rows_mut(o, d).fill(0.0);
            }
        }
        let start = Self::start_pose(x_init);
        let mut time = TimeSplit::default();
        let mut iterations = 0;
        let mut qp_iterations = 0;
        let mut message = None;
        let mut history = Vec::new();

        let tl = Instant::now();
        let mut current = match self.evaluate_point(&start, &traj) {
            Ok(p) => p,
            Err(e) => {
                return Err(OcpError::Numerical(format!(
                    "the initial guess cannot be evaluated: {e}"
                )));
            }
        };
        time.line_search += tl.elapsed();
        let mut status = SqpStatus::IterationLimit;
        let mut trial = traj.clone();
        // Once the cost has settled (or the violation stalled, or no step was accepted) but the
        // point is not yet feasible, projection steps (the same QP without the cost gradient:
        // the smallest step in the Hessian's metric onto the linearised constraints) restore
        // feasibility at Newton's rate; when they stall the mode is locally infeasible
        // ([`Progress`]).
        let mut progress = if self.settings.restore_first {
            Progress::restoring_from(current.g)
        } else {
            Progress::new(current.g)
        };
        // The filter's memory: `(cost, violation)` pairs of earlier iterates that a trial point
        // must improve on. Testing against the current point alone lets the iterates cycle
        // (lower cost, then lower violation, then back to the first point, seen on the door's
        // establish-contact modes); every iterate left by a filter-accepted step (not an
        // Armijo step of the nearly feasible case) is remembered, so no later iterate may
        // return to it (Fletcher and Leyffer 2002).
        let mut filter: Vec<(f64, f64)> = Vec::new();
        while iterations < self.settings.max_iter {
            iterations += 1;
            let tm = Instant::now();
            if let Err(e) = self.linearise(&start, &traj) {
                time.model += tm.elapsed();
                status = SqpStatus::NumericalFailure;
                message = Some(e.to_string());
                break;
            }
            if progress.restoring() {
                for st in &mut self.qp.stages {
                    st.qv.fill(0.0);
                    st.rv.fill(0.0);
                }
            }
            time.model += tm.elapsed();
            let tq = Instant::now();
            let qp_set = &self.settings.qp;
            // A loose QP's step may end the solve only by feasibility (a restoration), never
            // by a settled cost: one more step with the strict QP decides optimality.
            let loose = current.max_violation() > self.settings.tol_feasibility;
            if loose {
                let t = self.settings.qp_tol_infeasible.max(qp_set.tol_feas);
                self.ipm
                    .set_tolerances(t, t.max(qp_set.tol_gap_abs), t.max(qp_set.tol_gap_rel));
            } else {
                self.ipm
                    .set_tolerances(qp_set.tol_feas, qp_set.tol_gap_abs, qp_set.tol_gap_rel);
            }
            let solved = self.ipm.solve(&self.qp).cloned();
            // The structured IPM has no homogeneous embedding: on a QP without a feasible point
            // it can break down instead of finding a Farkas certificate (seen on an affordance
            // out of reach). Clarabel, the reference solver, settles such a QP either way.
            let solved = match solved {
                Ok(s) if s.status == QpStatus::NumericalError => {
                    clarabel_ref::solve(&self.qp, &reference_settings(&self.settings.qp))
                }
                other => other,
            };
            time.qp += tq.elapsed();
            let sol = match &solved {
                Ok(s) => s,
                Err(e) => {
                    status = SqpStatus::NumericalFailure;
                    message = Some(format!("QP rejected: {e}"));
                    break;
                }
            };
            qp_iterations += sol.info.iterations;
            let qp_its = sol.info.iterations;
            let qp_status = sol.status;
            match sol.status {
                QpStatus::Solved | QpStatus::AlmostSolved | QpStatus::MaxIterations => {}
                QpStatus::PrimalInfeasible => {
                    status = SqpStatus::Infeasible;
                    message = Some(format!("QP of iteration {iterations} is primal infeasible"));
                    break;
                }
                other => {
                    status = SqpStatus::NumericalFailure;
                    message = Some(format!("QP of iteration {iterations} ended with {other:?}"));
                    break;
                }
            }
            let finite = sol
                .x
                .iter()
                .chain(&sol.u)
                .all(|v| v.iter().all(|a| a.is_finite()));
            if !finite {
                status = SqpStatus::NumericalFailure;
                message = Some(format!(
                    "QP of iteration {iterations} returned non-finite values"
                ));
                break;
            }
            let qp_solved = matches!(sol.status, QpStatus::Solved | QpStatus::AlmostSolved);
            if progress.qp(qp_solved) == Next::Infeasible {
                status = SqpStatus::Infeasible;
                message = Some(format!(
                    "locally infeasible: the QPs of the first {iterations} iterations stopped unsolved (nearly infeasible linearisations)"
                ));
                break;
            }
            let dx: Vec<DVector<f64>> = sol.x.clone();
            let mut du: Vec<DVector<f64>> = vec![DVector::zeros(nu); n];
            for (k, d) in du.iter_mut().enumerate() {
                for (i, &a) in self.plans[k].active.iter().enumerate() {
                    d[a] = sol.u[k][i];
                }
            }
            // Directional derivative of the cost and the step size.
            let mut dcost = 0.0;
            let mut step = 0.0_f64;
            for k in 0..=n {
                dcost += self.qp.stages[k].qv.dot(&dx[k]);
                step = step.max(dx[k].amax());
                if k < n {
                    dcost += self.qp.stages[k].rv.dot(&sol.u[k]);
                    step = step.max(du[k].amax());
                }
            }
            let tl = Instant::now();
            let mut alpha = 1.0;
            let mut accepted = None;
            let mut f_type = false;
            while alpha >= self.settings.alpha_min {
                for k in 0..=n {
                    trial.x[k].copy_from(&traj.x[k]);
                    trial.x[k].axpy(alpha, &dx[k], 1.0);
                    if k < n {
                        trial.u[k].copy_from(&traj.u[k]);
                        trial.u[k].axpy(alpha, &du[k], 1.0);
                    }
                }
                trial.x[0].copy_from(x_init);
                if let Ok(p) = self.evaluate_point(&start, &trial)
                    && let Some(f) = self.filter_accepts(&current, &p, alpha, dcost, &filter)
                {
                    accepted = Some(p);
                    f_type = f;
                    break;
                }
                alpha *= 0.5;
            }
            time.line_search += tl.elapsed();
            history.push(IterationLog {
                alpha: if accepted.is_some() { alpha } else { 0.0 },
                cost: accepted.as_ref().map_or(current.cost, |p| p.cost),
                violation: accepted.as_ref().map_or(current.g, |p| p.g),
                step,
                qp_iterations: qp_its,
            });
            let Some(next) = accepted else {
                let small = step <= self.settings.tol_step * (1.0 + z_norm(&traj));
                let feasible = current.max_violation() <= self.settings.tol_feasibility;
                if feasible && small {
                    status = SqpStatus::Converged;
                    break;
                }
                if feasible {
                    status = SqpStatus::LineSearchFailed;
                    message = Some(format!(
                        "no step ≥ {} accepted at iteration {iterations}",
                        self.settings.alpha_min
                    ));
                    break;
                }
                // A QP that ran out of iterations gives no evidence about the constraints.
                let trusted = matches!(qp_status, QpStatus::Solved | QpStatus::AlmostSolved);
                if progress.rejected(current.g) == Next::Infeasible {
                    if trusted {
                        status = SqpStatus::Infeasible;
                        message = Some(format!(
                            "locally infeasible: no projection step onto the constraints was accepted at iteration {iterations} (violation {:.2e})",
                            current.g
                        ));
                    } else {
                        status = SqpStatus::LineSearchFailed;
                        message = Some(format!(
                            "no projection step ≥ {} accepted at iteration {iterations} after an inexact QP",
                            self.settings.alpha_min
                        ));
                    }
                    break;
                }
                continue;
            };
            if !f_type {
                filter.push((current.cost, current.g));
            }
            std::mem::swap(&mut traj, &mut trial);
            let dj = (next.cost - current.cost).abs();
            let prev_cost = current.cost;
            current = next;
            let feasible = current.max_violation() <= self.settings.tol_feasibility;
            let small_step = alpha * step <= self.settings.tol_step * (1.0 + z_norm(&traj));
            let small_dj = alpha == 1.0 && dj <= self.settings.tol_cost * (1.0 + prev_cost.abs());
            let settled = alpha == 1.0 && dj <= self.settings.tol_settle * (1.0 + prev_cost.abs());
            if feasible && (small_step || small_dj) && !loose {
                status = SqpStatus::Converged;
                break;
            }
            if feasible && progress.restoring() {
                status = SqpStatus::Converged;
                break;
            }
            if feasible {
                progress.feasible();
            }
            let seen = Iterate {
                iteration: iterations,
                trajectory: &traj,
                cost: current.cost,
                max_violation: current.max_violation(),
            };
            if !observe(&seen) {
                message = Some(format!(
                    "stopped by the caller after iteration {iterations}"
                ));
                break;
            }
            if !feasible
                && progress.accepted(
                    current.g,
                    alpha,
                    settled,
                    current.g < self.settings.g_max,
                    matches!(qp_status, QpStatus::Solved | QpStatus::AlmostSolved),
                    prev_cost - current.cost > COST_PROGRESS * prev_cost.abs(),
                ) == Next::Infeasible
            {
                status = SqpStatus::Infeasible;
                message = Some(format!(
                    "locally infeasible: the restoration stalled (projection steps without progress, or their QPs unsolved) at violation {:.2e} (iteration {iterations})",
                    current.g
                ));
                break;
            }
        }
        time.total = t_start.elapsed();
        if status == SqpStatus::IterationLimit && message.is_none() {
            message = Some(format!(
                "{} SQP iterations without convergence",
                self.settings.max_iter
            ));
        }
        let violation = TermKind::ALL
            .iter()
            .map(|k| (*k, current.max_by_kind[kind_index(*k)]))
            .collect();
        Ok(SegmentResult {
            status,
            trajectory: traj,
            cost: current.cost,
            merit: current.cost + self.settings.merit_penalty * current.g,
            violation_norm: current.g,
            violation,
            iterations,
            qp_iterations,
            time,
            history,
            message,
        })
    }

    /// OCS2's filter acceptance test (formulation.md §4) against the current point, and the
    /// same sufficient-decrease test against every remembered pair of `filter`. `None`
    /// rejects the trial point; `Some(true)` accepts it by the Armijo condition of the
    /// nearly feasible case (an f-type step, which does not enter the filter), `Some(false)`
    /// by the filter.
    fn filter_accepts(
        &self,
        cur: &PointEval,
        new: &PointEval,
        alpha: f64,
        dcost: f64,
        filter: &[(f64, f64)],
    ) -> Option<bool> {
        let s = &self.settings;
        if !(new.cost.is_finite() && new.g.is_finite()) {
            return None;
        }
        let dominated =
            |c: f64, g: f64| !(new.cost < c - s.gamma * g || new.g < (1.0 - s.gamma) * g);
        if filter.iter().any(|&(c, g)| dominated(c, g)) {
            return None;
        }
        let accepted = if new.g > s.g_max {
            new.g < (1.0 - s.gamma) * cur.g
        } else if new.g < s.g_min && cur.g < s.g_min && dcost < 0.0 {
            return (new.cost < cur.cost + s.armijo * alpha * dcost).then_some(true);
        } else {
            !dominated(cur.cost, cur.g)
        };
        accepted.then_some(false)
    }

    /// Fill the QP with the linearisation at `traj`.
    fn linearise(&mut self, start: &Se2, traj: &Trajectory) -> Result<(), OcpError> {
        let model = self.model;
        let lay = model.layout().clone();
        let n = self.n;
        let dt = self.structure.dt;
        let reg = self.settings.hessian_reg;
        self.qp.x0.fill(0.0);
        for k in 0..n {
            let (x, u) = (&traj.x[k], &traj.u[k]);
            self.shoot.step_with(
                model,
                &mut self.ws,
                self.structure.scheme,
                x,
                u,
                &self.plans[k].loads,
                dt,
                Derivatives::First,
            )?;
            let xn = self.shoot.x_next.as_slice();
            model.end_effector_positions(
                &mut self.ws,
                xn,
                &mut self.next_pos,
                Some(&mut self.next_jac),
            );
            self.cost(start, k, x, Some(u), true);
            let plan = &self.plans[k];
            let act = &plan.active;
            let st = &mut self.qp.stages[k];
            st.q.copy_from(&self.quad.q);
            st.qv.copy_from(&self.quad.qv);
            for (i, &a) in act.iter().enumerate() {
                st.rv[i] = self.quad.rv[a];
                for (j, &b) in act.iter().enumerate() {
                    st.r[(i, j)] = self.quad.r[(a, b)];
                }
            }
            for i in 0..st.q.nrows() {
                st.q[(i, i)] += reg;
            }
            for i in 0..st.r.nrows() {
                st.r[(i, i)] += reg;
            }
            let dynamics = st
                .dynamics
                .as_mut()
                .expect("non-terminal stage has dynamics");
            dynamics.a.copy_from(&self.shoot.a);
            for (i, &a) in act.iter().enumerate() {
                dynamics.b.set_column(i, &self.shoot.b.column(a));
            }
            dynamics.c.copy_from(&self.shoot.x_next);
            dynamics.c -= &traj.x[k + 1];
            let ev = &self.shoot.stages[0];
            for item in &plan.eq {
                let (r, m) = (item.row, item.rows);
                let value = &mut self.eq_val.as_mut_slice()[r..r + m];
                let jx = st.eq.cx.rows_mut(r, m);
                let ju = self.cu_full.rows_mut(r, m);
                match item.kind {
                    TermKind::StanceVelocity => {
                        let e = item.ee;
                        let d = stance::Displacement {
                            p: &ev.ee_pos[e],
                            p_next: &self.next_pos[e],
                            jac: &ev.ee_pos_x[e],
                            jac_next: &self.next_jac[e],
                            a: &self.shoot.a,
                            b: &self.shoot.b,
                            dt,
                        };
                        stance::evaluate(&d, value, Some((jx, ju)));
                    }
                    TermKind::SwingHeight => {
                        let sw = item.swing.as_ref().expect("swing rows carry their swing");
                        let (prof, gain) = (&self.structure.swing, self.structure.swing_gain);
                        swing::swing_height(
                            ev,
                            item.ee,
                            plan.t,
                            sw,
                            prof,
                            gain,
                            value,
                            Some((jx, ju)),
                        );
                    }
                    TermKind::Touchdown => {
                        let sw = item
                            .swing
                            .as_ref()
                            .expect("touchdown rows carry their swing");
                        swing::touchdown(
                            self.next_pos[item.ee][2],
                            sw.touchdown_height,
                            &self.next_jac[item.ee],
                            &self.shoot.a,
                            &self.shoot.b,
                            value,
                            Some((jx, ju)),
                        );
                    }
                    TermKind::ContactSticking | TermKind::ContactArrival => {
                        let e = item.ee;
                        let (r0, j0) =
                            rel_at(model, x, item.aff, &ev.ee_pos[e], Some(&ev.ee_pos_x[e]));
                        let (r1, j1) = rel_at(
                            model,
                            &self.shoot.x_next,
                            item.aff,
                            &self.next_pos[e],
                            Some(&self.next_jac[e]),
                        );
                        let d = stance::Displacement {
                            p: &r0,
                            p_next: &r1,
                            jac: &j0,
                            jac_next: &j1,
                            a: &self.shoot.a,
                            b: &self.shoot.b,
                            dt,
                        };
                        stance::evaluate(&d, value, Some((jx, ju)));
                    }
                    TermKind::GraspRotation => {
                        let e = item.ee;
                        let obj = model.object().expect("validated: grasps need an object");
                        let (r0, w0) = grasp::relative_rotation(
                            &lay,
                            obj,
                            x.as_slice(),
                            item.aff,
                            &ev.ee_rot[e],
                            &ev.ee_rot_x[e],
                        );
                        let frame = [model.end_effectors()[e].frame];
                        let mut pose = [nalgebra::Isometry3::identity()];
                        let mut j6 = [DMatrix::zeros(6, lay.nx())];
                        let xn = self.shoot.x_next.as_slice();
                        model.frame_poses(&mut self.ws, xn, &frame, &mut pose, Some(&mut j6));
                        let re1 = *pose[0].rotation.to_rotation_matrix().matrix();
                        let rot1 = j6[0].rows(3, 3).into_owned();
                        let (r1, w1) =
                            grasp::relative_rotation(&lay, obj, xn, item.aff, &re1, &rot1);
                        let w1x = &w1 * &self.shoot.a;
                        let w1u = &w1 * &self.shoot.b;
                        grasp::rotation_holding(
                            &r0,
                            &w0,
                            &r1,
                            &w1x,
                            &w1u,
                            dt,
                            value,
                            Some((jx, ju)),
                        );
                    }
                    TermKind::GraspOrientation => {
                        let e = item.ee;
                        let obj = model.object().expect("validated: grasps need an object");
                        let mut j = DMatrix::zeros(3, lay.nx());
                        let err = grasp::orientation_error(
                            &lay,
                            obj,
                            x.as_slice(),
                            item.aff,
                            &ev.ee_rot[e],
                            &ev.ee_rot_x[e],
                            Some(&mut j),
                        );
                        let (mut jx, mut ju) = (jx, ju);
                        ju.fill(0.0);
                        jx.copy_from(&j);
                        value.copy_from_slice(err.as_slice());
                    }
                    TermKind::ContactEstablish => {
                        let e = item.ee;
                        let (r0, j0) =
                            rel_at(model, x, item.aff, &ev.ee_pos[e], Some(&ev.ee_pos_x[e]));
                        let (mut jx, mut ju) = (jx, ju);
                        ju.fill(0.0);
                        let c0 = 3 - m;
                        value.copy_from_slice(&r0.as_slice()[c0..]);
                        jx.copy_from(&j0.rows(c0, m));
                    }
                    _ => unreachable!("only equality kinds are planned as QP rows"),
                }
                for (i, v) in value.iter().enumerate() {
                    st.eq.rhs[r + i] = -v;
                }
            }
            for (i, &a) in act.iter().enumerate() {
                for r in 0..plan.n_eq {
                    st.eq.cu[(r, i)] = self.cu_full[(r, a)];
                }
            }
            for (c, (e, mu)) in plan.cones.iter().enumerate() {
                let cone = &mut st.cones[c];
                cone.tx.fill(0.0);
                friction_cone::evaluate(
                    u.as_slice(),
                    lay.wrench(*e),
                    *mu,
                    &mut self.tu_full,
                    &mut cone.t,
                );
                for (i, &a) in act.iter().enumerate() {
                    cone.tu.set_column(i, &self.tu_full.column(a));
                }
            }
            for (c, &(e, aff, mu)) in plan.obj_cones.iter().enumerate() {
                let cone = &mut st.cones[plan.cones.len() + c];
                let frame = affordance_frame(model, x, aff);
                object_contact::cone(
                    &lay,
                    &frame,
                    u.as_slice(),
                    lay.wrench(e),
                    mu,
                    &mut cone.tx,
                    &mut self.tu_full,
                    &mut cone.t,
                );
                for (i, &a) in act.iter().enumerate() {
                    cone.tu.set_column(i, &self.tu_full.column(a));
                }
            }
            for it in &plan.ineq {
                let (r0, j0) = rel_at(
                    model,
                    x,
                    it.aff,
                    &ev.ee_pos[it.ee],
                    Some(&ev.ee_pos_x[it.ee]),
                );
                for (i, &(c, lo, hi)) in it.rows.iter().enumerate() {
                    let row = it.row + i;
                    st.ineq.gx.row_mut(row).copy_from(&j0.row(c));
                    st.ineq.gu.row_mut(row).fill(0.0);
                    st.ineq.lb[row] = lo - r0[c];
                    st.ineq.ub[row] = hi - r0[c];
                }
            }
            self.bounds(k, x, Some(u));
            if k > 0 {
                let n0 = self.plans[k].n_ineq;
                self.collision_rows(k, n0, x)?;
            }
        }
        self.collision_rows(n, 0, &traj.x[n])?;
        self.cost(start, n, &traj.x[n], None, true);
        let st = &mut self.qp.stages[n];
        st.q.copy_from(&self.quad.q);
        st.qv.copy_from(&self.quad.qv);
        for i in 0..st.q.nrows() {
            st.q[(i, i)] += reg;
        }
        self.bounds(n, &traj.x[n], None);
        Ok(())
    }

    fn bounds(&mut self, k: usize, x: &DVector<f64>, u: Option<&DVector<f64>>) {
        let lay = self.model.layout();
        let st = &mut self.qp.stages[k];
        if k > 0 {
            let nb = self.base_bounded.len();
            for (i, &a) in self.base_bounded.iter().enumerate() {
                let (lo, hi) = self.base_limits[a];
                let v = x[Layout::BASE_POS + a];
                st.x_bounds.lb[i] = lo - v;
                st.x_bounds.ub[i] = hi - v;
            }
            for (i, &j) in self.x_bounded.iter().enumerate() {
                let (lo, hi) = self.pos_limits[j];
                let v = x[Layout::JOINTS + j];
                st.x_bounds.lb[nb + i] = lo - v;
                st.x_bounds.ub[nb + i] = hi - v;
            }
        }
        if let Some(u) = u {
            for (i, &j) in self.u_bounded.iter().enumerate() {
                let (lo, hi) = self.vel_limits[j];
                let v = u[lay.joint_velocities() + j];
                st.u_bounds.lb[i] = lo - v;
                st.u_bounds.ub[i] = hi - v;
            }
            let n0 = self.u_bounded.len();
            for (i, &(a, lim)) in self.plans[k].wrench_bounds.iter().enumerate() {
                st.u_bounds.lb[n0 + i] = -lim - u[a];
                st.u_bounds.ub[n0 + i] = lim - u[a];
            }
        }
    }

    /// Cost and violation of a trajectory (no derivatives): the line search's measure, and
    /// the violation report.
    fn evaluate_point(&mut self, start: &Se2, traj: &Trajectory) -> Result<PointEval, OcpError> {
        let model = self.model;
        let lay = model.layout().clone();
        let n = self.n;
        let dt = self.structure.dt;
        let mut cost = 0.0;
        let mut g2 = 0.0;
        let mut max = [0.0_f64; TermKind::ALL.len()];
        let note = |kind: TermKind, v: f64, max: &mut [f64; TermKind::ALL.len()]| {
            let i = kind_index(kind);
            max[i] = max[i].max(v.abs());
        };
        for k in 0..n {
            let (x, u) = (&traj.x[k], &traj.u[k]);
            self.shoot.step_with(
                model,
                &mut self.ws,
                self.structure.scheme,
                x,
                u,
                &self.plans[k].loads,
                dt,
                Derivatives::None,
            )?;
            model.end_effector_positions(
                &mut self.ws,
                self.shoot.x_next.as_slice(),
                &mut self.next_pos,
                None,
            );
            self.cost(start, k, x, Some(u), false);
            cost += self.quad.value;
            for i in 0..lay.nx() {
                let d = self.shoot.x_next[i] - traj.x[k + 1][i];
                g2 += dt * d * d;
                note(TermKind::Dynamics, d, &mut max);
            }
            let ev = &self.shoot.stages[0];
            let plan = &self.plans[k];
            for item in &plan.eq {
                let (r, m) = (item.row, item.rows);
                let value = &mut self.eq_val.as_mut_slice()[r..r + m];
                match item.kind {
                    TermKind::StanceVelocity => {
                        stance::value(&ev.ee_pos[item.ee], &self.next_pos[item.ee], dt, value)
                    }
                    TermKind::SwingHeight => {
                        let sw = item.swing.as_ref().expect("swing rows carry their swing");
                        let (prof, gain) = (&self.structure.swing, self.structure.swing_gain);
                        swing::swing_height(ev, item.ee, plan.t, sw, prof, gain, value, None);
                    }
                    TermKind::Touchdown => {
                        let sw = item
                            .swing
                            .as_ref()
                            .expect("touchdown rows carry their swing");
                        value[0] = self.next_pos[item.ee][2] - sw.touchdown_height;
                    }
                    TermKind::ContactSticking | TermKind::ContactArrival => {
                        let e = item.ee;
                        let (r0, _) = rel_at(model, x, item.aff, &ev.ee_pos[e], None);
                        let (r1, _) =
                            rel_at(model, &self.shoot.x_next, item.aff, &self.next_pos[e], None);
                        stance::value(&r0, &r1, dt, value);
                    }
                    TermKind::ContactEstablish => {
                        let (r0, _) = rel_at(model, x, item.aff, &ev.ee_pos[item.ee], None);
                        value.copy_from_slice(&r0.as_slice()[3 - m..]);
                    }
                    TermKind::GraspRotation => {
                        let e = item.ee;
                        let obj = model.object().expect("validated: grasps need an object");
                        let empty = DMatrix::zeros(0, 0);
                        let xs = x.as_slice();
                        let (r0, _) = grasp::relative_rotation(
                            &lay,
                            obj,
                            xs,
                            item.aff,
                            &ev.ee_rot[e],
                            &empty,
                        );
                        let frame = [model.end_effectors()[e].frame];
                        let mut pose = [nalgebra::Isometry3::identity()];
                        let xn = self.shoot.x_next.as_slice();
                        model.frame_poses(&mut self.ws, xn, &frame, &mut pose, None);
                        let re1 = *pose[0].rotation.to_rotation_matrix().matrix();
                        let (r1, _) =
                            grasp::relative_rotation(&lay, obj, xn, item.aff, &re1, &empty);
                        grasp::rotation_holding(&r0, &empty, &r1, &empty, &empty, dt, value, None);
                    }
                    TermKind::GraspOrientation => {
                        let obj = model.object().expect("validated: grasps need an object");
                        let empty = DMatrix::zeros(0, 0);
                        let err = grasp::orientation_error(
                            &lay,
                            obj,
                            x.as_slice(),
                            item.aff,
                            &ev.ee_rot[item.ee],
                            &empty,
                            None,
                        );
                        value.copy_from_slice(err.as_slice());
                    }
                    _ => unreachable!("only equality kinds are planned as rows"),
                }
                for v in value.iter() {
                    g2 += dt * v * v;
                    note(item.kind, *v, &mut max);
                }
            }
            for &(o, d) in &plan.zero {
                let value = &mut self.eq_val.as_mut_slice()[..d];
                swing::zero_wrench(u.as_slice(), o, d, value, None);
                for v in value.iter() {
                    g2 += dt * v * v;
                    note(TermKind::ZeroWrench, *v, &mut max);
                }
            }
            for (e, mu) in &plan.cones {
                let v = friction_cone::violation(u.as_slice(), lay.wrench(*e), *mu);
                g2 += dt * v * v;
                note(TermKind::FrictionCone, v, &mut max);
            }
            for &(e, aff, mu) in &plan.obj_cones {
                let frame = affordance_frame(model, x, aff);
                let v = object_contact::cone_violation(&frame, u.as_slice(), lay.wrench(e), mu);
                g2 += dt * v * v;
                note(TermKind::ContactCone, v, &mut max);
            }
            for &(a, lim) in &plan.wrench_bounds {
                let v = (u[a].abs() - lim).max(0.0);
                g2 += dt * v * v;
                note(TermKind::WrenchLimits, v, &mut max);
            }
            for it in &plan.ineq {
                let (r0, _) = rel_at(model, x, it.aff, &ev.ee_pos[it.ee], None);
                for &(c, lo, hi) in &it.rows {
                    let v = (lo - r0[c]).max(r0[c] - hi).max(0.0);
                    g2 += dt * v * v;
                    note(it.kind, v, &mut max);
                }
            }
            let vj = &u.as_slice()[lay.joint_velocities()..];
            let v = joint_limits::violation(vj, &self.vel_limits);
            g2 += dt * v * v;
            note(TermKind::JointVelocity, v, &mut max);
            if k > 0 {
                self.note_position_limits(x, dt, &mut g2, &mut max);
                self.note_collisions(x, dt, &mut g2, &mut max)?;
            }
        }
        let xn = &traj.x[n];
        if !euler::is_regular(&xn.fixed_rows::<3>(Layout::BASE_EULER).into_owned())
            || xn.iter().any(|v| !v.is_finite())
        {
            return Err(OcpError::Numerical(
                "terminal state is not finite or singular".into(),
            ));
        }
        self.cost(start, n, xn, None, false);
        cost += self.quad.value;
        self.note_position_limits(xn, dt, &mut g2, &mut max);
        self.note_collisions(xn, dt, &mut g2, &mut max)?;
        Ok(PointEval {
            cost,
            g: g2.sqrt(),
            max_by_kind: max,
        })
    }
}

impl SegmentSolver<'_> {
    /// Cost `J` and violation `g` (and its ∞-norm over every kind) of `traj` from `x_init`,
    /// as the line search measures them: what long-horizon polishing reports as the cost
    /// before it solves (`traj.x[0]` is taken as `x_init`).
    pub fn evaluate(
        &mut self,
        x_init: &DVector<f64>,
        traj: &Trajectory,
    ) -> Result<(f64, f64, f64), OcpError> {
        let lay = self.model.layout().clone();
        let n = self.n;
        if x_init.len() != lay.nx() || traj.x.len() != n + 1 || traj.u.len() != n {
            return Err(OcpError::Dimension {
                what: "evaluated trajectory nodes",
                expected: n + 1,
                found: traj.x.len(),
            });
        }
        if traj.x.iter().any(|x| x.len() != lay.nx()) || traj.u.iter().any(|u| u.len() != lay.nu())
        {
            return Err(OcpError::Structure(
                "evaluated states or inputs have the wrong length".into(),
            ));
        }
        self.update_force_reference(x_init);
        let oq = lay.object_q();
        self.obj_start = x_init.as_slice()[oq..oq + lay.no].to_vec();
        let mut t = traj.clone();
        t.x[0].copy_from(x_init);
        for (k, u) in t.u.iter_mut().enumerate() {
            for &(o, d) in &self.plans[k].zero {
                u.rows_mut(o, d).fill(0.0);
            }
        }
        let p = self.evaluate_point(&Self::start_pose(x_init), &t)?;
        Ok((p.cost, p.g, p.max_violation()))
    }
}

impl SegmentSolver<'_> {
    /// Linearised collision rows of node `k` from row `n0` of its inequalities.
    fn collision_rows(&mut self, k: usize, n0: usize, x: &DVector<f64>) -> Result<(), OcpError> {
        let Some(col) = self.collision.as_mut() else {
            return Ok(());
        };
        col.evaluate(
            self.model,
            &mut self.ws,
            x.as_slice(),
            &mut self.col_val,
            Some(&mut self.col_jac),
        )?;
        let st = &mut self.qp.stages[k];
        for (i, &v) in self.col_val.iter().enumerate() {
            let row = n0 + i;
            st.ineq.gx.row_mut(row).copy_from(&self.col_jac.row(i));
            if st.ineq.gu.ncols() > 0 {
                st.ineq.gu.row_mut(row).fill(0.0);
            }
            st.ineq.lb[row] = if v.is_finite() { -v } else { f64::NEG_INFINITY };
            st.ineq.ub[row] = f64::INFINITY;
        }
        Ok(())
    }

    /// Collision violations `max(0, margin − d)` of a node state.
    fn note_collisions(
        &mut self,
        x: &DVector<f64>,
        dt: f64,
        g2: &mut f64,
        max: &mut [f64; TermKind::ALL.len()],
    ) -> Result<(), OcpError> {
        let Some(col) = self.collision.as_mut() else {
            return Ok(());
        };
        col.evaluate(
            self.model,
            &mut self.ws,
            x.as_slice(),
            &mut self.col_val,
            None,
        )?;
        let i = kind_index(TermKind::Collision);
        for &v in &self.col_val {
            let viol = (-v).max(0.0);
            *g2 += dt * viol * viol;
            max[i] = max[i].max(viol);
        }
        Ok(())
    }

    /// Joint position, object range and workspace violations of a node state.
    fn note_position_limits(
        &self,
        x: &DVector<f64>,
        dt: f64,
        g2: &mut f64,
        max: &mut [f64; TermKind::ALL.len()],
    ) {
        let nj = self.n_pos_joints;
        let q = &x.as_slice()[Layout::JOINTS..];
        let vj = joint_limits::violation(&q[..nj], &self.pos_limits[..nj]);
        let vo = joint_limits::violation(&q[nj..], &self.pos_limits[nj..]);
        let base = &x.as_slice()[Layout::BASE_POS..Layout::BASE_POS + 2];
        let vw = joint_limits::violation(base, &self.base_limits);
        for (kind, v) in [
            (TermKind::JointPosition, vj),
            (TermKind::ObjectRange, vo),
            (TermKind::Workspace, vw),
        ] {
            *g2 += dt * v * v;
            let i = kind_index(kind);
            max[i] = max[i].max(v);
        }
    }
}

/// The affordance frame of `aff` at the object coordinates of `x`.
fn affordance_frame(model: &CentroidalModel, x: &DVector<f64>, aff: usize) -> AffordanceFrame {
    let obj = model
        .object()
        .expect("validated: object contacts need an object");
    AffordanceFrame::new(obj, &model.object_coordinates(x.as_slice()), aff)
}

/// The end effector's position in the affordance frame at `x` and, given `∂p_e/∂x`, its
/// Jacobian (3 × nx).
fn rel_at(
    model: &CentroidalModel,
    x: &DVector<f64>,
    aff: usize,
    p_e: &Vector3<f64>,
    p_e_x: Option<&DMatrix<f64>>,
) -> (Vector3<f64>, DMatrix<f64>) {
    let lay = model.layout();
    let frame = affordance_frame(model, x, aff);
    match p_e_x {
        Some(jp) => {
            let mut j = DMatrix::zeros(3, lay.nx());
            let r = object_contact::relative(lay, &frame, p_e, jp, Some(&mut j));
            (r, j)
        }
        None => {
            let dummy = DMatrix::zeros(0, 0);
            (
                object_contact::relative(lay, &frame, p_e, &dummy, None),
                DMatrix::zeros(0, 0),
            )
        }
    }
}

/// Half extents of a surface affordance (`None` for points).
fn surface_extents(model: &CentroidalModel, aff: usize) -> Option<[f64; 2]> {
    match model.object()?.affordances().get(aff)?.kind {
        AffordanceKind::NonprehensileSurface { half_extents } => Some(half_extents),
        _ => None,
    }
}

/// Range limits of the object coordinates (unbounded where the object has none).
fn object_range(model: &CentroidalModel) -> Vec<(f64, f64)> {
    let Some(obj) = model.object() else {
        return Vec::new();
    };
    match obj.kind() {
        ObjectKind::Articulated(j) => match j.range {
            Some([lo, hi]) => vec![(lo, hi)],
            None => vec![(f64::NEG_INFINITY, f64::INFINITY)],
        },
        ObjectKind::Planar(_) => vec![(f64::NEG_INFINITY, f64::INFINITY); 3],
    }
}

/// The landing of end effector `e` at node `k`: when `k` is the last node of a zero-force
/// phase (free or release) followed by a stance, the touchdown row puts the foot at the
/// stance's ground height at `x_{k+1}` (the stance rows hold the foot where it is, so without
/// it a foot coming off an object would stand in the air). The swing's times are the phase's.
fn landing(s: &OcpStructure, e: usize, k: usize, last_node: bool) -> Option<Swing> {
    let next = following(s, e, k, last_node)?;
    let ph = s.phase(e, k);
    match next {
        PhaseKind::Stance { ground_height, .. } => Some(Swing {
            start: ph.t0,
            end: ph.t1,
            liftoff_height: ground_height,
            touchdown_height: ground_height,
        }),
        _ => None,
    }
}

/// The affordance that end effector `e` establishes a contact on at node `k + 1`, when node
/// `k` is the last of a contactless phase: its last interval then carries
/// [`TermKind::ContactArrival`] rows, the sticking rows of the coming contact, so the end
/// effector is on the affordance and at rest relative to it one node before the switch. An
/// arm that reached the object at speed would stop within one instant (an impact the
/// centroidal model does not see, and a tracker cannot follow). A foot landing on the
/// ground has its own rows ([`landing`]) and the stance's from the next node on.
fn arrival(s: &OcpStructure, e: usize, k: usize, last_node: bool) -> Option<usize> {
    match following(s, e, k, last_node)? {
        PhaseKind::Prehensile {
            affordance,
            establish: true,
            ..
        }
        | PhaseKind::Nonprehensile {
            affordance,
            establish: true,
            ..
        } => Some(affordance),
        _ => None,
    }
}

/// The kind of end effector `e`'s next phase when node `k` is the last of its phase and a
/// next one starts inside the horizon.
fn following(s: &OcpStructure, e: usize, k: usize, last_node: bool) -> Option<PhaseKind> {
    (last_node && k + 1 < s.intervals()).then(|| s.phase(e, k + 1).kind)
}

/// Object-contact phases must name nonprehensile affordances of the model's object.
fn check_object_phases(model: &CentroidalModel, s: &OcpStructure) -> Result<(), OcpError> {
    for (e, phases) in s.contacts.iter().enumerate() {
        for (i, p) in phases.iter().enumerate() {
            let (aff, grasp) = match p.kind {
                PhaseKind::Nonprehensile { affordance, .. } => (affordance, false),
                PhaseKind::Prehensile { affordance, .. } => (affordance, true),
                PhaseKind::Release { affordance, .. } => {
                    let before = i.checked_sub(1).map(|j| phases[j].kind);
                    let grasp = matches!(before, Some(PhaseKind::Prehensile { .. }));
                    (affordance, grasp)
                }
                _ => continue,
            };
            let kind = model
                .object()
                .and_then(|o| o.affordances().get(aff))
                .map(|a| a.kind);
            match kind {
                Some(AffordanceKind::NonprehensilePoint)
                | Some(AffordanceKind::NonprehensileSurface { .. })
                    if !grasp => {}
                Some(AffordanceKind::PrehensilePoint) if grasp => {}
                Some(k) => {
                    return Err(OcpError::Structure(format!(
                        "end effector {e}, phase {i}: affordance {aff} is {k:?}, which this phase cannot use (grasps need prehensile points, pushes nonprehensile ones)"
                    )));
                }
                None => {
                    return Err(OcpError::Structure(format!(
                        "end effector {e}, phase {i}: no affordance {aff} in the model's object"
                    )));
                }
            }
        }
    }
    Ok(())
}

/// Clarabel at the structured solver's tolerances (the fallback of a QP breakdown).
fn reference_settings(qp: &IpmSettings) -> ReferenceSettings {
    ReferenceSettings {
        tol_feas: qp.tol_feas,
        tol_gap_abs: qp.tol_gap_abs,
        tol_gap_rel: qp.tol_gap_rel,
        constant_row_tol: qp.constant_row_tol,
        ..ReferenceSettings::default()
    }
}

fn z_norm(t: &Trajectory) -> f64 {
    t.x.iter().chain(&t.u).map(|v| v.amax()).fold(0.0, f64::max)
}

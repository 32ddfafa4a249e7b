//! The MPC layer: a robot-only centroidal OCP over a short horizon, tracking the plan's CoM,
//! centroidal momentum and contact forces under the plan's contact schedule, solved
//! real-time-iteration style (one QP per call, linearised about the previous solution shifted
//! in time) with a specialised Riccati interior-point solver ([`crate::mpc_ipm`]: the
//! planner's method on fixed-size 9 × 12 blocks, started from the previous solution's forces)
//! or, on request or for more than [`MAX_FEET`] force-carrying end effectors, the planner's
//! generic one ([`MpcSolver`]).
//!
//! Model (paper: centroidal dynamics; OCS2's formulation in shared/notes/formulation.md):
//! state x = [c (CoM), l (linear momentum), k (angular momentum about the CoM)], input u =
//! the forces of the end effectors in stance at that stage (3 each; swing forces are not
//! variables, i.e. zero), explicit Euler over `dt`:
//!
//! ```text
//! c⁺ = c + dt l / m
//! l⁺ = l + dt (Σ f_e + m g)
//! k⁺ = k + dt Σ (p_e − c) × f_e        (bilinear: linearised about (c̄, f̄))
//! ```
//!
//! with the foot positions p_e from the plan. Costs: quadratic on (x − x_ref) and on
//! (f − f_ref); constraints: friction cones ‖(f_x, f_y)‖ ≤ μ f_z as second-order cones (the
//! QP solver's native cones) and f_z ≤ f_max. Stance and swing follow the plan's schedule at
//! each stage's time.
//!
//! Invariants: stage k is at `t0 + k dt`; both solvers see the same QP (one linearisation,
//! `linearise`, feeds both assemblies; `tests/mpc_solvers.rs` compares their solutions). The
//! generic solver's structure (inputs per stage) is rebuilt when the schedule within the
//! horizon changes, so it is rebuilt then (allocation) and reused otherwise; the specialised
//! one keeps every foot's input slot and allocates only when the horizon length changes.

use crate::mpc_ipm::{
    CentroidalIpm, CentroidalQp, FootDuals, IpmOptions, IpmStatus, MAX_FEET, MatXU, MatXX,
    Stage as SpecStage, VecU, VecX, WarmStart,
};
use crate::reference::{ContactKind, PlanReference};
use locoman_model::nalgebra::{DVector, Matrix3, Vector3};
use locoman_planner::qp::{IpmSettings, IpmSolver, OcpQp, QpError, QpStatus, StageDims};

/// Which QP solver runs the real-time iteration.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MpcSolver {
    /// [`crate::mpc_ipm`]: fixed-size blocks, warm-started from the previous solution (up to
    /// [`MAX_FEET`] force-carrying end effectors; beyond that the generic solver runs).
    Specialised,
    /// The planner's generic Riccati IPM (cold start every call).
    Generic,
}

/// One stage of the linearised problem, shared by both solvers' assembly.
struct StageModel {
    x_ref: [f64; 9],
    a: MatXX,
    c: VecX,
    /// Feet in stance, in end-effector order.
    feet: Vec<StageFoot>,
}

struct StageFoot {
    /// Index into [`CentroidalMpc::end_effectors`].
    slot: usize,
    /// dt · [p_e − c̄]×: the force's effect on the angular momentum.
    moment: Matrix3<f64>,
    f_ref: Vector3<f64>,
    f_guess: Vector3<f64>,
}

/// The specialised solver's per-stage cone duals and dynamics multipliers.
type SpecDuals = (Vec<[Option<FootDuals>; MAX_FEET]>, Vec<VecX>);

/// States, per-stage forces and iterations of one solve.
type Prediction = (Vec<[f64; 9]>, Vec<Vec<Vector3<f64>>>, usize);

/// Weights, horizon and limits.
#[derive(Debug, Clone)]
pub struct MpcConfig {
    /// Horizon length, s (default 1).
    pub horizon: f64,
    /// Stage length, s (default 0.015).
    pub dt: f64,
    /// Friction coefficient of the cones (default 0.6).
    pub friction: f64,
    /// Normal force limit, N (default 1000).
    pub f_max: f64,
    /// State weights: CoM position, linear momentum, angular momentum.
    pub w_com: f64,
    pub w_linear: f64,
    pub w_angular: f64,
    /// Force weight (towards the plan's forces).
    pub w_force: f64,
    /// Terminal state weight multiplier.
    pub terminal_scale: f64,
    /// The interior-point solver's settings (the specialised solver uses `max_iter`, the
    /// tolerances and `step_fraction`). Default tolerances 1e-4: one real-time iteration
    /// needs the QP only as accurately as the linearisation it solves; measured on the walk
    /// with the generic solver, 1e-4 takes 6 IPM iterations instead of 8 at 1e-6 with the same
    /// tracking to 0.1 mm (docs/tracker.md).
    pub ipm: IpmSettings,
    /// The QP solver (default [`MpcSolver::Specialised`]).
    pub solver: MpcSolver,
    /// Specialised solver: start from the previous solve's slacks and multipliers rather than
    /// from a fresh central point about the previous forces (default false: on the walk the
    /// fresh start needs 3 iterations at the default tolerances, the dual warm start 4–5,
    /// because the previous multipliers sit near the cone boundaries and shorten the steps).
    pub warm_start_duals: bool,
    /// Specialised solver: barrier parameter the warm start re-centres at (default 1e-2).
    pub warm_mu: f64,
    /// Specialised solver, fresh start: the central path's barrier parameter (default 0.1)
    /// and the stance forces' normal-force floor as a fraction of the robot's weight (default
    /// 0.08). Tuned on the walk: over 150 real-time iterations of the trot from perturbed
    /// states, (0.1, 0.08) takes 1.6 iterations on average; (1, ≈0.01) took 3.9.
    pub start_mu: f64,
    pub start_force_floor: f64,
}

impl Default for MpcConfig {
    fn default() -> Self {
        MpcConfig {
            horizon: 1.0,
            dt: 0.015,
            friction: 0.6,
            f_max: 1000.0,
            w_com: 1.0e4,
            w_linear: 10.0,
            w_angular: 10.0,
            w_force: 1.0e-3,
            terminal_scale: 10.0,
            ipm: IpmSettings {
                tol_feas: 1e-4,
                tol_gap_abs: 1e-4,
                tol_gap_rel: 1e-4,
                ..IpmSettings::default()
            },
            solver: MpcSolver::Specialised,
            warm_start_duals: false,
            warm_mu: 1e-2,
            start_mu: 0.1,
            start_force_floor: 0.08,
        }
    }
}

/// Why an MPC solve failed.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum MpcError {
    #[error(transparent)]
    Qp(#[from] QpError),
    #[error("the MPC QP ended with status {0:?}")]
    NotSolved(QpStatus),
    #[error("the specialised MPC QP solver ended with status {0:?}")]
    NotConverged(IpmStatus),
    #[error("invalid MPC setting: {0}")]
    Setting(String),
}

/// The last solution: predicted states and per-stage forces of every ground end effector.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MpcSolution {
    pub t0: f64,
    pub dt: f64,
    /// States x_0..=x_N: [c, l, k].
    pub states: Vec<[f64; 9]>,
    /// Per stage 0..N, per ground end effector (in [`CentroidalMpc::end_effectors`] order): the
    /// force (zero in swing).
    pub forces: Vec<Vec<Vector3<f64>>>,
    pub iterations: usize,
}

/// The MPC with its warm-start trajectory and cached solver.
pub struct CentroidalMpc {
    pub config: MpcConfig,
    mass: f64,
    gravity: Vector3<f64>,
    /// Plan end-effector indices that ever touch the ground (the force-carrying ones).
    ees: Vec<usize>,
    solver: Option<(Vec<StageDims>, IpmSolver)>,
    spec: CentroidalIpm,
    /// The specialised solver's slacks and multipliers of the last solve, per stage.
    /// and its dynamics multipliers.
    spec_duals: Option<SpecDuals>,
    last: Option<MpcSolution>,
}

fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    v.cross_matrix()
}

impl CentroidalMpc {
    /// An MPC for a plan's robot of mass `mass` under `gravity`.
    pub fn new(
        reference: &PlanReference,
        mass: f64,
        gravity: Vector3<f64>,
        config: MpcConfig,
    ) -> Result<Self, MpcError> {
        if !(config.dt > 0.0 && config.horizon >= config.dt && mass > 0.0) {
            return Err(MpcError::Setting(format!(
                "need dt > 0, horizon ≥ dt, mass > 0 (dt {}, horizon {}, mass {mass})",
                config.dt, config.horizon
            )));
        }
        config.ipm.validate()?;
        let positive = [
            ("friction", config.friction),
            ("f_max", config.f_max),
            ("w_force", config.w_force),
            ("warm_mu", config.warm_mu),
            ("start_mu", config.start_mu),
        ];
        if let Some((name, v)) = positive.iter().find(|(_, v)| !(v.is_finite() && *v > 0.0)) {
            return Err(MpcError::Setting(format!(
                "{name} must be finite and > 0, got {v}"
            )));
        }
        if !(config.start_force_floor > 0.0 && config.start_force_floor < 1.0) {
            return Err(MpcError::Setting(format!(
                "start_force_floor must lie in (0, 1), got {}",
                config.start_force_floor
            )));
        }
        let ees = (0..reference.end_effectors())
            .filter(|&e| reference.touches_ground(e))
            .collect();
        Ok(CentroidalMpc {
            config,
            mass,
            gravity,
            ees,
            solver: None,
            spec: CentroidalIpm::new(),
            spec_duals: None,
            last: None,
        })
    }

    /// Plan end-effector indices whose forces the MPC decides.
    pub fn end_effectors(&self) -> &[usize] {
        &self.ees
    }

    pub fn last(&self) -> Option<&MpcSolution> {
        self.last.as_ref()
    }

    /// Number of stages (inputs) in the horizon.
    pub fn stages(&self) -> usize {
        (self.config.horizon / self.config.dt).round() as usize
    }

    /// The warm-start guess at time t: the last solution's state and forces there (zero-order
    /// hold), else the plan's.
    fn guess(&self, t: f64, reference: &PlanReference) -> ([f64; 9], Vec<Vector3<f64>>) {
        if let Some(s) = &self.last {
            let k = ((t - s.t0) / s.dt).floor();
            if k >= 0.0 && (k as usize) < s.forces.len() {
                let k = k as usize;
                return (s.states[k], s.forces[k].clone());
            }
        }
        let r = reference.at(t);
        let mut x = [0.0; 9];
        x[..3].copy_from_slice(r.com.as_slice());
        x[3..6].copy_from_slice(r.linear_momentum.as_slice());
        x[6..].copy_from_slice(r.angular_momentum.as_slice());
        (x, self.ees.iter().map(|&e| r.ee_forces[e]).collect())
    }

    /// One real-time iteration from state `x0` = [c, l, k] at time `t`.
    pub fn solve(
        &mut self,
        t: f64,
        x0: &[f64; 9],
        reference: &PlanReference,
    ) -> Result<&MpcSolution, MpcError> {
        let n = self.stages();
        let dt = self.config.dt;
        let stages = self.linearise(t, reference);
        let specialised =
            self.config.solver == MpcSolver::Specialised && self.ees.len() <= MAX_FEET;
        let (states, forces, iterations) = if specialised {
            self.solve_specialised(t, x0, &stages)?
        } else {
            self.solve_generic(x0, &stages)?
        };
        debug_assert_eq!(forces.len(), n);
        self.last = Some(MpcSolution {
            t0: t,
            dt,
            states,
            forces,
            iterations,
        });
        Ok(self.last.as_ref().expect("just set"))
    }

    /// The schedule, references and dynamics linearised about the warm-start trajectory, per
    /// stage 0..=N (the last one only carries the terminal reference).
    fn linearise(&self, t: f64, reference: &PlanReference) -> Vec<StageModel> {
        let n = self.stages();
        let cfg = &self.config;
        let (dt, m) = (cfg.dt, self.mass);
        (0..=n)
            .map(|k| {
                let tk = t + k as f64 * dt;
                let r = reference.at(tk);
                let mut x_ref = [0.0; 9];
                x_ref[..3].copy_from_slice(r.com.as_slice());
                x_ref[3..6].copy_from_slice(r.linear_momentum.as_slice());
                x_ref[6..].copy_from_slice(r.angular_momentum.as_slice());
                let mut a = MatXX::identity();
                let mut c = VecX::zeros();
                let mut feet = Vec::new();
                if k < n {
                    let (xbar, fbar) = self.guess(tk, reference);
                    let cbar = Vector3::new(xbar[0], xbar[1], xbar[2]);
                    let mut ang_c = Matrix3::zeros();
                    let mut ang_const = Vector3::zeros();
                    for i in 0..3 {
                        a[(i, 3 + i)] = dt / m;
                    }
                    for (j, &e) in self.ees.iter().enumerate() {
                        if r.contacts[e] != ContactKind::Ground {
                            continue;
                        }
                        let fb = fbar[j];
                        ang_c += skew(&fb);
                        ang_const -= skew(&fb) * cbar;
                        feet.push(StageFoot {
                            slot: j,
                            moment: skew(&(r.ee_positions[e] - cbar)) * dt,
                            f_ref: r.ee_forces[e],
                            f_guess: fb,
                        });
                    }
                    a.fixed_view_mut::<3, 3>(6, 0).copy_from(&(ang_c * dt));
                    for i in 0..3 {
                        c[3 + i] = dt * m * self.gravity[i];
                        c[6 + i] = dt * ang_const[i];
                    }
                }
                StageModel { x_ref, a, c, feet }
            })
            .collect()
    }

    /// Diagonal state weight of stage k of `n`.
    fn state_weight(&self, k: usize, n: usize) -> VecX {
        let cfg = &self.config;
        let scale = if k == n { cfg.terminal_scale } else { 1.0 };
        let mut q = VecX::zeros();
        for (b, wb) in [cfg.w_com, cfg.w_linear, cfg.w_angular].iter().enumerate() {
            for i in 0..3 {
                q[3 * b + i] = wb * scale;
            }
        }
        q
    }

    /// The QP for [`CentroidalIpm`] (at most [`MAX_FEET`] force-carrying end effectors).
    fn specialised_qp(&self, x0: &[f64; 9], stages: &[StageModel]) -> CentroidalQp {
        let n = stages.len() - 1;
        let cfg = &self.config;
        let dt = cfg.dt;
        let qp_stages = stages[..n]
            .iter()
            .enumerate()
            .map(|(k, sm)| {
                let q = self.state_weight(k, n);
                let qv = -q.component_mul(&VecX::from_column_slice(&sm.x_ref));
                let mut b = MatXU::zeros();
                let mut rv = VecU::zeros();
                let mut stance = [false; MAX_FEET];
                for foot in &sm.feet {
                    let o = 3 * foot.slot;
                    stance[foot.slot] = true;
                    for i in 0..3 {
                        b[(3 + i, o + i)] = dt;
                        rv[o + i] = -cfg.w_force * foot.f_ref[i];
                    }
                    b.fixed_view_mut::<3, 3>(6, o).copy_from(&foot.moment);
                }
                SpecStage {
                    a: sm.a,
                    b,
                    c: sm.c,
                    stance,
                    q,
                    qv,
                    rv,
                }
            })
            .collect();
        let q_terminal = self.state_weight(n, n);
        let qv_terminal = -q_terminal.component_mul(&VecX::from_column_slice(&stages[n].x_ref));
        CentroidalQp {
            x0: VecX::from_column_slice(x0),
            stages: qp_stages,
            q_terminal,
            qv_terminal,
            r: cfg.w_force,
            friction: cfg.friction,
            f_max: cfg.f_max,
            f_floor: cfg.start_force_floor * self.mass * self.gravity.norm(),
        }
    }

    /// The warm start of the specialised solver: the guessed forces per stage, and the
    /// previous solve's slacks and multipliers at the same instant (zero-order hold).
    fn warm_start(&self, t: f64, stages: &[StageModel]) -> WarmStart {
        let n = stages.len() - 1;
        let u = stages[..n]
            .iter()
            .map(|sm| {
                let mut u = VecU::zeros();
                for foot in &sm.feet {
                    u.fixed_rows_mut::<3>(3 * foot.slot)
                        .copy_from(&foot.f_guess);
                }
                u
            })
            .collect();
        let (duals, pi) = match (&self.last, &self.spec_duals) {
            (Some(last), Some((prev, prev_pi))) if self.config.warm_start_duals => (0..n)
                .map(|k| {
                    let tk = t + k as f64 * self.config.dt;
                    let i = ((tk - last.t0) / last.dt + 1e-9).floor();
                    if i >= 0.0 && (i as usize) < prev.len() {
                        (prev[i as usize], prev_pi[i as usize])
                    } else {
                        ([None; MAX_FEET], VecX::zeros())
                    }
                })
                .unzip(),
            _ => (Vec::new(), Vec::new()),
        };
        WarmStart { u, duals, pi }
    }

    fn solve_specialised(
        &mut self,
        t: f64,
        x0: &[f64; 9],
        stages: &[StageModel],
    ) -> Result<Prediction, MpcError> {
        let qp = self.specialised_qp(x0, stages);
        let start = self.warm_start(t, stages);
        let ipm = &self.config.ipm;
        let options = IpmOptions {
            max_iter: ipm.max_iter,
            tol_feas: ipm.tol_feas,
            tol_gap_abs: ipm.tol_gap_abs,
            tol_gap_rel: ipm.tol_gap_rel,
            step_fraction: ipm.step_fraction,
            warm_mu: self.config.warm_mu,
            start_mu: self.config.start_mu,
        };
        let status = self.spec.solve(&qp, &start, &options);
        if !matches!(status, IpmStatus::Solved | IpmStatus::AlmostSolved) {
            return Err(MpcError::NotConverged(status));
        }
        self.spec_duals = Some((
            self.spec.duals(&qp),
            self.spec.dynamics_multipliers().to_vec(),
        ));
        let states = self
            .spec
            .states()
            .iter()
            .map(|x| {
                let mut a = [0.0; 9];
                a.copy_from_slice(x.as_slice());
                a
            })
            .collect();
        let forces = self
            .spec
            .inputs()
            .iter()
            .zip(&qp.stages)
            .map(|(u, st)| {
                (0..self.ees.len())
                    .map(|j| {
                        if st.stance[j] {
                            Vector3::new(u[3 * j], u[3 * j + 1], u[3 * j + 2])
                        } else {
                            Vector3::zeros()
                        }
                    })
                    .collect()
            })
            .collect();
        Ok((states, forces, self.spec.iterations))
    }

    /// The same QP as an [`OcpQp`] for the planner's generic Riccati IPM.
    fn solve_generic(
        &mut self,
        x0: &[f64; 9],
        stages: &[StageModel],
    ) -> Result<Prediction, MpcError> {
        let cfg = self.config.clone();
        let n = stages.len() - 1;
        let dt = cfg.dt;
        let dims: Vec<StageDims> = stages
            .iter()
            .enumerate()
            .map(|(k, sm)| {
                let ns = if k < n { sm.feet.len() } else { 0 };
                StageDims {
                    nx: 9,
                    nu: 3 * ns,
                    u_bounded: (0..ns).map(|i| 3 * i + 2).collect(),
                    cones: vec![3; ns],
                    ..StageDims::default()
                }
            })
            .collect();
        let mut qp = OcpQp::new(&dims)?;
        qp.x0 = DVector::from_column_slice(x0);
        for (k, sm) in stages.iter().enumerate() {
            let q = self.state_weight(k, n);
            let st = &mut qp.stages[k];
            for i in 0..9 {
                st.q[(i, i)] = q[i];
                st.qv[i] = -q[i] * sm.x_ref[i];
            }
            if k == n {
                break;
            }
            let dynamics = st.dynamics.as_mut().expect("non-terminal stage");
            dynamics.a.copy_from(&sm.a);
            dynamics.c.copy_from(&sm.c);
            for (b, foot) in sm.feet.iter().enumerate() {
                let col = 3 * b;
                for i in 0..3 {
                    dynamics.b[(3 + i, col + i)] = dt;
                }
                dynamics
                    .b
                    .view_mut((6, col), (3, 3))
                    .copy_from(&foot.moment);
                // Force cost towards the plan's force.
                for i in 0..3 {
                    st.r[(col + i, col + i)] = cfg.w_force;
                    st.rv[col + i] = -cfg.w_force * foot.f_ref[i];
                }
                // Friction cone w = (μ f_z, f_x, f_y) and f_z ≤ f_max.
                let cone = &mut st.cones[b];
                cone.tu[(0, col + 2)] = cfg.friction;
                cone.tu[(1, col)] = 1.0;
                cone.tu[(2, col + 1)] = 1.0;
                st.u_bounds.lb[b] = f64::NEG_INFINITY;
                st.u_bounds.ub[b] = cfg.f_max;
            }
        }
        let reuse = matches!(&self.solver, Some((d, _)) if *d == dims);
        if !reuse {
            self.solver = Some((dims.clone(), IpmSolver::new(&qp, cfg.ipm.clone())?));
        }
        let (_, solver) = self.solver.as_mut().expect("just built");
        let sol = solver.solve(&qp)?;
        if sol.status != QpStatus::Solved {
            return Err(MpcError::NotSolved(sol.status));
        }
        let states = sol
            .x
            .iter()
            .map(|x| {
                let mut a = [0.0; 9];
                a.copy_from_slice(x.as_slice());
                a
            })
            .collect();
        let ne = self.ees.len();
        let forces = (0..n)
            .map(|k| {
                let mut f = vec![Vector3::zeros(); ne];
                for (b, foot) in stages[k].feet.iter().enumerate() {
                    let u = &sol.u[k];
                    f[foot.slot] = Vector3::new(u[3 * b], u[3 * b + 1], u[3 * b + 2]);
                }
                f
            })
            .collect();
        Ok((states, forces, sol.info.iterations))
    }

    /// The planned forces at time `t` (zero-order hold of the last solution), per ground end
    /// effector; `None` before the first solve or beyond its horizon.
    pub fn forces_at(&self, t: f64) -> Option<&[Vector3<f64>]> {
        let s = self.last.as_ref()?;
        let k = ((t - s.t0) / s.dt).floor();
        (k >= 0.0 && (k as usize) < s.forces.len()).then(|| s.forces[k as usize].as_slice())
    }
}

//! The MPC layer: a robot-only centroidal OCP over a short horizon, tracking the plan's CoM,
//! centroidal momentum and contact forces under the plan's contact schedule, solved
//! real-time-iteration style (one QP per call, linearised about the previous solution shifted
//! in time) with the planner's Riccati interior-point QP solver.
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
//! Invariants: stage k is at `t0 + k dt`; the structure (inputs per stage) is rebuilt when the
//! schedule within the horizon changes, so the solver is rebuilt then (allocation) and reused
//! otherwise.

use crate::reference::{ContactKind, PlanReference};
use locoman_model::nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use locoman_planner::qp::{IpmSettings, IpmSolver, OcpQp, QpError, QpStatus, StageDims};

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
    /// The interior-point solver's settings. Default tolerances 1e-4: one real-time iteration
    /// needs the QP only as accurately as the linearisation it solves; measured on the walk,
    /// 1e-4 takes 6 IPM iterations instead of 8 at 1e-6 (8.2 → 6.7 ms) with the same tracking
    /// to 0.1 mm (docs/tracker.md).
    pub ipm: IpmSettings,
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
        let ees = (0..reference.end_effectors())
            .filter(|&e| reference.touches_ground(e))
            .collect();
        Ok(CentroidalMpc {
            config,
            mass,
            gravity,
            ees,
            solver: None,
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
        let cfg = self.config.clone();
        let n = self.stages();
        let dt = cfg.dt;
        let m = self.mass;
        // The schedule, references and linearisation point per stage.
        let mut stance = Vec::with_capacity(n);
        let mut refs = Vec::with_capacity(n + 1);
        let mut guesses = Vec::with_capacity(n);
        for k in 0..=n {
            let tk = t + k as f64 * dt;
            let r = reference.at(tk);
            if k < n {
                stance.push(
                    self.ees
                        .iter()
                        .map(|&e| r.contacts[e] == ContactKind::Ground)
                        .collect::<Vec<bool>>(),
                );
                guesses.push(self.guess(tk, reference));
            }
            refs.push(r);
        }
        let dims: Vec<StageDims> = (0..=n)
            .map(|k| {
                let ns = if k < n {
                    stance[k].iter().filter(|&&s| s).count()
                } else {
                    0
                };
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
        for k in 0..=n {
            let r = &refs[k];
            let scale = if k == n { cfg.terminal_scale } else { 1.0 };
            let w = [cfg.w_com, cfg.w_linear, cfg.w_angular];
            let xref = [r.com, r.linear_momentum, r.angular_momentum];
            let st = &mut qp.stages[k];
            for (b, (wb, xb)) in w.iter().zip(&xref).enumerate() {
                for (i, xi) in xb.iter().enumerate() {
                    st.q[(3 * b + i, 3 * b + i)] = wb * scale;
                    st.qv[3 * b + i] = -wb * scale * xi;
                }
            }
            if k == n {
                break;
            }
            let (xbar, fbar) = &guesses[k];
            let cbar = Vector3::new(xbar[0], xbar[1], xbar[2]);
            let dynamics = st.dynamics.as_mut().expect("non-terminal stage");
            dynamics.a = DMatrix::identity(9, 9);
            let mut ang_c = Matrix3::zeros();
            let mut ang_const = Vector3::zeros();
            for i in 0..3 {
                dynamics.a[(i, 3 + i)] = dt / m;
            }
            let mut col = 0;
            for (j, &e) in self.ees.iter().enumerate() {
                if !stance[k][j] {
                    continue;
                }
                let fb = fbar[j];
                ang_c += skew(&fb);
                ang_const -= skew(&fb) * cbar;
                let lever = refs[k].ee_positions[e] - cbar;
                for i in 0..3 {
                    dynamics.b[(3 + i, col + i)] = dt;
                }
                dynamics
                    .b
                    .view_mut((6, col), (3, 3))
                    .copy_from(&(skew(&lever) * dt));
                // Force cost towards the plan's force.
                for i in 0..3 {
                    st.r[(col + i, col + i)] = cfg.w_force;
                    st.rv[col + i] = -cfg.w_force * refs[k].ee_forces[e][i];
                }
                // Friction cone w = (μ f_z, f_x, f_y) and f_z ≤ f_max.
                let cone = &mut st.cones[col / 3];
                cone.tu[(0, col + 2)] = cfg.friction;
                cone.tu[(1, col)] = 1.0;
                cone.tu[(2, col + 1)] = 1.0;
                let b = col / 3;
                st.u_bounds.lb[b] = f64::NEG_INFINITY;
                st.u_bounds.ub[b] = cfg.f_max;
                col += 3;
            }
            dynamics.a.view_mut((6, 0), (3, 3)).copy_from(&(ang_c * dt));
            let mut c = DVector::zeros(9);
            for i in 0..3 {
                c[3 + i] = dt * m * self.gravity[i];
                c[6 + i] = dt * ang_const[i];
            }
            dynamics.c = c;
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
        let forces = (0..n)
            .map(|k| {
                let mut col = 0;
                stance[k]
                    .iter()
                    .map(|&s| {
                        if s {
                            let u = &sol.u[k];
                            col += 3;
                            Vector3::new(u[col - 3], u[col - 2], u[col - 1])
                        } else {
                            Vector3::zeros()
                        }
                    })
                    .collect()
            })
            .collect();
        self.last = Some(MpcSolution {
            t0: t,
            dt,
            states,
            forces,
            iterations: sol.info.iterations,
        });
        Ok(self.last.as_ref().expect("just set"))
    }

    /// The planned forces at time `t` (zero-order hold of the last solution), per ground end
    /// effector; `None` before the first solve or beyond its horizon.
    pub fn forces_at(&self, t: f64) -> Option<&[Vector3<f64>]> {
        let s = self.last.as_ref()?;
        let k = ((t - s.t0) / s.dt).floor();
        (k >= 0.0 && (k as usize) < s.forces.len()).then(|| s.forces[k as usize].as_slice())
    }
}

//! A specialised interior-point solver for the centroidal MPC's QP (see [`crate::mpc`]): the
//! same Mehrotra predictor–corrector method with Nesterov–Todd scaling of the friction cones
//! as the planner's generic [`IpmSolver`](locoman_planner::qp::IpmSolver), written for this
//! one structure so that every block has a compile-time size.
//!
//! Why: the MPC's stages are tiny (9 states, at most 12 force inputs), and at that size the
//! generic solver's dynamically sized blocks, its per-solve validation and layout pass and its
//! full-system refinement cost more than the arithmetic (measured side by side in
//! `docs/benchmarks.md`, "MPC"). Here the stage blocks are `nalgebra` fixed-size matrices
//! (9 × 9, 9 × 12), the input Hessian is factored over the stance feet's inputs only
//! ([`StageFactor`]), the Riccati recursion factors once per iteration and is reused by
//! predictor and corrector, and there is no refinement (the Newton systems are solved
//! exactly up to rounding: the stage Hessians are positive definite by the force weight, so no
//! regularisation is needed). Feet in swing keep their three input slots with unit curvature,
//! no cost and no constraint, so their forces stay exactly zero.
//!
//! Problem (stage k = 0..N−1, x₀ fixed):
//!
//! ```text
//! min Σ_k ½ xₖᵀ diag(q_k) xₖ + q̄ₖᵀ xₖ + ½ r ‖uₖ‖² + r̄ₖᵀ uₖ  + ½ x_Nᵀ diag(q_N) x_N + q̄_Nᵀ x_N
//! s.t. xₖ₊₁ = Aₖ xₖ + Bₖ uₖ + cₖ,
//!      per foot in stance: (μ f_z, f_x, f_y) ∈ SOC₃ and f_z ≤ f_max.
//! ```
//!
//! Starting point (real-time iteration): the previous solution's forces (the caller's
//! [`WarmStart::u`]) moved inside the friction cones (normal force at least
//! [`CentroidalQp::f_floor`], tangential force at most 90 % of the cone), states rolled out
//! through the dynamics, slacks s = T f, multipliers on the central path at
//! [`IpmOptions::start_mu`]: a primal warm start with a fresh dual. On the walk this converges
//! in 1.6 iterations per real-time iteration on average where the generic solver, which
//! starts from its own central point, takes 6 (`docs/benchmarks.md`, "MPC"). Starting from the
//! previous multipliers too ([`WarmStart::duals`], re-centred at [`IpmOptions::warm_mu`]) was
//! measured slower (they sit near the cone boundaries and shorten the first steps) and is
//! opt-in.
//!
//! Invariants: buffers are sized on the first solve of a horizon length and reused; a solve
//! never panics on finite input and never reports NaN as a solution.

// Dense linear algebra over index ranges (the active inputs, several arrays per index) reads as
// the formulas; iterator chains would obscure which row meets which column.
#![allow(clippy::needless_range_loop)]

use locoman_model::nalgebra::{Matrix3, SMatrix, SVector, Vector3};

/// Force-carrying end effectors the specialised solver handles (input size 3 × this).
pub const MAX_FEET: usize = 4;
/// Input size of a stage.
pub const NU: usize = 3 * MAX_FEET;
/// State size: CoM, linear momentum, angular momentum.
pub const NX: usize = 9;

pub type VecX = SVector<f64, NX>;
pub type VecU = SVector<f64, NU>;
pub type MatXX = SMatrix<f64, NX, NX>;
pub type MatXU = SMatrix<f64, NX, NU>;

/// The Riccati factor of one stage over its *active* inputs only (the forces of the feet in
/// stance, `na` of them, listed in `act`): swing inputs are decoupled with unit curvature and
/// zero gradient, so their step is zero and they need no arithmetic. Compact storage: row `a`
/// belongs to input `act[a]`. Hand-written loops over `na` instead of nalgebra's 12 × 12
/// Cholesky: a trot has 6 active inputs on most stages, and the generic triangular solves
/// were a quarter of the solve time (perf, see `docs/benchmarks.md`).
#[derive(Debug, Clone, Copy)]
struct StageFactor {
    na: usize,
    act: [usize; NU],
    /// Cholesky factor (lower) of R̃ + BᵀPB over the active inputs.
    l: [[f64; NU]; NU],
    /// BᵀPA, active rows.
    rux: [[f64; NX]; NU],
    /// Feedback gain K = −(R̃ + BᵀPB)⁻¹ BᵀPA, active rows.
    k: [[f64; NX]; NU],
    /// Feed-forward, active rows.
    kff: [f64; NU],
}

impl Default for StageFactor {
    fn default() -> Self {
        StageFactor {
            na: 0,
            act: [0; NU],
            l: [[0.0; NU]; NU],
            rux: [[0.0; NX]; NU],
            k: [[0.0; NX]; NU],
            kff: [0.0; NU],
        }
    }
}

impl StageFactor {
    /// Solve L Lᵀ Y = B in place for NX right-hand sides at once (row `a` of `b` belongs to
    /// active input `a`; the inner loops run along the contiguous rows).
    fn solve_rows(&self, b: &mut [[f64; NX]; NU]) {
        let na = self.na;
        for i in 0..na {
            let mut v = b[i];
            for p in 0..i {
                let lp = self.l[i][p];
                for (vc, bc) in v.iter_mut().zip(&b[p]) {
                    *vc -= lp * bc;
                }
            }
            let d = 1.0 / self.l[i][i];
            b[i] = v.map(|x| x * d);
        }
        for i in (0..na).rev() {
            let mut v = b[i];
            for p in i + 1..na {
                let lp = self.l[p][i];
                for (vc, bc) in v.iter_mut().zip(&b[p]) {
                    *vc -= lp * bc;
                }
            }
            let d = 1.0 / self.l[i][i];
            b[i] = v.map(|x| x * d);
        }
    }

    /// Solve L Lᵀ y = b in place (b over the active inputs).
    fn solve(&self, b: &mut [f64; NU]) {
        let na = self.na;
        for i in 0..na {
            let mut v = b[i];
            for p in 0..i {
                v -= self.l[i][p] * b[p];
            }
            b[i] = v / self.l[i][i];
        }
        for i in (0..na).rev() {
            let mut v = b[i];
            for p in i + 1..na {
                v -= self.l[p][i] * b[p];
            }
            b[i] = v / self.l[i][i];
        }
    }
}

/// One stage of the QP.
#[derive(Debug, Clone)]
pub struct Stage {
    pub a: MatXX,
    pub b: MatXU,
    pub c: VecX,
    /// Which feet carry force (their columns of `b` are used, the others must be zero).
    pub stance: [bool; MAX_FEET],
    /// Diagonal state weight and linear state cost of xₖ (unused for k = 0: x₀ is fixed).
    pub q: VecX,
    pub qv: VecX,
    /// Linear force cost (the quadratic one is [`CentroidalQp::r`] on every stance force).
    pub rv: VecU,
}

/// The MPC QP: stages 0..N−1 plus the terminal cost on x_N.
#[derive(Debug, Clone)]
pub struct CentroidalQp {
    pub x0: VecX,
    pub stages: Vec<Stage>,
    pub q_terminal: VecX,
    pub qv_terminal: VecX,
    /// Force weight (> 0).
    pub r: f64,
    pub friction: f64,
    pub f_max: f64,
    /// The fresh start lifts every stance foot's normal force to at least this and pulls its
    /// tangential force to 90 % of the cone, so the starting slacks are s = T f exactly and
    /// well inside (the previous solution's forces lie on cone boundaries and near zero at
    /// lift-off, and starting there cost the first iterations short steps).
    pub f_floor: f64,
}

/// Termination and step settings (the tolerances mean what the planner's
/// [`IpmSettings`](locoman_planner::qp::IpmSettings) fields of the same names mean).
#[derive(Debug, Clone, PartialEq)]
pub struct IpmOptions {
    pub max_iter: usize,
    pub tol_feas: f64,
    pub tol_gap_abs: f64,
    pub tol_gap_rel: f64,
    pub step_fraction: f64,
    /// Barrier parameter of the warm start's centring (slack × multiplier per cone).
    pub warm_mu: f64,
    /// Barrier parameter of the fresh start's central point.
    pub start_mu: f64,
}

/// How a solve ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum IpmStatus {
    Solved,
    /// Stopped at the iteration limit within 100× of the tolerances.
    AlmostSolved,
    MaxIterations,
    /// A factorisation failed or an iterate became non-finite.
    NumericalError,
}

/// The previous solution as a starting point (per stage of the new QP; `None` entries start
/// cold).
#[derive(Debug, Clone, Default)]
pub struct WarmStart {
    /// Per stage k: the force inputs uₖ, and per foot the cone slack and multiplier
    /// (s_c, λ_c, s_o, λ_o) if that foot was in stance there.
    pub u: Vec<VecU>,
    pub duals: Vec<[Option<FootDuals>; MAX_FEET]>,
    /// Per stage k: the multiplier of the dynamics row that defines xₖ₊₁.
    pub pi: Vec<VecX>,
}

/// Slack and multiplier of one foot's friction cone and normal-force bound.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FootDuals {
    pub s_cone: Vector3<f64>,
    pub l_cone: Vector3<f64>,
    pub s_bound: f64,
    pub l_bound: f64,
}

/// Per-foot iterate, scaling and step.
#[derive(Debug, Clone, Copy)]
struct Foot {
    sc: Vector3<f64>,
    lc: Vector3<f64>,
    so: f64,
    lo: f64,
    // Residuals r = G f + s − h.
    rc: Vector3<f64>,
    ro: f64,
    // Nesterov–Todd scaling: W (symmetric), W⁻¹, v = W λ = W⁻¹ s; orthant w = √(s/λ).
    w: Matrix3<f64>,
    winv: Matrix3<f64>,
    v: Vector3<f64>,
    wo: f64,
    vo: f64,
    // Complementarity right-hand sides.
    dc: Vector3<f64>,
    d_o: f64,
    // Step.
    dsc: Vector3<f64>,
    dlc: Vector3<f64>,
    dso: f64,
    dlo: f64,
}

impl Default for Foot {
    fn default() -> Self {
        Foot {
            sc: Vector3::new(1.0, 0.0, 0.0),
            lc: Vector3::new(1.0, 0.0, 0.0),
            so: 1.0,
            lo: 1.0,
            rc: Vector3::zeros(),
            ro: 0.0,
            w: Matrix3::identity(),
            winv: Matrix3::identity(),
            v: Vector3::new(1.0, 0.0, 0.0),
            wo: 1.0,
            vo: 1.0,
            dc: Vector3::zeros(),
            d_o: 0.0,
            dsc: Vector3::zeros(),
            dlc: Vector3::zeros(),
            dso: 0.0,
            dlo: 0.0,
        }
    }
}

/// The solver with its buffers (reused across solves of the same horizon length).
#[derive(Default)]
pub struct CentroidalIpm {
    x: Vec<VecX>,
    u: Vec<VecU>,
    /// π_k: multiplier of the dynamics row that defines x_k (k ≥ 1; index 0 unused).
    pi: Vec<VecX>,
    feet: Vec<[Foot; MAX_FEET]>,
    rdyn: Vec<VecX>,
    rx: Vec<VecX>,
    ru: Vec<VecU>,
    qu: Vec<VecU>,
    // Riccati factors.
    p_mat: Vec<MatXX>,
    p_vec: Vec<VecX>,
    factors: Vec<StageFactor>,
    // Direction.
    dx: Vec<VecX>,
    du: Vec<VecU>,
    dpi: Vec<VecX>,
    /// Iterations of the last solve.
    pub iterations: usize,
}

/// Residual norms of the current iterate.
struct Residuals {
    primal: f64,
    dual: f64,
    gap: f64,
    objective: f64,
    scale_p: f64,
    scale_d: f64,
}

/// T f = (μ f_z, f_x, f_y).
fn t_apply(mu: f64, f: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(mu * f.z, f.x, f.y)
}

/// Tᵀ w.
fn t_transpose(mu: f64, w: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(w.y, w.z, mu * w.x)
}

/// The matrix T.
fn t_matrix(mu: f64) -> Matrix3<f64> {
    Matrix3::new(0.0, 0.0, mu, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0)
}

/// x₀² − ‖x₁‖² (the cone's "determinant").
fn soc_det(x: &Vector3<f64>) -> f64 {
    x.x * x.x - x.y * x.y - x.z * x.z
}

/// Jordan product u ∘ w = (uᵀw, u₀ w₁ + w₀ u₁).
fn jordan(u: &Vector3<f64>, w: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(u.dot(w), u.x * w.y + w.x * u.y, u.x * w.z + w.x * u.z)
}

/// x with v ∘ x = d (v in the cone interior).
fn jordan_div(v: &Vector3<f64>, d: &Vector3<f64>) -> Vector3<f64> {
    let eta = soc_det(v);
    let x0 = (v.x * d.x - v.y * d.y - v.z * d.z) / eta;
    Vector3::new(x0, (d.y - x0 * v.y) / v.x, (d.z - x0 * v.z) / v.x)
}

/// Largest α ≤ cap with x + α d in the second-order cone (x in its interior).
fn soc_step(x: &Vector3<f64>, d: &Vector3<f64>, cap: f64) -> f64 {
    // f(α) = a α² + b α + c, c > 0: the first positive root is the boundary.
    let a = soc_det(d);
    let b = 2.0 * (x.x * d.x - x.y * d.y - x.z * d.z);
    let c = soc_det(x).max(0.0);
    let mut alpha = cap;
    if a.abs() <= 1e-14 * (b.abs() + c) {
        if b < 0.0 {
            alpha = alpha.min(-c / b);
        }
    } else {
        let disc = b * b - 4.0 * a * c;
        if disc >= 0.0 {
            let sq = disc.sqrt();
            // Stable roots.
            let qq = -0.5 * (b + b.signum() * sq);
            for r in [qq / a, if qq != 0.0 { c / qq } else { f64::INFINITY }] {
                if r > 0.0 {
                    alpha = alpha.min(r);
                }
            }
        }
    }
    // The negative nappe: x₀ + α d₀ must stay ≥ 0.
    if d.x < 0.0 {
        alpha = alpha.min(-x.x / d.x);
    }
    alpha
}

/// Nesterov–Todd scaling of one cone pair (both interior): (W, W⁻¹, v = W λ).
fn nt_scaling(s: &Vector3<f64>, l: &Vector3<f64>) -> (Matrix3<f64>, Matrix3<f64>, Vector3<f64>) {
    let ns = soc_det(s).max(f64::MIN_POSITIVE).sqrt();
    let nl = soc_det(l).max(f64::MIN_POSITIVE).sqrt();
    let sb = s / ns;
    let lb = l / nl;
    let gamma = ((1.0 + sb.dot(&lb)) / 2.0).max(f64::MIN_POSITIVE).sqrt();
    let jl = Vector3::new(lb.x, -lb.y, -lb.z);
    // The NT point's square: w̄ = (s̄ + J λ̄)/(2γ); the scaling uses its Jordan square root
    // (w̄ + e)/√(2(w̄₀ + 1)), which keeps wᵀJw = 1 (CVXOPT's `compute_scaling`).
    let mut wb = (sb + jl) / (2.0 * gamma);
    wb.x += 1.0;
    wb /= (2.0 * wb.x).sqrt();
    let beta = (ns / nl).sqrt();
    let j = Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, -1.0));
    let w = (wb * wb.transpose() * 2.0 - j) * beta;
    let jw = j * wb;
    let winv = (jw * jw.transpose() * 2.0 - j) / beta;
    let v = w * l;
    (w, winv, v)
}

impl CentroidalIpm {
    pub fn new() -> Self {
        CentroidalIpm::default()
    }

    fn resize(&mut self, n: usize) {
        if self.u.len() == n {
            return;
        }
        self.x = vec![VecX::zeros(); n + 1];
        self.u = vec![VecU::zeros(); n];
        self.pi = vec![VecX::zeros(); n + 1];
        self.feet = vec![[Foot::default(); MAX_FEET]; n];
        self.rdyn = vec![VecX::zeros(); n];
        self.rx = vec![VecX::zeros(); n + 1];
        self.ru = vec![VecU::zeros(); n];
        self.qu = vec![VecU::zeros(); n];
        self.p_mat = vec![MatXX::zeros(); n + 1];
        self.p_vec = vec![VecX::zeros(); n + 1];
        self.factors = vec![StageFactor::default(); n];
        self.dx = vec![VecX::zeros(); n + 1];
        self.du = vec![VecU::zeros(); n];
        self.dpi = vec![VecX::zeros(); n + 1];
    }

    /// The solution: states x₀..=x_N.
    pub fn states(&self) -> &[VecX] {
        &self.x
    }

    /// The solution: inputs u₀..u_{N−1} (zero in swing).
    pub fn inputs(&self) -> &[VecU] {
        &self.u
    }

    /// The solution's dynamics multipliers π₁..=π_N (per stage k, that of xₖ₊₁).
    pub fn dynamics_multipliers(&self) -> &[VecX] {
        &self.pi[1..]
    }

    /// The solution's slacks and multipliers, to warm-start the next solve.
    pub fn duals(&self, qp: &CentroidalQp) -> Vec<[Option<FootDuals>; MAX_FEET]> {
        qp.stages
            .iter()
            .zip(&self.feet)
            .map(|(st, feet)| {
                std::array::from_fn(|j| {
                    st.stance[j].then(|| FootDuals {
                        s_cone: feet[j].sc,
                        l_cone: feet[j].lc,
                        s_bound: feet[j].so,
                        l_bound: feet[j].lo,
                    })
                })
            })
            .collect()
    }

    /// Solve `qp` from `start` (per-stage inputs, and optionally duals).
    pub fn solve(&mut self, qp: &CentroidalQp, start: &WarmStart, opt: &IpmOptions) -> IpmStatus {
        let n = qp.stages.len();
        self.resize(n);
        self.initialize(qp, start, opt);
        let m: f64 = qp
            .stages
            .iter()
            .map(|s| 2.0 * s.stance.iter().filter(|&&a| a).count() as f64)
            .sum();
        let mut best = IpmStatus::MaxIterations;
        for it in 0..=opt.max_iter {
            self.iterations = it;
            let r = self.residuals(qp);
            if !(r.primal.is_finite() && r.dual.is_finite() && r.gap.is_finite()) {
                return IpmStatus::NumericalError;
            }
            let gap_tol = opt.tol_gap_abs.max(opt.tol_gap_rel * r.objective.abs());
            let merit = (r.primal / (opt.tol_feas * r.scale_p))
                .max(r.dual / (opt.tol_feas * r.scale_d))
                .max(r.gap / gap_tol);
            if merit <= 1.0 {
                return IpmStatus::Solved;
            }
            if it == opt.max_iter {
                if merit <= 100.0 {
                    best = IpmStatus::AlmostSolved;
                }
                break;
            }
            self.scaling(qp);
            if !self.factor(qp) {
                return IpmStatus::NumericalError;
            }
            // Predictor: d = v ∘ v.
            for (st, feet) in qp.stages.iter().zip(self.feet.iter_mut()) {
                for (j, f) in feet.iter_mut().enumerate() {
                    if st.stance[j] {
                        f.dc = jordan(&f.v, &f.v);
                        f.d_o = f.vo * f.vo;
                    }
                }
            }
            self.newton(qp);
            let alpha_aff = self.max_step(qp, 1.0);
            let mu = if m > 0.0 { r.gap / m } else { 0.0 };
            let sigma = (1.0 - alpha_aff).clamp(0.0, 1.0).powi(3);
            // Corrector: d = v ∘ v − σμe + (W⁻¹Δs_a) ∘ (WΔλ_a).
            for (st, feet) in qp.stages.iter().zip(self.feet.iter_mut()) {
                for (j, f) in feet.iter_mut().enumerate() {
                    if st.stance[j] {
                        let mut d = jordan(&f.v, &f.v) + jordan(&(f.winv * f.dsc), &(f.w * f.dlc));
                        d.x -= sigma * mu;
                        f.dc = d;
                        f.d_o = f.vo * f.vo - sigma * mu + f.dso * f.dlo;
                    }
                }
            }
            self.newton(qp);
            let alpha = (opt.step_fraction * self.max_step(qp, 1e6)).min(1.0);
            for k in 0..n {
                self.x[k + 1] += alpha * self.dx[k + 1];
                self.pi[k + 1] += alpha * self.dpi[k + 1];
                self.u[k] += alpha * self.du[k];
                for (j, f) in self.feet[k].iter_mut().enumerate() {
                    if qp.stages[k].stance[j] {
                        f.sc += alpha * f.dsc;
                        f.lc += alpha * f.dlc;
                        f.so += alpha * f.dso;
                        f.lo += alpha * f.dlo;
                    }
                }
            }
        }
        best
    }

    /// Starting point: the given inputs, states rolled out through the dynamics, zero dynamics
    /// multipliers; slacks from the inputs pushed into the cone interior, multipliers on the
    /// central path (s ∘ λ = μ e) — with the previous solution's slacks and multipliers where
    /// the warm start has them.
    fn initialize(&mut self, qp: &CentroidalQp, start: &WarmStart, opt: &IpmOptions) {
        let mu = qp.friction;
        self.x[0] = qp.x0;
        let fz_min = qp.f_floor.clamp(f64::MIN_POSITIVE, 0.5 * qp.f_max);
        for (k, st) in qp.stages.iter().enumerate() {
            let mut u = start.u.get(k).copied().unwrap_or_else(VecU::zeros);
            for j in 0..MAX_FEET {
                let mut f = u.fixed_rows_mut::<3>(3 * j);
                if !st.stance[j] {
                    f.fill(0.0);
                    continue;
                }
                // Into the cone's interior: the starting slacks are then s = T f exactly.
                f[2] = f[2].max(fz_min).min(qp.f_max - fz_min);
                let tangential = (f[0] * f[0] + f[1] * f[1]).sqrt();
                let cap = 0.9 * mu * f[2];
                if tangential > cap {
                    f[0] *= cap / tangential;
                    f[1] *= cap / tangential;
                }
            }
            self.u[k] = u;
            self.x[k + 1] = st.a * self.x[k] + st.b * u + st.c;
            self.pi[k + 1] = start.pi.get(k).copied().unwrap_or_else(VecX::zeros);
            let warm = start.duals.get(k);
            for j in 0..MAX_FEET {
                if !st.stance[j] {
                    continue;
                }
                let f = Vector3::new(u[3 * j], u[3 * j + 1], u[3 * j + 2]);
                let foot = &mut self.feet[k][j];
                if let Some(Some(d)) = warm.map(|w| w[j]) {
                    // Previous slacks and multipliers, re-centred at warm_mu: keep the
                    // direction of each, move towards the central path.
                    let (sc, lc) = centre(&d.s_cone, &d.l_cone, opt.warm_mu);
                    foot.sc = sc;
                    foot.lc = lc;
                    let so = d.s_bound.max(1e-8);
                    foot.so = so;
                    foot.lo = (d.l_bound.max(0.0) + opt.warm_mu / so).max(opt.warm_mu / so);
                    continue;
                }
                // Fresh: s = T f (inside, see `f_floor`), λ = μ₀ s⁻¹ on the central path.
                let sc = t_apply(mu, &f);
                let margin = fz_min;
                let mu0 = opt.start_mu;
                let det = soc_det(&sc);
                foot.sc = sc;
                foot.lc = Vector3::new(sc.x, -sc.y, -sc.z) * (mu0 / det);
                foot.so = (qp.f_max - f.z).max(margin);
                foot.lo = mu0 / foot.so;
            }
        }
    }

    fn residuals(&mut self, qp: &CentroidalQp) -> Residuals {
        let n = qp.stages.len();
        let mu = qp.friction;
        let mut primal = 0.0_f64;
        let mut dual = 0.0_f64;
        let mut gap = 0.0;
        let mut objective = 0.0;
        let mut scale_p = 1.0_f64;
        let mut scale_d = 1.0_f64;
        for k in 0..n {
            let st = &qp.stages[k];
            let x1 = self.x[k + 1];
            let rd = st.a * self.x[k] + st.b * self.u[k] + st.c - x1;
            primal = primal.max(rd.amax());
            self.rdyn[k] = rd;
            scale_p = scale_p.max(x1.amax()).max(self.u[k].amax());
            // Stationarity in u.
            let mut ru = st.b.transpose() * self.pi[k + 1];
            for j in 0..MAX_FEET {
                let o = 3 * j;
                if !st.stance[j] {
                    for i in 0..3 {
                        ru[o + i] = self.u[k][o + i];
                    }
                    continue;
                }
                let f = Vector3::new(self.u[k][o], self.u[k][o + 1], self.u[k][o + 2]);
                let foot = &mut self.feet[k][j];
                let mut g = f * qp.r + Vector3::new(st.rv[o], st.rv[o + 1], st.rv[o + 2]);
                objective += 0.5 * qp.r * f.norm_squared()
                    + f.dot(&Vector3::new(st.rv[o], st.rv[o + 1], st.rv[o + 2]));
                scale_d = scale_d.max(g.amax());
                g -= t_transpose(mu, &foot.lc);
                g.z += foot.lo;
                for i in 0..3 {
                    ru[o + i] += g[i];
                }
                foot.rc = foot.sc - t_apply(mu, &f);
                foot.ro = f.z + foot.so - qp.f_max;
                primal = primal.max(foot.rc.amax()).max(foot.ro.abs());
                gap += foot.sc.dot(&foot.lc) + foot.so * foot.lo;
            }
            dual = dual.max(ru.amax());
            self.ru[k] = ru;
        }
        // Stationarity in x_k, k = 1..N.
        for k in 1..=n {
            let (q, qv) = if k < n {
                (&qp.stages[k].q, &qp.stages[k].qv)
            } else {
                (&qp.q_terminal, &qp.qv_terminal)
            };
            let x = &self.x[k];
            let hx = q.component_mul(x);
            objective += 0.5 * hx.dot(x) + qv.dot(x);
            scale_d = scale_d.max(hx.amax()).max(qv.amax());
            let mut rx = hx + qv - self.pi[k];
            if k < n {
                rx += qp.stages[k].a.transpose() * self.pi[k + 1];
            }
            dual = dual.max(rx.amax());
            self.rx[k] = rx;
        }
        Residuals {
            primal,
            dual,
            gap,
            objective,
            scale_p,
            scale_d,
        }
    }

    /// Nesterov–Todd scaling of every stance foot.
    fn scaling(&mut self, qp: &CentroidalQp) {
        for (st, feet) in qp.stages.iter().zip(self.feet.iter_mut()) {
            for (j, f) in feet.iter_mut().enumerate() {
                if st.stance[j] {
                    let (w, winv, v) = nt_scaling(&f.sc, &f.lc);
                    f.w = w;
                    f.winv = winv;
                    f.v = v;
                    f.wo = (f.so / f.lo).sqrt();
                    f.vo = (f.so * f.lo).sqrt();
                }
            }
        }
    }

    /// Riccati factorisation of the Newton system's LQ problem (the barrier Hessians folded
    /// into the input Hessians).
    fn factor(&mut self, qp: &CentroidalQp) -> bool {
        let n = qp.stages.len();
        let mu = qp.friction;
        let t = t_matrix(mu);
        self.p_mat[n] = MatXX::from_diagonal(&qp.q_terminal);
        for k in (0..n).rev() {
            let st = &qp.stages[k];
            let fac = &mut self.factors[k];
            // Active inputs and the barrier-augmented input Hessian's diagonal blocks.
            let mut na = 0;
            let mut blocks = [Matrix3::zeros(); MAX_FEET];
            for j in 0..MAX_FEET {
                if !st.stance[j] {
                    continue;
                }
                for i in 0..3 {
                    fac.act[na] = 3 * j + i;
                    na += 1;
                }
                let f = &self.feet[k][j];
                let wt = f.winv * t;
                let mut h = wt.transpose() * wt;
                for i in 0..3 {
                    h[(i, i)] += qp.r;
                }
                h[(2, 2)] += f.lo / f.so;
                blocks[j] = h;
            }
            fac.na = na;
            let p1 = &self.p_mat[k + 1];
            let pa = p1 * st.a;
            // P B over the active columns.
            let mut pb = [VecX::zeros(); NU];
            for a in 0..na {
                pb[a] = p1 * st.b.column(fac.act[a]);
            }
            // R̃ + BᵀPB (lower triangle), then its Cholesky factor in place.
            for a in 0..na {
                let ca = fac.act[a];
                for b in 0..=a {
                    let cb = fac.act[b];
                    let mut v = st.b.column(ca).dot(&pb[b]);
                    if ca / 3 == cb / 3 {
                        v += blocks[ca / 3][(ca % 3, cb % 3)];
                    }
                    fac.l[a][b] = v;
                }
            }
            for j in 0..na {
                let mut d = fac.l[j][j];
                for p in 0..j {
                    d -= fac.l[j][p] * fac.l[j][p];
                }
                if !(d > 0.0 && d.is_finite()) {
                    return false;
                }
                let d = d.sqrt();
                fac.l[j][j] = d;
                for i in j + 1..na {
                    let mut v = fac.l[i][j];
                    for p in 0..j {
                        v -= fac.l[i][p] * fac.l[j][p];
                    }
                    fac.l[i][j] = v / d;
                }
            }
            // BᵀPA = (PB)ᵀA and K = −(R̃ + BᵀPB)⁻¹ BᵀPA, column by column.
            for a in 0..na {
                let row = pb[a].transpose() * st.a;
                for i in 0..NX {
                    fac.rux[a][i] = row[i];
                }
            }
            let mut kk = [[0.0; NX]; NU];
            for a in 0..na {
                kk[a] = fac.rux[a].map(|v| -v);
            }
            fac.solve_rows(&mut kk);
            fac.k = kk;
            if k >= 1 {
                // P = Q + AᵀPA + (BᵀPA)ᵀ K.
                let mut p = st.a.transpose() * pa;
                for r in 0..NX {
                    for c in 0..NX {
                        let mut v = 0.0;
                        for a in 0..na {
                            v += fac.rux[a][r] * fac.k[a][c];
                        }
                        p[(r, c)] += v;
                    }
                    p[(r, r)] += qp.stages[k].q[r];
                }
                self.p_mat[k] = (p + p.transpose()) * 0.5;
            }
        }
        true
    }

    /// Solve the Newton system for the current complementarity right-hand sides (`dc`, `d_o`
    /// per foot) with the stored factorisation; fills the direction.
    fn newton(&mut self, qp: &CentroidalQp) {
        let n = qp.stages.len();
        let mu = qp.friction;
        // Linear input terms q̃ᵤ = rᵤ + Gᵀ W⁻¹ (W⁻¹ r − v \ d).
        for k in 0..n {
            let st = &qp.stages[k];
            let mut qu = self.ru[k];
            for j in 0..MAX_FEET {
                if !st.stance[j] {
                    continue;
                }
                let f = &self.feet[k][j];
                let o = 3 * j;
                let yc = f.winv * (f.winv * f.rc - jordan_div(&f.v, &f.dc));
                let g = -t_transpose(mu, &yc);
                let yo = (f.ro / f.wo - f.d_o / f.vo) / f.wo;
                qu[o] += g.x;
                qu[o + 1] += g.y;
                qu[o + 2] += g.z + yo;
            }
            self.qu[k] = qu;
        }
        // Backward vector pass.
        self.p_vec[n] = self.rx[n];
        for k in (0..n).rev() {
            let st = &qp.stages[k];
            let e = -self.rdyn[k];
            let pe = self.p_mat[k + 1] * e + self.p_vec[k + 1];
            let fac = &mut self.factors[k];
            let mut kff = [0.0; NU];
            for a in 0..fac.na {
                let c = fac.act[a];
                kff[a] = -(self.qu[k][c] + st.b.column(c).dot(&pe));
            }
            fac.solve(&mut kff);
            fac.kff = kff;
            if k >= 1 {
                let mut p = self.rx[k] + st.a.transpose() * pe;
                for a in 0..fac.na {
                    for i in 0..NX {
                        p[i] += fac.rux[a][i] * kff[a];
                    }
                }
                self.p_vec[k] = p;
            }
        }
        // Forward pass.
        self.dx[0].fill(0.0);
        for k in 0..n {
            let st = &qp.stages[k];
            let fac = &self.factors[k];
            let mut du = VecU::zeros();
            for a in 0..fac.na {
                let mut v = fac.kff[a];
                for i in 0..NX {
                    v += fac.k[a][i] * self.dx[k][i];
                }
                du[fac.act[a]] = v;
            }
            let dx1 = st.a * self.dx[k] + st.b * du - self.rdyn[k];
            self.dpi[k + 1] = self.p_mat[k + 1] * dx1 + self.p_vec[k + 1];
            self.du[k] = du;
            self.dx[k + 1] = dx1;
            for j in 0..MAX_FEET {
                if !st.stance[j] {
                    continue;
                }
                let o = 3 * j;
                let df = Vector3::new(du[o], du[o + 1], du[o + 2]);
                let f = &mut self.feet[k][j];
                // Δs = −r − G Δf (G_c = −T, G_o = e_zᵀ); Δλ from W⁻¹Δs + WΔλ = −v \ d.
                f.dsc = t_apply(mu, &df) - f.rc;
                f.dlc = -f.winv * (jordan_div(&f.v, &f.dc) + f.winv * f.dsc);
                f.dso = -f.ro - df.z;
                f.dlo = -(f.d_o / f.vo + f.dso / f.wo) / f.wo;
            }
        }
    }

    /// Largest step ≤ cap keeping every slack and multiplier in its cone.
    fn max_step(&self, qp: &CentroidalQp, cap: f64) -> f64 {
        let mut alpha = cap;
        for (st, feet) in qp.stages.iter().zip(&self.feet) {
            for (j, f) in feet.iter().enumerate() {
                if !st.stance[j] {
                    continue;
                }
                alpha = soc_step(&f.sc, &f.dsc, alpha);
                alpha = soc_step(&f.lc, &f.dlc, alpha);
                if f.dso < 0.0 {
                    alpha = alpha.min(-f.so / f.dso);
                }
                if f.dlo < 0.0 {
                    alpha = alpha.min(-f.lo / f.dlo);
                }
            }
        }
        alpha
    }
}

/// A cone pair moved towards the central path at `mu`: s keeps its direction (pushed inside
/// if on the boundary), λ becomes the blend of its own value and μ s⁻¹.
fn centre(s: &Vector3<f64>, l: &Vector3<f64>, mu: f64) -> (Vector3<f64>, Vector3<f64>) {
    let mut s = *s;
    let tail = (s.y * s.y + s.z * s.z).sqrt();
    let margin = (1e-3 * s.x.abs()).max(1e-6);
    if s.x - tail < margin {
        s.x = tail + margin;
    }
    let sinv = Vector3::new(s.x, -s.y, -s.z) / soc_det(&s);
    let mut l = *l;
    let ltail = (l.y * l.y + l.z * l.z).sqrt();
    if l.x - ltail < 0.0 {
        l.x = ltail;
    }
    (s, l + sinv * mu)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nt_scaling_maps_both_points_to_the_same_scaled_point() {
        let s = Vector3::new(3.0, 1.0, 0.5);
        let l = Vector3::new(2.0, -0.3, 1.2);
        let (w, winv, v) = nt_scaling(&s, &l);
        assert!((winv * s - v).amax() < 1e-12, "{} vs {}", winv * s, v);
        assert!((w * winv - Matrix3::identity()).amax() < 1e-12);
        assert!((w - w.transpose()).amax() < 1e-12);
    }

    #[test]
    fn jordan_division_inverts_the_product() {
        let v = Vector3::new(2.0, 0.5, -0.7);
        let x = Vector3::new(-0.3, 1.1, 0.4);
        let d = jordan(&v, &x);
        assert!((jordan_div(&v, &d) - x).amax() < 1e-12);
    }

    #[test]
    fn cone_step_stops_at_the_boundary() {
        let x = Vector3::new(1.0, 0.0, 0.0);
        let d = Vector3::new(0.0, 1.0, 0.0);
        assert!((soc_step(&x, &d, 10.0) - 1.0).abs() < 1e-12);
        let d = Vector3::new(-1.0, 0.0, 0.0);
        assert!((soc_step(&x, &d, 10.0) - 1.0).abs() < 1e-12);
        // Moving inwards never stops.
        let d = Vector3::new(1.0, 0.5, 0.0);
        assert_eq!(soc_step(&x, &d, 10.0), 10.0);
    }
}

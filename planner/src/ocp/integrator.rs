//! One shooting interval: explicit Runge–Kutta of `ẋ = f(x, u)` with `u` held constant, and
//! the sensitivities `A = ∂x⁺/∂x`, `B = ∂x⁺/∂u` by the chain rule through every stage.
//!
//! RK2 is Heun's method (OCS2's default for multiple shooting); RK4 the classical scheme. Each
//! stage's `(x, u)` Jacobian is `∂k_s = ∂f(x_s) · [∂x_s/∂x, ∂x_s/∂u] + [0, ∂f/∂u]`.
//!
//! Stiff objects: the smoothed stiction `tanh(v/ε)` of an object makes `∂v̇_o/∂v_o` as large
//! as `f'(0)/I` (640 1/s for the valve with ε = 0.05 rad/s), far outside explicit RK2's
//! stability interval `dt·λ ≤ 2` at `dt = 0.05 s`. When `dt·λ > 2` (λ from
//! [`CentroidalModel::object_stiffness`], fixed per model) the object's `(q_o, v_o)` are
//! re-integrated inside the interval with `m = ⌈dt·λ⌉` Heun substeps of `h = dt/m`, the robot
//! frozen at the interval's start (end-effector positions of `stages[0]`, `u` constant), and
//! their rows of `x⁺`, `A`, `B` replaced by the substeps' result, chain-ruled exactly. The
//! robot's rows are the plain scheme's (they do not depend on the object state). Non-stiff
//! objects (`dt·λ ≤ 2`) keep the plain scheme unchanged.
//!
//! Invariant: [`Shooting::step`] leaves the result in `x_next`, `a`, `b`; the node evaluation
//! at the interval's start (`stages[0]`) is kept for the contact terms at that node.

use nalgebra::{DMatrix, DVector};

use super::OcpError;
use super::centroidal::{CentroidalModel, Derivatives, ModelWorkspace, NodeEval, ObjectLoad};

/// The integration scheme of each shooting interval (compiler data, part of a structure).
pub use locoman_compiler::ocp::Scheme;

/// Workspace and result of one interval.
#[derive(Clone, Debug)]
pub struct Shooting {
    /// Model evaluations at each Runge–Kutta stage; `stages[0]` is at `(x, u)`.
    pub stages: Vec<NodeEval>,
    /// `x⁺`.
    pub x_next: DVector<f64>,
    /// `∂x⁺/∂x`.
    pub a: DMatrix<f64>,
    /// `∂x⁺/∂u`.
    pub b: DMatrix<f64>,
    xs: DVector<f64>,
    dxs_dx: DMatrix<f64>,
    dxs_du: DMatrix<f64>,
    dk_dx: Vec<DMatrix<f64>>,
    dk_du: Vec<DMatrix<f64>>,
    stiffness: f64,
    sub: NodeEval,
    zx: DMatrix<f64>,
    zu: DMatrix<f64>,
    z2x: DMatrix<f64>,
    z2u: DMatrix<f64>,
    k1x: DMatrix<f64>,
    k1u: DMatrix<f64>,
    k2x: DMatrix<f64>,
    k2u: DMatrix<f64>,
}

impl Shooting {
    /// Allocate for `model`.
    pub fn new(model: &CentroidalModel) -> Self {
        let (nx, nu) = (model.layout().nx(), model.layout().nu());
        Shooting {
            stages: (0..4).map(|_| model.node_eval()).collect(),
            x_next: DVector::zeros(nx),
            a: DMatrix::zeros(nx, nx),
            b: DMatrix::zeros(nx, nu),
            xs: DVector::zeros(nx),
            dxs_dx: DMatrix::zeros(nx, nx),
            dxs_du: DMatrix::zeros(nx, nu),
            dk_dx: (0..4).map(|_| DMatrix::zeros(nx, nx)).collect(),
            dk_du: (0..4).map(|_| DMatrix::zeros(nx, nu)).collect(),
            stiffness: model.object_stiffness(),
            sub: model.node_eval(),
            zx: DMatrix::zeros(0, 0),
            zu: DMatrix::zeros(0, 0),
            z2x: DMatrix::zeros(0, 0),
            z2u: DMatrix::zeros(0, 0),
            k1x: DMatrix::zeros(0, 0),
            k1u: DMatrix::zeros(0, 0),
            k2x: DMatrix::zeros(0, 0),
            k2u: DMatrix::zeros(0, 0),
        }
    }

    /// Number of object substeps per interval of length `dt` (1: the plain scheme).
    pub fn object_substeps(&self, dt: f64) -> usize {
        let r = dt * self.stiffness;
        if r > 2.0 { r.ceil() as usize } else { 1 }
    }

    /// Integrate one interval of length `dt` from `(x, u)`; with `deriv = First` also `A`, `B`
    /// (and the model Jacobians at the start node).
    #[allow(clippy::too_many_arguments)]
    pub fn step(
        &mut self,
        model: &CentroidalModel,
        ws: &mut ModelWorkspace,
        scheme: Scheme,
        x: &DVector<f64>,
        u: &DVector<f64>,
        dt: f64,
        deriv: Derivatives,
    ) -> Result<(), OcpError> {
        self.step_with(model, ws, scheme, x, u, &[], dt, deriv)
    }

    /// [`Self::step`] with the mode's active object contacts driving the object.
    #[allow(clippy::too_many_arguments)]
    pub fn step_with(
        &mut self,
        model: &CentroidalModel,
        ws: &mut ModelWorkspace,
        scheme: Scheme,
        x: &DVector<f64>,
        u: &DVector<f64>,
        loads: &[ObjectLoad],
        dt: f64,
        deriv: Derivatives,
    ) -> Result<(), OcpError> {
        // (c_s, weight_s): stage s is evaluated at x + c_s·dt·k_{s−1}.
        let (cs, ws_): (&[f64], &[f64]) = match scheme {
            Scheme::Rk2 => (&[0.0, 1.0], &[0.5, 0.5]),
            Scheme::Rk4 => (
                &[0.0, 0.5, 0.5, 1.0],
                &[1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0],
            ),
        };
        let first = deriv == Derivatives::First;
        self.x_next.copy_from(x);
        if first {
            self.a.fill_with_identity();
            self.b.fill(0.0);
        }
        for s in 0..cs.len() {
            self.xs.copy_from(x);
            if s > 0 {
                self.xs.axpy(cs[s] * dt, &self.stages[s - 1].f, 1.0);
            }
            model.evaluate_with(
                ws,
                self.xs.as_slice(),
                u.as_slice(),
                loads,
                deriv,
                &mut self.stages[s],
            )?;
            self.x_next.axpy(ws_[s] * dt, &self.stages[s].f, 1.0);
            if !first {
                continue;
            }
            let st = &self.stages[s];
            if s == 0 {
                self.dk_dx[0].copy_from(&st.fx);
                self.dk_du[0].copy_from(&st.fu);
            } else {
                // ∂x_s/∂x = I + c dt ∂k_{s−1}/∂x, ∂x_s/∂u = c dt ∂k_{s−1}/∂u.
                let c = cs[s] * dt;
                self.dxs_dx.copy_from(&self.dk_dx[s - 1]);
                self.dxs_dx *= c;
                for i in 0..self.dxs_dx.nrows() {
                    self.dxs_dx[(i, i)] += 1.0;
                }
                self.dxs_du.copy_from(&self.dk_du[s - 1]);
                self.dxs_du *= c;
                self.dk_dx[s].gemm(1.0, &st.fx, &self.dxs_dx, 0.0);
                self.dk_du[s].copy_from(&st.fu);
                self.dk_du[s].gemm(1.0, &st.fx, &self.dxs_du, 1.0);
            }
            let w = ws_[s] * dt;
            self.a.zip_apply(&self.dk_dx[s], |a, d| *a += w * d);
            self.b.zip_apply(&self.dk_du[s], |a, d| *a += w * d);
        }
        let m = self.object_substeps(dt);
        if m > 1 {
            self.object_substep(model, x, u, loads, dt, m, deriv)?;
        }
        Ok(())
    }

    /// Replace the object rows of `x⁺`, `A`, `B` by `m` Heun substeps (module doc).
    #[allow(clippy::too_many_arguments)]
    fn object_substep(
        &mut self,
        model: &CentroidalModel,
        x: &DVector<f64>,
        u: &DVector<f64>,
        loads: &[ObjectLoad],
        dt: f64,
        m: usize,
        deriv: Derivatives,
    ) -> Result<(), OcpError> {
        let lay = model.layout();
        let (oq, nz, nx, nu) = (lay.object_q(), 2 * lay.no, lay.nx(), lay.nu());
        let first = deriv == Derivatives::First;
        let h = dt / m as f64;
        let st0 = &self.stages[0];
        for e in 0..st0.ee_pos.len() {
            self.sub.ee_pos[e] = st0.ee_pos[e];
            if first {
                self.sub.ee_pos_x[e].copy_from(&st0.ee_pos_x[e]);
            }
        }
        if first && self.zx.shape() != (nz, nx) {
            for mat in [&mut self.zx, &mut self.z2x, &mut self.k1x, &mut self.k2x] {
                *mat = DMatrix::zeros(nz, nx);
            }
            for mat in [&mut self.zu, &mut self.z2u, &mut self.k1u, &mut self.k2u] {
                *mat = DMatrix::zeros(nz, nu);
            }
        }
        // z = object part of xs; robot part of xs frozen at x.
        self.xs.copy_from(x);
        if first {
            self.zx.fill(0.0);
            for i in 0..nz {
                self.zx[(i, oq + i)] = 1.0;
            }
            self.zu.fill(0.0);
        }
        let mut z = x.rows(oq, nz).into_owned();
        for _ in 0..m {
            // Stage 1 at z.
            self.xs.rows_mut(oq, nz).copy_from(&z);
            model.evaluate_object(
                self.xs.as_slice(),
                u.as_slice(),
                loads,
                deriv,
                &mut self.sub,
            )?;
            let k1 = self.sub.f.rows(oq, nz).into_owned();
            if first {
                rate_jacobians(
                    &self.sub,
                    oq,
                    nz,
                    &self.zx,
                    &self.zu,
                    &mut self.k1x,
                    &mut self.k1u,
                );
            }
            // Stage 2 at z + h k1.
            let z2 = &z + &k1 * h;
            self.xs.rows_mut(oq, nz).copy_from(&z2);
            model.evaluate_object(
                self.xs.as_slice(),
                u.as_slice(),
                loads,
                deriv,
                &mut self.sub,
            )?;
            let k2 = self.sub.f.rows(oq, nz).into_owned();
            if first {
                self.z2x.copy_from(&self.zx);
                add_scaled(&mut self.z2x, h, &self.k1x);
                self.z2u.copy_from(&self.zu);
                add_scaled(&mut self.z2u, h, &self.k1u);
                rate_jacobians(
                    &self.sub,
                    oq,
                    nz,
                    &self.z2x,
                    &self.z2u,
                    &mut self.k2x,
                    &mut self.k2u,
                );
                add_scaled(&mut self.zx, 0.5 * h, &self.k1x);
                add_scaled(&mut self.zx, 0.5 * h, &self.k2x);
                add_scaled(&mut self.zu, 0.5 * h, &self.k1u);
                add_scaled(&mut self.zu, 0.5 * h, &self.k2u);
            }
            z += (k1 + k2) * (0.5 * h);
        }
        self.x_next.rows_mut(oq, nz).copy_from(&z);
        if first {
            self.a.rows_mut(oq, nz).copy_from(&self.zx);
            self.b.rows_mut(oq, nz).copy_from(&self.zu);
        }
        Ok(())
    }
}

/// `∂k/∂x = F_r + G_z Z_x`, `∂k/∂u = F_u + G_z Z_u` for the object rate `k` at a substep point
/// whose object part has sensitivities `(Z_x, Z_u)` and whose robot part is `x` itself.
fn rate_jacobians(
    ev: &NodeEval,
    oq: usize,
    nz: usize,
    zx: &DMatrix<f64>,
    zu: &DMatrix<f64>,
    kx: &mut DMatrix<f64>,
    ku: &mut DMatrix<f64>,
) {
    let f = ev.fx.rows(oq, nz);
    kx.copy_from(&f);
    kx.columns_mut(oq, nz).fill(0.0);
    let gz = f.columns(oq, nz);
    kx.gemm(1.0, &gz, zx, 1.0);
    ku.copy_from(&ev.fu.rows(oq, nz));
    ku.gemm(1.0, &gz, zu, 1.0);
}

/// `a += w·d`.
fn add_scaled(a: &mut DMatrix<f64>, w: f64, d: &DMatrix<f64>) {
    a.zip_apply(d, |a, d| *a += w * d);
}

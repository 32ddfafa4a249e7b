//! One shooting interval: explicit Runge–Kutta of `ẋ = f(x, u)` with `u` held constant, and
//! the sensitivities `A = ∂x⁺/∂x`, `B = ∂x⁺/∂u` by the chain rule through every stage.
//!
//! RK2 is Heun's method (OCS2's default for multiple shooting); RK4 the classical scheme. Each
//! stage's `(x, u)` Jacobian is `∂k_s = ∂f(x_s) · [∂x_s/∂x, ∂x_s/∂u] + [0, ∂f/∂u]`.
//!
//! Invariant: [`Shooting::step`] leaves the result in `x_next`, `a`, `b`; the node evaluation
//! at the interval's start (`stages[0]`) is kept for the contact terms at that node.

use nalgebra::{DMatrix, DVector};

use super::OcpError;
use super::centroidal::{CentroidalModel, Derivatives, ModelWorkspace, NodeEval, ObjectLoad};

/// The integration scheme of each shooting interval.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum Scheme {
    /// Heun's method (2 model evaluations per interval).
    #[default]
    Rk2,
    /// Classical 4th-order Runge–Kutta (4 evaluations).
    Rk4,
}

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
        }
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
        Ok(())
    }
}

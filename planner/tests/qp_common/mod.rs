//! Seeded generator of random, strictly feasible QPs with the shape of one SQP step of the
//! robot (`shared/notes/clarabel-sizing.md`), shared by the tests and `benches/qp.rs`.
//!
//! Per stage: nx = 32 (momentum 6, base pose 6, joints 18, object 2), nu = 36 (4 foot forces,
//! arm wrench 6, joint velocities 18); dense dynamics `A = I + small`, `B` small; 12
//! stance-velocity equality rows; box bounds on the 18 joint velocities and 18 joint positions;
//! 10 one-sided collision rows; 4 friction cones of dimension 3 on the foot forces. Feasible by
//! construction around a reference trajectory; the cost pulls away from it so that bounds,
//! collision rows and cones become active at the optimum.

#![allow(dead_code)]

use locoman_planner::qp::{OcpQp, StageDims};
use nalgebra::{DMatrix, DVector};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

pub const NX: usize = 32;
pub const NU: usize = 36;
const JOINT_POS: std::ops::Range<usize> = 12..30;
const JOINT_VEL: std::ops::Range<usize> = 18..36;

fn mat(rng: &mut ChaCha8Rng, r: usize, c: usize, scale: f64) -> DMatrix<f64> {
    DMatrix::from_fn(r, c, |_, _| scale * rng.random_range(-1.0..1.0))
}

fn vec(rng: &mut ChaCha8Rng, n: usize, scale: f64) -> DVector<f64> {
    DVector::from_fn(n, |_, _| scale * rng.random_range(-1.0..1.0))
}

/// Options of the generator.
#[derive(Clone, Copy, Debug)]
pub struct GenOptions {
    /// Make the cost Hessian only positive semidefinite (rank-deficient input block).
    pub psd_only: bool,
    /// How far the cost's target lies from the feasible reference (activity of constraints).
    pub pull: f64,
    /// With `psd_only`: a diagonal weight put back on the arm wrench (0 = truly PSD).
    pub wrench_reg: f64,
}

impl Default for GenOptions {
    fn default() -> Self {
        GenOptions {
            psd_only: false,
            pull: 3.0,
            wrench_reg: 0.0,
        }
    }
}

pub fn dims(n: usize) -> Vec<StageDims> {
    (0..=n)
        .map(|k| {
            let terminal = k == n;
            StageDims {
                nx: NX,
                nu: if terminal { 0 } else { NU },
                n_eq: if terminal { 0 } else { 12 },
                n_ineq: 10,
                x_bounded: JOINT_POS.collect(),
                u_bounded: if terminal {
                    vec![]
                } else {
                    JOINT_VEL.collect()
                },
                cones: if terminal { vec![] } else { vec![3; 4] },
            }
        })
        .collect()
}

/// A random robot-shaped QP with `n` intervals.
pub fn robot_qp(n: usize, seed: u64) -> OcpQp {
    robot_qp_with(n, seed, GenOptions::default())
}

pub fn robot_qp_with(n: usize, seed: u64, opt: GenOptions) -> OcpQp {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut qp = OcpQp::new(&dims(n)).expect("generator structure is valid");
    // Reference trajectory: strictly feasible for all stage constraints.
    let mut xs: Vec<DVector<f64>> = Vec::with_capacity(n + 1);
    let mut us: Vec<DVector<f64>> = Vec::with_capacity(n);
    xs.push(vec(&mut rng, NX, 1.0));
    for k in 0..=n {
        if k < n {
            let mut u = vec(&mut rng, NU, 1.0);
            for f in 0..4 {
                let fz = rng.random_range(5.0..20.0);
                let ang: f64 = rng.random_range(0.0..std::f64::consts::TAU);
                let rad = 0.5 * rng.random_range(0.0..0.6) * fz;
                u[3 * f] = rad * ang.cos();
                u[3 * f + 1] = rad * ang.sin();
                u[3 * f + 2] = fz;
            }
            us.push(u);
        }
        let st = &mut qp.stages[k];
        let nu = st.nu();
        let nz = NX + nu;
        // Cost: dense PSD Hessian (PD unless psd_only), target pulled away from the reference.
        let m = mat(&mut rng, nz, nz, 1.0);
        let mut h = &m * m.transpose() / nz as f64;
        if opt.psd_only && nu > 0 {
            // Zero the cost on the arm wrench (inputs 12..18): H is then only PSD.
            for i in 12..18 {
                for j in 0..nz {
                    h[(NX + i, j)] = 0.0;
                    h[(j, NX + i)] = 0.0;
                }
            }
            for i in 0..NX {
                h[(i, i)] += 0.1;
            }
            for i in 12..18 {
                h[(NX + i, NX + i)] += opt.wrench_reg;
            }
        } else {
            for i in 0..nz {
                h[(i, i)] += 0.1;
            }
        }
        st.q.copy_from(&h.view((0, 0), (NX, NX)));
        st.s.copy_from(&h.view((NX, 0), (nu, NX)));
        st.r.copy_from(&h.view((NX, NX), (nu, nu)));
        let mut zbar = DVector::zeros(nz);
        zbar.rows_mut(0, NX).copy_from(&xs[k]);
        if k < n {
            zbar.rows_mut(NX, nu).copy_from(&us[k]);
        }
        let target = &zbar + vec(&mut rng, nz, opt.pull);
        let g = -(&h * target);
        st.qv.copy_from(&g.rows(0, NX));
        st.rv.copy_from(&g.rows(NX, nu));
        // Collision rows on base pose and joints: lb = G x̄ − margin.
        for i in 0..10 {
            for j in 6..30 {
                st.ineq.gx[(i, j)] = rng.random_range(-1.0..1.0);
            }
            let v = (st.ineq.gx.row(i) * &xs[k])[0];
            st.ineq.lb[i] = v - rng.random_range(0.05..0.5);
        }
        // Joint position boxes.
        for (j, i) in JOINT_POS.enumerate() {
            st.x_bounds.lb[j] = xs[k][i] - rng.random_range(0.1..1.0);
            st.x_bounds.ub[j] = xs[k][i] + rng.random_range(0.1..1.0);
        }
        if k < n {
            let u = &us[k];
            for (j, i) in JOINT_VEL.enumerate() {
                st.u_bounds.lb[j] = u[i] - rng.random_range(0.2..1.0);
                st.u_bounds.ub[j] = u[i] + rng.random_range(0.2..1.0);
            }
            // Stance-velocity equalities on x (momentum, pose, joints) and joint velocities.
            for i in 0..12 {
                for j in 0..30 {
                    st.eq.cx[(i, j)] = 0.3 * rng.random_range(-1.0..1.0);
                }
                for j in JOINT_VEL {
                    st.eq.cu[(i, j)] = rng.random_range(-1.0..1.0);
                }
            }
            st.eq.rhs = &st.eq.cx * &xs[k] + &st.eq.cu * u;
            // Friction cones ‖(f_x, f_y)‖ ≤ μ f_z.
            for (f, cone) in st.cones.iter_mut().enumerate() {
                let mu = 0.6;
                cone.tu.fill(0.0);
                cone.tu[(0, 3 * f + 2)] = mu;
                cone.tu[(1, 3 * f)] = 1.0;
                cone.tu[(2, 3 * f + 1)] = 1.0;
            }
            // Dynamics: A = I + small dense, B small dense, offset makes the reference exact.
            let d = st.dynamics.as_mut().expect("non-terminal");
            d.a = DMatrix::identity(NX, NX) + mat(&mut rng, NX, NX, 0.02);
            d.b = mat(&mut rng, NX, NU, 0.05);
            let next = vec(&mut rng, NX, 1.0) * 0.2 + &xs[k] * 0.8;
            d.c = &next - &d.a * &xs[k] - &d.b * u;
            xs.push(next);
        }
    }
    qp.x0.copy_from(&xs[0]);
    qp
}

//! The approach part of the default initial guess: limbs that establish an object contact
//! inside the segment reach for it.
//!
//! Why: with every node at the start state, the first Gauss–Newton steps have to carry the
//! end effector across tens of centimetres through the arm's nonlinear kinematics to meet the
//! contact's establish rows at the switch node; the linearisation is poor that far away, the
//! filter takes short steps, and such segments needed 60–80 SQP iterations. Here the guess
//! already puts the end effector on the affordance at the switch node: a few damped
//! least-squares IK steps on the limb's joints at the start base pose (the joints of the
//! other limbs have no effect on it, so the stance feet stay where they are), then the joints
//! are interpolated with a smooth ramp from the start over the approach phase and held
//! afterwards, the joint-velocity inputs being the ramp's differences.
//!
//! The target on the affordance: its origin for a point (and a grasp); for a surface the
//! closest point of the surface, kept within half its extents so the bounds stay inactive.
//! Only the position is aimed at; the grasp's orientation is left to the SQP.

use nalgebra::{DMatrix, DVector, Vector3};

use super::centroidal::{CentroidalModel, ModelWorkspace};
use super::layout::Layout;
use super::result::Trajectory;
use super::structure::{OcpStructure, PhaseKind};
use super::terms::object_contact::AffordanceFrame;
use locoman_model::object::AffordanceKind;

/// Damped least-squares iterations per target (each one forward kinematics and a 3 × 3 solve).
const IK_STEPS: usize = 20;
/// Damping `λ` of the IK, m (a step is `Jᵀ (J Jᵀ + λ² I)⁻¹ e`).
const IK_DAMPING: f64 = 0.05;
/// Largest joint change per IK step, rad (keeps each step inside the linear region).
const IK_MAX_STEP: f64 = 0.3;
/// Stop once the end effector is this close to its target, m.
const IK_TOL: f64 = 1e-4;
/// A limb whose IK ends farther than this from its target (m) keeps the start posture: the
/// contact is out of reach from the start base pose, the robot has to walk first, and an arm
/// stretched against its limits is a worse start than the rest pose.
const REACH_TOL: f64 = 0.02;
/// Fraction of a surface's half extents the target may use.
const SURFACE_MARGIN: f64 = 0.5;

/// One limb that establishes a contact: end effector, affordance, switch node.
struct Approach {
    ee: usize,
    affordance: usize,
    node: usize,
}

fn approaches(s: &OcpStructure) -> Vec<Approach> {
    let mut out = Vec::new();
    for (e, phases) in s.contacts.iter().enumerate() {
        for p in phases {
            let (affordance, establish) = match p.kind {
                PhaseKind::Nonprehensile {
                    affordance,
                    establish,
                    ..
                }
                | PhaseKind::Prehensile {
                    affordance,
                    establish,
                    ..
                } => (affordance, establish),
                _ => continue,
            };
            let node = (p.t0 / s.dt).round() as usize;
            if establish && node > 0 {
                out.push(Approach {
                    ee: e,
                    affordance,
                    node,
                });
            }
        }
    }
    out
}

/// Where the end effector at `p` should meet affordance `aff` (world).
fn contact_target(
    model: &CentroidalModel,
    x: &[f64],
    aff: usize,
    p: &Vector3<f64>,
) -> Option<Vector3<f64>> {
    let obj = model.object()?;
    let kind = obj.affordances().get(aff)?.kind;
    let frame = AffordanceFrame::new(obj, &model.object_coordinates(x), aff);
    let local = match kind {
        AffordanceKind::NonprehensileSurface {
            half_extents: [a, b],
        } => {
            let r = frame.rot.transpose() * (p - frame.origin);
            let (a, b) = (SURFACE_MARGIN * a, SURFACE_MARGIN * b);
            Vector3::new(r.x.clamp(-a, a), r.y.clamp(-b, b), 0.0)
        }
        _ => Vector3::zeros(),
    };
    Some(frame.origin + frame.rot * local)
}

/// Joint positions that put end effector `ee` at `target` from state `x` (joints only;
/// `limits` per joint, `±∞` where free); `None` when the target is out of reach.
fn reach(
    model: &CentroidalModel,
    ws: &mut ModelWorkspace,
    x: &DVector<f64>,
    ee: usize,
    target: &Vector3<f64>,
    limits: &[(f64, f64)],
) -> Option<DVector<f64>> {
    let lay = model.layout();
    let (nx, nj) = (lay.nx(), lay.nj);
    let mut xs = x.clone();
    let mut pos = vec![Vector3::zeros(); lay.n_ee()];
    let mut jac = vec![DMatrix::zeros(3, nx); lay.n_ee()];
    for _ in 0..IK_STEPS {
        model.end_effector_positions(ws, xs.as_slice(), &mut pos, Some(&mut jac));
        let err = target - pos[ee];
        if err.norm() < IK_TOL {
            return Some(xs.rows(Layout::JOINTS, nj).into_owned());
        }
        let j = jac[ee].columns(Layout::JOINTS, nj);
        let mut jjt = j * j.transpose();
        for i in 0..3 {
            jjt[(i, i)] += IK_DAMPING * IK_DAMPING;
        }
        let Some(w) = jjt
            .cholesky()
            .map(|c| c.solve(&DVector::from_column_slice(err.as_slice())))
        else {
            break;
        };
        let mut dq = j.transpose() * w;
        let big = dq.amax();
        if big > IK_MAX_STEP {
            dq *= IK_MAX_STEP / big;
        }
        for (i, d) in dq.iter().enumerate() {
            let q = &mut xs[Layout::JOINTS + i];
            let (lo, hi) = limits
                .get(i)
                .copied()
                .unwrap_or((f64::NEG_INFINITY, f64::INFINITY));
            *q = (*q + d).clamp(lo, hi);
        }
    }
    model.end_effector_positions(ws, xs.as_slice(), &mut pos, None);
    ((target - pos[ee]).norm() < REACH_TOL).then(|| xs.rows(Layout::JOINTS, nj).into_owned())
}

/// Smooth ramp 0 → 1 over `[0, 1]` (zero slope at both ends).
fn ramp(s: f64) -> f64 {
    let s = s.clamp(0.0, 1.0);
    s * s * (3.0 - 2.0 * s)
}

/// Move the limbs of `traj` (every node at `traj.x[0]`) that establish a contact toward it
/// (see the module docs). `limits` are the joint position limits.
pub fn reach_for_contacts(
    model: &CentroidalModel,
    ws: &mut ModelWorkspace,
    s: &OcpStructure,
    limits: &[(f64, f64)],
    traj: &mut Trajectory,
) {
    let lay = model.layout();
    let nj = lay.nj;
    let x0 = traj.x[0].clone();
    let mut pos = vec![Vector3::zeros(); lay.n_ee()];
    model.end_effector_positions(ws, x0.as_slice(), &mut pos, None);
    let q0 = x0.rows(Layout::JOINTS, nj).into_owned();
    let n = traj.u.len();
    for a in approaches(s) {
        let Some(target) = contact_target(model, x0.as_slice(), a.affordance, &pos[a.ee]) else {
            continue;
        };
        let Some(q_star) = reach(model, ws, &x0, a.ee, &target, limits) else {
            continue;
        };
        let dq = &q_star - &q0;
        // Only this limb's joints move: add its ramp to what earlier approaches wrote.
        for k in 1..=n {
            let w = ramp(k as f64 / a.node as f64);
            let mut qj = traj.x[k].rows_mut(Layout::JOINTS, nj);
            qj.axpy(w, &dq, 1.0);
        }
    }
    let vj = lay.joint_velocities();
    for k in 0..n {
        let d =
            (traj.x[k + 1].rows(Layout::JOINTS, nj) - traj.x[k].rows(Layout::JOINTS, nj)) / s.dt;
        traj.u[k].rows_mut(vj, nj).copy_from(&d);
    }
}

//! The MPC's specialised QP solver (`mpc_ipm`) against the planner's generic Riccati IPM on
//! the same QPs: the walk fixture's plan (`tests/fixtures/walk.plan.json`) at several instants
//! of the trot, from the plan's state and from perturbed states, with the friction cones
//! binding (low friction, a sideways momentum error) and free, cold and warm-started. Both
//! solvers run at tight tolerances; predicted states and forces must agree.

use locoman_compiler::ir::compile_document;
use locoman_dsl::{Document, SourceLoader};
use locoman_model::RobotModel;
use locoman_model::nalgebra::Vector3;
use locoman_planner::plan::Plan;
use locoman_tracker::mpc::{CentroidalMpc, MpcConfig, MpcSolution, MpcSolver};
use locoman_tracker::reference::PlanReference;
use std::path::PathBuf;

struct Fs;

impl SourceLoader for Fs {
    fn load(&self, path: &str) -> Result<Vec<u8>, String> {
        std::fs::read(path).map_err(|e| e.to_string())
    }
}

fn fixture() -> (RobotModel, Plan) {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures");
    let path = dir.join("walk.loco").to_string_lossy().into_owned();
    let doc = Document::load(&path, &Fs).expect("the fixture loads");
    let compiled = compile_document(&doc, &Fs);
    assert!(!compiled.has_errors(), "{:#?}", compiled.diagnostics);
    let ir = compiled
        .variant(None)
        .and_then(|v| v.ir.clone())
        .expect("an IR");
    let text = std::fs::read_to_string(dir.join("walk.plan.json")).expect("the plan fixture");
    let plan = Plan::from_json(&text).expect("the plan parses");
    (ir.robot_model().clone(), plan)
}

fn config(solver: MpcSolver, friction: f64) -> MpcConfig {
    let mut c = MpcConfig {
        solver,
        friction,
        ..MpcConfig::default()
    };
    c.ipm.tol_feas = 1e-9;
    c.ipm.tol_gap_abs = 1e-9;
    c.ipm.tol_gap_rel = 1e-12;
    c
}

fn state(reference: &PlanReference, t: f64, dc: Vector3<f64>, dl: Vector3<f64>) -> [f64; 9] {
    let r = reference.at(t);
    let c = r.com + dc;
    let l = r.linear_momentum + dl;
    let k = r.angular_momentum;
    [c.x, c.y, c.z, l.x, l.y, l.z, k.x, k.y, k.z]
}

/// Largest difference of states and of forces; also the largest friction-cone use
/// ‖f_t‖ / (μ f_z) of the specialised solution.
fn compare(a: &MpcSolution, b: &MpcSolution, mu: f64) -> (f64, f64, f64) {
    let dx = a
        .states
        .iter()
        .zip(&b.states)
        .flat_map(|(p, q)| p.iter().zip(q).map(|(u, v)| (u - v).abs()))
        .fold(0.0, f64::max);
    let mut df = 0.0_f64;
    let mut cone = 0.0_f64;
    for (p, q) in a.forces.iter().zip(&b.forces) {
        for (f, g) in p.iter().zip(q) {
            df = df.max((f - g).amax());
            if f.z > 1.0 {
                cone = cone.max(f.xy().norm() / (mu * f.z));
            }
        }
    }
    (dx, df, cone)
}

#[test]
fn specialised_solver_matches_the_generic_ipm() {
    let (model, plan) = fixture();
    let reference = PlanReference::new(&plan, &model).expect("the plan fits the robot");
    let g = Vector3::new(0.0, 0.0, -9.81);
    let cases = [
        // (t, CoM offset, momentum offset, friction, expect binding cones)
        (0.3, Vector3::zeros(), Vector3::zeros(), 0.6, false),
        (1.0, Vector3::zeros(), Vector3::zeros(), 0.6, false),
        (
            1.0,
            Vector3::new(0.02, -0.03, 0.01),
            Vector3::new(5.0, -4.0, 2.0),
            0.6,
            false,
        ),
        (
            1.7,
            Vector3::new(0.0, 0.04, 0.0),
            Vector3::new(0.0, 15.0, 0.0),
            0.1,
            true,
        ),
        (
            2.4,
            Vector3::new(-0.03, 0.0, -0.01),
            Vector3::new(-10.0, 8.0, 0.0),
            0.15,
            true,
        ),
    ];
    for (t, dc, dl, mu, binding) in cases {
        let x0 = state(&reference, t, dc, dl);
        let mut spec = CentroidalMpc::new(
            &reference,
            model.mass(),
            g,
            config(MpcSolver::Specialised, mu),
        )
        .unwrap();
        let mut generic =
            CentroidalMpc::new(&reference, model.mass(), g, config(MpcSolver::Generic, mu))
                .unwrap();
        // Cold, then warm-started at a later instant from the first solution (the generic
        // solver linearises about the same previous solution, so both solve the same QP).
        for (i, ti) in [t, t + 0.01].into_iter().enumerate() {
            let a = spec
                .solve(ti, &x0, &reference)
                .expect("specialised solves")
                .clone();
            let b = generic
                .solve(ti, &x0, &reference)
                .expect("generic solves")
                .clone();
            let (dx, df, cone) = compare(&a, &b, mu);
            eprintln!(
                "t {ti:.2} solve {i}: iterations {} vs {}, |Δx| {dx:.2e}, |Δf| {df:.2e} N, cone use {cone:.4}",
                a.iterations, b.iterations
            );
            assert_eq!(a.states.len(), b.states.len());
            // The force cost is flat (weight 1e-3: the dynamics see only the feet's sum and
            // moment), so at equal tolerances forces agree to ~1e-4 relative, states tighter.
            assert!(dx <= 2e-5, "t {ti}: states differ by {dx}");
            assert!(df <= 1e-2, "t {ti}: forces differ by {df} N");
            assert!(cone <= 1.0 + 1e-6, "t {ti}: a cone is violated ({cone})");
            if binding {
                assert!(
                    cone >= 1.0 - 1e-4,
                    "t {ti}: the cones were meant to bind ({cone})"
                );
            }
        }
    }
}

/// Swing feet carry no force over a run of real-time iterations, and starting from the
/// previous solve's slacks and multipliers (`warm_start_duals`) reaches the same solutions.
#[test]
fn swing_feet_are_unloaded_and_the_dual_warm_start_agrees() {
    let (model, plan) = fixture();
    let reference = PlanReference::new(&plan, &model).expect("the plan fits the robot");
    let g = Vector3::new(0.0, 0.0, -9.81);
    let tight = config(MpcSolver::Specialised, 0.6);
    let mut cold = CentroidalMpc::new(&reference, model.mass(), g, tight.clone()).unwrap();
    let mut warm = CentroidalMpc::new(
        &reference,
        model.mass(),
        g,
        MpcConfig {
            warm_start_duals: true,
            ..tight
        },
    )
    .unwrap();
    let ees = cold.end_effectors().to_vec();
    let (mut it_cold, mut it_warm) = (Vec::new(), Vec::new());
    for i in 0..20 {
        let t = 0.8 + 0.01 * i as f64;
        // A state off the plan, as in closed loop.
        let x0 = state(
            &reference,
            t,
            Vector3::new(0.003 * i as f64, 0.0, 0.0),
            Vector3::new(0.0, 0.5 * i as f64, 0.0),
        );
        let a = cold.solve(t, &x0, &reference).expect("solves").clone();
        let b = warm.solve(t, &x0, &reference).expect("solves").clone();
        it_cold.push(a.iterations);
        it_warm.push(b.iterations);
        for (k, forces) in a.forces.iter().enumerate() {
            let r = reference.at(t + k as f64 * a.dt);
            for (f, &e) in forces.iter().zip(&ees) {
                if r.contacts[e] != locoman_tracker::reference::ContactKind::Ground {
                    assert_eq!(
                        *f,
                        Vector3::zeros(),
                        "stage {k}: a swing foot carries force"
                    );
                }
            }
        }
        let (dx, df, _) = compare(&a, &b, 0.6);
        assert!(dx <= 2e-5, "t {t}: predictions differ by {dx}");
        assert!(df <= 1e-2, "t {t}: forces differ by {df} N");
    }
    eprintln!("iterations: primal warm start {it_cold:?}, with duals {it_warm:?}");
}

/// Bad settings are refused with the setting's name, not a panic or a failed solve later.
#[test]
fn bad_settings_are_refused() {
    let (model, plan) = fixture();
    let reference = PlanReference::new(&plan, &model).expect("the plan fits the robot");
    let g = Vector3::new(0.0, 0.0, -9.81);
    let cases: [(&str, MpcConfig); 4] = [
        (
            "start_mu",
            MpcConfig {
                start_mu: 0.0,
                ..MpcConfig::default()
            },
        ),
        (
            "friction",
            MpcConfig {
                friction: f64::NAN,
                ..MpcConfig::default()
            },
        ),
        (
            "start_force_floor",
            MpcConfig {
                start_force_floor: 1.5,
                ..MpcConfig::default()
            },
        ),
        ("step_fraction", {
            let mut c = MpcConfig::default();
            c.ipm.step_fraction = 1.0;
            c
        }),
    ];
    for (name, config) in cases {
        let err = CentroidalMpc::new(&reference, model.mass(), g, config)
            .err()
            .unwrap_or_else(|| panic!("{name}: accepted"));
        assert!(err.to_string().contains(name), "{name}: {err}");
    }
}

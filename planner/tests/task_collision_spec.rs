//! The planner's collision rows ([`Avoidance`]) and the compiler's always-on collision spec
//! ([`CollisionSpec`](locoman_compiler::ocp::CollisionSpec)) are built by the same rule in two
//! places; this test holds them together: for every example and variant, for a segment
//! carrying no object or each object in turn, with no end effector or each one touching it,
//! the (robot link, body, margin) pairs the OCP is built with equal the compiled structure's.

#[path = "task_common/mod.rs"]
mod task_common;

use std::collections::BTreeSet;

use locoman_compiler::ir::ProblemIr;
use locoman_compiler::ocp::{CollisionTarget, OcpProblem};
use locoman_dsl::Document;
use locoman_planner::task::OcpModeSolver;
use locoman_planner::task::avoidance::Avoidance;

type PairSet = BTreeSet<(String, String, u64)>;

fn planner_pairs(
    ir: &ProblemIr,
    solver: &OcpModeSolver,
    object: Option<usize>,
    touching: &[usize],
) -> PairSet {
    let avoidance = Avoidance::new(ir, solver.model().robot()).expect("bodies");
    let objects: Vec<f64> = ir.data().start.objects.iter().flatten().copied().collect();
    let Some(terms) = avoidance
        .terms(solver.model_for(object), object, touching, &objects)
        .expect("rows build")
    else {
        return PairSet::new();
    };
    let cm = terms.collision_model();
    let name = |b: usize| cm.bodies()[b].name.clone();
    cm.pairs()
        .iter()
        .map(|p| (name(p.body_a), name(p.body_b), p.margin.to_bits()))
        .collect()
}

fn compiler_pairs(p: &OcpProblem, object: Option<usize>, touching: &[usize]) -> PairSet {
    p.always_on
        .collision
        .pairs(object, touching)
        .map(|(link, t, margin)| {
            let body = match t {
                CollisionTarget::Obstacle { name } => format!("obstacle:{name}"),
                CollisionTarget::Object { name, .. } => format!("object:{name}"),
            };
            (link.to_string(), body, margin.to_bits())
        })
        .collect()
}

#[test]
fn the_planners_collision_pairs_are_the_compiled_ones() {
    let mut checked = 0;
    for name in [
        "dishwasher.loco",
        "door.loco",
        "obstacle.loco",
        "sliding_door.loco",
        "valve.loco",
        "walk.loco",
    ] {
        let text = std::fs::read(
            std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("../examples")
                .join(name),
        )
        .expect("example");
        let loader = task_common::loader_with(name, &text);
        let doc = Document::load(name, &loader).expect("readable");
        let variants: Vec<Option<String>> = std::iter::once(None)
            .chain(doc.variants().into_iter().map(|v| Some(v.value)))
            .collect();
        for variant in variants {
            let ir = task_common::compile_text(name, &text, variant.as_deref());
            let solver = OcpModeSolver::new(&ir, Default::default()).expect("solver");
            let p = OcpProblem::new(&ir).expect("OCP data");
            let n_ee = ir.data().n_end_effectors();
            let objects = std::iter::once(None).chain((0..ir.data().objects.len()).map(Some));
            for object in objects {
                let touching = std::iter::once(vec![]).chain((0..n_ee).map(|e| vec![e]));
                for touching in touching {
                    let (want, got) = (
                        compiler_pairs(&p, object, &touching),
                        planner_pairs(&ir, &solver, object, &touching),
                    );
                    assert_eq!(
                        got, want,
                        "{name} {variant:?}, carrying {object:?}, touching {touching:?}"
                    );
                    checked += want.len();
                }
            }
        }
    }
    assert!(checked > 1000, "only {checked} pairs compared");
}

//! Task packs: determinism, round trip without sources, the per-variant size budget, and the
//! state / admitted-action counts of every example variant against hand-derived numbers.

#[path = "lower_common/mod.rs"]
mod common;
use common::*;
use locoman_compiler::pack::Pack;

/// Every example (each compiles without errors).
const PACKABLE: &[&str] = &[
    "examples/dishwasher.loco",
    "examples/door.loco",
    "examples/obstacle.loco",
    "examples/sliding_door.loco",
    "examples/valve.loco",
];

fn pack(path: &str) -> Pack {
    let (doc, c) = compile(path);
    assert!(
        !c.has_errors(),
        "{path}:\n{}",
        render(&doc.sources, &c.diagnostics)
    );
    let files: Vec<(String, Vec<u8>)> = doc
        .sources
        .files()
        .map(|(_, f)| (f.path.clone(), f.text.clone().into_bytes()))
        .collect();
    Pack::build(&c, &files).expect("packable")
}

#[test]
fn same_sources_give_byte_identical_packs() {
    for p in PACKABLE {
        let a = pack(p).to_bytes();
        let b = pack(p).to_bytes();
        assert_eq!(a, b, "{p}");
    }
}

#[test]
fn packs_load_without_sources_and_round_trip() {
    for p in PACKABLE {
        let built = pack(p);
        let bytes = built.to_bytes();
        let loaded = Pack::from_bytes(&bytes).expect("loads");
        assert_eq!(loaded, built, "{p}");
        assert_eq!(
            loaded.to_bytes(),
            bytes,
            "{p}: re-encoding changes the bytes"
        );
        for (a, b) in loaded.variants.iter().zip(&built.variants) {
            // The models are rebuilt from the embedded URDF; compare them too.
            let (ma, mb) = (a.ir.robot_model(), b.ir.robot_model());
            assert_eq!(ma.bodies, mb.bodies);
            assert_eq!(ma.joints, mb.joints);
            assert_eq!(ma.frames, mb.frames);
            assert_eq!(a.ir.object_models(), b.ir.object_models());
            assert_eq!(a.table, b.table);
            assert!(a.table_stored);
            assert!(a.structures.is_some(), "{p}: OCP structures stored");
            assert_eq!(a.ocp, b.ocp);
        }
    }
}

#[test]
fn every_variant_fits_the_one_megabyte_budget() {
    for p in PACKABLE {
        for v in &pack(p).variants {
            let size = Pack::variant_size(v);
            assert!(
                size <= 1_000_000,
                "{p} {:?}: {size} bytes",
                v.ir.data().variant
            );
        }
    }
}

#[test]
fn the_source_hash_changes_with_any_source() {
    let (doc, c) = compile("examples/door.loco");
    let mut files: Vec<(String, Vec<u8>)> = doc
        .sources
        .files()
        .map(|(_, f)| (f.path.clone(), f.text.clone().into_bytes()))
        .collect();
    let a = Pack::build(&c, &files).unwrap();
    files[0].1.push(b'\n');
    let b = Pack::build(&c, &files).unwrap();
    assert_ne!(a.source_hash, b.source_hash);
    assert!(
        a.sources.iter().any(|s| s.path.ends_with("locobot.urdf")),
        "{:?}",
        a.sources
    );
    assert!(
        a.sources.iter().any(|s| s.path.ends_with("(SRDF)")),
        "{:?}",
        a.sources
    );
}

/// (file, variant, n_contacts, n_states, n_actions, reachable states from the all-open start).
///
/// Derivation: 5 end effectors (4 nonprehensile feet, a prehensile gripper), so
/// |S| = (n_c + 1)^5 and |A| = 1 + 5 (n_c + 1). Reachable: at most one foot leaves the gait
/// (min_locomoting_feet = 3 of 4), feet only take surfaces, end effectors outside
/// `manipulators` never establish, a point holds one limb. Door-like tasks and the dishwasher
/// (a handle and two surfaces, manipulators gripper, LF, RF): gripper in {open, 3 contacts} x feet in {all open,
/// LF on 2 surfaces, RF on 2 surfaces} = 4 x 5 = 20. Obstacle (4 surfaces, `forbid gripper with
/// box.far_side`): gripper in {open, 3 sides} x feet (1 + 4 + 4) = 36; `arm` (gripper only) 4;
/// `feet` (LF, RF, gripper disabled) 9. Valve: gripper only, so 1 + the
/// gripper's contacts.
const COUNTS: &[(&str, &str, usize, u32, usize, usize)] = &[
    ("examples/dishwasher.loco", "", 3, 1024, 21, 20),
    ("examples/dishwasher.loco", "open", 3, 1024, 21, 20),
    ("examples/dishwasher.loco", "close", 3, 1024, 21, 20),
    (
        "examples/dishwasher.loco",
        "open_no_limits",
        3,
        1024,
        21,
        20,
    ),
    ("examples/door.loco", "", 3, 1024, 21, 20),
    ("examples/door.loco", "push_recoil", 3, 1024, 21, 20),
    ("examples/door.loco", "pull_recoil", 3, 1024, 21, 20),
    ("examples/door.loco", "push_no_recoil", 3, 1024, 21, 20),
    ("examples/sliding_door.loco", "", 3, 1024, 21, 20),
    ("examples/sliding_door.loco", "recoil", 3, 1024, 21, 20),
    ("examples/obstacle.loco", "", 4, 3125, 26, 36),
    ("examples/obstacle.loco", "arm", 4, 3125, 26, 4),
    ("examples/obstacle.loco", "feet", 4, 3125, 26, 9),
    ("examples/obstacle.loco", "small_box", 4, 3125, 26, 36),
    ("examples/valve.loco", "", 0, 1, 6, 1),
    ("examples/valve.loco", "nonprehensile", 1, 32, 11, 2),
    ("examples/valve.loco", "prehensile_low", 1, 32, 11, 2),
    ("examples/valve.loco", "prehensile_high", 5, 7776, 31, 6),
];

#[test]
fn counts_match_hand_derived_numbers() {
    let mut checked = 0;
    for p in PACKABLE {
        let summary = pack(p).summary();
        for v in &summary.variants {
            let name = v.variant.as_deref().unwrap_or("");
            let want = COUNTS
                .iter()
                .find(|c| c.0 == *p && c.1 == name)
                .unwrap_or_else(|| panic!("no expected counts for {p} {name:?}"));
            assert_eq!(v.n_end_effectors, 5, "{p} {name}");
            assert_eq!(
                (v.n_contacts, v.n_states, v.n_actions, v.reachable_states),
                (want.2, want.3, want.4, want.5),
                "{p} {name}"
            );
            checked += 1;
        }
    }
    assert_eq!(checked, COUNTS.len());
}

/// Admitted pairs over all of S, by hand for the valve. One point contact, 32 states, only the
/// gripper manipulates: keep in every state (32), a break wherever the limb holds the point
/// (5 limbs x 16 states = 80), and the gripper's establish only when no limb holds the point
/// (1 state): 113. Without contacts there is one state and keep: 1.
#[test]
fn admitted_pairs_match_hand_derived_numbers() {
    let summary = pack("examples/valve.loco").summary();
    let by = |n: &str| {
        summary
            .variants
            .iter()
            .find(|v| v.variant.as_deref().unwrap_or("") == n)
            .unwrap()
            .admitted_pairs
    };
    assert_eq!(by(""), 1);
    assert_eq!(by("nonprehensile"), 113);
    assert_eq!(by("prehensile_low"), 113);
}

#[test]
fn a_document_with_errors_is_not_packed() {
    let (doc, c) = compile("compiler/tests/semantic/start_in_obstacle.loco");
    let files: Vec<(String, Vec<u8>)> = doc
        .sources
        .files()
        .map(|(_, f)| (f.path.clone(), f.text.clone().into_bytes()))
        .collect();
    let e = Pack::build(&c, &files).expect_err("the start state is in collision");
    assert!(e.to_string().contains("error"), "{e}");
}

/// A task whose rule table exceeds the pack's table budget: 12 pushable points on a panel give
/// 13^5 = 371 293 states x 2 words = 5.9 MB of bits, so the pack stores the rule set and the
/// loader rebuilds the table; the variant still fits in 1 MB.
#[test]
fn tables_over_budget_are_rebuilt_on_load() {
    use locoman_compiler::ir::compile_document;
    use locoman_dsl::{Document, MemoryLoader};
    let root = repo_root().join("examples");
    let mut loader = MemoryLoader::new();
    for rel in [
        "robots/locobot.loco",
        "robots/locobot/locobot.urdf",
        "robots/locobot/locobot.srdf",
    ] {
        loader.insert(
            &format!("examples/{rel}"),
            std::fs::read(root.join(rel)).unwrap(),
        );
    }
    let task = r#"
use "robots/locobot.loco"
object panel {
  joint slide {
    type = prismatic
    anchor = [1.5 m, 0 m, 0 m]
    axis = [0, 1, 0]
    range = 0 m..1 m
  }
  mass = 5 kg
  inertia = 1 kg*m*m
  box plate {
    size = [0.02 m, 1.2 m, 1.0 m]
    position = [1.5 m, 0 m, 0.5 m]
  }
  repeat i in 0..12 {
    affordance button[i] {
      type = nonprehensile_point
      position = [1.49 m, -0.55 m + i * 0.1 m, 0.5 m]
      normal = [-1, 0, 0]
      friction = 0.5
    }
  }
}
task {
  start {
    base {
      x = 0 m
      y = 0 m
    }
  }
  goal {
    object panel {
      slide = 0.5 m..1 m
    }
  }
}
"#;
    loader.insert("examples/big.loco", task.as_bytes().to_vec());
    let doc = Document::load("examples/big.loco", &loader).unwrap();
    let c = compile_document(&doc, &loader);
    assert!(!c.has_errors(), "{}", render(&doc.sources, &c.diagnostics));
    let pack = Pack::build(&c, &[]).unwrap();
    let v = &pack.variants[0];
    assert_eq!(v.ir.rules().space().n_states(), 13u32.pow(5));
    assert!(
        !v.table_stored,
        "a {} byte table should not be stored",
        v.table.bits().len() * 8
    );
    assert!(
        v.structures.is_none(),
        "the structures of {} pairs are made per mode, not stored",
        v.table.admitted_pairs()
    );
    assert!(Pack::variant_size(v) <= 1_000_000);
    let bytes = pack.to_bytes();
    let loaded = Pack::from_bytes(&bytes).unwrap();
    assert_eq!(loaded, pack);
    assert_eq!(loaded.variants[0].table.bits(), v.table.bits());
    assert!(!pack.summary().variants[0].ocp_structures_stored);
}

//! Variants as patches: setting by path, merging blocks, `remove`, `let` overrides, label-only
//! paths, and the errors for paths that match nothing.

use locoman_dsl::ast::*;
use locoman_dsl::{Code, Document, MemoryLoader};

const BASE: &str = r#"
let reach = 1.0 m
robot r {
  urdf = "r.urdf"
  base_link = "base"
  end_effector hand {
    category = arm
    contact = prehensile
    max_force = 100 N
  }
  end_effector foot {
    category = foot
    contact = nonprehensile
    max_force = 500 N
  }
  posture nominal {
    base_height = 0.5 m
  }
}
object door {
  joint hinge {
    type = revolute
    anchor = [1 m, 0 m, 0 m]
    axis = [0, 0, 1]
    range = -90 deg..90 deg
  }
  mass = 20 kg
  inertia = 5 kg*m^2
  affordance handle {
    type = prehensile_point
    position = [1 m, 0.4 m, 1 m]
    friction = 0.8
  }
  affordance plate {
    type = nonprehensile_point
    position = [1 m, 0 m, 1 m]
    normal = [-1, 0, 0]
    friction = 0.5
  }
}
task {
  goal {
    object door {
      hinge = 80 deg..90 deg
    }
  }
}
rules {
  reach {
    radius {
      hand = reach
    }
  }
}
"#;

fn lower(variants: &str, name: Option<&str>) -> Lowered {
    let text = format!("{BASE}\n{variants}");
    let loader = MemoryLoader::new().with("t.loco", text.clone());
    let doc = Document::load("t.loco", &loader).expect("in memory");
    let l = doc.lower(name, &loader);
    Lowered {
        problem: l.problem,
        codes: l.diagnostics.iter().map(|d| d.code).collect(),
        messages: l.diagnostics.iter().map(|d| d.message.clone()).collect(),
    }
}

struct Lowered {
    problem: Problem,
    codes: Vec<Code>,
    messages: Vec<String>,
}

#[test]
fn set_merge_remove_and_let() {
    let v = r#"
variant v {
  let reach = 2 m
  object.door.hinge.range = -90 deg..0 deg
  object.door.mass = 30 kg
  remove object.door.plate
  object door {
    affordance knob {
      type = prehensile_point
      position = [1 m, -0.4 m, 1 m]
      friction = 0.7
    }
    handle.friction = 0.9
  }
  robot.r.hand.max_force = 50 N
  rules.min_locomoting_feet = 1
}
"#;
    let base = lower(v, None);
    assert!(base.codes.is_empty(), "{:?}", base.messages);
    let l = lower(v, Some("v"));
    assert!(l.codes.is_empty(), "{:?}", l.messages);
    let door = l.problem.object("door").unwrap();
    assert_eq!(door.mass.value, 30.0);
    let names: Vec<&str> = door
        .affordances
        .iter()
        .map(|a| a.name.value.as_str())
        .collect();
    assert_eq!(names, ["handle", "knob"]);
    assert_eq!(door.affordance("handle").unwrap().friction.value, 0.9);
    let ObjectKind::Articulated(j) = &door.kind else {
        panic!()
    };
    assert_eq!(j.range.hi, 0.0);
    assert_eq!(l.problem.rules.reach.radii[0].1.value, 2.0);
    assert_eq!(
        l.problem
            .robot
            .as_ref()
            .unwrap()
            .end_effector("hand")
            .unwrap()
            .max_force
            .value,
        50.0
    );
    assert_eq!(l.problem.rules.min_locomoting_feet.value, 1);
    // The base problem is untouched.
    let b = base.problem.object("door").unwrap();
    assert_eq!((b.mass.value, b.affordances.len()), (20.0, 2));
    assert_eq!(base.problem.rules.reach.radii[0].1.value, 1.0);
}

#[test]
fn variant_errors() {
    let l = lower(
        "variant v {\n  object.dor.mass = 1 kg\n  remove object.door.knob\n}\n",
        Some("v"),
    );
    assert_eq!(
        l.codes,
        [Code::VariantPath, Code::VariantPath],
        "{:?}",
        l.messages
    );
    let l = lower("variant v {\n  object.door.mass = 1 m\n}\n", Some("v"));
    assert_eq!(l.codes, [Code::UnitMismatch]);
    let l = lower("variant v {\n}\n", Some("w"));
    assert_eq!(l.codes, [Code::UnknownVariant]);
    let l = lower("variant v {\n}\nvariant v {\n}\n", None);
    assert_eq!(l.codes, [Code::DuplicateVariant]);
}

#[test]
fn a_variant_error_is_reported_once_by_check() {
    let text = format!(
        "{BASE}\nvariant a {{\n  object.door.mass = -1 kg\n}}\nvariant b {{\n  object.door.hinge.range = 1 deg..0 deg\n}}\n"
    );
    let loader = MemoryLoader::new().with("t.loco", text);
    let doc = Document::load("t.loco", &loader).expect("in memory");
    let codes: Vec<Code> = doc.check(&loader).iter().map(|d| d.code).collect();
    assert_eq!(codes, [Code::OutOfRange, Code::OutOfRange]);
}

#[test]
fn rules_cover_the_agreed_vocabulary() {
    let v = r#"
variant v {
  rules {
    min_locomoting_feet = 1
    disabled = [hand]
    no_immediate_undo = false
    reach {
      enabled = false
      default_radius = 0.8 m
    }
    forbid foot with door.plate
    max_closed_contacts = 2
  }
}
"#;
    let l = lower(v, Some("v"));
    assert!(l.codes.is_empty(), "{:?}", l.messages);
    let r = &l.problem.rules;
    assert_eq!(r.min_locomoting_feet.value, 1);
    assert_eq!(r.disabled[0].value, "hand");
    assert!(!r.no_immediate_undo.value && !r.reach.enabled.value);
    assert_eq!(r.reach.default_radius.value, 0.8);
    assert_eq!(
        (
            r.forbid[0].end_effector.value.as_str(),
            r.forbid[0].object.value.as_str(),
            r.forbid[0].affordance.value.as_str()
        ),
        ("foot", "door", "plate")
    );
    assert_eq!(r.max_closed_contacts.as_ref().unwrap().value, 2);
    let defaults = lower("", None).problem.rules;
    assert_eq!(defaults.min_locomoting_feet.value, 3);
    assert!(
        defaults.no_immediate_undo.value
            && defaults.reach.enabled.value
            && defaults.max_closed_contacts.is_none()
    );
    let bad = lower(
        "variant v {\n  rules {\n    forbid foot with door.handel\n    disabled = [hnd]\n  }\n}\n",
        Some("v"),
    );
    assert_eq!(
        bad.codes,
        [Code::UnknownReference, Code::UnknownReference],
        "{:?}",
        bad.messages
    );
}

#[test]
fn patching_a_variant_leaves_the_shared_tree_alone() {
    let text = format!(
        "{BASE}\nvariant v {{\n  object.door.mass = 30 kg\n  object door {{\n    remove handle\n  }}\n}}\n"
    );
    let loader = MemoryLoader::new().with("t.loco", text);
    let doc = Document::load("t.loco", &loader).expect("in memory");
    let before = doc.lower(None, &loader).problem;
    let v = doc.lower(Some("v"), &loader).problem;
    let after = doc.lower(None, &loader).problem;
    assert_eq!(v.object("door").unwrap().mass.value, 30.0);
    assert_eq!(v.object("door").unwrap().affordances.len(), 1);
    assert_eq!(before, after);
    assert_eq!(after.object("door").unwrap().mass.value, 20.0);
}

/// The planner's two grids: `search_time_step` is kept as written (the compiler picks it
/// when it is not, `locoman_compiler::ocp::default_search_step`); bad grids are errors at the
/// setting.
#[test]
fn the_search_grid_divides_the_horizon_and_is_no_finer_than_the_time_step() {
    let grid = |planner: &str| {
        let l = lower(
            &format!("variant g {{\n  task {{\n    planner {{\n{planner}\n    }}\n  }}\n}}\n"),
            Some("g"),
        );
        let p = &l.problem.task.as_ref().expect("a task").planner;
        (
            p.time_step.value,
            p.search_time_step.as_ref().map(|s| s.value),
            l.codes,
        )
    };
    assert_eq!(grid(""), (0.05, None, vec![]));
    assert_eq!(
        grid("search_time_step = 0.05 s"),
        (0.05, Some(0.05), vec![])
    );
    assert_eq!(grid("search_time_step = 0.2 s"), (0.05, Some(0.2), vec![]));
    // Not a whole multiple of 0.05 s, but 16 and 20 steps of the 1.4 s horizon.
    assert_eq!(
        grid("search_time_step = 0.0875 s"),
        (0.05, Some(0.0875), vec![])
    );
    assert_eq!(
        grid("search_time_step = 0.07 s"),
        (0.05, Some(0.07), vec![])
    );
    for bad in [
        "search_time_step = 0.15 s",
        "search_time_step = 0.04 s",
        "time_step = 0.03 s",
        "time_step = 0.1 s\nsearch_time_step = 0.05 s",
    ] {
        assert_eq!(grid(bad).2, [Code::OutOfRange], "{bad}");
    }
}

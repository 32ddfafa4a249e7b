//! Workspace limits end to end in the compiler: the task's `workspace` block lowers into the
//! IR, becomes an always-on term of every segment structure, shows in `--dump-ocp`, travels in
//! packs byte-identically and is re-checked when IR data is loaded.

#[path = "lower_common/mod.rs"]
mod common;
use common::*;
use locoman_compiler::contact::notation::{parse_action, parse_state};
use locoman_compiler::ir::{IrError, ProblemIr, WorkspaceIr};
use locoman_compiler::ocp::{OcpDump, OcpProblem, Se2};
use locoman_compiler::pack::{Pack, PackError};

const FIXTURE: &str = "compiler/tests/fixtures/workspace.loco";

fn ir(path: &str, variant: Option<&str>) -> ProblemIr {
    let (doc, c) = compile(path);
    let v = c.variant(variant).expect("variant exists");
    assert!(
        v.diagnostics.is_empty(),
        "{}",
        render(&doc.sources, &v.diagnostics)
    );
    v.ir.clone().expect("lowers")
}

#[test]
fn the_workspace_lowers_into_the_ir_and_every_structure() {
    let ir = ir(FIXTURE, None);
    let want = WorkspaceIr {
        x: Some([-0.5, 1.5]),
        y: Some([-0.3, 0.3]),
    };
    assert_eq!(ir.data().workspace, want);
    let p = OcpProblem::new(&ir).unwrap();
    assert_eq!(p.always_on.workspace, want);
    let catalog = ir.rules().catalog();
    let from = parse_state(catalog, "open").unwrap();
    let to = ir
        .rules()
        .space()
        .apply(&from, parse_action(catalog, "keep").unwrap())
        .unwrap();
    let m = p.mode(0, &from, &to).unwrap();
    let s = p.structure(&m, Se2::default(), vec![]);
    assert_eq!(s.workspace, want);
    s.validate(p.layout(None)).expect("valid");
    let mut bad = s.clone();
    bad.workspace.y = Some([0.3, -0.3]);
    assert!(bad.validate(p.layout(None)).is_err(), "inverted bounds");

    let along = ir_variant_x();
    assert_eq!(along.x, Some([-0.5, 1.5]));
    assert_eq!(along.y, None, "the variant removes the y bound");
    // A task without a workspace is unbounded.
    let door = self::ir("examples/door.loco", None);
    assert!(
        !OcpProblem::new(&door)
            .unwrap()
            .always_on
            .workspace
            .is_bounded()
    );
}

fn ir_variant_x() -> WorkspaceIr {
    ir(FIXTURE, Some("along_x")).data().workspace.clone()
}

#[test]
fn the_dump_shows_the_workspace() {
    let ir = ir(FIXTURE, None);
    let p = OcpProblem::new(&ir).unwrap();
    let text = OcpDump::new(&ir, p, &[]).to_string();
    assert!(
        text.contains("  workspace: base x in [-0.500, 1.500] m, base y in [-0.300, 0.300] m"),
        "{text}"
    );
    let ir = self::ir(FIXTURE, Some("along_x"));
    let text = OcpDump::new(&ir, OcpProblem::new(&ir).unwrap(), &[]).to_string();
    assert!(
        text.contains("  workspace: base x in [-0.500, 1.500] m, base y free"),
        "{text}"
    );
    let door = self::ir("examples/door.loco", None);
    let text = OcpDump::new(&door, OcpProblem::new(&door).unwrap(), &[]).to_string();
    assert!(text.contains("  workspace: unbounded"), "{text}");
}

#[test]
fn packs_carry_the_workspace_deterministically() {
    let (doc, c) = compile(FIXTURE);
    let files: Vec<(String, Vec<u8>)> = doc
        .sources
        .files()
        .map(|(_, f)| (f.path.clone(), f.text.clone().into_bytes()))
        .collect();
    let bytes = Pack::build(&c, &files).unwrap().to_bytes();
    let again = Pack::build(&compile(FIXTURE).1, &files).unwrap().to_bytes();
    assert_eq!(bytes, again, "same sources, same pack");
    let loaded = Pack::from_bytes(&bytes).expect("loads");
    assert_eq!(loaded.variants[0].ir.data().workspace.y, Some([-0.3, 0.3]));
    assert_eq!(
        loaded.variants[0].ocp.always_on.workspace,
        loaded.variants[0].ir.data().workspace
    );
    assert_eq!(loaded.variants[1].ir.data().workspace.y, None);

    // A pack whose OCP data disagrees with its IR's workspace is refused.
    let mut tampered = loaded.clone();
    tampered.variants[0].ocp.always_on.workspace.x = Some([-0.5, 1.0]);
    let e = Pack::from_bytes(&tampered.to_bytes()).expect_err("refused");
    assert!(matches!(e, PackError::Inconsistent { .. }), "{e}");
}

#[test]
fn loaded_ir_data_is_rechecked() {
    let ir = ir(FIXTURE, None);
    let mut data = ir.data().clone();
    data.workspace.x = Some([0.5, 1.5]);
    let e = ProblemIr::from_data(data).expect_err("start outside");
    assert!(
        matches!(e, IrError::Workspace(ref m) if m.contains("start base")),
        "{e}"
    );
    let mut data = ir.data().clone();
    data.workspace.y = Some([f64::NAN, 0.3]);
    assert!(matches!(
        ProblemIr::from_data(data),
        Err(IrError::Workspace(_))
    ));
}

//! The plans section of a task pack (format 3): plans round-trip, sit in variant order whatever
//! the order they were added in, are replaced only when asked and never touch another
//! variant's; a plan for a variant the pack lacks, or whose bytes do not match their hash, is
//! refused; a format-2 pack is refused with what it lacks; the source hash a pack of the same
//! sources would carry is the pack's own.

#[path = "lower_common/mod.rs"]
mod common;
use common::*;
use locoman_compiler::pack::{FORMAT_VERSION, Pack, PackError, StoredPlan};

fn door() -> (Pack, Vec<(String, Vec<u8>)>) {
    let (doc, c) = compile("examples/door.loco");
    assert!(!c.has_errors());
    let files: Vec<(String, Vec<u8>)> = doc
        .sources
        .files()
        .map(|(_, f)| (f.path.clone(), f.text.clone().into_bytes()))
        .collect();
    (Pack::build(&c, &files).expect("packable"), files)
}

/// Stand-in plan bytes: the compiler stores plans without decoding them.
fn plan(variant: Option<&str>, tag: u8) -> StoredPlan {
    StoredPlan::new(variant, 1, vec![tag; 64 + tag as usize])
}

#[test]
fn plans_round_trip_in_variant_order_and_are_replaced_only_when_asked() {
    assert_eq!(FORMAT_VERSION, 4);
    let (mut a, _) = door();
    let (mut b, _) = door();
    assert!(a.plans.is_empty() && a.summary().plans.is_empty());
    // Added in opposite orders: the same bytes.
    a.set_plan(plan(Some("pull_recoil"), 1), false).unwrap();
    a.set_plan(plan(None, 2), false).unwrap();
    b.set_plan(plan(None, 2), false).unwrap();
    b.set_plan(plan(Some("pull_recoil"), 1), false).unwrap();
    assert_eq!(a.to_bytes(), b.to_bytes());
    let back = Pack::from_bytes(&a.to_bytes()).unwrap();
    assert_eq!(back, a);
    let order: Vec<Option<&str>> = back.plans.iter().map(|p| p.variant.as_deref()).collect();
    assert_eq!(order, [None, Some("pull_recoil")], "base task first");
    assert_eq!(back.plan(Some("pull_recoil")).unwrap().bytes, vec![1; 65]);

    // Not replaced unless asked; replacing one leaves the other alone.
    let e = a.set_plan(plan(None, 3), false).unwrap_err();
    assert_eq!(e, PackError::PlanExists("base".into()));
    assert!(e.to_string().contains("--force"), "{e}");
    a.set_plan(plan(None, 3), true).unwrap();
    assert_eq!(a.plan(None).unwrap().bytes, vec![3; 67]);
    assert_eq!(a.plan(Some("pull_recoil")).unwrap().bytes, vec![1; 65]);

    let e = a
        .set_plan(plan(Some("no_such_variant"), 4), false)
        .unwrap_err();
    assert!(matches!(e, PackError::UnknownVariant(_)), "{e}");

    let s = back.summary();
    assert_eq!(s.plans.len(), 2);
    assert_eq!(s.plans[1].variant.as_deref(), Some("pull_recoil"));
    assert_eq!(s.plans[1].bytes, 65);
    let text = s.to_string();
    assert!(text.contains("plans: 2"), "{text}");
    assert!(text.contains("variant pull_recoil: 65 bytes"), "{text}");
}

#[test]
fn a_plan_that_does_not_match_its_hash_or_a_format_2_pack_is_refused() {
    let (mut p, _) = door();
    let mut bad = plan(Some("push_recoil"), 5);
    bad.bytes[0] ^= 1;
    p.set_plan(bad, false).unwrap();
    let e = Pack::from_bytes(&p.to_bytes()).unwrap_err();
    assert!(
        matches!(&e, PackError::Inconsistent { reason, .. } if reason.contains("SHA-256")),
        "{e}"
    );

    let (p, _) = door();
    let mut bytes = p.to_bytes();
    bytes[8..10].copy_from_slice(&2u16.to_le_bytes());
    let e = Pack::from_bytes(&bytes).unwrap_err();
    assert_eq!(e, PackError::OlderFormat { found: 2 });
    let text = e.to_string();
    assert!(
        text.contains("no plans section") && text.contains("compile the task again"),
        "{text}"
    );
    bytes[8..10].copy_from_slice(&3u16.to_le_bytes());
    let e = Pack::from_bytes(&bytes).unwrap_err();
    assert_eq!(e, PackError::OlderFormat { found: 3 });
    assert!(e.to_string().contains("search_time_step"), "{e}");
}

#[test]
fn the_source_hash_of_the_same_sources_is_the_packs() {
    let (p, files) = door();
    let (doc, c) = compile("examples/door.loco");
    let _ = doc;
    let (hash, sources) = Pack::source_hash_of(&c, &files).unwrap();
    assert_eq!(hash, p.source_hash);
    assert_eq!(sources, p.sources);
    // Another task's sources hash differently.
    let (vdoc, vc) = compile("examples/valve.loco");
    let vfiles: Vec<(String, Vec<u8>)> = vdoc
        .sources
        .files()
        .map(|(_, f)| (f.path.clone(), f.text.clone().into_bytes()))
        .collect();
    let (other, _) = Pack::source_hash_of(&vc, &vfiles).unwrap();
    assert_ne!(other, p.source_hash);
}

//! Every example lowers to an IR per variant without errors.

#[path = "lower_common/mod.rs"]
mod common;
use common::*;

#[test]
fn every_example_variant_lowers_cleanly() {
    for f in example_files() {
        let (doc, c) = compile(&f);
        for v in &c.variants {
            let name = v.variant.as_deref().unwrap_or("");
            let rendered = render(&doc.sources, &v.diagnostics);
            assert!(v.ir.is_some(), "{f} variant {name:?}: no IR\n{rendered}");
            assert!(
                !v.diagnostics.iter().any(|d| d.is_error()),
                "{f} {name:?}\n{rendered}"
            );
        }
    }
}

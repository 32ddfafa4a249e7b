//! Every example lowers to an IR per variant, except where the semantic checks find a real
//! problem in it (listed in `KNOWN_FINDINGS`; each must still be reported).

#[path = "lower_common/mod.rs"]
mod common;
use common::*;

/// (file, variant, text every error of that variant contains). The dishwasher door lying open
/// at −90° reaches x = 0.3 m at 0.1 m height, where the front shanks of the robot standing at
/// x = 0 are.
const KNOWN_FINDINGS: &[(&str, &str, &str)] = &[(
    "examples/dishwasher.loco",
    "close",
    "_SHANK` and object `dishwasher` overlap",
)];

#[test]
fn examples_lower_cleanly_or_report_known_findings() {
    let mut seen = 0;
    for f in example_files() {
        let (doc, c) = compile(&f);
        for v in &c.variants {
            let name = v.variant.as_deref().unwrap_or("");
            let rendered = render(&doc.sources, &v.diagnostics);
            let known: Vec<_> = KNOWN_FINDINGS
                .iter()
                .filter(|(kf, kv, _)| *kf == f && *kv == name)
                .collect();
            if known.is_empty() {
                assert!(v.ir.is_some(), "{f} variant {name:?}: no IR\n{rendered}");
                assert!(
                    !v.diagnostics.iter().any(|d| d.is_error()),
                    "{f} {name:?}\n{rendered}"
                );
            } else {
                seen += 1;
                assert!(v.ir.is_none(), "{f} {name}: expected the known finding");
                for d in v.diagnostics.iter().filter(|d| d.is_error()) {
                    assert!(
                        known.iter().any(|(_, _, t)| d.message.contains(t)),
                        "{f} {name}: unexpected error\n{rendered}"
                    );
                }
            }
        }
    }
    assert_eq!(seen, KNOWN_FINDINGS.len());
}

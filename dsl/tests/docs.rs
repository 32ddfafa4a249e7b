//! `docs/language.md` lists every diagnostic code with its summary, so the table cannot drift
//! from `Code`.

use locoman_dsl::Code;

#[test]
fn language_doc_lists_every_code() {
    let doc = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/language.md"))
        .expect("docs/language.md");
    for c in Code::ALL {
        let row = format!("| `{}` | {} |", c.as_str(), c.summary());
        assert!(doc.contains(&row), "docs/language.md lacks the row {row}");
    }
    let rows = doc.lines().filter(|l| l.starts_with("| `E")).count();
    assert_eq!(
        rows,
        Code::ALL.len(),
        "the table lists codes that do not exist"
    );
}

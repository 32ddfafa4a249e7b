//! Property tests: the parser and checker never panic, on random bytes or on mutated examples;
//! the formatter is idempotent, keeps every comment and never changes what a file means.
//! Case counts are bounded so the suite runs in seconds under `cargo test --release`.

mod common;
use common::*;
use locoman_dsl::format::format_source;
use locoman_dsl::{Document, MemoryLoader};
use proptest::prelude::*;

const ROOT: &str = "examples/task.loco";

fn loader_with(text: &str) -> MemoryLoader {
    let robot = std::fs::read(examples_dir().join("robots/locobot.loco")).expect("robot file");
    MemoryLoader::new()
        .with("examples/robots/locobot.loco", robot)
        .with(ROOT, text)
}

fn example_texts() -> Vec<String> {
    let mut v: Vec<String> = example_files()
        .iter()
        .map(|p| std::fs::read_to_string(p).expect("example"))
        .collect();
    v.push(std::fs::read_to_string(examples_dir().join("robots/locobot.loco")).expect("robot"));
    v
}

/// Parse and check everything, returning the number of diagnostics (must not panic).
fn check_all(bytes: &[u8]) -> usize {
    let loader = MemoryLoader::new().with(ROOT, bytes.to_vec());
    let doc = Document::load(ROOT, &loader).expect("in memory");
    let mut n = doc.check(&loader).len();
    for v in doc.variants() {
        n += doc.lower(Some(&v.value), &loader).diagnostics.len();
    }
    n
}

const TOKENS: &[&str] = &[
    "{",
    "}",
    "(",
    ")",
    "[",
    "]",
    "=",
    "==",
    "..",
    ",",
    ".",
    "-",
    "+",
    "*",
    "/",
    "\"",
    "\n",
    " ",
    "//",
    "m",
    "deg",
    "N*m/rad",
    "kg",
    "let x = ",
    "repeat i in 0..3 {",
    "use \"robots/locobot.loco\"",
    "remove task.goal",
    "forbid gripper with ",
    "variant v {",
    "tunable(",
    "around(",
    "rim[i]",
    "0",
    "-1e9",
    "1e308",
    "é",
    "\u{0}",
    "true",
    "LF_FOOT",
    "object ",
];

#[derive(Debug, Clone)]
enum Edit {
    Delete(usize, usize),
    Insert(usize, usize),
    Duplicate(usize, usize),
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        (any::<usize>(), 0usize..40).prop_map(|(a, n)| Edit::Delete(a, n)),
        (any::<usize>(), 0..TOKENS.len()).prop_map(|(a, t)| Edit::Insert(a, t)),
        (any::<usize>(), 0usize..200).prop_map(|(a, n)| Edit::Duplicate(a, n)),
    ]
}

fn floor_boundary(s: &str, mut i: usize) -> usize {
    i = i.min(s.len());
    while !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

fn mutate(text: &str, edits: &[Edit]) -> String {
    let mut s = text.to_string();
    for e in edits {
        let len = s.len().max(1);
        match *e {
            Edit::Delete(a, n) => {
                let a = floor_boundary(&s, a % len);
                let b = floor_boundary(&s, a + n);
                s.replace_range(a..b, "");
            }
            Edit::Insert(a, t) => {
                let a = floor_boundary(&s, a % len);
                s.insert_str(a, TOKENS[t]);
            }
            Edit::Duplicate(a, n) => {
                let a = floor_boundary(&s, a % len);
                let b = floor_boundary(&s, a + n);
                let piece = s[a..b].to_string();
                s.insert_str(b, &piece);
            }
        }
    }
    s
}

fn comment_count(text: &str) -> usize {
    // Comments contain no quotes in the examples, so counting `//` outside strings per line is enough.
    text.lines()
        .filter(|l| l.split('"').step_by(2).any(|part| part.contains("//")))
        .count()
}

/// The lowered problems (base and variants) as JSON with all source positions removed.
fn meaning(text: &str) -> Vec<serde_json::Value> {
    fn strip(v: &mut serde_json::Value) {
        match v {
            serde_json::Value::Object(m) => {
                m.retain(|k, _| k != "span");
                m.values_mut().for_each(strip);
            }
            serde_json::Value::Array(a) => a.iter_mut().for_each(strip),
            _ => {}
        }
    }
    let loader = loader_with(text);
    let doc = Document::load(ROOT, &loader).expect("in memory");
    let mut out = Vec::new();
    let mut names = vec![None];
    names.extend(doc.variants().into_iter().map(|v| Some(v.value)));
    for v in names {
        let l = doc.lower(v.as_deref(), &loader);
        let mut j = serde_json::to_value(&l.problem).expect("serialisable");
        strip(&mut j);
        let codes: Vec<&str> = l.diagnostics.iter().map(|d| d.code.as_str()).collect();
        out.push(serde_json::json!({ "problem": j, "codes": codes }));
    }
    out
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..512)) {
        check_all(&bytes);
    }

    #[test]
    fn random_token_soup_never_panics(tokens in proptest::collection::vec(0..TOKENS.len(), 0..80)) {
        let text: String = tokens.iter().map(|&t| TOKENS[t]).collect();
        check_all(text.as_bytes());
        let _ = format_source(&text);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]

    #[test]
    fn mutated_examples_never_panic(which in 0usize..6, edits in proptest::collection::vec(edit(), 1..6)) {
        let texts = example_texts();
        let text = mutate(&texts[which % texts.len()], &edits);
        let loader = loader_with(&text);
        let doc = Document::load(ROOT, &loader).expect("in memory");
        doc.check(&loader);
        for v in doc.variants() {
            doc.lower(Some(&v.value), &loader);
        }
    }

    #[test]
    fn formatting_is_idempotent_and_keeps_meaning(which in 0usize..6, edits in proptest::collection::vec(edit(), 0..3)) {
        let texts = example_texts();
        let text = mutate(&texts[which % texts.len()], &edits);
        if let Ok(once) = format_source(&text) {
            let twice = format_source(&once).expect("formatted output parses");
            prop_assert_eq!(&twice, &once);
            prop_assert_eq!(comment_count(&once), comment_count(&text));
            prop_assert_eq!(meaning(&once), meaning(&text));
        }
    }
}

#[test]
fn examples_are_formatted() {
    for (p, text) in example_files().iter().zip(example_texts()) {
        assert_eq!(
            format_source(&text).expect("formats"),
            text,
            "{} is not formatted",
            p.display()
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    /// Any indentation, and any spacing around the `=` of code lines, formats back to the
    /// canonical example.
    #[test]
    fn reindented_examples_format_back(which in 0usize..6, indents in proptest::collection::vec(0usize..6, 400)) {
        let texts = example_texts();
        let text = &texts[which % texts.len()];
        let messy: String = text
            .lines()
            .enumerate()
            .map(|(i, l)| {
                let l = l.trim_start();
                // Comments are kept verbatim by the formatter, so only code lines get extra spaces.
                let l = if l.starts_with("//") { l.to_string() } else { l.replacen(" = ", "   =  ", 1) };
                format!("{}{}\n", " ".repeat(indents[i % indents.len()]), l)
            })
            .collect();
        prop_assert_eq!(format_source(&messy).expect("formats"), text.clone());
    }
}

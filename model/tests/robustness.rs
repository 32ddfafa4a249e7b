//! Bad input never panics: seeded random corruptions of real URDFs (truncations, byte
//! substitutions, deleted spans) either load or return an error.

mod common;

use common::Rng;
use locoman_model::{LoadOptions, load_urdf_str};

fn corrupt(text: &str, rng: &mut Rng) -> String {
    let bytes = text.as_bytes();
    let n = bytes.len();
    let at = (rng.next_u64() as usize) % n;
    let mut out = bytes.to_vec();
    match rng.next_u64() % 4 {
        0 => out.truncate(at),
        1 => {
            let junk = b"<>\"=/ 0x-n.e";
            out[at] = junk[(rng.next_u64() as usize) % junk.len()];
        }
        2 => {
            let len = 1 + (rng.next_u64() as usize) % 200;
            out.drain(at..(at + len).min(n));
        }
        _ => {
            // Duplicate a span (repeated elements, names and attributes).
            let len = 1 + (rng.next_u64() as usize) % 300;
            let span: Vec<u8> = out[at..(at + len).min(n)].to_vec();
            let to = (rng.next_u64() as usize) % n;
            out.splice(to..to, span);
        }
    }
    String::from_utf8_lossy(&out).into_owned()
}

#[test]
fn corrupted_urdfs_never_panic() {
    let mut rng = Rng::new(2024);
    let mut errors = 0;
    let total = 300;
    for (_, path) in common::robots() {
        let text = std::fs::read_to_string(&path).unwrap();
        for _ in 0..total / 5 {
            let bad = corrupt(&text, &mut rng);
            let result =
                std::panic::catch_unwind(|| load_urdf_str(&bad, None, &LoadOptions::default()));
            match result {
                Err(_) => panic!("loader panicked on a corrupted {}:\n{bad}", path.display()),
                Ok(Err(e)) => {
                    errors += 1;
                    assert!(!e.message.is_empty());
                }
                Ok(Ok(_)) => {}
            }
        }
    }
    // Most corruptions must be caught (a corrupted comment or whitespace may still load).
    assert!(
        errors > total / 3,
        "only {errors} of {total} corruptions were rejected"
    );
}

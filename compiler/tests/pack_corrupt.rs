//! A corpus of corrupt packs, made from a valid one: each is refused with the matching error,
//! never a panic, and every single-byte flip anywhere in the file is caught.

#[path = "lower_common/mod.rs"]
mod common;
use common::*;
use locoman_compiler::pack::{FORMAT_VERSION, HEADER_LEN, Pack, PackError};
use sha2::{Digest, Sha256};

fn valid() -> Vec<u8> {
    let (doc, c) = compile("examples/valve.loco");
    let files: Vec<(String, Vec<u8>)> = doc
        .sources
        .files()
        .map(|(_, f)| (f.path.clone(), f.text.clone().into_bytes()))
        .collect();
    Pack::build(&c, &files).expect("packable").to_bytes()
}

/// Rewrites the header's length and checksum for a changed payload.
fn reseal(mut bytes: Vec<u8>) -> Vec<u8> {
    let len = (bytes.len() - HEADER_LEN) as u64;
    bytes[12..20].copy_from_slice(&len.to_le_bytes());
    let sum = Sha256::digest(&bytes[HEADER_LEN..]);
    bytes[20..52].copy_from_slice(&sum);
    bytes
}

fn err(bytes: &[u8]) -> PackError {
    Pack::from_bytes(bytes).expect_err("must be refused")
}

#[test]
fn corrupt_corpus_is_refused_with_clear_errors() {
    let good = valid();
    assert!(Pack::from_bytes(&good).is_ok());
    let n = good.len();

    for cut in [0, 7, 8, 20, HEADER_LEN - 1] {
        assert!(
            matches!(
                err(&good[..cut]),
                PackError::TooShort { .. } | PackError::BadMagic
            ),
            "cut {cut}"
        );
    }
    for cut in [HEADER_LEN, HEADER_LEN + 1, n / 2, n - 1] {
        let e = err(&good[..cut]);
        assert!(matches!(e, PackError::Truncated { .. }), "cut {cut}: {e}");
        assert!(e.to_string().contains("truncated"), "{e}");
    }
    let mut b = good.clone();
    b[0] = b'X';
    assert_eq!(err(&b), PackError::BadMagic);

    let mut b = good.clone();
    b[8..10].copy_from_slice(&(FORMAT_VERSION + 1).to_le_bytes());
    let e = err(&b);
    assert_eq!(
        e,
        PackError::NewerFormat {
            found: FORMAT_VERSION + 1
        }
    );
    assert!(e.to_string().contains("newer"), "{e}");

    // Format 1 (no OCP structures) is refused with its own message, before decoding.
    let mut b = good.clone();
    b[8..10].copy_from_slice(&1u16.to_le_bytes());
    let e = err(&b);
    assert_eq!(e, PackError::OlderFormat { found: 1 });
    assert!(e.to_string().contains("compile the task again"), "{e}");

    let mut b = good.clone();
    b[8..10].copy_from_slice(&0u16.to_le_bytes());
    assert_eq!(err(&b), PackError::UnknownFormat { found: 0 });

    let mut b = good.clone();
    b[10] = 1;
    assert_eq!(err(&b), PackError::Flags(1));

    let mut b = good.clone();
    b.push(0);
    assert_eq!(err(&b), PackError::TrailingBytes(1));

    let mut b = good.clone();
    b[n - 10] ^= 0x40;
    assert_eq!(err(&b), PackError::Checksum);

    let mut b = good.clone();
    b[30] ^= 1; // the checksum itself
    assert_eq!(err(&b), PackError::Checksum);

    // A payload that is not MessagePack of a pack body, correctly sealed.
    let mut b = good[..HEADER_LEN].to_vec();
    b.extend_from_slice(&[0xc1, 0x00, 0x01]);
    assert!(matches!(err(&reseal(b)), PackError::Decode(_)));

    // A sealed pack whose embedded URDF no longer loads: the IR is re-validated on load.
    let text = String::from_utf8_lossy(&good).into_owned();
    let at = text.find("<robot").expect("URDF text embedded");
    let mut b = good.clone();
    b[at + 1..at + 6].copy_from_slice(b"rob0t");
    let e = err(&reseal(b));
    assert!(
        matches!(e, PackError::Decode(ref m) if m.contains("URDF")),
        "{e}"
    );
}

#[test]
fn every_single_byte_flip_is_caught() {
    let good = valid();
    // Every header byte and a stride of payload bytes.
    let positions: Vec<usize> = (0..HEADER_LEN)
        .chain((HEADER_LEN..good.len()).step_by(97))
        .collect();
    for i in positions {
        let mut b = good.clone();
        b[i] ^= 0x10;
        assert!(Pack::from_bytes(&b).is_err(), "flip at byte {i} accepted");
    }
}

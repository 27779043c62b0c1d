//! Fuzz target for the database reader (`database::decode`) and the predictor built from
//! what it accepts (`Predictor::new`: the key index and the directivity triangulations).
//!
//! A database's payload is checksummed, so mutated files would almost all stop at the
//! checksum. The first input byte therefore chooses how the rest is used:
//! - `0 mod 3`: the rest is a whole file, header included;
//! - `1 mod 3`: the rest patches a small valid payload (two hemispheres of
//!   `fuzz/seeds/one-flyover.hemi`): four bytes of offset, then the bytes written there;
//! - `2 mod 3`: the valid payload cut at an offset (four bytes) with the rest appended.
//!
//! In the last two the header is rebuilt with the right length and checksum, so that the
//! bincode decoder and the database's invariant check see the mutation. Nothing may panic.
//!
//! Run: `cargo +nightly fuzz run read_database -- -runs=10000000` from the crate root.
#![no_main]

use hemiprint::database::{Database, FORMAT_VERSION, MAGIC, decode, encode};
use hemiprint::footprint::Predictor;
use libfuzzer_sys::fuzz_target;
use std::path::Path;
use std::sync::OnceLock;

const SEED: &[u8] = include_bytes!("../seeds/one-flyover.hemi");
const HEADER_LEN: usize = 8 + 4 + 8 + 4;

/// The payload of the seed database cut to two hemispheres.
fn small_payload() -> &'static [u8] {
    static PAYLOAD: OnceLock<Vec<u8>> = OnceLock::new();
    PAYLOAD.get_or_init(|| {
        let mut db: Database = decode(SEED, Path::new("one-flyover.hemi")).expect("seed database");
        db.hemispheres.truncate(2);
        encode(&db).expect("encodes")[HEADER_LEN..].to_vec()
    })
}

fn with_header(payload: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(HEADER_LEN + payload.len());
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(&crc32fast::hash(payload).to_le_bytes());
    out.extend_from_slice(payload);
    out
}

fn offset(bytes: &[u8], len: usize) -> usize {
    let mut b = [0u8; 4];
    b[..bytes.len().min(4)].copy_from_slice(&bytes[..bytes.len().min(4)]);
    u32::from_le_bytes(b) as usize % len.max(1)
}

fuzz_target!(|data: &[u8]| {
    let Some((&mode, rest)) = data.split_first() else {
        return;
    };
    let file = match mode % 3 {
        0 => rest.to_vec(),
        1 => {
            let mut payload = small_payload().to_vec();
            let at = offset(rest, payload.len());
            for (i, &b) in rest.iter().skip(4).enumerate() {
                if let Some(slot) = payload.get_mut(at + i) {
                    *slot = b;
                }
            }
            with_header(&payload)
        }
        _ => {
            let payload = small_payload();
            let at = offset(rest, payload.len());
            let mut cut = payload[..at].to_vec();
            cut.extend_from_slice(rest.get(4..).unwrap_or(&[]));
            with_header(&cut)
        }
    };
    if let Ok(db) = decode(&file, Path::new("fuzz.hemi")) {
        let _ = Predictor::new(&db);
    }
});

//! The `.hemi` database file: a checked header, then the bincode-encoded [`Database`].
//!
//! Layout (little endian): magic `b"HEMIPRNT"` (8 bytes), format version `u32`, payload
//! length `u64`, CRC-32 (IEEE) of the payload `u32`, payload. A truncated, foreign,
//! wrong-version or corrupted file is refused with its own error. Files are written
//! atomically: into a temporary sibling, flushed, then renamed over the target.

use super::Database;
use crate::effects::{EffectError, Registry};
use std::path::{Path, PathBuf};

/// File magic.
pub const MAGIC: &[u8; 8] = b"HEMIPRNT";
/// Current format version.
pub const FORMAT_VERSION: u32 = 4;
/// The oldest format version still read. Each version since appended one field to the
/// database: version 3 [`super::DatabaseKind`], version 4 the
/// [`super::ConditionBlendRecord`]. So a version-3 payload is a version-4 payload blending
/// in dB without that last field, and a version-2 payload one of the seed kind without
/// the last two; both are read as such.
pub const LEGACY_FORMAT_VERSION: u32 = 2;
const HEADER_LEN: usize = 8 + 4 + 8 + 4;

/// Why a database file cannot be read or written.
#[derive(Debug, thiserror::Error)]
pub enum DatabaseFileError {
    /// The file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// The file does not start with the hemiprint magic: not a database.
    #[error("{path}: not a hemiprint database (no HEMIPRNT magic)")]
    Foreign {
        /// The file.
        path: PathBuf,
    },
    /// A database of another format version; rebuild it with this hemiprint.
    #[error(
        "{path}: database format version {found}, this hemiprint reads version {expected}; rebuild it with `hemiprint ingest`"
    )]
    WrongVersion {
        /// The file.
        path: PathBuf,
        /// Version found.
        found: u32,
        /// Version expected.
        expected: u32,
    },
    /// The file is shorter than its header says.
    #[error("{path}: truncated: {found} bytes, expected {expected}")]
    Truncated {
        /// The file.
        path: PathBuf,
        /// Bytes found.
        found: u64,
        /// Bytes expected.
        expected: u64,
    },
    /// The payload does not match its checksum or does not decode.
    #[error("{path}: corrupted: {what}")]
    Corrupted {
        /// The file.
        path: PathBuf,
        /// What failed.
        what: String,
    },
    /// The database was built with an effect this program does not hold as stored.
    #[error("{path}: {source}")]
    Effects {
        /// The file.
        path: PathBuf,
        /// Which effect and why.
        source: EffectError,
    },
    /// The decoded database violates an invariant.
    #[error("{path}: {source}")]
    Invalid {
        /// The file.
        path: PathBuf,
        /// The violated invariant.
        source: super::InvariantError,
    },
}

/// Encodes a database into the file format.
pub fn encode(db: &Database) -> Result<Vec<u8>, String> {
    let payload = bincode::serde::encode_to_vec(db, bincode::config::standard())
        .map_err(|e| e.to_string())?;
    let mut out = Vec::with_capacity(HEADER_LEN + payload.len());
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(&crc32fast::hash(&payload).to_le_bytes());
    out.extend_from_slice(&payload);
    Ok(out)
}

/// Decodes the bincode payload with a limit on what its length prefixes may claim: a
/// corrupted length (a string of 7·10¹⁸ bytes in a 10-byte payload) is an error, not an
/// allocation that aborts the process. The limit is the first of 16 MiB, 256 MiB, 4 GiB and
/// 64 GiB that is at least 16 times the payload (a decoded database takes at most that many
/// bytes per payload byte: varint integers of one byte decode to eight).
fn decode_payload(payload: &[u8]) -> Result<(Database, usize), bincode::error::DecodeError> {
    use bincode::config::standard;
    use bincode::serde::decode_from_slice;
    let need = 16 * payload.len() as u64;
    if need <= 1 << 24 {
        decode_from_slice(payload, standard().with_limit::<{ 1 << 24 }>())
    } else if need <= 1 << 28 {
        decode_from_slice(payload, standard().with_limit::<{ 1 << 28 }>())
    } else if need <= 1 << 32 {
        decode_from_slice(payload, standard().with_limit::<{ 1 << 32 }>())
    } else {
        decode_from_slice(payload, standard().with_limit::<{ 1 << 36 }>())
    }
}

/// Decodes a database from file bytes; `path` names the file in errors.
pub fn decode(bytes: &[u8], path: &Path) -> Result<Database, DatabaseFileError> {
    let path_buf = path.to_path_buf();
    if bytes.len() < 8 || &bytes[..8] != MAGIC {
        return Err(DatabaseFileError::Foreign { path: path_buf });
    }
    if bytes.len() < HEADER_LEN {
        return Err(DatabaseFileError::Truncated {
            path: path_buf,
            found: bytes.len() as u64,
            expected: HEADER_LEN as u64,
        });
    }
    let version = u32::from_le_bytes(bytes[8..12].try_into().expect("4 bytes"));
    if !(LEGACY_FORMAT_VERSION..=FORMAT_VERSION).contains(&version) {
        return Err(DatabaseFileError::WrongVersion {
            path: path_buf,
            found: version,
            expected: FORMAT_VERSION,
        });
    }
    let length = u64::from_le_bytes(bytes[12..20].try_into().expect("8 bytes"));
    let crc = u32::from_le_bytes(bytes[20..24].try_into().expect("4 bytes"));
    let expected = HEADER_LEN as u64 + length;
    if (bytes.len() as u64) < expected {
        return Err(DatabaseFileError::Truncated {
            path: path_buf,
            found: bytes.len() as u64,
            expected,
        });
    }
    if (bytes.len() as u64) > expected {
        return Err(DatabaseFileError::Corrupted {
            path: path_buf,
            what: format!("{} bytes after the payload", bytes.len() as u64 - expected),
        });
    }
    let payload = &bytes[HEADER_LEN..];
    if crc32fast::hash(payload) != crc {
        return Err(DatabaseFileError::Corrupted {
            path: path_buf,
            what: "checksum mismatch".into(),
        });
    }
    // An older payload with the fields appended since (the module constants): the seed
    // kind's variant index (varint 0) for version 2, then for versions 2 and 3 the dB
    // blend's variant index and an empty candidate table (varints 0, 0).
    let appended: &[u8] = match version {
        2 => &[0, 0, 0],
        3 => &[0, 0],
        _ => &[],
    };
    let legacy: Vec<u8>;
    let payload = if appended.is_empty() {
        payload
    } else {
        legacy = payload.iter().chain(appended).copied().collect();
        &legacy[..]
    };
    let (db, used) = decode_payload(payload).map_err(|e| DatabaseFileError::Corrupted {
        path: path_buf.clone(),
        what: e.to_string(),
    })?;
    if used != payload.len() {
        return Err(DatabaseFileError::Corrupted {
            path: path_buf,
            what: "payload longer than the database".into(),
        });
    }
    db.check().map_err(|source| DatabaseFileError::Invalid {
        path: path.to_path_buf(),
        source,
    })?;
    Ok(db)
}

/// Reads and checks a database file. The header is read first: a file that is not a
/// database (`/dev/zero`, a campaign folder's CSV) is refused after 24 bytes, and no more
/// than the payload length the header declares is read, at most
/// [`crate::io::MAX_DATABASE_BYTES`]. Its effects must be built-in ones at the stored versions
/// and parameters ([`read_database_with`] for a registry with a user's effects).
pub fn read_database(path: &Path) -> Result<Database, DatabaseFileError> {
    read_database_with(path, &Registry::builtin())
}

/// As [`read_database`], with the effects stored in the database rebuilt from `registry`:
/// a database built with an effect the registry does not hold, or holds at another version
/// or with other parameters, is refused with a message that names it.
pub fn read_database_with(path: &Path, registry: &Registry) -> Result<Database, DatabaseFileError> {
    let db = read_database_unchecked(path)?;
    registry
        .effects_for(&db.effects)
        .map_err(|source| DatabaseFileError::Effects {
            path: path.to_path_buf(),
            source,
        })?;
    Ok(db)
}

fn read_database_unchecked(path: &Path) -> Result<Database, DatabaseFileError> {
    use std::io::Read;
    let io = |source| DatabaseFileError::Io {
        path: path.to_path_buf(),
        source,
    };
    let mut file = std::fs::File::open(path).map_err(io)?;
    if file.metadata().map_err(io)?.is_dir() {
        return Err(io(std::io::Error::other(
            "is a folder, expected a database file",
        )));
    }
    let mut bytes = Vec::with_capacity(HEADER_LEN);
    (&mut file)
        .take(HEADER_LEN as u64)
        .read_to_end(&mut bytes)
        .map_err(io)?;
    if bytes.len() < HEADER_LEN || &bytes[..8] != MAGIC {
        // Foreign or truncated: decode says which.
        return decode(&bytes, path);
    }
    let length = u64::from_le_bytes(bytes[12..20].try_into().expect("8 bytes"));
    if length > crate::io::MAX_DATABASE_BYTES {
        return Err(DatabaseFileError::Corrupted {
            path: path.to_path_buf(),
            what: format!(
                "the header declares a payload of {length} bytes, more than the {} MiB a database may hold",
                crate::io::MAX_DATABASE_BYTES >> 20
            ),
        });
    }
    // One byte more than declared, so that trailing bytes are reported.
    file.take(length + 1).read_to_end(&mut bytes).map_err(io)?;
    decode(&bytes, path)
}

/// Writes a database atomically (temporary sibling, then rename).
pub fn write_database(db: &Database, path: &Path) -> Result<(), DatabaseFileError> {
    db.check().map_err(|source| DatabaseFileError::Invalid {
        path: path.to_path_buf(),
        source,
    })?;
    let bytes = encode(db).map_err(|what| DatabaseFileError::Corrupted {
        path: path.to_path_buf(),
        what,
    })?;
    crate::io::write_atomically(path, &bytes).map_err(|source| DatabaseFileError::Io {
        path: path.to_path_buf(),
        source,
    })
}

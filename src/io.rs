//! File input and output: every file hemiprint writes goes through here, so that a reader
//! never sees a half-written file and a rejected input writes nothing; capped reads; the
//! memory the machine has available for a run.

use std::io::{Read, Write};
use std::path::{Path, PathBuf};

/// Memory the kernel can still give this process without swapping, bytes: `MemAvailable`
/// of `/proc/meminfo` (Linux); `None` where that is not known.
pub fn available_memory_bytes() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

/// Largest procedure, helicopter, spectrum, carpet-microphone or validation-summary file
/// read, bytes (64 MiB). These files are a few kB (a 200-flyover validation summary is
/// under 1 MB); the cap stops a wrong path such as `/dev/zero` from being read until memory
/// runs out.
pub const MAX_TEXT_FILE_BYTES: u64 = 64 << 20;

/// Largest campaign file read (`track.csv`, `levels.csv`, ...), bytes (1 GiB). A flyover's
/// `levels.csv` over 29 microphones is under 1 MB; a gigabyte is a thousand times that and
/// still fits in memory once parsed (levels are kept as 4-byte numbers).
pub const MAX_CAMPAIGN_FILE_BYTES: u64 = 1 << 30;

/// Largest database file read, bytes (4 GiB). The 200-flyover default database is 18 MB; a
/// database is decoded whole into memory, and 4 GiB leaves room on a machine with 16 GB.
pub const MAX_DATABASE_BYTES: u64 = 4 << 30;

/// Reads the whole of `path`, refusing more than `max_bytes` (an `InvalidData` error that
/// says so) and a folder (`Is a directory`) before reading.
pub fn read_capped(path: &Path, max_bytes: u64) -> std::io::Result<Vec<u8>> {
    let file = std::fs::File::open(path)?;
    let meta = file.metadata()?;
    if meta.is_dir() {
        return Err(std::io::Error::other("is a folder, expected a file"));
    }
    let mut bytes = Vec::with_capacity(meta.len().min(max_bytes) as usize);
    file.take(max_bytes + 1).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > max_bytes {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!(
                "larger than {} MiB, more than such a file can hold: is it the right file?",
                max_bytes >> 20
            ),
        ));
    }
    Ok(bytes)
}

/// As [`read_capped`], as UTF-8 text (an `InvalidData` error otherwise).
pub fn read_text_capped(path: &Path, max_bytes: u64) -> std::io::Result<String> {
    String::from_utf8(read_capped(path, max_bytes)?).map_err(|e| {
        std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!(
                "not UTF-8 text (first invalid byte at offset {})",
                e.utf8_error().valid_up_to()
            ),
        )
    })
}

/// A hidden temporary sibling of `path` in the same directory (so the rename is atomic),
/// unique to this process, keeping the extension (plotters picks the image format from
/// it): `dir/a.png` → `dir/.a.tmp-PID.png`.
pub fn temporary_sibling(path: &Path) -> PathBuf {
    let stem = path
        .file_stem()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "output".into());
    let tmp = match path.extension() {
        Some(ext) => format!(
            ".{stem}.tmp-{}.{}",
            std::process::id(),
            ext.to_string_lossy()
        ),
        None => format!(".{stem}.tmp-{}", std::process::id()),
    };
    match path.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => dir.join(tmp),
        _ => PathBuf::from(tmp),
    }
}

/// Writes `bytes` to `path` atomically: a temporary sibling is written and flushed to
/// disk, then renamed over `path`. On error the temporary file is removed.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let tmp = temporary_sibling(path);
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atomic_write_replaces_and_leaves_no_temporary() {
        let dir = std::env::temp_dir().join(format!("hemiprint-io-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("a.txt");
        write_atomically(&p, b"one").unwrap();
        write_atomically(&p, b"two").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"two");
        assert!(!temporary_sibling(&p).exists());
        // A target in a missing directory fails and leaves nothing behind.
        let bad = dir.join("missing").join("b.txt");
        assert!(write_atomically(&bad, b"x").is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn capped_reads_refuse_endless_files_and_folders() {
        let e = read_capped(Path::new("/dev/zero"), 1 << 20).unwrap_err();
        assert!(e.to_string().contains("larger than 1 MiB"), "{e}");
        let e = read_capped(&std::env::temp_dir(), 1 << 20).unwrap_err();
        assert!(e.to_string().contains("is a folder"), "{e}");
        let e = read_text_capped(Path::new("/dev/zero"), 1 << 20).unwrap_err();
        assert!(e.to_string().contains("larger than"), "{e}");
    }
}

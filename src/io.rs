//! File output that never leaves a half-written file behind, and the lock that keeps two
//! processes out of one run directory.

use std::fs::{File, OpenOptions, TryLockError};
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Writes `bytes` to a temporary file beside `path` (a name unique to this process and
/// call, so two writers never share one), flushes it to the disk, renames it over `path`
/// and flushes the directory, so a reader, a crash or a power cut sees either the old
/// file or the new one, whole.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(format!(
        ".{}-{}.tmp",
        std::process::id(),
        COUNTER.fetch_add(1, Ordering::Relaxed)
    ));
    let tmp = PathBuf::from(tmp);
    let written = (|| {
        let mut f = File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if written.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    written?;
    sync_dir(path)
}

/// Flushes the directory holding `path`, so a rename in it survives a power cut.
fn sync_dir(path: &Path) -> std::io::Result<()> {
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    // Directories cannot be opened for syncing on every platform; where they can, do.
    match File::open(dir) {
        Ok(d) => d.sync_all().or(Ok(())),
        Err(_) => Ok(()),
    }
}

/// An exclusive lock on a file, held for the lock's lifetime (an advisory OS lock, so it
/// ends with the process that held it, however that process ended: a lock file left by a
/// killed process is stale and taken over). The file holds the holder's process id.
#[derive(Debug)]
pub struct FileLock {
    _file: File,
}

/// Why a lock could not be taken.
#[derive(Debug, thiserror::Error)]
pub enum LockError {
    /// Another live process holds it.
    #[error("{file}: held by another process (pid {pid}); stop it or wait for it to end")]
    Held {
        /// The lock file.
        file: String,
        /// The holder's process id, as it wrote it ("unknown" if unreadable).
        pid: String,
    },
    /// The lock file could not be opened or written.
    #[error("{file}: {source}")]
    Io {
        /// The lock file.
        file: String,
        /// What failed.
        source: std::io::Error,
    },
}

impl FileLock {
    /// Takes the lock on `path` (created if needed) and writes this process's id into it.
    pub fn acquire(path: &Path) -> Result<Self, LockError> {
        let io = |source| LockError::Io {
            file: path.display().to_string(),
            source,
        };
        let mut file = OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(path)
            .map_err(io)?;
        match file.try_lock() {
            Ok(()) => {}
            Err(TryLockError::WouldBlock) => {
                return Err(LockError::Held {
                    file: path.display().to_string(),
                    pid: holder(&mut file),
                })
            }
            Err(TryLockError::Error(e)) => return Err(io(e)),
        }
        file.set_len(0).map_err(io)?;
        file.seek(SeekFrom::Start(0)).map_err(io)?;
        writeln!(file, "{}", std::process::id()).map_err(io)?;
        file.sync_all().map_err(io)?;
        Ok(Self { _file: file })
    }

    /// The id of the live process that holds the lock on `path`, if one does (`None` when
    /// the file is missing or its lock is free: no holder, or a stale file).
    pub fn holder(path: &Path) -> Option<String> {
        let mut file = OpenOptions::new().read(true).write(true).open(path).ok()?;
        match file.try_lock() {
            Err(TryLockError::WouldBlock) => Some(holder(&mut file)),
            _ => None,
        }
    }
}

fn holder(file: &mut File) -> String {
    let mut text = String::new();
    let _ = file.seek(SeekFrom::Start(0));
    let _ = file.read_to_string(&mut text);
    match text.trim() {
        "" => "unknown".into(),
        t => t.to_string(),
    }
}

/// FNV-1a (64 bit) of `bytes`: a checksum that catches corrupted files (not an attacker).
pub fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x0100_0000_01b3)
    })
}

/// `magic`, the payload's checksum (8 bytes, little-endian) and the payload: a binary file
/// that [`unframe`] can tell from a truncated or corrupted one.
pub fn frame(magic: &[u8], payload: &[u8]) -> Vec<u8> {
    let mut bytes = Vec::with_capacity(magic.len() + 8 + payload.len());
    bytes.extend_from_slice(magic);
    bytes.extend_from_slice(&fnv1a(payload).to_le_bytes());
    bytes.extend_from_slice(payload);
    bytes
}

/// The payload of a file written by [`frame`] with `magic`, or what is wrong with it.
pub fn unframe<'a>(magic: &[u8], bytes: &'a [u8]) -> Result<&'a [u8], &'static str> {
    let rest = bytes.strip_prefix(magic).ok_or("bad header")?;
    if rest.len() < 8 {
        return Err("truncated");
    }
    let (sum, payload) = rest.split_at(8);
    if sum != fnv1a(payload).to_le_bytes() {
        return Err("checksum mismatch: the file is truncated or corrupted");
    }
    Ok(payload)
}

//! File output that never leaves a half-written file behind.

use std::path::Path;

/// Writes `bytes` to a temporary file beside `path`, then renames it over `path`, so a
/// reader (or a crash) sees either the old file or the new one.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    let tmp = std::path::PathBuf::from(tmp);
    std::fs::write(&tmp, bytes)?;
    std::fs::rename(&tmp, path)
}

/// FNV-1a (64 bit) of `bytes`: a checksum that catches corrupted files (not an attacker).
fn fnv1a(bytes: &[u8]) -> u64 {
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

//! The vendored Rapier is the crates.io source plus exactly `vendor/rapier3d.patch`: the
//! patch reversed in memory gives back, file by file, the SHA-256 checksums that
//! `vendor/rapier3d.sh apply` recorded from the crates.io crate (in `cargo vendor`'s
//! `.cargo-checksum.json` format), and no other file was added or changed. Offline.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use sha2::{Digest, Sha256};

/// One file's part of a unified diff: its path and its hunks' body lines.
struct FilePatch {
    path: String,
    created: bool,
    hunks: Vec<Hunk>,
}

struct Hunk {
    /// First line of the hunk in the patched file (1-based; 0 for an empty file).
    new_start: usize,
    /// Body lines with their first character (' ', '-', '+') and the line ending.
    lines: Vec<(char, String)>,
}

/// Parses a `git diff` unified diff (as `vendor/rapier3d.sh diff` writes it).
fn parse_patch(text: &str) -> Result<Vec<FilePatch>, String> {
    let mut files: Vec<FilePatch> = Vec::new();
    let mut lines = text.split_inclusive('\n').peekable();
    while let Some(line) = lines.next() {
        if line.starts_with("diff --git ") {
            files.push(FilePatch {
                path: String::new(),
                created: false,
                hunks: Vec::new(),
            });
        } else if let Some(old) = line.strip_prefix("--- ") {
            let file = files.last_mut().ok_or("'---' before 'diff --git'")?;
            file.created = old.trim_end() == "/dev/null";
        } else if let Some(new) = line.strip_prefix("+++ ") {
            let file = files.last_mut().ok_or("'+++' before 'diff --git'")?;
            let new = new.trim_end();
            file.path = new
                .strip_prefix("b/")
                .ok_or_else(|| format!("a deleted or unprefixed file: {new}"))?
                .to_string();
        } else if let Some(header) = line.strip_prefix("@@ -") {
            let file = files.last_mut().ok_or("hunk before 'diff --git'")?;
            let plus = header.split(' ').nth(1).ok_or("bad hunk header")?;
            let new_start: usize = plus
                .trim_start_matches('+')
                .split(',')
                .next()
                .and_then(|s| s.parse().ok())
                .ok_or_else(|| format!("bad hunk header: {line}"))?;
            let mut body = Vec::new();
            while let Some(l) = lines.peek() {
                let kind = l.chars().next().unwrap_or('\n');
                match kind {
                    ' ' | '-' | '+' => body.push((kind, l[1..].to_string())),
                    '\\' => {
                        // "\ No newline at end of file": the previous line has no ending.
                        let last: &mut (char, String) =
                            body.last_mut().ok_or("'\\' before any hunk line")?;
                        last.1.pop();
                    }
                    _ => break,
                }
                lines.next();
            }
            file.hunks.push(Hunk {
                new_start,
                lines: body,
            });
        }
    }
    Ok(files)
}

/// The file before the patch, from the patched file and its hunks (checking that every
/// context and added line is where the patch says).
fn unapply(patched: &str, file: &FilePatch) -> Result<String, String> {
    let new: Vec<&str> = patched.split_inclusive('\n').collect();
    let mut old = String::new();
    let mut at = 0;
    for hunk in &file.hunks {
        let start = hunk.new_start.saturating_sub(1);
        if start < at || start > new.len() {
            return Err(format!(
                "{}: hunk at line {} out of order",
                file.path, hunk.new_start
            ));
        }
        new[at..start].iter().for_each(|l| old.push_str(l));
        at = start;
        for (kind, text) in &hunk.lines {
            if *kind == '-' {
                old.push_str(text);
                continue;
            }
            if new.get(at) != Some(&text.as_str()) {
                return Err(format!(
                    "{}: line {} is not the patch's {text:?}",
                    file.path,
                    at + 1
                ));
            }
            if *kind == ' ' {
                old.push_str(text);
            }
            at += 1;
        }
    }
    new[at..].iter().for_each(|l| old.push_str(l));
    Ok(old)
}

fn sha256(bytes: &[u8]) -> String {
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// Every file under `dir`, as paths relative to it with '/' separators.
fn files_under(dir: &Path, prefix: &str, out: &mut BTreeSet<String>) {
    for entry in std::fs::read_dir(dir).expect("readable vendor directory") {
        let entry = entry.expect("directory entry");
        let name = format!("{prefix}{}", entry.file_name().to_string_lossy());
        if entry.file_type().expect("file type").is_dir() {
            files_under(&entry.path(), &format!("{name}/"), out);
        } else {
            out.insert(name);
        }
    }
}

fn vendor_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("vendor")
}

#[test]
fn vendored_rapier_is_crates_io_source_plus_the_patch() {
    let root = vendor_dir().join("rapier3d");
    let recorded: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(root.join(".cargo-checksum.json")).expect("checksums recorded"),
    )
    .expect("checksum file is JSON");
    let package = recorded["package"].as_str().expect("package checksum");
    assert_eq!(package.len(), 64, "the crate's SHA-256 is recorded");
    let pristine: BTreeMap<String, String> = recorded["files"]
        .as_object()
        .expect("files map")
        .iter()
        .map(|(k, v)| (k.clone(), v.as_str().expect("hex digest").to_string()))
        .collect();
    assert!(pristine.contains_key("src/lib.rs"));

    let patch = std::fs::read_to_string(vendor_dir().join("rapier3d.patch")).expect("patch");
    let patches = parse_patch(&patch).expect("a well-formed patch");
    assert!(!patches.is_empty(), "the patch changes something");
    let patched: BTreeMap<&str, &FilePatch> =
        patches.iter().map(|f| (f.path.as_str(), f)).collect();

    let mut present = BTreeSet::new();
    files_under(&root, "", &mut present);
    present.remove(".cargo-checksum.json");
    for path in &present {
        let bytes = std::fs::read(root.join(path)).expect("readable file");
        match (patched.get(path.as_str()), pristine.get(path)) {
            (Some(file), Some(digest)) => {
                assert!(!file.created, "{path}: patch creates a file the crate has");
                let text = String::from_utf8(bytes).expect("patched files are text");
                let old = unapply(&text, file).unwrap_or_else(|e| panic!("{e}"));
                assert_eq!(&sha256(old.as_bytes()), digest, "{path}: reversed patch");
            }
            (Some(file), None) => assert!(file.created, "{path}: not in the crate"),
            (None, Some(digest)) => assert_eq!(&sha256(&bytes), digest, "{path}: changed"),
            (None, None) => panic!("{path}: neither in the crate nor in the patch"),
        }
    }
    let missing: Vec<_> = pristine.keys().filter(|p| !present.contains(*p)).collect();
    assert!(
        missing.is_empty(),
        "crate files missing from the copy: {missing:?}"
    );
}

#[test]
fn unapply_detects_a_line_the_patch_did_not_make() {
    let patch =
        "diff --git a/x.rs b/x.rs\n--- a/x.rs\n+++ b/x.rs\n@@ -1,3 +1,3 @@\n a\n-b\n+B\n c\n";
    let files = parse_patch(patch).expect("parses");
    assert_eq!(unapply("a\nB\nc\n", &files[0]).as_deref(), Ok("a\nb\nc\n"));
    assert!(unapply("a\nX\nc\n", &files[0]).is_err());
}

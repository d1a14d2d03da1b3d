//! TensorBoard event files: what a run writes beside `metrics.csv` so that TensorBoard
//! (and W&B or MLflow, which read the same directories) shows its curves.
//!
//! An event file is a sequence of records: the data's length (u64, little-endian), the
//! masked CRC-32C of those 8 bytes, the data, the masked CRC-32C of the data. Each data is
//! an `Event` protocol buffer (TensorFlow's `event.proto`), encoded here by hand: the few
//! fields used are `wall_time` (1, double), `step` (2, int64), `file_version` (3, string)
//! and `summary` (5), a `Summary` whose repeated `value` (1) holds `tag` (1) with either
//! `simple_value` (2, float) or, for text, `metadata` (9, plugin "text") and a string
//! `tensor` (8).
//!
//! A run writes one file per session (a start, or a resume) named after the iteration it
//! started from and the time, so the files sort in the order they were written and no
//! session reuses another's name (a TensorBoard that is watching keeps reading the file it
//! knows under a name, and would miss a new one written under it). On a resume the older
//! files are cut back to the checkpoint's step ([`keep_through`]), as `metrics.csv` is, so
//! a TensorBoard started later never sees a step twice; the new file begins with a
//! `SessionLog` START event (field 7) one step after the checkpoint, which makes a
//! TensorBoard that watched the old rows drop those it read after the checkpoint. Which
//! column of `metrics.csv` becomes which tag: [`metric_tag`].

use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};

/// The start of every event file's name (TensorBoard reads files whose name holds
/// `tfevents`).
pub const FILE_PREFIX: &str = "events.out.tfevents.";
/// The end of the names of the event files mphrl writes (its files, never another tool's).
const FILE_SUFFIX: &str = ".mphrl";

/// An event file that cannot be read or written.
#[derive(Debug, thiserror::Error)]
#[error("{file}: {message}")]
pub struct EventFileError {
    /// The file.
    pub file: String,
    /// What is wrong.
    pub message: String,
}

fn error(path: &Path, message: impl std::fmt::Display) -> EventFileError {
    EventFileError {
        file: path.display().to_string(),
        message: message.to_string(),
    }
}

/// The tag of a `metrics.csv` column: CleanRL's name where it has one (`charts/…`,
/// `losses/…`), `eval/…` for the evaluation, `rewards/NAME` for a reward term, and
/// `mphrl/…` for the rest.
pub fn metric_tag(column: &str) -> String {
    let tag = match column {
        "success_rate" => "charts/success_rate",
        "mean_return" => "charts/episodic_return",
        "mean_length" => "charts/episodic_length",
        "episodes" => "charts/episodes",
        "steps_per_second" => "charts/SPS",
        "lr_mult" => "charts/learning_rate_multiplier",
        "policy_loss" => "losses/policy_loss",
        "value_loss" => "losses/value_loss",
        "approx_kl" => "losses/approx_kl",
        "clip_fraction" => "losses/clipfrac",
        "explained_variance" => "losses/explained_variance",
        "moving_success_rate" => "mphrl/moving_success",
        "eval_mean_return" => "eval/episodic_return",
        other => {
            return match (other.strip_prefix("eval_"), other.strip_prefix("reward_")) {
                (Some(rest), _) => format!("eval/{rest}"),
                (_, Some(term)) => format!("rewards/{term}"),
                _ => format!("mphrl/{other}"),
            }
        }
    };
    tag.to_string()
}

/// The prefix of a task's own tags: `tasks/NN-NAME` (NN its 1-based number, two digits).
pub fn task_tag(index: usize, name: &str) -> String {
    format!("tasks/{:02}-{name}", index + 1)
}

/// What an event carries.
#[derive(Clone, Debug, PartialEq)]
pub enum Payload {
    /// The file's first event: its format version (`brain.Event:2`).
    FileVersion(String),
    /// A session's start (`SessionLog` START): TensorBoard drops the points it holds at
    /// this step and after.
    SessionStart,
    /// Scalar summaries: (tag, value).
    Scalars(Vec<(String, f32)>),
    /// A text summary (Markdown) under a tag.
    Text {
        /// The tag.
        tag: String,
        /// The text.
        text: String,
    },
}

/// One event of a file.
#[derive(Clone, Debug, PartialEq)]
pub struct Event {
    /// When it was written (seconds since the Unix epoch).
    pub wall_time: f64,
    /// Its step (a run's `timesteps`: environment steps in all).
    pub step: i64,
    /// What it carries.
    pub payload: Payload,
}

impl Event {
    /// The `Event` protocol buffer.
    fn encode(&self) -> Vec<u8> {
        let mut out = Vec::new();
        out.push(1 << 3 | 1);
        out.extend_from_slice(&self.wall_time.to_le_bytes());
        out.push(2 << 3);
        varint(&mut out, self.step as u64);
        match &self.payload {
            Payload::FileVersion(v) => bytes_field(&mut out, 3, v.as_bytes()),
            // SessionLog.status (1) = START (1).
            Payload::SessionStart => bytes_field(&mut out, 7, &[1 << 3, 1]),
            Payload::Scalars(values) => {
                let mut summary = Vec::new();
                for (tag, value) in values {
                    let mut v = Vec::new();
                    bytes_field(&mut v, 1, tag.as_bytes());
                    v.push(2 << 3 | 5);
                    v.extend_from_slice(&value.to_le_bytes());
                    bytes_field(&mut summary, 1, &v);
                }
                bytes_field(&mut out, 5, &summary);
            }
            Payload::Text { tag, text } => {
                // TensorProto: dtype DT_STRING (7), a scalar shape, one string_val.
                let mut tensor = vec![1 << 3, 7];
                bytes_field(&mut tensor, 2, &[]);
                bytes_field(&mut tensor, 8, text.as_bytes());
                // SummaryMetadata.plugin_data.plugin_name = "text".
                let mut plugin = Vec::new();
                bytes_field(&mut plugin, 1, b"text");
                let mut metadata = Vec::new();
                bytes_field(&mut metadata, 1, &plugin);
                let mut v = Vec::new();
                bytes_field(&mut v, 1, tag.as_bytes());
                bytes_field(&mut v, 8, &tensor);
                bytes_field(&mut v, 9, &metadata);
                let mut summary = Vec::new();
                bytes_field(&mut summary, 1, &v);
                bytes_field(&mut out, 5, &summary);
            }
        }
        out
    }

    /// Decodes an `Event` (the subset [`Event::encode`] writes; other fields are skipped).
    fn decode(bytes: &[u8]) -> Result<Self, &'static str> {
        let mut event = Event {
            wall_time: 0.0,
            step: 0,
            payload: Payload::Scalars(Vec::new()),
        };
        for field in Fields(bytes) {
            match field? {
                (1, Value::Fixed64(x)) => event.wall_time = f64::from_bits(x),
                (2, Value::Varint(x)) => event.step = x as i64,
                (3, Value::Bytes(b)) => {
                    let v = std::str::from_utf8(b).map_err(|_| "file_version is not UTF-8")?;
                    event.payload = Payload::FileVersion(v.to_string());
                }
                (5, Value::Bytes(b)) => event.payload = decode_summary(b)?,
                (7, Value::Bytes(b)) => {
                    let start = Fields(b).any(|f| matches!(f, Ok((1, Value::Varint(1)))));
                    if !start {
                        return Err("a session log other than START");
                    }
                    event.payload = Payload::SessionStart;
                }
                _ => {}
            }
        }
        Ok(event)
    }
}

fn decode_summary(bytes: &[u8]) -> Result<Payload, &'static str> {
    let mut scalars = Vec::new();
    for field in Fields(bytes) {
        let (1, Value::Bytes(value)) = field? else {
            continue;
        };
        let (mut tag, mut simple, mut text) = (String::new(), None, None);
        for f in Fields(value) {
            match f? {
                (1, Value::Bytes(b)) => {
                    tag = String::from_utf8(b.to_vec()).map_err(|_| "a tag is not UTF-8")?
                }
                (2, Value::Fixed32(x)) => simple = Some(f32::from_bits(x)),
                (8, Value::Bytes(tensor)) => {
                    for t in Fields(tensor) {
                        if let (8, Value::Bytes(s)) = t? {
                            text = Some(String::from_utf8_lossy(s).into_owned());
                        }
                    }
                }
                _ => {}
            }
        }
        match (simple, text) {
            (Some(x), _) => scalars.push((tag, x)),
            (None, Some(text)) => return Ok(Payload::Text { tag, text }),
            (None, None) => return Err("a summary value is neither a scalar nor text"),
        }
    }
    Ok(Payload::Scalars(scalars))
}

fn varint(out: &mut Vec<u8>, mut x: u64) {
    while x >= 0x80 {
        out.push(x as u8 | 0x80);
        x >>= 7;
    }
    out.push(x as u8);
}

/// A length-delimited field (wire type 2).
fn bytes_field(out: &mut Vec<u8>, field: u64, bytes: &[u8]) {
    varint(out, field << 3 | 2);
    varint(out, bytes.len() as u64);
    out.extend_from_slice(bytes);
}

/// A field's value by wire type.
enum Value<'a> {
    Varint(u64),
    Fixed64(u64),
    Bytes(&'a [u8]),
    Fixed32(u32),
}

/// The fields of a protocol buffer message, in order.
struct Fields<'a>(&'a [u8]);

impl<'a> Fields<'a> {
    fn varint(&mut self) -> Result<u64, &'static str> {
        let mut x = 0u64;
        for shift in (0..64).step_by(7) {
            let (&b, rest) = self.0.split_first().ok_or("a truncated varint")?;
            self.0 = rest;
            x |= u64::from(b & 0x7f) << shift;
            if b < 0x80 {
                return Ok(x);
            }
        }
        Err("a varint longer than 10 bytes")
    }

    fn take(&mut self, n: usize) -> Result<&'a [u8], &'static str> {
        if n > self.0.len() {
            return Err("a field runs past the end of its message");
        }
        let (head, rest) = self.0.split_at(n);
        self.0 = rest;
        Ok(head)
    }
}

impl<'a> Iterator for Fields<'a> {
    type Item = Result<(u64, Value<'a>), &'static str>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.0.is_empty() {
            return None;
        }
        let field = (|| {
            let key = self.varint()?;
            let value = match key & 7 {
                0 => Value::Varint(self.varint()?),
                1 => Value::Fixed64(u64::from_le_bytes(self.take(8)?.try_into().unwrap())),
                2 => {
                    let n = self.varint()? as usize;
                    Value::Bytes(self.take(n)?)
                }
                5 => Value::Fixed32(u32::from_le_bytes(self.take(4)?.try_into().unwrap())),
                _ => return Err("an unknown wire type"),
            };
            Ok((key >> 3, value))
        })();
        if field.is_err() {
            self.0 = &[];
        }
        Some(field)
    }
}

/// CRC-32C (Castagnoli, reflected polynomial 0x82F63B78), a byte at a time from a table.
pub fn crc32c(bytes: &[u8]) -> u32 {
    const TABLE: [u32; 256] = {
        let mut table = [0u32; 256];
        let mut i = 0;
        while i < 256 {
            let mut c = i as u32;
            let mut k = 0;
            while k < 8 {
                c = if c & 1 == 1 {
                    0x82F6_3B78 ^ (c >> 1)
                } else {
                    c >> 1
                };
                k += 1;
            }
            table[i] = c;
            i += 1;
        }
        table
    };
    !bytes.iter().fold(!0u32, |c, &b| {
        TABLE[((c ^ u32::from(b)) & 0xff) as usize] ^ (c >> 8)
    })
}

/// The masked CRC-32C of TensorFlow's record format.
fn masked_crc(bytes: &[u8]) -> u32 {
    crc32c(bytes).rotate_right(15).wrapping_add(0xa282_ead8)
}

/// One record: length, its masked CRC, the data, its masked CRC.
fn record(data: &[u8]) -> Vec<u8> {
    let len = (data.len() as u64).to_le_bytes();
    let mut out = Vec::with_capacity(data.len() + 16);
    out.extend_from_slice(&len);
    out.extend_from_slice(&masked_crc(&len).to_le_bytes());
    out.extend_from_slice(data);
    out.extend_from_slice(&masked_crc(data).to_le_bytes());
    out
}

/// The records of an event file's bytes, each as (its bytes, its event), up to the first
/// one that is torn (cut short by a process that was killed mid-write) or corrupt, and
/// what is wrong with that one.
fn records(bytes: &[u8]) -> (Vec<(&[u8], Event)>, Option<&'static str>) {
    let mut found = Vec::new();
    let mut at = 0;
    while at < bytes.len() {
        let rest = &bytes[at..];
        let parsed = (|| {
            let header = rest.get(..12).ok_or("a torn record header")?;
            let (len, crc) = header.split_at(8);
            if masked_crc(len).to_le_bytes() != crc {
                return Err("a record length's checksum does not match");
            }
            let n = u64::from_le_bytes(len.try_into().unwrap()) as usize;
            let data = rest.get(12..12 + n).ok_or("a torn record")?;
            let crc = rest.get(12 + n..16 + n).ok_or("a torn record")?;
            if masked_crc(data).to_le_bytes() != crc {
                return Err("a record's checksum does not match");
            }
            Ok((&rest[..16 + n], Event::decode(data)?))
        })();
        match parsed {
            Ok((raw, event)) => {
                at += raw.len();
                found.push((raw, event));
            }
            Err(e) => return (found, Some(e)),
        }
    }
    (found, None)
}

/// Every event of the event file at `path`; a torn or corrupt record is an error naming
/// the file.
pub fn read_events(path: &Path) -> Result<Vec<Event>, EventFileError> {
    let bytes = std::fs::read(path).map_err(|e| error(path, e))?;
    match records(&bytes) {
        (found, None) => Ok(found.into_iter().map(|(_, e)| e).collect()),
        (found, Some(what)) => Err(error(path, format!("{what} after {} events", found.len()))),
    }
}

/// The event files mphrl wrote in `dir`, in the order they were written (by name).
pub fn event_files(dir: &Path) -> Result<Vec<PathBuf>, EventFileError> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| error(dir, e))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with(FILE_PREFIX) && n.ends_with(FILE_SUFFIX))
        })
        .collect();
    files.sort();
    Ok(files)
}

/// The bytes of the event file at `path` as of a checkpoint at `step`: without the events
/// after `step`, the text summaries at `step` (the configuration of a session that started
/// there, which the next session writes again) and a torn or corrupt tail.
pub fn through(path: &Path, step: u64) -> Result<Vec<u8>, EventFileError> {
    let bytes = std::fs::read(path).map_err(|e| error(path, e))?;
    let (found, _) = records(&bytes);
    let step = step as i64;
    Ok(found
        .into_iter()
        .filter(|(_, e)| match e.payload {
            Payload::Text { .. } => e.step < step,
            _ => e.step <= step,
        })
        .flat_map(|(raw, _)| raw.iter().copied())
        .collect())
}

/// Cuts every event file mphrl wrote in `dir` back to a checkpoint at `step` ([`through`];
/// each file rewritten atomically if it changes): a run resumed from that checkpoint then
/// writes the steps after it once. A file left with its file version alone stays, because
/// a TensorBoard that is watching may be reading it (and moves on to the next file when it
/// reaches its end; a removed file would stop it).
pub fn keep_through(dir: &Path, step: u64) -> Result<(), EventFileError> {
    for path in event_files(dir)? {
        let size = std::fs::metadata(&path).map_err(|e| error(&path, e))?.len();
        let kept = through(&path, step)?;
        if kept.len() as u64 != size {
            crate::io::write_atomic(&path, &kept).map_err(|e| error(&path, e))?;
        }
    }
    Ok(())
}

/// The event file of one session of a run, appended to as it trains.
pub struct EventWriter {
    file: File,
    path: PathBuf,
}

impl EventWriter {
    /// Creates the event file in `dir` of the session that starts after `iteration`
    /// iterations of the run, at `step` (its timesteps), and writes its file version and,
    /// for a resume (`iteration` > 0), its session start one step after `step`.
    pub fn create(dir: &Path, iteration: u64, step: u64) -> Result<Self, EventFileError> {
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_nanos());
        let name = format!("{FILE_PREFIX}{iteration:010}.{nanos}{FILE_SUFFIX}");
        let path = dir.join(name);
        let file = File::create_new(&path).map_err(|e| error(&path, e))?;
        let mut w = Self { file, path };
        w.write(0, Payload::FileVersion("brain.Event:2".into()))?;
        if iteration > 0 {
            w.write(step + 1, Payload::SessionStart)?;
        }
        Ok(w)
    }

    /// Appends one event at `step` carrying `payload`, time-stamped now, in one write.
    pub fn write(&mut self, step: u64, payload: Payload) -> Result<(), EventFileError> {
        let wall_time = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0.0, |d| d.as_secs_f64());
        let event = Event {
            wall_time,
            step: step as i64,
            payload,
        };
        self.file
            .write_all(&record(&event.encode()))
            .map_err(|e| error(&self.path, e))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crc32c_matches_the_standard_check_value() {
        // The check value of CRC-32C (RFC 3720, appendix B.4) and the empty string.
        assert_eq!(crc32c(b"123456789"), 0xE306_9283);
        assert_eq!(crc32c(b""), 0);
        assert_eq!(crc32c(&[0u8; 32]), 0x8A91_36AA);
    }

    #[test]
    fn events_round_trip_and_a_torn_tail_is_cut() {
        let events = [
            Event {
                wall_time: 1.5e9,
                step: 0,
                payload: Payload::FileVersion("brain.Event:2".into()),
            },
            Event {
                wall_time: 1.6e9,
                step: 4096,
                payload: Payload::Scalars(vec![("charts/SPS".into(), 1234.5), ("a".into(), -0.0)]),
            },
            Event {
                wall_time: 1.65e9,
                step: 8193,
                payload: Payload::SessionStart,
            },
            Event {
                wall_time: 1.7e9,
                step: 1 << 40,
                payload: Payload::Text {
                    tag: "config".into(),
                    text: "    name = \"x\"\n".into(),
                },
            },
        ];
        let mut bytes: Vec<u8> = events.iter().flat_map(|e| record(&e.encode())).collect();
        let (found, problem) = records(&bytes);
        assert_eq!(problem, None);
        let decoded: Vec<Event> = found.into_iter().map(|(_, e)| e).collect();
        assert_eq!(decoded, events);
        let whole = bytes.len();
        bytes.truncate(whole - 3);
        let (found, problem) = records(&bytes);
        assert_eq!(found.len(), 3);
        assert_eq!(problem, Some("a torn record"));
        let mut flipped: Vec<u8> = events.iter().flat_map(|e| record(&e.encode())).collect();
        let last = flipped.len() - 6;
        flipped[last] ^= 1;
        assert_eq!(
            records(&flipped).1,
            Some("a record's checksum does not match")
        );
    }

    #[test]
    fn columns_get_cleanrl_names_where_there_is_one() {
        for (column, tag) in [
            ("mean_return", "charts/episodic_return"),
            ("steps_per_second", "charts/SPS"),
            ("approx_kl", "losses/approx_kl"),
            ("clip_fraction", "losses/clipfrac"),
            ("explained_variance", "losses/explained_variance"),
            ("gating_accuracy", "mphrl/gating_accuracy"),
            ("moving_success_rate", "mphrl/moving_success"),
            ("eval_success_rate", "eval/success_rate"),
            ("eval_mean_return", "eval/episodic_return"),
            ("reward_progress", "rewards/progress"),
            ("task", "mphrl/task"),
        ] {
            assert_eq!(metric_tag(column), tag);
        }
        assert_eq!(task_tag(0, "L-Maze"), "tasks/01-L-Maze");
    }
}

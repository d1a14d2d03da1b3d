//! Every parser survives hostile input: valid files of each format (URDF, maze TOML, run
//! configuration TOML, checkpoint.bin, policy and primitives JSON, action CSV) mutated by
//! truncation, byte flips, swapped lines or chunks, hostile numbers (NaN, infinities,
//! huge, negative) and emptiness. Each mutant must give a clean result, never a panic: an
//! error whose message names the file, or (for a mutant that is still a valid file) a
//! value; mutants that cannot be valid (NaN for a number, an empty file, any change to a
//! checkpoint, which carries a checksum) must be errors. Reading writes no file.
//!
//! Seeded and offline: a fixed RNG seed, no persistence files.

use std::path::{Path, PathBuf};

use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed, TestRunner};

/// Cases per format.
const CASES: u32 = 2000;

/// Substitutes for one number of a text file: never valid where a number is expected.
const INVALID_NUMBERS: [&str; 2] = ["NaN", "nan"];
/// Substitutes that may or may not be valid where they land.
const HOSTILE_NUMBERS: [&str; 10] = [
    "",
    "inf",
    "-inf",
    "1e39",
    "1e300",
    "-1",
    "0",
    "18446744073709551616",
    "-9223372036854775809",
    "4294967296",
];

/// One mutation of a file's bytes.
#[derive(Clone, Debug)]
enum Mutation {
    /// The empty file.
    Empty,
    /// The first `n` bytes (fewer than the file has).
    Truncate(usize),
    /// XOR of these bytes with these (non-zero) masks.
    Flip(Vec<(usize, u8)>),
    /// Two lines exchanged (text), or two 8-byte chunks (binary).
    Swap(usize, usize),
    /// The `n`-th number of the text replaced by `INVALID_NUMBERS[k]` (`invalid`) or
    /// `HOSTILE_NUMBERS[k]`.
    Number { n: usize, k: usize, invalid: bool },
}

/// How a format is mutated and what its parser must refuse.
#[derive(Clone, Copy, Debug)]
struct Format {
    /// Swap 8-byte chunks instead of lines.
    binary: bool,
    /// Numbers are found inside quotes too (XML attributes), not only outside quotes and
    /// `#` comments (TOML, JSON, CSV).
    numbers_in_quotes: bool,
    /// A NaN in place of a number must be refused (where every number is data).
    nan_refused: bool,
    /// The empty file must be refused (where there are no defaults for everything).
    empty_refused: bool,
    /// Every change must be refused (a checksum).
    every_change_refused: bool,
}

impl Format {
    /// TOML, JSON, CSV.
    const TEXT: Format = Format {
        binary: false,
        numbers_in_quotes: false,
        nan_refused: true,
        empty_refused: true,
        every_change_refused: false,
    };

    /// Whether `m` cannot give a valid file of this format.
    fn refuses(&self, m: &Mutation) -> bool {
        self.every_change_refused
            || (self.empty_refused && matches!(m, Mutation::Empty))
            || (self.nan_refused && matches!(m, Mutation::Number { invalid: true, .. }))
    }
}

fn mutations(len: usize) -> impl Strategy<Value = Mutation> {
    prop_oneof![
        1 => Just(Mutation::Empty),
        3 => (0..len).prop_map(Mutation::Truncate),
        4 => proptest::collection::vec((0..len, 1u8..=255), 1..4).prop_map(Mutation::Flip),
        2 => (0..len, 0..len).prop_map(|(a, b)| Mutation::Swap(a, b)),
        2 => (0..len, 0..INVALID_NUMBERS.len())
            .prop_map(|(n, k)| Mutation::Number { n, k, invalid: true }),
        3 => (0..len, 0..HOSTILE_NUMBERS.len())
            .prop_map(|(n, k)| Mutation::Number { n, k, invalid: false }),
    ]
}

/// Byte ranges of the numbers of `text` (runs of digits with their sign, point and
/// exponent, not inside a word), outside double quotes and `#` comments unless
/// `in_quotes` (then everywhere).
fn numbers(text: &[u8], in_quotes: bool) -> Vec<(usize, usize)> {
    let mut spans = Vec::new();
    let (mut quoted, mut comment) = (false, false);
    let mut i = 0;
    while i < text.len() {
        let c = text[i];
        if !in_quotes {
            match c {
                b'\n' => comment = false,
                b'"' if !comment => quoted = !quoted,
                b'#' if !quoted => comment = true,
                _ => {}
            }
            if quoted || comment {
                i += 1;
                continue;
            }
        }
        let starts = c.is_ascii_digit()
            || (matches!(c, b'-' | b'+') && text.get(i + 1).is_some_and(u8::is_ascii_digit));
        let inside_word = i > 0 && (text[i - 1].is_ascii_alphanumeric() || text[i - 1] == b'_');
        if starts && !inside_word {
            let start = i;
            i += 1;
            while i < text.len()
                && (text[i].is_ascii_digit()
                    || matches!(text[i], b'.' | b'e' | b'E' | b'_')
                    || (matches!(text[i], b'-' | b'+') && matches!(text[i - 1], b'e' | b'E')))
            {
                i += 1;
            }
            spans.push((start, i));
        } else {
            i += 1;
        }
    }
    spans
}

/// `valid` mutated by `m`. `None` if the mutation does not apply (no number to replace)
/// or leaves the file as it was.
fn apply(valid: &[u8], m: &Mutation, format: Format) -> Option<Vec<u8>> {
    let out = match m {
        Mutation::Empty => Vec::new(),
        Mutation::Truncate(n) => valid[..*n].to_vec(),
        Mutation::Flip(flips) => {
            let mut v = valid.to_vec();
            for &(i, mask) in flips {
                v[i] ^= mask;
            }
            v
        }
        Mutation::Swap(a, b) if format.binary => {
            let n = (valid.len() / 8).max(1);
            let (a, b) = (a % n, b % n);
            let mut v = valid.to_vec();
            for j in 0..8.min(valid.len()) {
                v.swap(a * 8 + j, b * 8 + j);
            }
            v
        }
        Mutation::Swap(a, b) => {
            let text = String::from_utf8_lossy(valid);
            let mut lines: Vec<&str> = text.split('\n').collect();
            let n = lines.len();
            lines.swap(a % n, b % n);
            lines.join("\n").into_bytes()
        }
        Mutation::Number { n, k, invalid } => {
            let spans = numbers(valid, format.numbers_in_quotes);
            if spans.is_empty() {
                return None;
            }
            let (start, end) = spans[n % spans.len()];
            let with = if *invalid {
                INVALID_NUMBERS[*k]
            } else {
                HOSTILE_NUMBERS[*k]
            };
            [&valid[..start], with.as_bytes(), &valid[end..]].concat()
        }
    };
    (out != valid).then_some(out)
}

/// The files of `dir` with their sizes and modification times.
fn listing(dir: &Path) -> Vec<(PathBuf, u64, std::time::SystemTime)> {
    let mut files: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            let meta = e.metadata().unwrap();
            (e.path(), meta.len(), meta.modified().unwrap())
        })
        .collect();
    files.sort();
    files
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("mphrl-hostile-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Runs `parse` on `CASES` mutants of `valid`, written to `dir/name` (the directory holds
/// nothing else the parser may read but `keep`), and checks the contract of the module
/// docs. `parse` returns the error message, if any.
fn survives(
    name: &str,
    valid: &[u8],
    format: Format,
    dir: &Path,
    parse: impl Fn(&Path) -> Result<(), String>,
) {
    let file = dir.join(name);
    std::fs::write(&file, valid).unwrap();
    assert_eq!(parse(&file), Ok(()), "the valid {name}");
    let config = Config {
        cases: CASES,
        failure_persistence: None,
        rng_seed: RngSeed::Fixed(14),
        ..Config::default()
    };
    let mut runner = TestRunner::new(config);
    let result = runner.run(&mutations(valid.len()), |m| {
        let Some(bytes) = apply(valid, &m, format) else {
            return Ok(());
        };
        std::fs::write(&file, &bytes).unwrap();
        let before = listing(dir);
        let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| parse(&file)));
        prop_assert!(outcome.is_ok(), "{name}: panicked on {m:?}");
        prop_assert_eq!(listing(dir), before, "{}: a file was written", name);
        match outcome.unwrap() {
            Err(message) => prop_assert!(
                message.contains(name) && message.len() > name.len() + 2,
                "{name}: the error does not name the file: {message}"
            ),
            Ok(()) => prop_assert!(
                !format.refuses(&m),
                "{name}: {m:?} was accepted:\n{}",
                String::from_utf8_lossy(&bytes)
            ),
        }
        Ok(())
    });
    if let Err(e) = result {
        panic!("{e}");
    }
}

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn urdf_files_survive_hostile_edits() {
    let dir = scratch("urdf");
    // The loader reads the sidecar next to the URDF; `robot show` also inserts the model.
    std::fs::copy(root().join("robots/ant.toml"), dir.join("ant.toml")).unwrap();
    let valid = std::fs::read(root().join("robots/ant.urdf")).unwrap();
    let xml = Format {
        numbers_in_quotes: true,
        // Numbers in comments too: a NaN there is harmless.
        nan_refused: false,
        ..Format::TEXT
    };
    survives("ant.urdf", &valid, xml, &dir, |p| {
        mphrl::robot::describe(p)
            .map(drop)
            .map_err(|e| e.to_string())
    });
}

#[test]
fn robot_sidecars_survive_hostile_edits() {
    let dir = scratch("sidecar");
    std::fs::copy(root().join("robots/ant.urdf"), dir.join("ant.urdf")).unwrap();
    let valid = std::fs::read(root().join("robots/ant.toml")).unwrap();
    let urdf = dir.join("ant.urdf");
    // Every key has a default: the empty sidecar is valid.
    let sidecar = Format {
        empty_refused: false,
        ..Format::TEXT
    };
    survives("ant.toml", &valid, sidecar, &dir, |_| {
        mphrl::robot::describe(&urdf)
            .map(drop)
            .map_err(|e| e.to_string())
    });
}

#[test]
fn maze_files_survive_hostile_edits() {
    let dir = scratch("maze");
    let valid = std::fs::read(root().join("mazes/10-maze/03.toml")).unwrap();
    survives("maze.toml", &valid, Format::TEXT, &dir, |p| {
        mphrl::maze::Maze::from_file(p)
            .map(drop)
            .map_err(|e| e.to_string())
    });
}

#[test]
fn run_configurations_survive_hostile_edits() {
    let dir = scratch("config");
    for preset in ["ant-10-maze-mphrl", "8-pick-place-mphrl"] {
        // The presets' mazes are shipped (compiled in), so the edited copy loads them anywhere.
        let config = mphrl::experiment::presets::preset(preset).unwrap();
        let valid = config.to_toml().into_bytes();
        survives("run.toml", &valid, Format::TEXT, &dir, |p| {
            let config = mphrl::experiment::TrainConfig::from_file(p).map_err(|e| e.to_string())?;
            config
                .env
                .load_tasks()
                .map(drop)
                .map_err(|e| format!("{}: {e}", p.display()))
        });
    }
}

/// A finished one-iteration point-maze run in `dir`: its checkpoint, its saved policy
/// and its agent's policy.
fn tiny_run(dir: &Path) -> (Vec<u8>, Vec<u8>, mphrl::mphrl::MixturePolicy) {
    let mut config = mphrl::experiment::presets::preset("point-l-maze-mphrl").unwrap();
    config.agent.ppo.actors = 2;
    config.agent.ppo.steps_per_actor = 32;
    config.agent.ppo.minibatch_per_actor = 16;
    config.lifelong.task_budget = 64;
    config.threads = Some(1);
    let run_dir = dir.join("run");
    let mut run = mphrl::experiment::lifelong::Run::create(config, &run_dir).unwrap();
    struct Quiet;
    impl mphrl::experiment::lifelong::Observer for Quiet {
        fn iteration(
            &mut self,
            _: &mphrl::experiment::lifelong::RunInfo<'_>,
            _: &mphrl::experiment::lifelong::IterationRecord,
        ) {
        }
        fn task_end(
            &mut self,
            _: &mphrl::experiment::lifelong::RunInfo<'_>,
            _: &mphrl::experiment::lifelong::TaskRecord,
        ) {
        }
    }
    run.train(None, &mut Quiet).unwrap();
    let checkpoint = std::fs::read(run_dir.join("checkpoint.bin")).unwrap();
    let policy = std::fs::read(run_dir.join("policy-after-task-1.json")).unwrap();
    let like = run.agent().policy.clone();
    std::fs::remove_dir_all(&run_dir).unwrap();
    (checkpoint, policy, like)
}

#[test]
fn checkpoints_policies_and_primitives_survive_hostile_edits() {
    let dir = scratch("state");
    let (checkpoint, policy, like) = tiny_run(&dir);
    let binary = Format {
        binary: true,
        nan_refused: false,
        every_change_refused: true,
        ..Format::TEXT
    };
    survives("checkpoint.bin", &checkpoint, binary, &dir, |p| {
        mphrl::experiment::lifelong::load_checkpoint(p)
            .map(drop)
            .map_err(|e| e.to_string())
    });
    survives("policy.json", &policy, Format::TEXT, &dir, |p| {
        mphrl::experiment::lifelong::load_policy(p, &like)
            .map(drop)
            .map_err(|e| e.to_string())
    });

    let mut rng = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(0);
    let nets = (0..4)
        .map(|_| mphrl::mphrl::Learned::new_net(10, 2, &mut rng).unwrap())
        .collect();
    let file = dir.join("valid-primitives.json");
    mphrl::mphrl::Learned { nets }.save(&file).unwrap();
    let valid = std::fs::read(&file).unwrap();
    std::fs::remove_file(&file).unwrap();
    survives("primitives.json", &valid, Format::TEXT, &dir, |p| {
        mphrl::mphrl::Learned::load(p, 10, 2)
            .map(drop)
            .map_err(|e| e.to_string())
    });
}

#[test]
fn action_files_survive_hostile_edits() {
    let dir = scratch("actions");
    let mut valid = String::from("hip_4,ankle_4,hip_1,ankle_1,hip_2,ankle_2,hip_3,ankle_3\n");
    for t in 0..20 {
        let a = (t as f32 * 0.3).sin();
        valid += &format!("{a},-0.5,{a},0.25,{a},1,{a},-1\n");
    }
    survives("actions.csv", valid.as_bytes(), Format::TEXT, &dir, |p| {
        mphrl::replay::read_actions(p, 8, "Gymnasium's Ant order")
            .map(drop)
            .map_err(|e| e.to_string())
    });
}

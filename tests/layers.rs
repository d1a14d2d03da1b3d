//! The one-way rule of README's "Layout of the code", checked on the source: a module of
//! `src/` uses only modules of lower layers ([`LAYERS`]), and no file uses another that
//! uses it back, directly or round a longer circle. "Uses" is any `crate::`, `super::`,
//! `self::` or child-module path in the code (a `use` or inline, tests included; comments
//! and strings are not code), resolved to the file that defines the item: a directory's
//! `mod.rs` re-exporting a file's item sends the path on to that file. A `mod.rs` may use
//! its own directory's files: it is their front.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use crate::common;

/// The crate's top-level modules, bottom layer first: each uses only modules of the layers
/// below its own (so two modules of one layer use neither the other).
const LAYERS: &[&[&str]] = &[
    &["check", "interrupt", "io", "maze", "nn", "robot"],
    &["sim", "tensorboard"],
    &["env"],
    &["expert", "motion_reference", "mphrl"],
    // Its reference rollouts drive the scripted expert.
    &["replay"],
    &["evaluation"],
    &["render"],
    &["experiment"],
    &["bench"],
];

/// A source file: its path under `src/` (`env/mod.rs`) and its text.
type Source = (String, String);

/// An edge between two files, `from` using `to`.
type Edge = (String, String);

/// The module path of a file under `src/`: `env/mod.rs` → `[env]`, `env/ant.rs` →
/// `[env, ant]`, `lib.rs` → `[]`.
fn module_path(file: &str) -> Vec<String> {
    let mut parts: Vec<String> = file
        .trim_end_matches(".rs")
        .split('/')
        .map(str::to_string)
        .collect();
    if matches!(parts.last().map(String::as_str), Some("mod" | "lib")) {
        parts.pop();
    }
    parts
}

/// The tokens of Rust source `text` that paths are made of (identifiers, `::`, braces,
/// `,`, `;`, `*`; everything else as `.`), without comments, strings and characters.
fn tokens(text: &str) -> Vec<String> {
    let c: Vec<char> = text.chars().collect();
    let (mut out, mut i) = (Vec::new(), 0);
    let ident = |ch: char| ch.is_alphanumeric() || ch == '_';
    while i < c.len() {
        let at = |k: usize| c.get(k).copied().unwrap_or(' ');
        match c[i] {
            '/' if at(i + 1) == '/' => {
                while i < c.len() && c[i] != '\n' {
                    i += 1;
                }
            }
            '/' if at(i + 1) == '*' => {
                let mut depth = 0;
                loop {
                    if c[i] == '/' && at(i + 1) == '*' {
                        depth += 1;
                        i += 2;
                    } else if c[i] == '*' && at(i + 1) == '/' {
                        depth -= 1;
                        i += 2;
                        if depth == 0 {
                            break;
                        }
                    } else {
                        i += 1;
                    }
                }
            }
            'r' if at(i + 1) == '"'
                || (at(i + 1) == '#' && (at(i + 2) == '"' || at(i + 2) == '#')) =>
            {
                let hashes = c[i + 1..].iter().take_while(|&&h| h == '#').count();
                let close: String = std::iter::once('"')
                    .chain("#".repeat(hashes).chars())
                    .collect();
                let body: String = c[i + 2 + hashes..].iter().collect();
                i += 2 + hashes + body.find(&close).expect("a closed raw string") + close.len();
                out.push(".".into());
            }
            '"' => {
                i += 1;
                while c[i] != '"' {
                    i += if c[i] == '\\' { 2 } else { 1 };
                }
                i += 1;
                out.push(".".into());
            }
            // A character ('x', '\n', '\u{1F}'); otherwise a lifetime ('a).
            '\'' if at(i + 1) == '\\' || at(i + 2) == '\'' => {
                i += if at(i + 1) == '\\' { 4 } else { 3 };
                while c[i - 1] != '\'' {
                    i += 1;
                }
                out.push(".".into());
            }
            ':' if at(i + 1) == ':' => {
                out.push("::".into());
                i += 2;
            }
            ch if ident(ch) => {
                let start = i;
                while i < c.len() && ident(c[i]) {
                    i += 1;
                }
                out.push(c[start..i].iter().collect());
            }
            ch if ch.is_whitespace() => i += 1,
            ch => {
                out.push(if "{},;*".contains(ch) {
                    ch.to_string()
                } else {
                    ".".into()
                });
                i += 1;
            }
        }
    }
    out
}

/// Expands the use tree at `t[*i..]` (after `use`, or a path in code) into its paths,
/// each prefixed by `prefix`; leaves `*i` after it.
fn use_tree(t: &[String], i: &mut usize, prefix: &[String], out: &mut Vec<Vec<String>>) {
    let mut path = prefix.to_vec();
    loop {
        match t.get(*i).map(String::as_str) {
            Some("{") => {
                *i += 1;
                while t.get(*i).is_some_and(|s| s != "}") {
                    use_tree(t, i, &path, out);
                    if t.get(*i).is_some_and(|s| s == ",") {
                        *i += 1;
                    }
                }
                *i += 1;
                return;
            }
            Some("*") => {
                *i += 1;
                break;
            }
            Some(s) if s.chars().all(|ch| ch.is_alphanumeric() || ch == '_') => {
                if s != "self" || path.is_empty() {
                    path.push(s.to_string());
                }
                *i += 1;
                if t.get(*i).is_some_and(|s| s == "::") {
                    *i += 1;
                    continue;
                }
                // `as NAME`: the path is the same.
                if t.get(*i).is_some_and(|s| s == "as") {
                    *i += 2;
                }
                break;
            }
            _ => break,
        }
    }
    out.push(path);
}

/// Every path `file` (under `src/`, text `text`) uses, as an absolute module path; with
/// `children`, the names of every module's child modules (to tell `vec_env::Actor` from
/// `std::mem::swap`).
fn paths(
    file: &str,
    text: &str,
    children: &BTreeMap<Vec<String>, BTreeSet<String>>,
) -> Vec<Vec<String>> {
    let t = tokens(text);
    let here = module_path(file);
    // Inline modules (`mod tests { ... }`) open at brace depth: their names.
    let (mut inline, mut depth): (Vec<(String, usize)>, usize) = (Vec::new(), 0);
    let mut out = Vec::new();
    let mut i = 0;
    while i < t.len() {
        match t[i].as_str() {
            "{" => depth += 1,
            "}" => {
                depth -= 1;
                inline.retain(|(_, d)| *d <= depth);
            }
            "mod" if t.get(i + 2).is_some_and(|s| s == "{") => {
                inline.push((t[i + 1].clone(), depth + 1));
            }
            _ => {}
        }
        let starts_path = i == 0 || t[i - 1] != "::";
        let module: Vec<String> = here
            .iter()
            .cloned()
            .chain(inline.iter().map(|(n, _)| n.clone()))
            .collect();
        let word = t[i].as_str();
        let is_child = children.get(&module).is_some_and(|c| c.contains(word));
        let next_is_path = t.get(i + 1).is_some_and(|s| s == "::");
        if starts_path && next_is_path && (matches!(word, "crate" | "super" | "self") || is_child) {
            let mut found = Vec::new();
            use_tree(&t, &mut i, &[], &mut found);
            for p in found {
                let mut abs = match p[0].as_str() {
                    "crate" => Vec::new(),
                    "super" | "self" => module.clone(),
                    _ => {
                        let mut m = module.clone();
                        m.push(p[0].clone());
                        m
                    }
                };
                let mut rest = p[1..].iter().peekable();
                if p[0] == "super" {
                    abs.pop();
                    while rest.next_if(|s| *s == "super").is_some() {
                        abs.pop();
                    }
                }
                abs.extend(rest.cloned());
                out.push(abs);
            }
            continue;
        }
        i += 1;
    }
    out
}

/// The file-to-file uses of `sources` (each file's path under `src/` and its text).
fn edges(sources: &[Source]) -> BTreeSet<Edge> {
    let files: BTreeMap<Vec<String>, &str> = sources
        .iter()
        .map(|(f, _)| (module_path(f), f.as_str()))
        .collect();
    let mut children: BTreeMap<Vec<String>, BTreeSet<String>> = BTreeMap::new();
    for m in files.keys().filter(|m| !m.is_empty()) {
        let parent = m[..m.len() - 1].to_vec();
        children
            .entry(parent)
            .or_default()
            .insert(m[m.len() - 1].clone());
    }
    // What each `mod.rs` re-exports from its files: (directory, name) → the path it names.
    let mut reexports: BTreeMap<(Vec<String>, String), Vec<String>> = BTreeMap::new();
    for (file, text) in sources.iter().filter(|(f, _)| f.ends_with("mod.rs")) {
        let dir = module_path(file);
        for p in paths(file, text, &children) {
            let in_child = p.len() > dir.len() + 1 && p.starts_with(&dir);
            if in_child && files.contains_key(&p[..dir.len() + 1]) {
                reexports.insert((dir.clone(), p[p.len() - 1].clone()), p);
            }
        }
    }
    // The file defining what `path` names: its longest prefix that is a file, followed
    // through re-exports.
    let resolve = |path: &[String]| -> Option<&str> {
        let mut path = path.to_vec();
        loop {
            let n = (0..=path.len())
                .rev()
                .find(|&n| files.contains_key(&path[..n]))?;
            let next = path
                .get(n)
                .and_then(|name| reexports.get(&(path[..n].to_vec(), name.clone())));
            match next {
                Some(target) => path = [target.clone(), path[n + 1..].to_vec()].concat(),
                None => return Some(files[&path[..n]]),
            }
        }
    };
    let mut out = BTreeSet::new();
    for (file, text) in sources {
        let front_of = file.strip_suffix("mod.rs").filter(|_| file.contains('/'));
        for p in paths(file, text, &children) {
            let Some(to) = resolve(&p) else { continue };
            let own_file = front_of.is_some_and(|dir| to.starts_with(dir)) || file == "lib.rs";
            if to != file && !own_file {
                out.insert((file.clone(), to.to_string()));
            }
        }
    }
    out
}

/// The uses that go against [`LAYERS`]: from a top-level module to one of its own layer or
/// above (and any top-level module missing from the layers).
fn against_layers(edges: &BTreeSet<Edge>, layers: &[&[&str]]) -> Vec<String> {
    let top = |f: &str| {
        f.split('/')
            .next()
            .unwrap_or(f)
            .trim_end_matches(".rs")
            .to_string()
    };
    let layer = |m: &str| layers.iter().position(|l| l.contains(&m));
    let mut bad = Vec::new();
    for (from, to) in edges {
        let (a, b) = (top(from), top(to));
        if a == b {
            continue;
        }
        match (layer(&a), layer(&b)) {
            (Some(x), Some(y)) if y < x => {}
            (Some(_), Some(_)) => bad.push(format!("{from} uses {to}")),
            _ => bad.push(format!("{from} → {to}: `{a}` or `{b}` is in no layer")),
        }
    }
    bad
}

/// A circle of uses (its files, the first repeated at the end), if there is one.
fn circle(edges: &BTreeSet<Edge>) -> Option<Vec<String>> {
    let mut next: BTreeMap<&str, Vec<&str>> = BTreeMap::new();
    for (a, b) in edges {
        next.entry(a).or_default().push(b);
    }
    // Depth-first: a file met again while still on the path closes a circle.
    fn visit<'a>(
        f: &'a str,
        next: &BTreeMap<&'a str, Vec<&'a str>>,
        path: &mut Vec<&'a str>,
        done: &mut BTreeSet<&'a str>,
    ) -> Option<Vec<String>> {
        if let Some(start) = path.iter().position(|p| *p == f) {
            let mut c: Vec<String> = path[start..].iter().map(|s| s.to_string()).collect();
            c.push(f.to_string());
            return Some(c);
        }
        if !done.insert(f) {
            return None;
        }
        path.push(f);
        for to in next.get(f).into_iter().flatten() {
            if let Some(c) = visit(to, next, path, done) {
                return Some(c);
            }
        }
        path.pop();
        None
    }
    let mut done = BTreeSet::new();
    next.keys()
        .find_map(|f| visit(f, &next, &mut Vec::new(), &mut done))
}

/// Every `.rs` file under `src/` but the command line's (`src/bin/`, above everything).
fn crate_sources() -> Vec<Source> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let rust =
        |p: &Path| p.extension().is_some_and(|e| e == "rs") && !p.starts_with(root.join("bin"));
    common::files_under(&root, &rust)
        .into_iter()
        .map(|p| {
            let name = p
                .strip_prefix(&root)
                .unwrap()
                .to_string_lossy()
                .replace('\\', "/");
            (name, std::fs::read_to_string(&p).unwrap())
        })
        .collect()
}

#[test]
fn every_import_points_down_and_none_comes_back() {
    let sources = crate_sources();
    let edges = edges(&sources);
    // The scanner sees the uses it must: each kind of path, through a re-export.
    for edge in [
        ("experiment/lifelong.rs", "experiment/config.rs"), // `use super::config::...`
        ("env/ant_maze.rs", "env/mod.rs"),                  // `use super::{Env, ...}`
        ("env/ant_maze.rs", "sim/lidar.rs"),                // `crate::sim::Lidar`, re-exported
        ("mphrl/agent.rs", "mphrl/ppo.rs"),                 // `use super::ppo::{self, ...}`
        ("experiment/config.rs", "env/task.rs"),            // `crate::env::EnvConfig`
    ] {
        let edge = (edge.0.to_string(), edge.1.to_string());
        assert!(
            edges.contains(&edge),
            "{edge:?} not found among {} uses",
            edges.len()
        );
    }
    let bad = against_layers(&edges, LAYERS);
    assert!(
        bad.is_empty(),
        "uses against the layers:\n{}",
        bad.join("\n")
    );
    assert_eq!(circle(&edges), None, "a circle of uses");
}

#[test]
fn the_checker_finds_a_circle_and_an_upward_use_and_ignores_comments() {
    let file = |name: &str, text: &str| (name.to_string(), text.to_string());
    let sources = [
        file("lib.rs", "pub mod a;\npub mod b;\npub mod d;"),
        file("a/mod.rs", "mod x;\nmod y;\npub use x::Thing;\n// crate::d::Nope\n"),
        file("a/x.rs", "use super::y::Other;\nconst S: &str = \"crate::d::Nope\";\npub struct Thing;"),
        file("a/y.rs", "pub struct Other;\nfn f() -> crate::a::Thing { let c = '{'; super::x::Thing }"),
        file("b.rs", "use crate::a::{self, Thing};\n#[cfg(test)]\nmod tests { use super::*; fn g() { super::super::d::f() } }"),
        file("d.rs", "pub fn f() {}"),
    ];
    let edges = edges(&sources);
    let e = |a: &str, b: &str| (a.to_string(), b.to_string());
    let expected: BTreeSet<Edge> = [
        e("a/x.rs", "a/y.rs"),
        e("a/y.rs", "a/x.rs"),
        e("b.rs", "a/mod.rs"),
        e("b.rs", "a/x.rs"),
        e("b.rs", "d.rs"),
    ]
    .into();
    assert_eq!(edges, expected);
    assert_eq!(
        circle(&edges),
        Some(vec!["a/x.rs".into(), "a/y.rs".into(), "a/x.rs".into()])
    );
    let upward = against_layers(&edges, &[&["d"], &["b"], &["a"]]);
    assert_eq!(upward, ["b.rs uses a/mod.rs", "b.rs uses a/x.rs"]);
    assert_eq!(
        against_layers(&edges, &[&["a", "d"], &["b"]]),
        Vec::<String>::new()
    );
    let same_layer = against_layers(&edges, &[&["a"], &["b", "d"]]);
    assert_eq!(same_layer, ["b.rs uses d.rs"]);
    assert_eq!(
        against_layers(&edges, &[&["a"], &["b"]]).len(),
        1,
        "d is in no layer"
    );
}

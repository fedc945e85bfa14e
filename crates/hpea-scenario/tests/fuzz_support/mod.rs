//! Mutations of the shipped inputs and the guard that runs a case under a time bound, shared
//! by the fuzz harnesses (issue 24): `crates/hpea-scenario/tests/fuzz.rs` (the parsers, in
//! process) and `crates/hpea-cli/tests/cli/fuzz.rs` (short runs of the binary, which includes
//! this file with `#[path]`).
//!
//! A mutation is a small, deterministic edit of a valid input (a value replaced by NaN, an
//! infinity, a negative, zero, a huge number or a value of the wrong type; a key dropped or
//! misspelt; for URDF an attribute or element corrupted, a joint's links renamed or a cycle;
//! for CSV rows shuffled, duplicated, cut, retimed or a column dropped), chosen by proptest
//! from indices taken modulo the number of candidates, so that every case is reproducible
//! from the seed and the failure report names the file and the mutations.
#![allow(dead_code)] // each harness uses a part

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::mpsc;
use std::time::Duration;

use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};

/// The seed of every harness's random number generator unless `HPEA_FUZZ_SEED` (a number)
/// replaces it: CI runs the same cases every time.
pub const SEED: u64 = 0x4850_4541_0024_0001;

/// `HPEA_FUZZ_CASES` (a number) if set, else `default`: run more cases locally.
pub fn cases(default: u32) -> u32 {
    cases_from("HPEA_FUZZ_CASES", default)
}

/// The number of cases in the environment variable `var` if set, else `default`.
pub fn cases_from(var: &str, default: u32) -> u32 {
    match std::env::var(var) {
        Ok(s) => s
            .trim()
            .parse()
            .unwrap_or_else(|_| panic!("{var} = {s:?}: want a whole number of cases")),
        Err(_) => default,
    }
}

/// A runner of `cases` cases seeded with [`SEED`] (or `HPEA_FUZZ_SEED`), writing no
/// regression files; a failure is shrunk for at most a minute (a hang costs its time bound
/// per shrinking step).
pub fn runner(cases: u32) -> TestRunner {
    let seed = match std::env::var("HPEA_FUZZ_SEED") {
        Ok(s) => s
            .trim()
            .parse()
            .unwrap_or_else(|_| panic!("HPEA_FUZZ_SEED = {s:?}: want a whole number")),
        Err(_) => SEED,
    };
    let mut bytes = [0u8; 32];
    for (i, chunk) in bytes.chunks_mut(8).enumerate() {
        chunk.copy_from_slice(
            &(seed ^ (i as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)).to_le_bytes(),
        );
    }
    let config = Config {
        cases,
        failure_persistence: None,
        rng_algorithm: RngAlgorithm::ChaCha,
        max_shrink_time: 60_000,
        ..Config::default()
    };
    TestRunner::new_with_rng(config, TestRng::from_seed(RngAlgorithm::ChaCha, &bytes))
}

/// Why a guarded call did not return.
#[derive(Debug)]
pub enum Failure {
    /// It panicked, with this message.
    Panicked(String),
    /// It ran longer than the bound.
    TimedOut(Duration),
}

/// Runs `f` on a thread of its own (8 MiB of stack, as a program's main thread) and waits at
/// most `limit`: its value, or the panic or the timeout. A thread that hangs is left behind
/// (the test fails anyway).
pub fn guarded<T: Send + 'static>(
    limit: Duration,
    f: impl FnOnce() -> T + Send + 'static,
) -> Result<T, Failure> {
    let (tx, rx) = mpsc::channel();
    std::thread::Builder::new()
        .name("fuzz-case".into())
        .stack_size(8 << 20)
        .spawn(move || {
            let r = catch_unwind(AssertUnwindSafe(f)).map_err(|payload| {
                payload
                    .downcast_ref::<&str>()
                    .map(|s| s.to_string())
                    .or_else(|| payload.downcast_ref::<String>().cloned())
                    .unwrap_or_else(|| "a panic without a message".into())
            });
            let _ = tx.send(r);
        })
        .expect("spawn a fuzz case thread");
    match rx.recv_timeout(limit) {
        Ok(Ok(v)) => Ok(v),
        Ok(Err(message)) => Err(Failure::Panicked(message)),
        Err(_) => Err(Failure::TimedOut(limit)),
    }
}

/// Whether an error message locates the problem: not blank, no panic in it, and, when
/// `origin` is given, naming the input it came from.
pub fn located(message: &str, origin: Option<&str>) -> Result<(), String> {
    if message.trim().is_empty() {
        return Err("an empty error message".into());
    }
    if message.contains("panicked") {
        return Err(format!("the error reports a panic: {message}"));
    }
    if let Some(o) = origin {
        if !message.contains(o) {
            return Err(format!(
                "the error does not name the input `{o}`: {message}"
            ));
        }
    }
    Ok(())
}

/// What a mutation puts in place of a value (or does to its key).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Value {
    Nan,
    Inf,
    NegInf,
    Negate,
    Zero,
    /// 1e300 (a float).
    Huge,
    /// `i64::MAX` (an integer: counts and sizes).
    HugeInt,
    Str,
    Bool,
    /// The value wrapped in an array.
    Array,
    EmptyTable,
    Drop,
    Misspell,
}

pub fn value() -> impl Strategy<Value = Value> {
    prop_oneof![
        Just(Value::Nan),
        Just(Value::Inf),
        Just(Value::NegInf),
        Just(Value::Negate),
        Just(Value::Zero),
        Just(Value::Huge),
        Just(Value::HugeInt),
        Just(Value::Str),
        Just(Value::Bool),
        Just(Value::Array),
        Just(Value::EmptyTable),
        Just(Value::Drop),
        Just(Value::Misspell),
    ]
}

// ---------------------------------------------------------------------------------------
// TOML (scenarios, limit sets)

/// One edit of a TOML document.
#[derive(Clone, Debug)]
pub enum TomlMutation {
    /// The value at the `at`-th path (every table, array and value, depth first, modulo
    /// their number) mutated.
    Value { at: usize, what: Value },
    /// The text cut at byte `at` (modulo its length, on a character boundary).
    Truncate { at: usize },
}

/// One to three TOML edits; cuts are rare (one case in 13), most cases change values.
pub fn toml_mutations() -> impl Strategy<Value = Vec<TomlMutation>> {
    toml_mutations_in(1..=3)
}

/// `count` edits (a range of how many).
pub fn toml_mutations_in(
    count: std::ops::RangeInclusive<usize>,
) -> impl Strategy<Value = Vec<TomlMutation>> {
    let one = prop_oneof![
        12 => (any::<usize>(), value()).prop_map(|(at, what)| TomlMutation::Value { at, what }),
        1 => any::<usize>().prop_map(|at| TomlMutation::Truncate { at }),
    ];
    prop::collection::vec(one, count)
}

#[derive(Clone, Debug)]
enum Step {
    Key(String),
    Index(usize),
}

fn toml_paths(v: &toml::Value, prefix: &mut Vec<Step>, out: &mut Vec<Vec<Step>>) {
    match v {
        toml::Value::Table(t) => {
            for (k, child) in t {
                prefix.push(Step::Key(k.clone()));
                out.push(prefix.clone());
                toml_paths(child, prefix, out);
                prefix.pop();
            }
        }
        toml::Value::Array(a) => {
            for (i, child) in a.iter().enumerate() {
                prefix.push(Step::Index(i));
                out.push(prefix.clone());
                toml_paths(child, prefix, out);
                prefix.pop();
            }
        }
        _ => {}
    }
}

fn toml_at<'a>(root: &'a mut toml::Value, path: &[Step]) -> &'a mut toml::Value {
    path.iter().fold(root, |v, s| match (s, v) {
        (Step::Key(k), toml::Value::Table(t)) => t.get_mut(k).expect("a key of the path"),
        (Step::Index(i), toml::Value::Array(a)) => &mut a[*i],
        _ => unreachable!("the path was taken from this document"),
    })
}

fn replaced(old: &toml::Value, what: Value) -> toml::Value {
    use toml::Value as V;
    match what {
        Value::Nan => V::Float(f64::NAN),
        Value::Inf => V::Float(f64::INFINITY),
        Value::NegInf => V::Float(f64::NEG_INFINITY),
        Value::Negate => match old {
            V::Integer(0) => V::Integer(-1),
            V::Integer(i) => V::Integer(i.checked_neg().unwrap_or(i64::MAX)),
            V::Float(f) if *f == 0.0 => V::Float(-1.0),
            V::Float(f) => V::Float(-f),
            V::Array(a) => V::Array(a.iter().map(|x| replaced(x, what)).collect()),
            _ => V::Integer(-1),
        },
        Value::Zero => match old {
            V::Float(_) => V::Float(0.0),
            _ => V::Integer(0),
        },
        Value::Huge => V::Float(1e300),
        Value::HugeInt => V::Integer(i64::MAX),
        Value::Str => V::String("fuzz".into()),
        Value::Bool => V::Boolean(true),
        Value::Array => V::Array(vec![old.clone()]),
        Value::EmptyTable => V::Table(toml::Table::new()),
        Value::Drop | Value::Misspell => unreachable!("edits of the key"),
    }
}

fn cut(text: &str, at: usize) -> String {
    if text.is_empty() {
        return String::new();
    }
    let mut at = at % text.len();
    while !text.is_char_boundary(at) {
        at -= 1;
    }
    text[..at].to_string()
}

/// `text` (a valid TOML document) with `mutations` applied in turn.
pub fn mutate_toml(text: &str, mutations: &[TomlMutation]) -> String {
    let mut doc = toml::Value::Table(text.parse::<toml::Table>().expect("a shipped TOML file"));
    let mut tail_cut = None;
    for m in mutations {
        match *m {
            TomlMutation::Truncate { at } => tail_cut = Some(at),
            TomlMutation::Value { at, what } => {
                let mut paths = Vec::new();
                toml_paths(&doc, &mut Vec::new(), &mut paths);
                if paths.is_empty() {
                    continue;
                }
                let path = &paths[at % paths.len()];
                let (last, parent) = path.split_last().expect("a path is not empty");
                let parent = toml_at(&mut doc, parent);
                match (what, last, parent) {
                    (Value::Drop, Step::Key(k), toml::Value::Table(t)) => {
                        t.remove(k);
                    }
                    (Value::Misspell, Step::Key(k), toml::Value::Table(t)) => {
                        let v = t.remove(k).expect("the key");
                        // A letter doubled: the kind of typo a reader overlooks.
                        let mut typo = k.clone();
                        let c = typo.chars().next().unwrap_or('x');
                        typo.insert(typo.len() / 2, c);
                        t.insert(typo, v);
                    }
                    (Value::Drop | Value::Misspell, Step::Index(i), toml::Value::Array(a)) => {
                        a.remove(*i);
                    }
                    (what, _, parent) => {
                        let v = toml_at(parent, std::slice::from_ref(last));
                        *v = replaced(v, what);
                    }
                }
            }
        }
    }
    let toml::Value::Table(t) = doc else {
        unreachable!("the root is a table")
    };
    let out = toml::to_string(&t).expect("a TOML table serializes");
    match tail_cut {
        Some(at) => cut(&out, at),
        None => out,
    }
}

// ---------------------------------------------------------------------------------------
// URDF

/// What is put in an attribute's value (one of its space-separated numbers).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Attr {
    Nan,
    Inf,
    NegInf,
    Negate,
    Zero,
    Huge,
    Str,
    /// The whole value empty.
    Empty,
    /// The attribute removed.
    Drop,
}

pub fn attr() -> impl Strategy<Value = Attr> {
    prop_oneof![
        Just(Attr::Nan),
        Just(Attr::Inf),
        Just(Attr::NegInf),
        Just(Attr::Negate),
        Just(Attr::Zero),
        Just(Attr::Huge),
        Just(Attr::Str),
        Just(Attr::Empty),
        Just(Attr::Drop),
    ]
}

/// The joint types a mutation may give a joint (`bogus` is none).
pub const JOINT_TYPES: [&str; 7] = [
    "revolute",
    "continuous",
    "prismatic",
    "fixed",
    "floating",
    "planar",
    "bogus",
];

/// One edit of a URDF document (indices modulo the number of candidates).
#[derive(Clone, Debug)]
pub enum UrdfMutation {
    /// Token `token` of the `at`-th attribute changed.
    Attr { at: usize, token: usize, what: Attr },
    /// The `at`-th element (not `<robot>`) removed with its content.
    DropElement { at: usize },
    /// The `at`-th `<link>` or `<joint>` written twice (duplicate names).
    Duplicate { at: usize },
    /// A joint's parent (or child) set to the `to`-th link, or to a link that does not exist.
    JointLink {
        joint: usize,
        child: bool,
        to: usize,
    },
    /// A joint's type changed.
    JointType { joint: usize, to: usize },
    /// A cycle: the joint from the root takes as parent the child of the `joint`-th joint
    /// (itself: a link that is its own parent).
    Cycle { joint: usize },
    /// The text cut at byte `at`.
    Truncate { at: usize },
}

pub fn urdf_mutations() -> impl Strategy<Value = Vec<UrdfMutation>> {
    urdf_mutations_in(1..=3)
}

/// `count` edits (a range of how many).
pub fn urdf_mutations_in(
    count: std::ops::RangeInclusive<usize>,
) -> impl Strategy<Value = Vec<UrdfMutation>> {
    let u = any::<usize>;
    let one = prop_oneof![
        8 => (u(), u(), attr()).prop_map(|(at, token, what)| UrdfMutation::Attr { at, token, what }),
        2 => u().prop_map(|at| UrdfMutation::DropElement { at }),
        1 => u().prop_map(|at| UrdfMutation::Duplicate { at }),
        2 => (u(), any::<bool>(), u()).prop_map(|(joint, child, to)| UrdfMutation::JointLink { joint, child, to }),
        1 => (u(), u()).prop_map(|(joint, to)| UrdfMutation::JointType { joint, to }),
        1 => u().prop_map(|joint| UrdfMutation::Cycle { joint }),
        1 => u().prop_map(|at| UrdfMutation::Truncate { at }),
    ];
    prop::collection::vec(one, count)
}

/// An element's start tag in the text: its name, its byte range (start tag, or the whole
/// element through its end tag) and its attributes (name, value range).
#[derive(Debug)]
struct Element {
    name: String,
    start: usize,
    end: usize,
    attrs: Vec<(String, std::ops::Range<usize>)>,
}

fn elements(text: &str) -> Vec<Element> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while let Some(off) = text[i..].find('<') {
        let s = i + off;
        i = s + 1;
        if matches!(b.get(s + 1), Some(b'/' | b'!' | b'?') | None) {
            continue;
        }
        let Some(close) = text[s..].find('>').map(|o| s + o) else {
            break;
        };
        let tag = &text[s + 1..close];
        let name_len = tag
            .find(|c: char| c.is_whitespace() || c == '/')
            .unwrap_or(tag.len());
        let name = tag[..name_len].to_string();
        let mut attrs = Vec::new();
        let mut j = s + 1 + name_len;
        while let Some(eq) = text[j..close].find('=').map(|o| j + o) {
            let key = text[j..eq].trim().to_string();
            let Some(q) = b.get(eq + 1).copied().filter(|c| *c == b'"' || *c == b'\'') else {
                break;
            };
            let Some(endq) = text[eq + 2..close].find(q as char).map(|o| eq + 2 + o) else {
                break;
            };
            attrs.push((key, eq + 2..endq));
            j = endq + 1;
        }
        let self_closing = text[..close].ends_with('/');
        let end = if self_closing {
            close + 1
        } else {
            // The matching end tag (the same name may nest: count).
            let (open, shut) = (format!("<{name}"), format!("</{name}>"));
            let mut depth = 1;
            let mut k = close + 1;
            loop {
                let next_open = text[k..].find(&open).map(|o| k + o);
                let next_shut = text[k..].find(&shut).map(|o| k + o);
                match (next_open, next_shut) {
                    (_, None) => break text.len(),
                    (Some(o), Some(c)) if o < c => {
                        depth += 1;
                        k = o + open.len();
                    }
                    (_, Some(c)) => {
                        depth -= 1;
                        k = c + shut.len();
                        if depth == 0 {
                            break k;
                        }
                    }
                }
            }
        };
        out.push(Element {
            name,
            start: s,
            end,
            attrs,
        });
    }
    out
}

fn splice(text: &mut String, range: std::ops::Range<usize>, with: &str) {
    text.replace_range(range, with);
}

/// The `(element index, attribute index)` of `attr` on the `kind` child of a joint.
fn joint_link_attr(els: &[Element], joint: usize, kind: &str) -> Option<std::ops::Range<usize>> {
    let j = &els[joint];
    els.iter()
        .filter(|e| e.name == kind && e.start > j.start && e.end <= j.end)
        .find_map(|e| {
            e.attrs
                .iter()
                .find(|(k, _)| k == "link")
                .map(|(_, r)| r.clone())
        })
}

fn attr_value(els: &[Element], el: usize, key: &str) -> Option<std::ops::Range<usize>> {
    els[el]
        .attrs
        .iter()
        .find(|(k, _)| k == key)
        .map(|(_, r)| r.clone())
}

/// `text` (a valid URDF) with `mutations` applied in turn.
pub fn mutate_urdf(text: &str, mutations: &[UrdfMutation]) -> String {
    let mut text = text.to_string();
    for m in mutations {
        let els = elements(&text);
        let joints: Vec<usize> = (0..els.len()).filter(|&i| els[i].name == "joint").collect();
        let links: Vec<usize> = (0..els.len()).filter(|&i| els[i].name == "link").collect();
        match *m {
            UrdfMutation::Attr { at, token, what } => {
                let all: Vec<(usize, usize)> = els
                    .iter()
                    .enumerate()
                    .flat_map(|(e, el)| (0..el.attrs.len()).map(move |a| (e, a)))
                    .collect();
                if all.is_empty() {
                    continue;
                }
                let (e, a) = all[at % all.len()];
                let range = els[e].attrs[a].1.clone();
                match what {
                    Attr::Drop => {
                        // From the space before the name through the closing quote.
                        let key_start = text[..range.start]
                            .rfind(char::is_whitespace)
                            .unwrap_or(range.start - 2);
                        splice(&mut text, key_start..range.end + 1, "");
                    }
                    Attr::Empty => splice(&mut text, range, ""),
                    _ => {
                        let value = &text[range.clone()];
                        let mut tokens: Vec<String> =
                            value.split_whitespace().map(str::to_string).collect();
                        if tokens.is_empty() {
                            tokens.push("0".into());
                        }
                        let t = token % tokens.len();
                        tokens[t] = match what {
                            Attr::Nan => "NaN".into(),
                            Attr::Inf => "inf".into(),
                            Attr::NegInf => "-inf".into(),
                            Attr::Negate => match tokens[t].parse::<f64>() {
                                Ok(0.0) => "-1".into(),
                                Ok(_) => match tokens[t].strip_prefix('-') {
                                    Some(rest) => rest.to_string(),
                                    None => format!("-{}", tokens[t]),
                                },
                                Err(_) => "-1".into(),
                            },
                            Attr::Zero => "0".into(),
                            Attr::Huge => "1e300".into(),
                            Attr::Str => "fuzz".into(),
                            Attr::Empty | Attr::Drop => unreachable!(),
                        };
                        splice(&mut text, range, &tokens.join(" "));
                    }
                }
            }
            UrdfMutation::DropElement { at } => {
                let candidates: Vec<usize> =
                    (0..els.len()).filter(|&i| els[i].name != "robot").collect();
                if let Some(&e) = candidates.get(at % candidates.len().max(1)) {
                    splice(&mut text, els[e].start..els[e].end, "");
                }
            }
            UrdfMutation::Duplicate { at } => {
                let candidates: Vec<usize> = joints.iter().chain(&links).copied().collect();
                if let Some(&e) = candidates.get(at % candidates.len().max(1)) {
                    let copy = text[els[e].start..els[e].end].to_string();
                    text.insert_str(els[e].end, &copy);
                }
            }
            UrdfMutation::JointLink { joint, child, to } => {
                if joints.is_empty() {
                    continue;
                }
                let j = joints[joint % joints.len()];
                let kind = if child { "child" } else { "parent" };
                let Some(range) = joint_link_attr(&els, j, kind) else {
                    continue;
                };
                let name = match to % (links.len() + 1) {
                    i if i < links.len() => attr_value(&els, links[i], "name")
                        .map(|r| text[r].to_string())
                        .unwrap_or_default(),
                    _ => "fuzz_no_such_link".into(),
                };
                splice(&mut text, range, &name);
            }
            UrdfMutation::JointType { joint, to } => {
                if joints.is_empty() {
                    continue;
                }
                let j = joints[joint % joints.len()];
                if let Some(range) = attr_value(&els, j, "type") {
                    splice(&mut text, range, JOINT_TYPES[to % JOINT_TYPES.len()]);
                }
            }
            UrdfMutation::Cycle { joint } => {
                if joints.is_empty() {
                    continue;
                }
                // The first joint (from the root, in the shipped files) takes as parent a
                // descendant's link: the links no longer form a tree.
                let first = joints[0];
                let j = joints[joint % joints.len()];
                let (Some(parent), Some(child)) = (
                    joint_link_attr(&els, first, "parent"),
                    joint_link_attr(&els, j, "child"),
                ) else {
                    continue;
                };
                let name = text[child].to_string();
                splice(&mut text, parent, &name);
            }
            UrdfMutation::Truncate { at } => text = cut(&text, at),
        }
    }
    text
}

// ---------------------------------------------------------------------------------------
// Trajectory CSV

/// One edit of a trajectory CSV (rows are the data rows after the header; indices modulo
/// their number).
#[derive(Clone, Debug)]
pub enum CsvMutation {
    /// Rows permuted (a Fisher-Yates shuffle drawn from `seed`).
    Shuffle {
        seed: u64,
    },
    Swap {
        a: usize,
        b: usize,
    },
    Duplicate {
        row: usize,
    },
    DropRow {
        row: usize,
    },
    /// Every time multiplied by 1e-6: the same motion a million times faster.
    Rush,
    /// A row's time set to the previous row's (`back` false) or before it.
    NonMonotonic {
        row: usize,
        back: bool,
    },
    /// A column dropped from the header and every row.
    DropColumn {
        col: usize,
    },
    /// A field dropped from one row only.
    DropField {
        row: usize,
        col: usize,
    },
    /// One field's value replaced.
    Field {
        row: usize,
        col: usize,
        what: Attr,
    },
    /// The text cut in the middle of a row (what follows is lost).
    TruncateRow {
        row: usize,
        at: usize,
    },
}

pub fn csv_mutations() -> impl Strategy<Value = Vec<CsvMutation>> {
    csv_mutations_in(1..=3)
}

/// `count` edits (a range of how many).
pub fn csv_mutations_in(
    count: std::ops::RangeInclusive<usize>,
) -> impl Strategy<Value = Vec<CsvMutation>> {
    let u = any::<usize>;
    let one = prop_oneof![
        1 => any::<u64>().prop_map(|seed| CsvMutation::Shuffle { seed }),
        1 => (u(), u()).prop_map(|(a, b)| CsvMutation::Swap { a, b }),
        1 => u().prop_map(|row| CsvMutation::Duplicate { row }),
        1 => u().prop_map(|row| CsvMutation::DropRow { row }),
        1 => Just(CsvMutation::Rush),
        1 => (u(), any::<bool>()).prop_map(|(row, back)| CsvMutation::NonMonotonic { row, back }),
        1 => u().prop_map(|col| CsvMutation::DropColumn { col }),
        1 => (u(), u()).prop_map(|(row, col)| CsvMutation::DropField { row, col }),
        4 => (u(), u(), attr()).prop_map(|(row, col, what)| CsvMutation::Field { row, col, what }),
        1 => (u(), u()).prop_map(|(row, at)| CsvMutation::TruncateRow { row, at }),
    ];
    prop::collection::vec(one, count)
}

/// `text` (a valid trajectory CSV: `#` comments, a header, data rows) with `mutations`
/// applied in turn. The comments are kept.
pub fn mutate_csv(text: &str, mutations: &[CsvMutation]) -> String {
    let mut comments = Vec::new();
    let mut rows: Vec<Vec<String>> = Vec::new();
    for line in text.lines() {
        if line.trim_start().starts_with('#') {
            comments.push(line.to_string());
        } else if !line.trim().is_empty() {
            rows.push(line.split(',').map(str::to_string).collect());
        }
    }
    let mut header = if rows.is_empty() {
        Vec::new()
    } else {
        rows.remove(0)
    };
    let mut tail: Option<String> = None;
    for m in mutations {
        let n = rows.len();
        if n == 0 {
            break;
        }
        match *m {
            CsvMutation::Shuffle { seed } => {
                let mut s = seed;
                for i in (1..n).rev() {
                    // splitmix64
                    s = s.wrapping_add(0x9E37_79B9_7F4A_7C15);
                    let mut z = s;
                    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
                    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
                    z ^= z >> 31;
                    rows.swap(i, (z % (i as u64 + 1)) as usize);
                }
            }
            CsvMutation::Swap { a, b } => rows.swap(a % n, b % n),
            CsvMutation::Duplicate { row } => {
                let r = rows[row % n].clone();
                rows.insert(row % n, r);
            }
            CsvMutation::DropRow { row } => {
                rows.remove(row % n);
            }
            CsvMutation::Rush => {
                for r in &mut rows {
                    if let Some(t) = r.first_mut() {
                        if let Ok(x) = t.trim().parse::<f64>() {
                            *t = format!("{:e}", x * 1e-6);
                        }
                    }
                }
            }
            CsvMutation::NonMonotonic { row, back } => {
                let r = row % n;
                let prev = if r == 0 { 1 % n } else { r - 1 };
                if let Some(t) = rows[prev]
                    .first()
                    .and_then(|t| t.trim().parse::<f64>().ok())
                {
                    let t = if back { t - 0.01 } else { t };
                    if let Some(f) = rows[r].first_mut() {
                        *f = format!("{t}");
                    }
                }
            }
            CsvMutation::DropColumn { col } => {
                let c = col % header.len().max(1);
                if c < header.len() {
                    header.remove(c);
                }
                for r in &mut rows {
                    if c < r.len() {
                        r.remove(c);
                    }
                }
            }
            CsvMutation::DropField { row, col } => {
                let r = &mut rows[row % n];
                if !r.is_empty() {
                    let c = col % r.len();
                    r.remove(c);
                }
            }
            CsvMutation::Field { row, col, what } => {
                let r = &mut rows[row % n];
                if r.is_empty() {
                    continue;
                }
                let c = col % r.len();
                r[c] = match what {
                    Attr::Nan => "NaN".into(),
                    Attr::Inf => "inf".into(),
                    Attr::NegInf => "-inf".into(),
                    Attr::Negate => match r[c].trim().parse::<f64>() {
                        Ok(0.0) => "-1".into(),
                        Ok(x) => format!("{}", -x),
                        Err(_) => "-1".into(),
                    },
                    Attr::Zero => "0".into(),
                    Attr::Huge => "1e300".into(),
                    Attr::Str => "fuzz".into(),
                    Attr::Empty | Attr::Drop => String::new(),
                };
            }
            CsvMutation::TruncateRow { row, at } => {
                let r = row % n;
                let line = rows[r].join(",");
                let cut_line = cut(&line, at.max(1));
                rows.truncate(r);
                tail = Some(cut_line);
                break;
            }
        }
    }
    let mut out = String::new();
    for c in &comments {
        out.push_str(c);
        out.push('\n');
    }
    out.push_str(&header.join(","));
    out.push('\n');
    for r in &rows {
        out.push_str(&r.join(","));
        out.push('\n');
    }
    if let Some(t) = tail {
        out.push_str(&t); // no newline: cut mid-row
    }
    out
}

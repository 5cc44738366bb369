//! Property tests of the files people write, study files ([`file::load`]), generated
//! from a valid file by wrong types,
//! huge arrays, out-of-range and non-finite numbers, unknown keys, deep nesting and torn
//! text. Loading always ends in `Ok` or an error that says what is wrong (an unknown key
//! or a value out of range by its name), never in a panic, and changes no file.

use super::file;
use crate::error::Error;
use proptest::prelude::*;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use toml::{Table, Value};

/// A valid study stating every key the properties below change.
const STUDY: &str = r#"
question = "Does the learner beat the tuned baselines?"
threads = 2
vessels = ["mariner", "tanker"]
currents = [{ speed = 0.5, direction_deg = 10.0, fit = { min_speed = 0.0, max_speed = 1.0 } }]

[fitting]
env = "configs/envs/straight-minimal.toml"
on_benchmark_path = true
episode_steps = 3000

[benchmark]
time_limit = 3000.0
tanker_path_scale = 1.0
acceptance_radius_lpp = 2.0
ssec_gain = 0.01
ssec_limit = 150.0

[starts]
selection = 32
report = 100

[baselines]
tuned = ["los", "ilos"]
search_evaluations = 40
fixed = [{ name = "LOS", file = "configs/los.toml", lookahead_lpp = 3.0 }]

[verdict]
min_gain = 0.02
max_rudder_ratio = 1.1
resamples = 10000

[arm]
seeds = [1, 2]
authority = 0.5

[quick]
vessels = ["mariner"]
seeds = 1
budget = 2
steps = 200
starts = 3
search_evaluations = 3

[[arms]]
name = "ars"
learner = { kind = "ars", generations = 40, validate_every = 5, directions = 16, top = 8, episodes = 6, noise = 0.03, step_size = 0.01, validation_episodes = 10 }

[[arms]]
name = "ddpg"
residual = "tuned"
observation = "extended"
learner = { kind = "ddpg", agent = "configs/agents/ddpg-thesis.toml", episodes = 300, checkpoint_every = 10, guided = true }
"#;

/// How a number may be out of range: below its lowest value, above its highest, or not
/// finite (floats only).
#[derive(Debug, Clone, Copy)]
enum Bound {
    /// An integer in `lo ..= hi` (`hi` none: no upper bound).
    Int(i64, Option<i64>),
    /// A float `> lo` (`open`) or `≥ lo`, and `≤ hi`; never NaN or ±∞.
    Float {
        lo: f64,
        open: bool,
        hi: Option<f64>,
    },
    /// Any finite float.
    Finite,
}

/// A numeric key: its path in the file (array entries by index), the name the refusal
/// gives it, and its bound, as `validate` states them.
type Key = (&'static [&'static str], &'static str, Bound);

const fn int(lo: i64, hi: i64) -> Bound {
    Bound::Int(lo, Some(hi))
}
const fn at_least(lo: i64) -> Bound {
    Bound::Int(lo, None)
}
const fn gt(lo: f64, hi: Option<f64>) -> Bound {
    Bound::Float { lo, open: true, hi }
}
const fn ge(lo: f64, hi: Option<f64>) -> Bound {
    Bound::Float {
        lo,
        open: false,
        hi,
    }
}

/// Every numeric key of [`STUDY`] with the bound `Study::validate` enforces.
const STUDY_KEYS: &[Key] = &[
    (&["threads"], "threads", int(1, 64)),
    (
        &["fitting", "episode_steps"],
        "fitting.episode_steps",
        int(1, 1_000_000),
    ),
    (&["starts", "selection"], "starts.selection", int(1, 10_000)),
    (&["starts", "report"], "starts.report", int(1, 10_000)),
    (
        &["baselines", "search_evaluations"],
        "baselines.search_evaluations",
        int(1, 10_000),
    ),
    (
        &["verdict", "min_gain"],
        "verdict.min_gain",
        ge(0.0, Some(1.0)),
    ),
    (
        &["verdict", "max_rudder_ratio"],
        "verdict.max_rudder_ratio",
        ge(1.0, None),
    ),
    (
        &["verdict", "resamples"],
        "verdict.resamples",
        int(100, 1_000_000),
    ),
    (
        &["benchmark", "time_limit"],
        "benchmark.time_limit",
        gt(0.0, Some(1e6)),
    ),
    (
        &["benchmark", "tanker_path_scale"],
        "benchmark.tanker_path_scale",
        gt(0.0, None),
    ),
    (
        &["benchmark", "acceptance_radius_lpp"],
        "benchmark.acceptance_radius_lpp",
        ge(0.0, None),
    ),
    (
        &["benchmark", "ssec_gain"],
        "benchmark.ssec_gain",
        ge(0.0, None),
    ),
    (
        &["benchmark", "ssec_limit"],
        "benchmark.ssec_limit",
        gt(0.0, None),
    ),
    (&["quick", "seeds"], "quick.seeds", int(1, 10_000)),
    (&["quick", "budget"], "quick.budget", int(1, 10_000)),
    (&["quick", "steps"], "quick.steps", int(1, 10_000)),
    (&["quick", "starts"], "quick.starts", int(1, 10_000)),
    (
        &["quick", "search_evaluations"],
        "quick.search_evaluations",
        int(1, 10_000),
    ),
    (
        &["currents", "0", "speed"],
        "currents[0].speed",
        ge(0.0, Some(10.0)),
    ),
    (
        &["currents", "0", "direction_deg"],
        "currents[0].direction_deg",
        Bound::Finite,
    ),
    (
        &["currents", "0", "fit", "max_speed"],
        "currents[0].fit.max_speed",
        ge(0.0, Some(10.0)),
    ),
    // ..= fit.max_speed, 1 in STUDY.
    (
        &["currents", "0", "fit", "min_speed"],
        "currents[0].fit.min_speed",
        ge(0.0, Some(1.0)),
    ),
    (
        &["baselines", "fixed", "0", "lookahead_lpp"],
        "baselines.fixed.lookahead_lpp",
        gt(0.0, Some(100.0)),
    ),
    (
        &["arm", "authority"],
        "arms[0].authority",
        gt(0.0, Some(2.0)),
    ),
    (
        &["arms", "1", "authority"],
        "arms[1].authority",
        gt(0.0, Some(2.0)),
    ),
    (
        &["arms", "0", "learner", "generations"],
        "arms[0].learner.generations",
        int(1, 1_000_000),
    ),
    (
        &["arms", "0", "learner", "validate_every"],
        "arms[0].learner.validate_every",
        at_least(1),
    ),
    (
        &["arms", "0", "learner", "directions"],
        "arms[0].learner.directions",
        int(1, 4096),
    ),
    // 1 ..= directions, 16 in STUDY.
    (
        &["arms", "0", "learner", "top"],
        "arms[0].learner.top",
        int(1, 16),
    ),
    (
        &["arms", "0", "learner", "episodes"],
        "arms[0].learner.episodes",
        int(1, 10_000),
    ),
    (
        &["arms", "0", "learner", "noise"],
        "arms[0].learner.noise",
        gt(0.0, None),
    ),
    (
        &["arms", "0", "learner", "step_size"],
        "arms[0].learner.step_size",
        gt(0.0, None),
    ),
    (
        &["arms", "0", "learner", "validation_episodes"],
        "arms[0].learner.validation_episodes",
        int(1, 1000),
    ),
    (
        &["arms", "1", "learner", "episodes"],
        "arms[1].learner.episodes",
        at_least(1),
    ),
    (
        &["arms", "1", "learner", "checkpoint_every"],
        "arms[1].learner.checkpoint_every",
        at_least(1),
    ),
];

/// Tables of [`STUDY`] an unknown key may be put in.
const STUDY_TABLES: &[&[&str]] = &[
    &[],
    &["fitting"],
    &["benchmark"],
    &["starts"],
    &["baselines"],
    &["verdict"],
    &["arm"],
    &["quick"],
    &["currents", "0"],
    &["currents", "0", "fit"],
    &["baselines", "fixed", "0"],
    &["arms", "0"],
    &["arms", "1"],
    &["arms", "0", "learner"],
    &["arms", "1", "learner"],
];

/// Every key path of a table (array entries by index), deepest last.
fn paths(v: &Value, at: &mut Vec<String>, out: &mut Vec<Vec<String>>) {
    match v {
        Value::Table(t) => {
            for (k, v) in t {
                at.push(k.clone());
                out.push(at.clone());
                paths(v, at, out);
                at.pop();
            }
        }
        Value::Array(a) => {
            for (i, v) in a.iter().enumerate() {
                at.push(i.to_string());
                paths(v, at, out);
                at.pop();
            }
        }
        _ => {}
    }
}

/// Puts `v` at `path`, making tables on the way (a non-table on the way is replaced).
fn set(at: &mut Value, path: &[impl AsRef<str>], v: Value) {
    let Some((first, rest)) = path.split_first() else {
        *at = v;
        return;
    };
    let first = first.as_ref();
    if let Value::Array(a) = at
        && let Some(next) = first.parse::<usize>().ok().and_then(|i| a.get_mut(i))
    {
        return set(next, rest, v);
    }
    if !at.is_table() {
        *at = Value::Table(Table::new());
    }
    if let Value::Table(t) = at {
        let next = t
            .entry(first.to_owned())
            .or_insert_with(|| Value::Table(Table::new()));
        set(next, rest, v);
    }
}

fn parse(text: &str) -> Value {
    Value::Table(toml::from_str(text).expect("the base file parses"))
}

/// Any TOML value, shallow; strings include names the files use.
fn leaf() -> impl Strategy<Value = Value> {
    prop_oneof![
        any::<i64>().prop_map(Value::Integer),
        prop_oneof![0i64..=2, 64i64..=66, 9_999i64..=10_001].prop_map(Value::Integer),
        prop_oneof![
            Just(f64::NAN),
            Just(f64::INFINITY),
            Just(f64::NEG_INFINITY),
            Just(-0.0),
            Just(f64::MAX),
            Just(f64::MIN_POSITIVE),
            any::<f64>(),
            -3.0..12.0f64,
        ]
        .prop_map(Value::Float),
        any::<bool>().prop_map(Value::Boolean),
        "[a-z_.]{0,8}".prop_map(Value::String),
        prop::sample::select(
            &[
                "mariner",
                "tanker",
                "container",
                "ars",
                "ddpg",
                "ppo",
                "tuned",
                "none",
                "random",
                "extended",
                "minimal",
                "table2",
                "table3",
                "los",
                "alos",
                "",
                "a b",
                "s.toml",
                "../",
                "extends",
            ][..]
        )
        .prop_map(|s| Value::String(s.to_owned())),
    ]
}

/// Any TOML value, nested a few levels.
fn value() -> impl Strategy<Value = Value> {
    leaf().prop_recursive(3, 24, 5, |inner| {
        prop_oneof![
            prop::collection::vec(inner.clone(), 0..5).prop_map(Value::Array),
            prop::collection::btree_map("[a-z_]{1,8}", inner, 0..4)
                .prop_map(|m| Value::Table(m.into_iter().collect())),
        ]
    })
}

/// Arrays and tables nested `depth` levels around a leaf.
fn deep(depth: usize, tables: bool, leaf: Value) -> Value {
    (0..depth).fold(leaf, |v, _| {
        if tables {
            Value::Table(Table::from_iter([("k".to_owned(), v)]))
        } else {
            Value::Array(vec![v])
        }
    })
}

/// One change to a valid file.
#[derive(Debug, Clone)]
enum Change {
    /// Any value at one of the file's key paths (by index into all its paths).
    Set(prop::sample::Index, Value),
    /// A key the types do not know, in one of the file's tables.
    Unknown(prop::sample::Index, String, Value),
    /// An array of `n` copies of a value in place of a key.
    Huge(prop::sample::Index, usize, Value),
    /// Arrays or tables nested `depth` levels deep in place of a key.
    Deep(prop::sample::Index, usize, bool),
    /// The `extends` key, naming a file (or not).
    Extends(Value),
}

fn change() -> impl Strategy<Value = Change> {
    prop_oneof![
        4 => (any::<prop::sample::Index>(), value()).prop_map(|(i, v)| Change::Set(i, v)),
        2 => (any::<prop::sample::Index>(), "zz_[a-z_]{0,6}", value())
            .prop_map(|(i, k, v)| Change::Unknown(i, k, v)),
        1 => (any::<prop::sample::Index>(), prop_oneof![0usize..4, 9_000usize..12_000], leaf())
            .prop_map(|(i, n, v)| Change::Huge(i, n, v)),
        1 => (any::<prop::sample::Index>(), 1usize..160, any::<bool>())
            .prop_map(|(i, d, t)| Change::Deep(i, d, t)),
        1 => prop_oneof![
            leaf(),
            prop::sample::select(&["base.toml", "s.toml", "missing.toml", "", ".", "/"][..])
                .prop_map(|s| Value::String(s.to_owned())),
        ]
        .prop_map(Change::Extends),
    ]
}

/// Text damage after the changes: cut at a byte or a snippet put in.
#[derive(Debug, Clone)]
enum Tear {
    None,
    Cut(prop::sample::Index),
    Insert(prop::sample::Index, &'static str),
}

fn tear() -> impl Strategy<Value = Tear> {
    prop_oneof![
        6 => Just(Tear::None),
        1 => any::<prop::sample::Index>().prop_map(Tear::Cut),
        2 => (
            any::<prop::sample::Index>(),
            prop::sample::select(&[
                "=", "[", "]]", "\"", "'''", "{", "\n[[arms]]\n", "\n[arm]\n", " = nan",
                " = -inf", "1e999", "0x", "\u{0}", "é", "\nquestion = 1\n", ".", ",",
                "\n[quick]\nx.y.z.w = 1\n",
            ][..]),
        )
            .prop_map(|(i, s)| Tear::Insert(i, s)),
    ]
}

/// The file of `base` with `changes` and `tear` applied.
fn write_changed(base: &str, changes: &[Change], tear: &Tear) -> String {
    let mut doc = parse(base);
    for c in changes {
        let mut all = Vec::new();
        paths(&doc, &mut Vec::new(), &mut all);
        let pick = |i: &prop::sample::Index| all.get(i.index(all.len().max(1))).cloned();
        match c {
            Change::Set(i, v) => {
                if let Some(p) = pick(i) {
                    set(&mut doc, &p, v.clone());
                }
            }
            Change::Unknown(i, k, v) => {
                let mut p = pick(i).unwrap_or_default();
                p.push(k.clone());
                set(&mut doc, &p, v.clone());
            }
            Change::Huge(i, n, v) => {
                if let Some(p) = pick(i) {
                    set(&mut doc, &p, Value::Array(vec![v.clone(); *n]));
                }
            }
            Change::Deep(i, d, tables) => {
                if let Some(p) = pick(i) {
                    set(&mut doc, &p, deep(*d, *tables, Value::Integer(1)));
                }
            }
            Change::Extends(v) => set(&mut doc, &["extends"], v.clone()),
        }
    }
    let mut text = toml::to_string(&doc).unwrap_or_else(|e| format!("# {e}\n{base}"));
    let at = |i: &prop::sample::Index| {
        let mut at = i.index(text.len() + 1);
        while !text.is_char_boundary(at) {
            at -= 1;
        }
        at
    };
    match tear {
        Tear::None => {}
        Tear::Cut(i) => text.truncate(at(i)),
        Tear::Insert(i, s) => text.insert_str(at(i), s),
    }
    text
}

/// A fresh folder of the test's own.
fn folder(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("helmsman-props-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp folder");
    dir
}

/// Every file of a folder (and the names in the current one), with its bytes.
fn snapshot(dir: &Path) -> (BTreeMap<PathBuf, Vec<u8>>, Vec<PathBuf>) {
    let files = std::fs::read_dir(dir)
        .expect("read temp folder")
        .map(|e| {
            let p = e.expect("entry").path();
            let bytes = std::fs::read(&p).unwrap_or_default();
            (p, bytes)
        })
        .collect();
    let mut here: Vec<PathBuf> = std::fs::read_dir(".")
        .expect("read the current folder")
        .filter_map(|e| Some(e.ok()?.path()))
        .collect();
    here.sort();
    (files, here)
}

/// Loads `text` as `s.toml` (beside `base.toml`, the base file) with `load`, and checks
/// that loading changed no file and that a refusal says something; returns the result,
/// a refusal as its chain of causes.
fn load_checked<T>(
    dir: &Path,
    text: &str,
    base: &str,
    load: impl Fn(&Path) -> crate::error::Result<T>,
) -> Result<T, Box<(Error, String)>> {
    std::fs::write(dir.join("s.toml"), text).expect("write s.toml");
    std::fs::write(dir.join("base.toml"), base).expect("write base.toml");
    let before = snapshot(dir);
    let r = load(&dir.join("s.toml"));
    assert_eq!(snapshot(dir), before, "loading changed a file");
    r.map_err(|e| {
        let chain = crate::chain::describe(&e);
        assert!(!e.to_string().trim().is_empty(), "empty error: {e:?}");
        assert!(!chain.trim().is_empty(), "empty error chain: {e:?}");
        Box::new((e, chain))
    })
}

/// The key an out-of-range refusal names, through the file's context.
fn refused_field(e: &Error) -> Option<&str> {
    match e {
        Error::InvalidConfig { source, .. } => refused_field(source),
        Error::OutOfRange { field, .. } => Some(field),
        _ => None,
    }
}

fn non_finite() -> impl Strategy<Value = f64> + Clone {
    prop_oneof![Just(f64::NAN), Just(f64::INFINITY), Just(f64::NEG_INFINITY)]
}

/// A value outside `bound`.
fn outside(bound: Bound) -> BoxedStrategy<Value> {
    match bound {
        Bound::Int(lo, hi) => {
            let below = (0..lo).prop_map(Value::Integer);
            match hi {
                Some(hi) => {
                    prop_oneof![below, (hi + 1..=i64::MAX).prop_map(Value::Integer)].boxed()
                }
                None => below.boxed(),
            }
        }
        Bound::Finite => non_finite().prop_map(Value::Float).boxed(),
        Bound::Float { lo, open, hi } => {
            let below = if open {
                prop_oneof![-1e300..lo, Just(lo)].boxed()
            } else {
                (-1e300..lo).boxed()
            };
            let above = match hi {
                Some(hi) => (hi..1e300).prop_filter("above", move |v| *v > hi).boxed(),
                None => non_finite().boxed(),
            };
            prop_oneof![non_finite(), below, above]
                .prop_map(Value::Float)
                .boxed()
        }
    }
}

/// A value no numeric key takes.
fn wrong_type() -> impl Strategy<Value = Value> {
    prop_oneof![
        Just(Value::String("3".into())),
        Just(Value::Boolean(true)),
        Just(Value::Array(vec![Value::Integer(1)])),
        Just(Value::Table(Table::new())),
    ]
}

/// A key of `keys` and a value out of its range.
fn out_of_range(keys: &'static [Key]) -> impl Strategy<Value = (&'static Key, Value)> {
    prop::sample::select(keys.iter().collect::<Vec<_>>()).prop_flat_map(|k| (Just(k), outside(k.2)))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn a_changed_study_loads_or_is_refused_clearly_and_no_file_changes(
        changes in prop::collection::vec(change(), 1..4),
        tear in tear(),
        extends in any::<bool>(),
    ) {
        let dir = folder("study-any");
        let text = write_changed(STUDY, &changes, &tear);
        // Half the cases load the changed file as the base of another.
        let (file_text, base_text) = if extends {
            ("extends = \"base.toml\"\nquestion = \"Over?\"\n".to_owned(), text)
        } else {
            (text, STUDY.to_owned())
        };
        if let Ok(r) = load_checked(&dir, &file_text, &base_text, file::load) {
            // A study that loads is valid and its normalised text reads back as itself.
            prop_assert!(r.study.validate().is_ok());
            let back: file::Study = toml::from_str(&r.text).expect("resolved text parses");
            prop_assert_eq!(&back, &r.study);
        }
    }

    #[test]
    fn an_unknown_study_key_is_refused_by_name(
        at in prop::sample::select(STUDY_TABLES),
        key in "zz_[a-z_]{0,8}",
        v in value(),
    ) {
        let dir = folder("study-unknown");
        let mut doc = parse(STUDY);
        let mut path: Vec<&str> = at.to_vec();
        path.push(&key);
        set(&mut doc, &path, v);
        let text = toml::to_string(&doc).expect("writes");
        let (_, chain) = *load_checked(&dir, &text, STUDY, file::load).expect_err("refused");
        prop_assert!(chain.contains(&key), "{} not named in: {}", key, chain);
    }

    #[test]
    fn a_study_key_of_the_wrong_type_is_refused_by_name(
        key in prop::sample::select(STUDY_KEYS),
        v in wrong_type(),
    ) {
        let dir = folder("study-type");
        let mut doc = parse(STUDY);
        set(&mut doc, key.0, v);
        let text = toml::to_string(&doc).expect("writes");
        let (_, chain) = *load_checked(&dir, &text, STUDY, file::load).expect_err("refused");
        let leaf = key.0.last().expect("a key");
        prop_assert!(chain.contains(leaf), "{} not named in: {}", leaf, chain);
    }

    #[test]
    fn a_study_value_out_of_range_is_refused_naming_its_key(
        (key, v) in out_of_range(STUDY_KEYS),
    ) {
        let dir = folder("study-range");
        let mut doc = parse(STUDY);
        set(&mut doc, key.0, v.clone());
        let text = toml::to_string(&doc).expect("writes");
        let (e, chain) = *load_checked(&dir, &text, STUDY, file::load).expect_err("refused");
        prop_assert_eq!(refused_field(&e), Some(key.1), "{} = {}: {}", key.1, v, chain);
    }
}

#[test]
fn the_base_files_load() {
    let dir = folder("bases");
    load_checked(&dir, STUDY, STUDY, file::load).expect("the base study loads");
}

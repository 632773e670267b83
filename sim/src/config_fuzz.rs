//! Random edits of TOML config tables, for the property tests that feed every config reader
//! hostile values (`sim/tests/config_fuzz.rs`, `tests/config_property.rs`).
//!
//! Contract: [`leaves`] lists every leaf of a table as a key path (a non-empty table is walked,
//! an empty one is a leaf); [`mutate`] replaces 1 to `max_edits` random leaves of a table by
//! [`random_value`]s and returns what it set, as `path = value` lines. A random value has the
//! replaced value's own type three times in five (its extremes: 0, -1, 10^9, `i64::MAX`, NaN,
//! infinities, 1e308, ...), else any TOML type (strings, booleans, arrays, a table). All draws
//! come from the generator passed in, so a failing case repeats.

use rand::Rng;
use toml::Value;

/// Integers tried: small counts, a sign error, large and extreme values.
const INTS: [i64; 9] = [0, 1, 2, -1, 3, 7, 1_000_000_000, i64::MAX, i64::MIN];

/// Floats tried: non-finite values, signed zeros, extremes and ordinary values.
const FLOATS: [f64; 12] = [
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    0.0,
    -0.0,
    1e308,
    -1e308,
    1e-308,
    0.5,
    -0.5,
    1.5,
    100.0,
];

/// Every leaf of `t` under `prefix`, as key paths.
pub fn leaves(t: &toml::Table, prefix: &[String]) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    for (k, v) in t {
        let mut p = prefix.to_vec();
        p.push(k.clone());
        match v {
            Value::Table(inner) if !inner.is_empty() => out.extend(leaves(inner, &p)),
            _ => out.push(p),
        }
    }
    out
}

/// The value at `path` in `t`, if there is one.
pub fn get<'a>(t: &'a toml::Table, path: &[String]) -> Option<&'a Value> {
    let (first, rest) = path.split_first()?;
    rest.iter()
        .try_fold(t.get(first)?, |v, k| v.as_table()?.get(k))
}

/// Sets `path` in `t` to `value` (the tables on the path must exist).
pub fn set(t: &mut toml::Table, path: &[String], value: Value) {
    let Some((last, tables)) = path.split_last() else {
        return;
    };
    let mut cur = t;
    for k in tables {
        match cur.get_mut(k).and_then(Value::as_table_mut) {
            Some(next) => cur = next,
            None => return,
        }
    }
    cur.insert(last.clone(), value);
}

fn any_value(rng: &mut impl Rng) -> Value {
    match rng.random_range(0..8) {
        0 => Value::Integer(INTS[rng.random_range(0..INTS.len())]),
        1 => Value::Float(FLOATS[rng.random_range(0..FLOATS.len())]),
        2 => Value::String(["", "x", "nan", "../../etc"][rng.random_range(0..4)].into()),
        3 => Value::Boolean(rng.random()),
        4 => Value::Array(Vec::new()),
        5 => Value::Array(vec![Value::Integer(INTS[rng.random_range(0..INTS.len())])]),
        6 => Value::Array(vec![Value::Float(1e9), Value::Float(f64::NAN)]),
        _ => {
            let mut t = toml::Table::new();
            t.insert("a".into(), Value::Integer(1));
            Value::Table(t)
        }
    }
}

/// A random value to put where `like` was; see the module docs.
pub fn random_value(rng: &mut impl Rng, like: &Value) -> Value {
    if rng.random_range(0..5) >= 3 {
        return any_value(rng);
    }
    match like {
        Value::Integer(_) => Value::Integer(INTS[rng.random_range(0..INTS.len())]),
        Value::Float(_) => Value::Float(FLOATS[rng.random_range(0..FLOATS.len())]),
        Value::Boolean(_) => Value::Boolean(rng.random()),
        Value::Array(a) if !a.is_empty() => {
            let n = rng.random_range(0..4);
            Value::Array((0..n).map(|_| random_value(rng, &a[0])).collect())
        }
        _ => any_value(rng),
    }
}

/// Replaces 1 to `max_edits` random leaves of `t` among `paths`; returns `path = value` lines.
pub fn mutate(
    rng: &mut impl Rng,
    t: &mut toml::Table,
    paths: &[Vec<String>],
    max_edits: usize,
) -> Vec<String> {
    let mut done = Vec::new();
    if paths.is_empty() {
        return done;
    }
    for _ in 0..rng.random_range(1..=max_edits.max(1)) {
        let p = &paths[rng.random_range(0..paths.len())];
        let like = get(t, p).cloned().unwrap_or(Value::Boolean(false));
        let v = random_value(rng, &like);
        done.push(format!("{} = {v}", p.join(".")));
        set(t, p, v);
    }
    done
}

//! Hostile values: NaN, ±inf, ±1e300, subnormals, signed zeros, huge integers, wrong types,
//! mismatched lengths, mixed with plausible values so that cases also get past validation.

use rand::Rng;
use rand::rngs::StdRng;

/// A float that breaks things: non-finite, extreme, subnormal, or signed zero.
pub fn nasty_f64(rng: &mut StdRng) -> f64 {
    let sign = if rng.random::<bool>() { 1.0 } else { -1.0 };
    match rng.random_range(0..12) {
        0 => f64::NAN,
        1 => f64::INFINITY * sign,
        2 => 1e300 * sign,
        3 => f64::MAX * sign,
        4 => 5e-324 * sign,
        5 => rng.random_range(1e-320..1e-308) * sign,
        6 => 0.0 * sign,
        7 => f64::MIN_POSITIVE * sign,
        8 => 1e-300 * sign,
        9 => 9_007_199_254_740_993.0 * sign,
        10 => f64::EPSILON * sign,
        _ => 1e20 * sign,
    }
}

/// A plausible float: log-uniform magnitude 1e-6 … 1e6, either sign (or in `lo..hi` half the time).
pub fn plausible_f64(rng: &mut StdRng, lo: f64, hi: f64) -> f64 {
    if rng.random::<bool>() && lo < hi {
        rng.random_range(lo..hi)
    } else {
        let m = 10f64.powf(rng.random_range(-6.0..6.0));
        if rng.random::<bool>() { m } else { -m }
    }
}

/// Usually plausible in `lo..hi`, sometimes nasty (probability `p_nasty`).
pub fn f64_in(rng: &mut StdRng, lo: f64, hi: f64, p_nasty: f64) -> f64 {
    if rng.random_bool(p_nasty) { nasty_f64(rng) } else { plausible_f64(rng, lo, hi) }
}

/// A count: usually `typical`, sometimes 0, 1, huge or random.
pub fn count(rng: &mut StdRng, typical: usize) -> usize {
    match rng.random_range(0..10) {
        0 => 0,
        1 => 1,
        2 => usize::MAX,
        3 => 1 << rng.random_range(20..64),
        4 => rng.random_range(0..4 * typical.max(1) + 2),
        _ => typical,
    }
}

/// A length for an input slice: the expected one, mostly.
pub fn len(rng: &mut StdRng, expected: usize) -> usize {
    if rng.random_bool(0.85) { expected } else { rng.random_range(0..=expected + 3) }
}

/// A vector of `n` floats, each nasty with probability `p_nasty`, else in `lo..hi`.
pub fn floats(rng: &mut StdRng, n: usize, lo: f64, hi: f64, p_nasty: f64) -> Vec<f64> {
    (0..n).map(|_| f64_in(rng, lo, hi, p_nasty)).collect()
}

/// An integer that breaks things.
fn nasty_i64(rng: &mut StdRng) -> i64 {
    match rng.random_range(0..8) {
        0 => 0,
        1 => -1,
        2 => i64::MAX,
        3 => i64::MIN,
        4 => 1 << 53,
        5 => 1 << 31,
        6 => rng.random_range(-10..10),
        _ => rng.random_range(0..1 << 40),
    }
}

/// A leaf of another type, or of the same type with a hostile value.
fn nasty_leaf(rng: &mut StdRng, like: &toml::Value) -> toml::Value {
    use toml::Value;
    if rng.random_bool(0.15) {
        return match rng.random_range(0..5) {
            0 => Value::String("nonsense".into()),
            1 => Value::Boolean(true),
            2 => Value::Array(vec![]),
            3 => Value::Table(toml::Table::new()),
            _ => Value::Integer(nasty_i64(rng)),
        };
    }
    match like {
        Value::Float(_) => Value::Float(nasty_f64(rng)),
        Value::Integer(_) => Value::Integer(nasty_i64(rng)),
        Value::String(s) => Value::String(match rng.random_range(0..3) {
            0 => String::new(),
            1 => format!("{s}x"),
            _ => s.chars().rev().collect(),
        }),
        Value::Boolean(b) => Value::Boolean(!b),
        other => other.clone(),
    }
}

/// Mutates a TOML value tree in place: each leaf with probability `p`, arrays resized.
pub fn mutate(rng: &mut StdRng, v: &mut toml::Value, p: f64) {
    use toml::Value;
    match v {
        Value::Table(t) => {
            let keys: Vec<String> = t.keys().cloned().collect();
            for k in keys {
                if rng.random_bool(p / 4.0) {
                    t.remove(&k);
                } else if let Some(child) = t.get_mut(&k) {
                    mutate(rng, child, p);
                }
            }
            if rng.random_bool(p / 4.0) {
                t.insert("unexpected".into(), Value::Float(nasty_f64(rng)));
            }
        }
        Value::Array(a) => {
            if rng.random_bool(p) && !a.is_empty() {
                match rng.random_range(0..3) {
                    0 => {
                        a.pop();
                    }
                    1 => {
                        let last = a[a.len() - 1].clone();
                        a.push(last);
                    }
                    _ => a.clear(),
                }
            }
            for x in a.iter_mut() {
                mutate(rng, x, p);
            }
        }
        leaf => {
            if rng.random_bool(p) {
                *leaf = nasty_leaf(rng, leaf);
            }
        }
    }
}

/// Mutates text: replaces a random `= value`, deletes, duplicates or truncates a line, or
/// inserts random bytes (kept valid UTF-8).
pub fn mutate_text(rng: &mut StdRng, text: &str, tokens: &[&str]) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_owned).collect();
    for _ in 0..rng.random_range(1..4) {
        if lines.is_empty() {
            break;
        }
        let i = rng.random_range(0..lines.len());
        match rng.random_range(0..6) {
            0 | 1 => {
                if let Some(eq) = lines[i].find('=') {
                    let token = tokens[rng.random_range(0..tokens.len())];
                    lines[i] = format!("{} {}", &lines[i][..=eq], token);
                }
            }
            2 => {
                lines.remove(i);
            }
            3 => {
                let l = lines[i].clone();
                lines.insert(i, l);
            }
            4 => {
                let cut = rng.random_range(0..=lines[i].len());
                let cut = (0..=cut).rev().find(|&c| lines[i].is_char_boundary(c)).unwrap_or(0);
                lines[i].truncate(cut);
            }
            _ => {
                let junk: String =
                    (0..rng.random_range(1..8)).map(|_| char::from(rng.random_range(0x20u8..0x7f))).collect();
                let at = rng.random_range(0..=lines[i].len());
                let at = (0..=at).rev().find(|&c| lines[i].is_char_boundary(c)).unwrap_or(0);
                lines[i].insert_str(at, &junk);
            }
        }
    }
    let mut out = lines.join("\n");
    if rng.random_bool(0.05) {
        let cut = rng.random_range(0..=out.len());
        let cut = (0..=cut).rev().find(|&c| out.is_char_boundary(c)).unwrap_or(0);
        out.truncate(cut);
    }
    out
}

/// Value tokens for text mutation: hostile numbers and types in TOML and XML syntax.
pub const TOKENS: &[&str] = &[
    "nan",
    "inf",
    "-inf",
    "+inf",
    "1e300",
    "-1e300",
    "1e309",
    "5e-324",
    "-5e-324",
    "0",
    "-0.0",
    "-1",
    "18446744073709551616",
    "9223372036854775807",
    "-9223372036854775808",
    "1e19",
    "\"text\"",
    "[]",
    "[1.0, 2.0]",
    "[nan, inf, 1e300]",
    "{}",
    "true",
    "0.1",
    "1e-3",
    "2",
    "6",
    "1000000000",
];

/// [`floats`] of a length that is usually `expected` (see [`len`]).
pub fn floats_around(rng: &mut StdRng, expected: usize, lo: f64, hi: f64, p_nasty: f64) -> Vec<f64> {
    let n = len(rng, expected);
    floats(rng, n, lo, hi, p_nasty)
}

//! Overrides: a value set with `--set KEY=VALUE` must be validated exactly as the same value
//! written at KEY in the file. Each case takes a shipped scenario, a key (one of its leaves,
//! a table, an array entry, or a key it does not have) and a hostile value, and reads the
//! scenario twice: with the override, and with the value written into the document. A
//! violation: one is accepted and the other refused, the two accepted scenarios differ, or
//! the two refusals name different keys or reasons. (Overrides once went through a JSON
//! tree: NaN became `null`, `[1, 2]` a table.)

use bench_sims::ScenarioError;
use bench_sims::document::{Format, parse, table};
use bench_sims::keypath::{self, Override};
use rand::Rng;
use rand::rngs::StdRng;

use crate::Outcome;
use crate::hostile::TOKENS;

const SHIPPED: &[&str] = &[
    include_str!("../../../../scenarios/paper/section_6_2.toml"),
    include_str!("../../../../scenarios/paper/faults.toml"),
    include_str!("../../../../scenarios/paper/two_dof.toml"),
];

/// More values: types a key does not take, nested arrays, inline tables of a variant.
const MORE: &[&str] = &[
    "[1, 2]",
    "[[1.0, 2.0], [3.0]]",
    "{ kind = \"soe\", tolerance = nan, window = 64, horizon = 1 }",
    "{ kind = \"power\", p = 5 }",
    "[0, 5]",
    "\"paper\"",
    "\"standard\"",
    "\"bogus\"",
    "-0.0",
    "0.5",
    "1e-300",
];

#[derive(Debug)]
pub struct Input {
    base: usize,
    key: String,
    value: String,
}

/// Every key path of `v` below `path`: tables, leaves and array entries.
fn paths(v: &toml::Value, path: &str, out: &mut Vec<String>) {
    match v {
        toml::Value::Table(t) => {
            for (k, x) in t {
                let p = if path.is_empty() { k.clone() } else { format!("{path}.{k}") };
                out.push(p.clone());
                paths(x, &p, out);
            }
        }
        toml::Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                let p = format!("{path}[{i}]");
                out.push(p.clone());
                paths(x, &p, out);
            }
        }
        _ => {}
    }
}

pub fn generate(rng: &mut StdRng) -> Input {
    let base = rng.random_range(0..SHIPPED.len());
    let tree: toml::Value = toml::from_str(SHIPPED[base]).unwrap_or(toml::Value::Table(toml::Table::new()));
    let mut all = Vec::new();
    paths(&tree, "", &mut all);
    let key = match rng.random_range(0..10) {
        0 => "controller.not_a_key".to_owned(),
        1 => "faults[9].joint".to_owned(),
        _ if all.is_empty() => "controller.alpha".to_owned(),
        _ => all[rng.random_range(0..all.len())].clone(),
    };
    let value = if rng.random_bool(0.6) {
        TOKENS[rng.random_range(0..TOKENS.len())]
    } else {
        MORE[rng.random_range(0..MORE.len())]
    };
    Input { base, key, value: value.to_owned() }
}

/// A refusal's key path and reason, without what only one route can say (the override that
/// set the value, the line and column).
fn refusal(e: &ScenarioError) -> (String, String) {
    match e {
        ScenarioError::File { path, message, .. } => {
            let reason = message.split(" (set by the override").next().unwrap_or(message);
            (path.clone(), reason.to_owned())
        }
        ScenarioError::At { path, source } => {
            let reason = source.to_string();
            (path.clone(), reason.split(" (set by the override").next().unwrap_or(&reason).to_owned())
        }
        other => (String::new(), other.to_string()),
    }
}

pub fn execute(input: &Input) -> Outcome {
    let text = SHIPPED[input.base];
    let o = match Override::parse(&format!("{}={}", input.key, input.value)) {
        Ok(o) => o,
        Err(e) => return crate::rejected("bench-sims", &e),
    };
    // Written into the document: set on its tree and written back as TOML text.
    let mut tree = match table(text, Format::Toml, "f.toml") {
        Ok(t) => t,
        Err(e) => return Outcome::Violation(format!("a shipped file does not parse: {e}")),
    };
    let written = keypath::set(&mut tree, &o.path, o.value.clone())
        .map_err(|e| e.to_string())
        .and_then(|()| toml::to_string(&tree).map_err(|e| e.to_string()));
    let by_override = parse(text, Format::Toml, "f.toml", std::slice::from_ref(&o));
    let written = match written {
        Ok(w) => w,
        // The key cannot be written (an index beyond an array): the override must fail too.
        Err(why) => {
            return match by_override {
                Ok(_) => Outcome::Violation(format!("`{o}` accepted, but the key cannot be written: {why}")),
                Err(e) => crate::rejected("bench-sims", &e),
            };
        }
    };
    let in_file = parse(&written, Format::Toml, "f.toml", &[]);
    match (by_override, in_file) {
        (Ok(a), Ok(b)) => {
            let (a, b) = (a.scenario, b.scenario);
            // Debug forms, not `==`: NaN is a value here, equal to itself.
            if a.run_id() == b.run_id() && format!("{a:?}") == format!("{b:?}") {
                Outcome::Accepted
            } else {
                Outcome::Violation(format!("`{o}` and the same value in the file read as different scenarios"))
            }
        }
        (Err(a), Err(b)) => {
            let (a, b) = (refusal(&a), refusal(&b));
            if a == b {
                Outcome::Rejected("bench-sims::Refused".into())
            } else {
                Outcome::Violation(format!("`{o}` refused as {a:?}, the same value in the file as {b:?}"))
            }
        }
        (Ok(_), Err(e)) => Outcome::Violation(format!("`{o}` accepted, the same value in the file refused: {e}")),
        (Err(e), Ok(_)) => Outcome::Violation(format!("`{o}` refused ({e}), the same value in the file accepted")),
    }
}

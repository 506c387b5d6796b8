//! Each experiment's setup table: the settings its runs differ in, read from the scenarios
//! that ran (every key of the scenario document whose value differs between the experiment's
//! runs that have it), one column per section of the document (`controller`,
//! `initial_state`, `simulation`, …).

use std::collections::BTreeMap;
use std::fmt::Write;

use ftc_scenario::keypath::inline;
use ftc_studies::reproduce::ExperimentRecord;

use super::markdown::cell;
use crate::table::{header, row};

/// Experiments with more runs than this (stability maps) are described by their axes.
const MAX_RUNS: usize = 60;

/// Keys that describe a run rather than set it.
const DESCRIPTIVE: [&str; 2] = ["name", "description"];

/// The leaves of a document: key path → value as TOML writes it inline.
fn leaves(prefix: &str, table: &toml::Table, out: &mut BTreeMap<String, String>) {
    for (k, v) in table {
        let path = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
        match v {
            toml::Value::Table(t) => leaves(&path, t, out),
            toml::Value::Array(items) if items.iter().any(toml::Value::is_table) => {
                for (i, item) in items.iter().enumerate() {
                    match item {
                        toml::Value::Table(t) => leaves(&format!("{path}[{i}]"), t, out),
                        other => {
                            out.insert(format!("{path}[{i}]"), inline(other));
                        }
                    }
                }
            }
            other => {
                out.insert(path, inline(other));
            }
        }
    }
}

/// The section of a key path (`controller` of `controller.k1`, `faults` of `faults[1].joint`).
fn section(path: &str) -> &str {
    let end = path.find(['.', '[']).unwrap_or(path.len());
    &path[..end]
}

/// Appends the setup table of `rec`: one row per run with the settings that differ between
/// its runs, grouped by section.
pub(crate) fn setup_table(out: &mut String, rec: &ExperimentRecord) {
    if rec.runs.len() < 2 || rec.runs.len() > MAX_RUNS {
        return;
    }
    let docs: Vec<BTreeMap<String, String>> = rec
        .runs
        .iter()
        .map(|r| {
            let mut m = BTreeMap::new();
            if let Ok(tree) = ftc_scenario::document::to_tree(r.scenario()) {
                leaves("", &tree, &mut m);
            }
            m
        })
        .collect();
    let mut keys: Vec<&String> = docs.iter().flat_map(|d| d.keys()).collect();
    keys.sort();
    keys.dedup();
    let differ: Vec<&String> = keys
        .into_iter()
        .filter(|k| !DESCRIPTIVE.contains(&k.as_str()))
        .filter(|k| {
            // A key that differs between the runs that have it, or that only some runs have
            // (but in `controller`, where a key only some laws have, with one value, is said
            // by the key that names the law).
            let mut values = docs.iter().filter_map(|d| d.get(*k));
            let first = values.next();
            let partial = section(k) != "controller" && docs.iter().any(|d| !d.contains_key(*k));
            partial || values.any(|v| Some(v) != first)
        })
        .collect();
    if differ.is_empty() {
        return;
    }
    let mut sections: Vec<&str> = differ.iter().map(|k| section(k)).collect();
    sections.dedup();
    let _ = writeln!(
        out,
        "Setup: the settings the runs of `{}` differ in (from the scenarios that ran; a key a run does not have \
         is left out of its cell).\n",
        rec.experiment.id()
    );
    header(out, &format!("run | {}", sections.join(" | ")));
    for (r, doc) in rec.runs.iter().zip(&docs) {
        let mut cells: Vec<String> = vec![cell(&r.label)];
        for s in &sections {
            let parts: Vec<String> = differ
                .iter()
                .filter(|k| section(k) == *s)
                .filter_map(|k| {
                    let v = doc.get(*k)?;
                    let key = k.strip_prefix(s).unwrap_or(k).trim_start_matches('.');
                    Some(if key.is_empty() { cell(v) } else { format!("{key} = {}", cell(v)) })
                })
                .collect();
            cells.push(if parts.is_empty() { "—".into() } else { parts.join(", ") });
        }
        let refs: Vec<&dyn std::fmt::Display> = cells.iter().map(|c| c as &dyn std::fmt::Display).collect();
        row(out, &refs);
    }
    out.push('\n');
}

#[cfg(test)]
mod tests {
    use super::{leaves, section};

    #[test]
    fn leaves_flatten_tables_and_arrays_of_tables() {
        let doc: toml::Table =
            toml::from_str("a = 1.5\n[b]\nc = [1, 2]\n[[f]]\nj = 1\n[[f]]\nj = 2\np = { kind = \"x\" }\n").unwrap();
        let mut m = std::collections::BTreeMap::new();
        leaves("", &doc, &mut m);
        assert_eq!(m["a"], "1.5");
        assert_eq!(m["b.c"], "[1, 2]");
        assert_eq!(m["f[0].j"], "1");
        assert_eq!(m["f[1].p.kind"], "\"x\"");
        assert_eq!(section("f[1].p.kind"), "f");
        assert_eq!(section("controller.k1"), "controller");
    }
}

//! Sizes: campaign files whose grids, ranges, Monte Carlo counts and draw arrays are hostile
//! (0, 1, the limits and one beyond, 2³², 10¹², i64::MAX), on scenarios whose `ts` and
//! `horizon` make 0 to 10³⁰⁰ samples. Read, counted and probed (the first, middle and last run
//! built, never run): a case must answer at once and never allocate for what it counts (a
//! range of 10¹² values aborted `ftc sweep --count`). A violation: a campaign accepted with
//! more than `MAX_RUNS` runs, a run built with more than `LONG_RUN_SAMPLES` samples without
//! `simulation.long_run`, or with fewer than two (`ts` > `horizon`: `ts = 1e308` was accepted).

use std::fmt::Write as _;
use std::path::PathBuf;

use bench_sims::campaign::{Campaign, MAX_RUNS};
use bench_sims::scenario::LONG_RUN_SAMPLES;
use rand::Rng;
use rand::rngs::StdRng;

use crate::hostile::f64_in;
use crate::{Outcome, rejected};

const BASES: &[&str] = &[
    include_str!("../../../../scenarios/paper/two_dof.toml"),
    include_str!("../../../../scenarios/paper/section_6_2.toml"),
];

/// Keys an axis or a draw may set (numbers in the shipped files, and one that is not).
const KEYS: &[&str] = &["controller.k1", "controller.alpha", "model.plant.inertia_scale", "initial_state.q[0]", "nope"];

#[derive(Debug)]
pub struct Input {
    text: String,
}

/// A count as TOML: usually near a limit, sometimes beyond what an integer holds.
fn count(rng: &mut StdRng, limit: u64) -> String {
    match rng.random_range(0..12) {
        0 => "0".into(),
        1 => "1".into(),
        2 => limit.to_string(),
        3 => (limit + 1).to_string(),
        4 => (1u64 << 32).to_string(),
        5 => "1000000000000".into(),
        6 => i64::MAX.to_string(),
        7 => "18446744073709551615".into(),
        8 => "-1".into(),
        9 => "1e12".into(),
        _ => rng.random_range(1..64u64).to_string(),
    }
}

pub fn generate(rng: &mut StdRng) -> Input {
    let mut text = BASES[rng.random_range(0..BASES.len())].to_owned();
    if rng.random_bool(0.4) {
        let ts = format!("{:?}", f64_in(rng, 1e-9, 1e-2, 0.3));
        let horizon = format!("{:?}", f64_in(rng, 1e-3, 1e7, 0.3));
        let long = rng.random_bool(0.2);
        text =
            set_in_table(&text, "simulation", &[("ts", &ts), ("horizon", &horizon)], long.then_some("long_run = true"));
    }
    text.push_str("\n[sweep]\n");
    for _ in 0..rng.random_range(0..4) {
        let key = KEYS[rng.random_range(0..KEYS.len())];
        let _ = writeln!(text, "\n[[sweep.vary]]\nkey = \"{key}\"");
        if rng.random_bool(0.5) {
            let (a, b) = (f64_in(rng, 0.05, 2.0, 0.1), f64_in(rng, 0.05, 2.0, 0.1));
            let log = rng.random_bool(0.2);
            let _ = writeln!(
                text,
                "range = {{ start = {a:?}, stop = {b:?}, count = {}, log = {log} }}",
                count(rng, bench_sims::campaign::MAX_AXIS_VALUES)
            );
        } else {
            let n = match rng.random_range(0..50) {
                0..5 => 0,
                5 => 10_000,
                _ => rng.random_range(1..6),
            };
            let values: Vec<String> = (0..n).map(|_| format!("{:?}", f64_in(rng, 0.05, 2.0, 0.05))).collect();
            let _ = writeln!(text, "values = [{}]", values.join(", "));
        }
    }
    if rng.random_bool(0.6) {
        let _ = writeln!(
            text,
            "\n[sweep.monte_carlo]\nruns = {}\nseed = {}",
            count(rng, MAX_RUNS),
            rng.random_range(0..1000u64)
        );
        for _ in 0..rng.random_range(0..3) {
            let key = KEYS[rng.random_range(0..KEYS.len())];
            let _ = writeln!(
                text,
                "\n[[sweep.monte_carlo.draws]]\nkeys = [\"{key}\"]\ndistribution = {{ kind = \"uniform\", low = {:?}, high = {:?} }}",
                f64_in(rng, 0.5, 1.0, 0.1),
                f64_in(rng, 1.0, 1.5, 0.1)
            );
            if rng.random_bool(0.5) {
                let _ = writeln!(text, "array = {}", count(rng, bench_sims::campaign::MAX_DRAW_ARRAY as u64));
            }
        }
    }
    Input { text }
}

/// `text` with the values of `keys` in table `[table]` replaced, and `extra` added under its
/// header.
fn set_in_table(text: &str, table: &str, keys: &[(&str, &str)], extra: Option<&str>) -> String {
    let mut inside = false;
    let mut out = String::with_capacity(text.len());
    for line in text.lines() {
        let t = line.trim();
        if t.starts_with('[') {
            inside = t.split('#').next().is_some_and(|h| h.trim() == format!("[{table}]"));
            out.push_str(line);
            out.push('\n');
            if inside && let Some(e) = extra {
                out.push_str(e);
                out.push('\n');
            }
            continue;
        }
        let key = t.split('=').next().unwrap_or("").trim();
        match keys.iter().find(|(k, _)| inside && *k == key) {
            Some((k, v)) => {
                let _ = writeln!(out, "{k} = {v}");
            }
            None => {
                out.push_str(line);
                out.push('\n');
            }
        }
    }
    out
}

/// This worker's scratch file.
fn scratch() -> PathBuf {
    std::env::temp_dir().join(format!("stress-sizes-{}.toml", std::process::id()))
}

pub fn execute(input: &Input) -> Outcome {
    let path = scratch();
    if let Err(e) = std::fs::write(&path, &input.text) {
        return Outcome::Violation(format!("scratch file: {e}"));
    }
    let campaign = Campaign::read(&path, &[], &[], None);
    let _ = std::fs::remove_file(&path);
    let campaign = match campaign {
        Ok(c) => c,
        Err(e) => return rejected("bench-sims", &e),
    };
    let runs = campaign.runs();
    if runs == 0 || runs > MAX_RUNS {
        return Outcome::Violation(format!("a campaign of {runs} runs accepted (limit {MAX_RUNS})"));
    }
    for i in [0, runs / 2, runs - 1] {
        let run = match campaign.run(i) {
            Ok(r) => r,
            Err(e) => return rejected("bench-sims", &e),
        };
        match run.scenario.build() {
            Ok(b) if b.samples() > LONG_RUN_SAMPLES && !run.scenario.simulation.long_run => {
                return Outcome::Violation(format!(
                    "run {i} built with {} samples without simulation.long_run",
                    b.samples()
                ));
            }
            Ok(b) if b.samples() < 2 => {
                return Outcome::Violation(format!("run {i} built with {} sample: ts > horizon", b.samples()));
            }
            Ok(_) => {}
            Err(e) => return rejected("bench-sims", &e),
        }
    }
    Outcome::Accepted
}

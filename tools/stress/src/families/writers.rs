//! Two writers: two campaign runs started together on one output directory (two
//! `ftc sweep --out D`), over a directory a crashed writer left behind (a torn last line, a
//! stale temporary file), sometimes holding another campaign. One writer runs, the other is
//! refused (`RunnerError::Busy`) or finds the work done; the directory ends with every run
//! exactly once, a clean journal and no temporaries. (Both used to run everything.)

use std::path::PathBuf;
use std::sync::{Arc, Barrier};

use bench_sims::campaign::{Axis, Campaign, CampaignSpec};
use bench_sims::result::RunResult;
use bench_sims::runner::journal::{DirLock, RESULTS, read_lines};
use bench_sims::runner::{Runner, RunnerError, Shard, campaign};
use bench_sims::scenario::Scenario;
use bench_sims::smc_ftc::{ComputedTorqueConfig, ControllerSpec};
use rand::Rng;
use rand::rngs::StdRng;

use crate::Outcome;

#[derive(Debug)]
pub struct Input {
    /// Grid values of the campaign (its runs).
    runs: usize,
    /// A torn line left at the end of the journal by a crashed writer.
    torn_tail: bool,
    /// A stale temporary file (`results.jsonl.tmp<pid>`).
    stale: bool,
    /// The directory already holds a different campaign.
    other_campaign: bool,
    /// The second writer starts after the first has finished (not together).
    sequential: bool,
}

pub fn generate(rng: &mut StdRng) -> Input {
    Input {
        runs: rng.random_range(1..5),
        torn_tail: rng.random_bool(0.3),
        stale: rng.random_bool(0.3),
        other_campaign: rng.random_bool(0.15),
        sequential: rng.random_bool(0.2),
    }
}

/// A campaign of `runs` short computed-torque runs (gains 20, 21, … rad/s).
fn small(runs: usize, offset: f64) -> Result<Campaign, String> {
    let mut s = Scenario::paper(0.1, vec![0.0; 3], 0.005);
    s.controller = ControllerSpec::ComputedTorque(ComputedTorqueConfig::critically_damped(20.0));
    let values = (0..runs).map(|i| toml::Value::Float(400.0 + offset + i as f64)).collect();
    let spec = CampaignSpec { vary: vec![Axis::of_values("controller.kp", values)], ..CampaignSpec::default() };
    Campaign::new(s, spec).map_err(|e| e.to_string())
}

fn scratch() -> PathBuf {
    let d = std::env::temp_dir().join(format!("stress-writers-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn run_once(c: &Campaign, dir: &std::path::Path) -> Result<u64, RunnerError> {
    let runner = Runner::new(1)?;
    campaign::run(runner, c, Some(dir), Shard::WHOLE).map(|o| o.computed)
}

pub fn execute(input: &Input) -> Outcome {
    let dir = scratch();
    let c = match small(input.runs, 0.0) {
        Ok(c) => c,
        Err(e) => return Outcome::Violation(format!("the test campaign: {e}")),
    };
    if input.other_campaign {
        let other = match small(1, 1000.0) {
            Ok(o) => o,
            Err(e) => return Outcome::Violation(format!("the other campaign: {e}")),
        };
        if let Err(e) = run_once(&other, &dir) {
            return Outcome::Violation(format!("the other campaign: {e}"));
        }
        let refused = run_once(&c, &dir);
        let _ = std::fs::remove_dir_all(&dir);
        return match refused {
            Err(RunnerError::Mismatch(_)) => Outcome::Rejected("bench-sims::Mismatch".into()),
            other => Outcome::Violation(format!("a directory of another campaign written over: {other:?}")),
        };
    }
    let _ = std::fs::create_dir_all(&dir);
    // A lock is exclusive within a process too (one open file description each).
    match DirLock::acquire(&dir).map(|a| (DirLock::acquire(&dir), a)) {
        Ok((Err(RunnerError::Busy { .. }), _held)) => {}
        other => return Outcome::Violation(format!("a second lock of a held directory: {:?}", other.map(|(b, _)| b))),
    }
    let stale = dir.join(format!("{RESULTS}.tmp4242424"));
    if input.stale {
        let _ = std::fs::write(&stale, b"half a file");
    }
    if input.torn_tail {
        let _ = std::fs::write(dir.join(RESULTS), "{\"id\":\"q̇ ±".as_bytes());
    }
    let outcomes: Vec<Result<u64, RunnerError>> = if input.sequential {
        vec![run_once(&c, &dir), run_once(&c, &dir)]
    } else {
        let barrier = Arc::new(Barrier::new(2));
        let handles: Vec<_> = (0..2)
            .map(|_| {
                let (b, c, d) = (barrier.clone(), c.clone(), dir.clone());
                std::thread::spawn(move || {
                    b.wait();
                    run_once(&c, &d)
                })
            })
            .collect();
        let mut out = Vec::new();
        for h in handles {
            match h.join() {
                Ok(r) => out.push(r),
                Err(_) => return Outcome::Violation("a writer thread panicked".into()),
            }
        }
        out
    };
    let computed: u64 = outcomes.iter().filter_map(|r| r.as_ref().ok()).sum();
    let busy = outcomes.iter().filter(|r| matches!(r, Err(RunnerError::Busy { .. }))).count();
    let failed: Vec<String> = outcomes
        .iter()
        .filter_map(|r| r.as_ref().err())
        .filter(|e| !matches!(e, RunnerError::Busy { .. }))
        .map(ToString::to_string)
        .collect();
    let journal = read_lines::<RunResult>(&dir.join(RESULTS), false);
    let leftover = stale.exists();
    let _ = std::fs::remove_dir_all(&dir);
    if !failed.is_empty() {
        return Outcome::Violation(format!("a writer failed: {}", failed.join("; ")));
    }
    if busy == 2 {
        return Outcome::Violation("both writers refused".into());
    }
    if computed != input.runs as u64 {
        return Outcome::Violation(format!("{computed} runs computed for a campaign of {}", input.runs));
    }
    if leftover {
        return Outcome::Violation("a stale temporary file left in the directory".into());
    }
    match journal {
        Ok(l) if l.lines.len() == input.runs && l.torn_bytes == 0 => {
            let mut indices: Vec<u64> = l.lines.iter().filter_map(|r| r.point.as_ref().map(|p| p.index)).collect();
            indices.sort_unstable();
            indices.dedup();
            if indices.len() == input.runs {
                if busy == 1 { Outcome::Rejected("bench-sims::Busy".into()) } else { Outcome::Accepted }
            } else {
                Outcome::Violation(format!("the journal's runs: {indices:?} of {}", input.runs))
            }
        }
        Ok(l) => Outcome::Violation(format!("a journal of {} lines and {} torn bytes", l.lines.len(), l.torn_bytes)),
        Err(e) => Outcome::Violation(format!("the journal: {e}")),
    }
}

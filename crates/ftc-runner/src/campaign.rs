//! Running a campaign: one slice of it ([`Shard`]) on the executor, resumed from what an
//! output directory already holds, and slices merged back into the whole.
//!
//! An output directory holds `campaign.json` (the [`Manifest`]: the campaign, its id, the
//! slice), `results.jsonl` (one [`RunResult`] line per run, appended as runs finish and
//! rewritten in index order at the end) and a lock. A run whose [`RunId`](ftc_scenario::result::RunId) the directory
//! already holds is not computed again: a crashed campaign resumes where it stopped, and runs
//! of equal scenarios are computed once. The summary tables and figures are `ftc-report`'s.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use ftc_scenario::campaign::Campaign;
use ftc_scenario::result::RunResult;

use crate::error::{Result, RunnerError, io_error};
use crate::executor::{Job, Runner};
use crate::journal::{self, Appender, DirLock, MANIFEST, Manifest, RESULTS, read_lines, write_atomically};
use crate::shard::Shard;

/// Runs made into jobs at a time: a campaign of a million runs is never held as jobs.
const CHUNK: u64 = 4096;

/// What [`run`] did.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// The slice's results, in index order.
    pub results: Vec<RunResult>,
    /// Runs computed now.
    pub computed: u64,
    /// Runs taken from the directory, the cache or an equal run.
    pub reused: u64,
    /// Things worth telling the user (a torn last line dropped from the results file).
    pub warnings: Vec<String>,
}

/// An output directory opened for a campaign: locked, its manifest checked and written, its
/// results read (a torn last line cut off), its results file open for appending.
struct Opened {
    _lock: DirLock,
    held: Vec<RunResult>,
    journal: Appender,
    warnings: Vec<String>,
}

fn open(dir: &Path, manifest: &Manifest<Campaign>) -> Result<Opened> {
    let lock = DirLock::acquire(dir)?;
    if let Some(old) = journal::held_id(dir)?
        && old != manifest.id
    {
        return Err(RunnerError::Mismatch(format!(
            "{} holds campaign {old} (this one is {}): use another directory",
            dir.display(),
            manifest.id
        )));
    }
    journal::clean_temporaries(dir);
    let text = serde_json::to_string_pretty(manifest).map_err(|e| RunnerError::Mismatch(e.to_string()))?;
    write_atomically(&dir.join(MANIFEST), text.as_bytes())?;
    let path = dir.join(RESULTS);
    let lines = read_lines::<RunResult>(&path, false)?;
    let mut warnings = Vec::new();
    if lines.torn_bytes > 0 {
        warnings.push(format!(
            "{}: its last line was cut short ({} bytes, a crash?): dropped, the run is computed again",
            path.display(),
            lines.torn_bytes
        ));
    }
    let held =
        lines.lines.into_iter().filter(|r| r.point.as_ref().is_some_and(|p| p.campaign == manifest.id)).collect();
    Ok(Opened { _lock: lock, held, journal: Appender::open(&path, Some(lines.complete_len), false)?, warnings })
}

/// Runs the slice `shard` of `campaign` on `runner`; with `dir`, resumes from and writes to
/// that directory. The campaign's probes (a run for each value of each axis) are built before
/// any run, so that a bad value stops the campaign at once; their builds are the runs'.
///
/// # Errors
/// A directory that holds another campaign or that another process writes; a run that
/// cannot be built (located in the campaign file, naming the value that set it); I/O.
pub fn run(runner: Runner<'_>, campaign: &Campaign, dir: Option<&Path>, shard: Shard) -> Result<Outcome> {
    let id = campaign.id();
    let runs = campaign.runs();
    let manifest = Manifest { id: id.clone(), runs, shard, campaign: campaign.clone() };
    let (runner, lock, warnings) = match dir {
        Some(d) => {
            let Opened { _lock, held, journal, warnings } = open(d, &manifest)?;
            let runner = runner.with_journal(journal);
            runner.hold(held);
            (runner, Some(_lock), warnings)
        }
        None => (runner, None, Vec::new()),
    };
    // Build the probes first: a value the scenario rejects fails here, before any run.
    let probes: Vec<u64> = campaign.probes();
    let built = runner.install(|| {
        use rayon::prelude::*;
        probes
            .par_iter()
            .map(|&i| {
                let r =
                    campaign.run(i).map_err(|e| RunnerError::Run { label: format!("run {i}"), source: Box::new(e) })?;
                let b = r.scenario.build().map_err(|e| RunnerError::Run {
                    label: format!("run {i}"),
                    source: Box::new(campaign.source(&r).locate(e)),
                })?;
                Ok((i, b))
            })
            .collect::<Result<Vec<_>>>()
    })?;
    let mut prebuilt: BTreeMap<u64, ftc_scenario::BuiltRun> =
        built.into_iter().filter(|(i, _)| shard.contains(*i)).collect();
    let phase = campaign.spec.name.clone().unwrap_or_else(|| "campaign".into());
    let mut results = Vec::with_capacity(usize::try_from(shard.len(runs)).unwrap_or(0));
    let indices: Vec<u64> = shard.indices(runs).collect();
    for chunk in indices.chunks(usize::try_from(CHUNK).unwrap_or(4096)) {
        let mut points = Vec::with_capacity(chunk.len());
        let mut jobs = Vec::with_capacity(chunk.len());
        for &i in chunk {
            let r = campaign.run(i).map_err(|e| RunnerError::Run { label: format!("run {i}"), source: Box::new(e) })?;
            let mut job = Job::new(format!("run {i}"), r.scenario.clone()).with_source(Some(campaign.source(&r)));
            job.built = prebuilt.remove(&i);
            jobs.push(job);
            points.push(r);
        }
        let entries = runner.run(&phase, jobs)?;
        for (entry, p) in entries.into_iter().zip(points) {
            let mut r = entry.result.clone();
            r.point = Some(p.point);
            r.scenario = p.scenario;
            results.push(r);
        }
    }
    let stats = runner.stats();
    if let Some(d) = dir {
        write_results(d, &results)?;
    }
    drop(lock);
    Ok(Outcome {
        computed: stats.computed,
        reused: results.len() as u64 - stats.computed.min(results.len() as u64),
        results,
        warnings,
    })
}

/// Writes `results.jsonl` in index order.
fn write_results(dir: &Path, results: &[RunResult]) -> Result<()> {
    let mut text = Vec::new();
    for r in results {
        r.write_json_line(&mut text).map_err(io_error(dir))?;
    }
    write_atomically(&dir.join(RESULTS), &text)
}

/// Joins the slices in `dirs` (each written by [`run`] with a [`Shard`] of one campaign) into
/// `out`: the results one machine running the whole campaign would write.
///
/// # Errors
/// Slices of different campaigns, a run missing from every slice, I/O.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<(Manifest<Campaign>, Vec<RunResult>)> {
    let first = dirs.first().ok_or_else(|| RunnerError::Mismatch("ftc merge needs at least one directory".into()))?;
    let manifest: Manifest<Campaign> = journal::read_manifest(first)?;
    let mut by_index: BTreeMap<u64, RunResult> = BTreeMap::new();
    for dir in dirs {
        let m: Manifest<Campaign> = journal::read_manifest(dir)?;
        if m.id != manifest.id {
            return Err(RunnerError::Mismatch(format!(
                "{} holds campaign {}, {} holds {}",
                dir.display(),
                m.id,
                first.display(),
                manifest.id
            )));
        }
        for r in read_lines::<RunResult>(&dir.join(RESULTS), false)?.lines {
            if let Some(p) = &r.point
                && p.campaign == manifest.id
            {
                by_index.insert(p.index, r);
            }
        }
    }
    let missing: Vec<u64> = (0..manifest.runs).filter(|i| !by_index.contains_key(i)).take(10).collect();
    if !missing.is_empty() {
        return Err(RunnerError::Mismatch(format!(
            "the slices miss runs {missing:?}{} of {}: run their shards first",
            if missing.len() == 10 { " …" } else { "" },
            manifest.runs
        )));
    }
    let results: Vec<RunResult> = by_index.into_values().collect();
    let _lock = DirLock::acquire(out)?;
    let whole = Manifest { shard: Shard::WHOLE, ..manifest };
    let text = serde_json::to_string_pretty(&whole).map_err(|e| RunnerError::Mismatch(e.to_string()))?;
    write_atomically(&out.join(MANIFEST), text.as_bytes())?;
    write_results(out, &results)?;
    Ok((whole, results))
}

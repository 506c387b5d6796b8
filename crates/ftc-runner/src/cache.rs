//! Results kept across invocations: a run whose [`RunId`] the cache holds for the same build
//! of the program is read, not computed again. A run is a pure function of its scenario and
//! the code, so the key is (the build's identity, the run id): a new build starts an empty
//! cache of its own (the last few builds' caches are kept, older ones removed).
//!
//! Layout under the cache root: `<build>/results.jsonl` (one [`RunResult`] per line,
//! appended under a file lock, so several processes can share the cache),
//! `<build>/envelopes/<run id>.env` (the figures' data, [`Envelope::to_bytes`]) and
//! `<build>/derived.jsonl` (other computed values by key, such as linearisations).

use std::collections::HashMap;
use std::io::Read;
use std::path::{Path, PathBuf};

use ftc_engine::trace::Envelope;
use ftc_scenario::result::{RunId, RunResult};
use serde::{Deserialize, Serialize};

use crate::error::{Result, io_error};
use crate::journal::{Appender, read_lines, write_atomically};

/// Builds whose caches are kept besides the current one.
const KEEP_BUILDS: usize = 3;

/// A value computed from a run that is not a run result, stored by key.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct Derived {
    key: String,
    value: serde_json::Value,
}

/// The result cache of one build.
#[derive(Debug)]
pub struct Cache {
    dir: PathBuf,
    results: HashMap<RunId, RunResult>,
    derived: HashMap<String, serde_json::Value>,
    appender: Appender,
    derived_appender: Appender,
}

/// The identity of a build: a 64-bit hash of the bytes of the running executable, as 16
/// hex digits. Two builds of the same sources by the same toolchain agree; any change of the
/// code gives another identity.
///
/// # Errors
/// The executable cannot be read.
pub fn current_build() -> Result<String> {
    let exe = std::env::current_exe()
        .map_err(|source| crate::RunnerError::Io { path: "the running executable".into(), source })?;
    let mut bytes = Vec::new();
    std::fs::File::open(&exe).and_then(|mut f| f.read_to_end(&mut bytes)).map_err(io_error(&exe))?;
    Ok(format!("{:016x}", hash_words(&bytes)))
}

/// FNV-1a over 8-byte words (and the tail bytes): fast enough for an executable of tens of
/// megabytes.
fn hash_words(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut chunks = bytes.chunks_exact(8);
    for c in &mut chunks {
        let mut w = [0u8; 8];
        w.copy_from_slice(c);
        h ^= u64::from_le_bytes(w);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    for &b in chunks.remainder() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h ^ bytes.len() as u64
}

impl Cache {
    /// Opens (creating) the cache of `build` under `root`, and removes the caches of all but
    /// the last few other builds.
    ///
    /// # Errors
    /// [`crate::RunnerError::Io`] if the directory cannot be made or read.
    pub fn open(root: &Path, build: &str) -> Result<Self> {
        let dir = root.join(build);
        std::fs::create_dir_all(dir.join("envelopes")).map_err(io_error(&dir))?;
        prune(root, build);
        let results_path = dir.join("results.jsonl");
        let derived_path = dir.join("derived.jsonl");
        // A cache is lenient: a line it cannot read is a run to compute again.
        let results = read_lines::<RunResult>(&results_path, true)?.lines.into_iter().map(|r| (r.id, r)).collect();
        let derived = read_lines::<Derived>(&derived_path, true)?.lines.into_iter().map(|d| (d.key, d.value)).collect();
        Ok(Self {
            appender: Appender::open(&results_path, None, true)?,
            derived_appender: Appender::open(&derived_path, None, true)?,
            dir,
            results,
            derived,
        })
    }

    /// Runs held.
    pub fn len(&self) -> usize {
        self.results.len()
    }

    /// `true` if the cache holds no run.
    pub fn is_empty(&self) -> bool {
        self.results.is_empty()
    }

    fn envelope_path(&self, id: RunId) -> PathBuf {
        self.dir.join("envelopes").join(format!("{id}.env"))
    }

    /// The result of run `id` (and its envelope, if `envelope`): `None` if the cache does
    /// not hold it, or not with an envelope when one is asked for.
    pub fn get(&self, id: RunId, envelope: bool) -> Option<(RunResult, Option<Envelope>)> {
        let result = self.results.get(&id)?.clone();
        let env =
            if envelope { Some(Envelope::from_bytes(&std::fs::read(self.envelope_path(id)).ok()?)?) } else { None };
        Some((result, env))
    }

    /// Stores a computed run (its envelope first, so that a result line always has the
    /// envelope written before it).
    ///
    /// # Errors
    /// [`crate::RunnerError::Io`].
    pub fn put(&self, result: &RunResult, envelope: Option<&Envelope>) -> Result<()> {
        if let Some(e) = envelope {
            write_atomically(&self.envelope_path(result.id), &e.to_bytes())?;
        }
        let mut stored = result.clone();
        stored.tag = None;
        stored.point = None;
        self.appender.append(&stored)
    }

    /// A derived value stored under `key`.
    pub fn derived(&self, key: &str) -> Option<&serde_json::Value> {
        self.derived.get(key)
    }

    /// Stores a derived value under `key`.
    ///
    /// # Errors
    /// [`crate::RunnerError::Io`].
    pub fn put_derived(&self, key: &str, value: serde_json::Value) -> Result<()> {
        self.derived_appender.append(&Derived { key: key.to_owned(), value })
    }
}

/// Removes the caches of builds other than `current` but the [`KEEP_BUILDS`] most recently
/// modified.
fn prune(root: &Path, current: &str) {
    let Ok(entries) = std::fs::read_dir(root) else { return };
    let mut others: Vec<(std::time::SystemTime, PathBuf)> = entries
        .flatten()
        .filter(|e| e.file_name() != current && e.path().join("results.jsonl").exists())
        .filter_map(|e| Some((e.metadata().ok()?.modified().ok()?, e.path())))
        .collect();
    others.sort_by_key(|b| std::cmp::Reverse(b.0));
    for (_, dir) in others.into_iter().skip(KEEP_BUILDS) {
        let _ = std::fs::remove_dir_all(dir);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_word_hash_sees_every_byte() {
        let a = b"0123456789abcdef-".to_vec();
        let mut b = a.clone();
        b[16] = b'+';
        let mut c = a.clone();
        c[3] = b'x';
        assert_ne!(hash_words(&a), hash_words(&b));
        assert_ne!(hash_words(&a), hash_words(&c));
        assert_ne!(hash_words(&a[..16]), hash_words(&a));
        assert_eq!(hash_words(&a), hash_words(&a.clone()));
    }
}

//! What a run yields: one typed [`RunResult`], written as one JSON line, identified by a
//! [`RunId`] derived from the canonical scenario.

use std::io::Write;

use ftc_engine::metrics::{Diagnostics, Metrics};
use ftc_engine::settings::Divergence;
use serde::{Deserialize, Serialize};

use crate::spec::{OutputSpec, Scenario};

/// The identity of a run: a 64-bit FNV-1a hash of the canonical JSON of its scenario with
/// the parts that do not change the numbers (name, description, output) removed and an
/// omitted initial velocity written as zeros, as 16 hex digits. Equal scenarios give equal
/// ids, on every machine.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct RunId(pub u64);

impl RunId {
    /// The id of `scenario`.
    pub fn of(scenario: &Scenario) -> Self {
        let mut s = scenario.clone();
        s.name = None;
        s.description = None;
        s.output = OutputSpec::default();
        // At rest is the same run whether said or left out.
        if s.initial_state.qd.is_none() {
            s.initial_state.qd = Some(vec![0.0; s.initial_state.q.len()]);
        }
        // Serializing plain data to JSON cannot fail; an empty string would still hash.
        let canonical = serde_json::to_string(&s).unwrap_or_default();
        Self(fnv1a(canonical.as_bytes()))
    }
}

/// FNV-1a, 64 bits.
pub fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

impl core::fmt::Display for RunId {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "{:016x}", self.0)
    }
}

impl Serialize for RunId {
    fn serialize<S: serde::Serializer>(&self, s: S) -> core::result::Result<S::Ok, S::Error> {
        s.serialize_str(&self.to_string())
    }
}

impl<'de> Deserialize<'de> for RunId {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> core::result::Result<Self, D::Error> {
        let text = String::deserialize(d)?;
        u64::from_str_radix(&text, 16)
            .map(RunId)
            .map_err(|_| serde::de::Error::custom(format!("run id `{text}` is not 16 hex digits")))
    }
}

/// How a result was made (the parts that may differ between machines).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Provenance {
    /// The program and version that made it.
    pub generator: String,
    /// Wall time of the run (s).
    pub wall_time_s: f64,
}

/// Where a run belongs in a campaign: its experiment and label (typed tags, so that no
/// reader parses labels for settings: the settings are in the scenario).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct RunTag {
    /// Experiment id.
    pub experiment: String,
    /// The run's key within the experiment.
    pub label: String,
    /// The controller's display name, if the experiment gives one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub controller: Option<String>,
    /// The setting, if the experiment gives one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub setting: Option<String>,
}

/// Where a run sits in a sweep ([`crate::campaign`]): typed, so that tables group runs
/// without parsing labels.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CampaignPoint {
    /// The campaign's id ([`crate::campaign::Campaign::id`]).
    pub campaign: String,
    /// The run's index in the campaign.
    pub index: u64,
    /// Its grid cell.
    pub cell: u64,
    /// Its Monte Carlo case, in a campaign with draws.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub case: Option<u64>,
    /// The values the cell and the case set, by key path.
    pub values: std::collections::BTreeMap<String, serde_json::Value>,
}

/// One run's result: its scenario (every setting it ran with), its id, metrics, divergence,
/// diagnostics and provenance.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunResult {
    /// The run's identity.
    pub id: RunId,
    /// Its place in a campaign, if it ran in one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tag: Option<RunTag>,
    /// Its place in a sweep (`ftc sweep`), if it ran in one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub point: Option<CampaignPoint>,
    /// The scenario that ran, exactly.
    pub scenario: Scenario,
    /// The controller's name (law and readings).
    pub controller: String,
    /// Names of the adaptive estimates in the metrics and diagnostics.
    pub estimate_names: Vec<String>,
    /// The metrics.
    pub metrics: Metrics,
    /// Where the run diverged, if it did.
    pub divergence: Option<Divergence>,
    /// The first instants, in numbers.
    pub diagnostics: Diagnostics,
    /// Physically impossible model parameters and other things worth knowing.
    pub warnings: Vec<String>,
    /// Who made it and how long it took.
    pub provenance: Provenance,
}

impl RunResult {
    /// Appends the result as one JSON line to `out`.
    ///
    /// # Errors
    /// An I/O failure.
    pub fn write_json_line(&self, out: &mut dyn Write) -> std::io::Result<()> {
        let line = serde_json::to_string(self).map_err(std::io::Error::other)?;
        writeln!(out, "{line}")
    }
}

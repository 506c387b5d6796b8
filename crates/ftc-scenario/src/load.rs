//! Reading scenario files: TOML (or JSON), unknown keys rejected, every error located by its
//! key path and line; `KEY=VALUE` overrides for sweeps and experiment manifests.

use std::path::Path;

use super::Scenario;
use crate::error::{Result, SimError};

/// The syntax of a scenario document.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// TOML, the documented format.
    Toml,
    /// JSON with the same structure.
    Json,
}

impl Format {
    /// JSON for a `.json` file, TOML otherwise.
    pub fn of(path: &Path) -> Self {
        match path.extension().and_then(|e| e.to_str()) {
            Some(e) if e.eq_ignore_ascii_case("json") => Format::Json,
            _ => Format::Toml,
        }
    }
}

/// A `KEY=VALUE` change to a scenario before it is read: `KEY` is a dotted key path
/// (`controller.alpha`, `simulation.ts`, `faults[1].profile.onset`), `VALUE` a TOML value
/// (`0.3`, `"rigid"`, `[1, 2, 3]`, `{ kind = "full", capacity = 40000 }`; a bare word is a
/// string).
#[derive(Debug, Clone, PartialEq)]
pub struct Override {
    /// The key path.
    pub path: String,
    /// The new value.
    pub value: serde_json::Value,
}

impl Override {
    /// Parses `KEY=VALUE`.
    ///
    /// # Errors
    /// [`SimError::Scenario`] without `=` or with an empty key.
    pub fn parse(text: &str) -> Result<Self> {
        let (path, raw) = text
            .split_once('=')
            .ok_or_else(|| SimError::Scenario(format!("override `{text}` is not KEY=VALUE")))?;
        let path = path.trim();
        if path.is_empty() {
            return Err(SimError::Scenario(format!("override `{text}` has an empty key")));
        }
        let raw = raw.trim();
        let value = match toml::from_str::<toml::Table>(&format!("v = {raw}")) {
            Ok(mut t) => t.remove("v").map_or(serde_json::Value::Null, |v| {
                serde_json::to_value(v).unwrap_or(serde_json::Value::Null)
            }),
            Err(_) => serde_json::Value::String(raw.to_owned()),
        };
        Ok(Self {
            path: path.to_owned(),
            value,
        })
    }

    /// The override of `path` by a value.
    pub fn set(path: impl Into<String>, value: impl Into<serde_json::Value>) -> Self {
        Self {
            path: path.into(),
            value: value.into(),
        }
    }
}

/// One segment of a key path.
#[derive(Debug, Clone, PartialEq)]
enum Segment {
    Key(String),
    Index(usize),
}

/// `a.b[2].c` → `[Key(a), Key(b), Index(2), Key(c)]`.
fn segments(path: &str) -> Vec<Segment> {
    let mut out = Vec::new();
    for part in path.split('.') {
        let mut rest = part;
        if let Some(open) = rest.find('[') {
            let key = &rest[..open];
            if !key.is_empty() {
                out.push(Segment::Key(key.to_owned()));
            }
            rest = &rest[open..];
            while let Some(stripped) = rest.strip_prefix('[') {
                let close = stripped.find(']').unwrap_or(stripped.len());
                if let Ok(i) = stripped[..close].parse() {
                    out.push(Segment::Index(i));
                }
                rest = stripped.get(close + 1..).unwrap_or("");
            }
        } else if !rest.is_empty() {
            out.push(Segment::Key(rest.to_owned()));
        }
    }
    out
}

/// Sets `path` in a JSON tree, creating tables on the way.
fn set_path(tree: &mut serde_json::Value, path: &str, value: serde_json::Value) -> Result<()> {
    let segs = segments(path);
    let mut at = tree;
    for (i, seg) in segs.iter().enumerate() {
        let last = i + 1 == segs.len();
        at = match seg {
            Segment::Key(k) => {
                let obj = at
                    .as_object_mut()
                    .ok_or_else(|| SimError::Scenario(format!("override `{path}`: `{k}` is not inside a table")))?;
                if last {
                    obj.insert(k.clone(), value);
                    return Ok(());
                }
                obj.entry(k.clone()).or_insert_with(|| serde_json::json!({}))
            }
            Segment::Index(j) => {
                let arr = at
                    .as_array_mut()
                    .ok_or_else(|| SimError::Scenario(format!("override `{path}`: [{j}] is not inside an array")))?;
                let len = arr.len();
                let slot = arr
                    .get_mut(*j)
                    .ok_or_else(|| SimError::Scenario(format!("override `{path}`: index {j} of an array of {len}")))?;
                if last {
                    *slot = value;
                    return Ok(());
                }
                slot
            }
        };
    }
    Err(SimError::Scenario(format!("override `{path}`: empty key path")))
}

/// Line and column (1-based) of byte `offset` of `text`.
fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

/// The position of the value at `path` in a TOML document (of its nearest ancestor that
/// exists).
fn locate_toml(text: &str, path: &str) -> Option<(usize, usize)> {
    let root = toml::de::DeTable::parse(text).ok()?;
    let mut span = root.span();
    let mut value: Option<&toml::Spanned<toml::de::DeValue<'_>>> = None;
    for seg in segments(path) {
        let next = match (seg, value) {
            (Segment::Key(k), None) => root.get_ref().get(k.as_str()),
            (Segment::Key(k), Some(v)) => v.get_ref().get(k.as_str()),
            (Segment::Index(i), Some(v)) => v.get_ref().get(i),
            (Segment::Index(_), None) => None,
        };
        match next {
            Some(v) => {
                span = v.span();
                value = Some(v);
            }
            None => break,
        }
    }
    Some(line_column(text, span.start))
}

/// The position of the key at `path` in a TOML document, if that exact key exists.
fn locate_toml_exact(text: &str, path: &str) -> Option<(usize, usize)> {
    let root = toml::de::DeTable::parse(text).ok()?;
    let segs = segments(path);
    let (last, parents) = segs.split_last()?;
    let Segment::Key(last) = last else { return None };
    let mut table = root.get_ref();
    let mut value: Option<&toml::Spanned<toml::de::DeValue<'_>>> = None;
    for seg in parents {
        let next = match (seg, value) {
            (Segment::Key(k), None) => table.get(k.as_str()),
            (Segment::Key(k), Some(v)) => v.get_ref().get(k.as_str()),
            (Segment::Index(i), Some(v)) => v.get_ref().get(*i),
            (Segment::Index(_), None) => None,
        }?;
        value = Some(next);
    }
    if let Some(v) = value {
        table = v.get_ref().as_table()?;
    }
    let (key, _) = table.get_key_value(last.as_str())?;
    Some(line_column(text, key.span().start))
}

/// A scenario error at `path`, located in `text` when it is a TOML document.
fn located(file: &str, text: &str, format: Format, path: String, message: String) -> SimError {
    let location = match format {
        Format::Toml => locate_toml(text, &path),
        Format::Json => None,
    };
    SimError::ScenarioFile {
        file: file.to_owned(),
        location,
        path: if path.is_empty() { ".".to_owned() } else { path },
        message,
    }
}

/// Deserializes `T` from a document, with the failing key path and position.
fn deserialize<T: serde::de::DeserializeOwned>(text: &str, format: Format, file: &str) -> Result<T> {
    match format {
        Format::Toml => {
            let de = toml::de::Deserializer::parse(text).map_err(|e| SimError::ScenarioFile {
                file: file.to_owned(),
                location: e.span().map(|s| line_column(text, s.start)),
                path: ".".to_owned(),
                message: e.message().to_owned(),
            })?;
            serde_path_to_error::deserialize(de).map_err(|e| {
                let path = e.path().to_string();
                let inner = e.into_inner();
                // An unknown key is located at the key itself, not at its table.
                let unknown = inner
                    .message()
                    .strip_prefix("unknown field `")
                    .and_then(|rest| rest.split('`').next())
                    .and_then(|key| {
                        let full = if path == "." {
                            key.to_owned()
                        } else {
                            format!("{path}.{key}")
                        };
                        locate_toml_exact(text, &full)
                    });
                SimError::ScenarioFile {
                    file: file.to_owned(),
                    location: unknown
                        .or_else(|| inner.span().map(|s| line_column(text, s.start)))
                        .or_else(|| locate_toml(text, &path)),
                    path,
                    message: inner.message().to_owned(),
                }
            })
        }
        Format::Json => {
            let mut de = serde_json::Deserializer::from_str(text);
            serde_path_to_error::deserialize(&mut de).map_err(|e| {
                let path = e.path().to_string();
                let inner = e.into_inner();
                let message = inner.to_string();
                let message = message.split(" at line ").next().unwrap_or(&message).to_owned();
                SimError::ScenarioFile {
                    file: file.to_owned(),
                    location: Some((inner.line(), inner.column())),
                    path,
                    message,
                }
            })
        }
    }
}

/// Reads a scenario from `text` in `format` (`file` names it in errors), applies
/// `overrides`, and checks it (every model, law, fault and setting is built once, so that a
/// bad value is reported here with its key path and line, not in the middle of a run).
///
/// # Errors
/// [`SimError::ScenarioFile`] naming the file, line, column (where known), key path and
/// what was expected, for syntax errors, unknown keys, wrong types, missing fields and
/// out-of-range values.
pub fn parse(text: &str, format: Format, file: &str, overrides: &[Override]) -> Result<Scenario> {
    // A campaign file is a scenario file with a `[sweep]` table (crate::campaign): the
    // scenario is the rest.
    let has_sweep = match format {
        Format::Toml => toml::de::DeTable::parse(text).is_ok_and(|t| t.get_ref().contains_key("sweep")),
        Format::Json => serde_json::from_str::<serde_json::Value>(text).is_ok_and(|v| v.get("sweep").is_some()),
    };
    let scenario: Scenario = if overrides.is_empty() && !has_sweep {
        deserialize(text, format, file)?
    } else {
        let mut tree: serde_json::Value = deserialize(text, format, file)?;
        if let Some(t) = tree.as_object_mut() {
            t.remove("sweep");
        }
        for o in overrides {
            set_path(&mut tree, &o.path, o.value.clone())?;
        }
        serde_path_to_error::deserialize(tree).map_err(|e| {
            let path = e.path().to_string();
            let message = format!("{} (after the overrides)", e.into_inner());
            located(file, text, format, path, message)
        })?
    };
    scenario
        .check()
        .map_err(|(path, message)| located(file, text, format, path, message))?;
    Ok(scenario)
}

/// `scenario` with `overrides` applied, checked as a file would be.
///
/// # Errors
/// As [`parse`] (the "file" is `<scenario>`).
pub fn apply(scenario: &Scenario, overrides: &[Override]) -> Result<Scenario> {
    let json = serde_json::to_string(scenario).map_err(|e| SimError::Scenario(e.to_string()))?;
    parse(&json, Format::Json, "<scenario>", overrides)
}

/// Reads the scenario file at `path` (TOML, or JSON for `.json`), with `overrides`; a
/// relative `model.urdf` is taken relative to the file's directory.
///
/// # Errors
/// As [`parse`]; [`SimError::Io`] if the file cannot be read.
pub fn read(path: &Path, overrides: &[Override]) -> Result<Scenario> {
    let text = std::fs::read_to_string(path).map_err(crate::error::io_error(path))?;
    let dir = path.parent().unwrap_or(Path::new("."));
    let mut overrides = overrides.to_vec();
    let file = path.display().to_string();
    // Resolve a relative URDF path before the check builds the model.
    let probe: Option<serde_json::Value> = deserialize(&text, Format::of(path), &file).ok();
    let urdf = overrides
        .iter()
        .rev()
        .find(|o| o.path == "model.urdf")
        .and_then(|o| o.value.as_str().map(std::path::PathBuf::from))
        .or_else(|| {
            let u = probe.as_ref()?.get("model")?.get("urdf")?.as_str()?;
            Some(std::path::PathBuf::from(u))
        });
    if let Some(u) = urdf.filter(|u| u.is_relative()) {
        overrides.push(Override::set("model.urdf", dir.join(u).display().to_string()));
    }
    parse(&text, Format::of(path), &file, &overrides)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn key_paths_split_into_segments() {
        assert_eq!(
            segments("faults[1].profile.onset"),
            vec![
                Segment::Key("faults".into()),
                Segment::Index(1),
                Segment::Key("profile".into()),
                Segment::Key("onset".into())
            ]
        );
        assert_eq!(segments("a"), vec![Segment::Key("a".into())]);
    }

    #[test]
    fn overrides_parse_toml_values() {
        assert_eq!(
            Override::parse("controller.alpha=0.3").unwrap().value,
            serde_json::json!(0.3)
        );
        assert_eq!(
            Override::parse("model.name = twolink").unwrap().value,
            serde_json::json!("twolink")
        );
        assert_eq!(Override::parse("x=[1, 2]").unwrap().value, serde_json::json!([1, 2]));
        assert!(Override::parse("novalue").is_err());
    }

    #[test]
    fn lines_are_one_based() {
        let text = "a = 1\n[b]\nc = 2\n";
        assert_eq!(locate_toml(text, "b.c"), Some((3, 5)));
        assert_eq!(locate_toml(text, "b.zz"), Some((2, 1)));
    }
}

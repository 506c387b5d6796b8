//! Scenario documents: a TOML (or JSON) file read into a value tree, overrides set on the
//! tree, the scenario read from it; every error located by its key path and, for TOML files,
//! its line. A [`Document`] keeps its [`Source`] so that an error found when the scenario is
//! built ([`Document::build`]) is located in the file too.

use std::path::Path;
use std::sync::Arc;

use crate::build::BuiltRun;
use crate::error::{Result, ScenarioError, io_error};
use crate::keypath::{self, Override, Segment, quoted, segments};
use crate::spec::Scenario;

/// Largest scenario, campaign or URDF document read (bytes): far above any real one.
pub const MAX_DOCUMENT_BYTES: u64 = 16 << 20;

/// The syntax of a scenario document.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// TOML, the documented format.
    Toml,
    /// JSON with the same structure (`null` stands for an absent value).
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

/// Where a scenario came from: its file, text and the overrides set on it, so that an error
/// at a key path can say where that value was written.
#[derive(Debug, Clone, PartialEq)]
pub struct Source {
    /// The file (`<string>` for text without one).
    pub file: String,
    text: String,
    format: Format,
    overrides: Vec<Override>,
}

impl Source {
    /// A source for `text` in `format` named `file`, with the overrides set on it.
    pub fn new(file: impl Into<String>, text: impl Into<String>, format: Format, overrides: &[Override]) -> Self {
        Self { file: file.into(), text: text.into(), format, overrides: overrides.to_vec() }
    }

    /// The same source with `more` overrides set after its own.
    pub fn with_overrides(&self, more: &[Override]) -> Self {
        let mut s = self.clone();
        s.overrides.extend(more.iter().cloned());
        s
    }

    /// The document read again with `more` overrides set after its own (a run's tuned
    /// gains, say): the new value is read exactly as if it were written in the file.
    ///
    /// # Errors
    /// As [`parse`].
    pub fn parse_with(&self, more: &[Override]) -> Result<Document> {
        let mut overrides = self.overrides.clone();
        overrides.extend(more.iter().cloned());
        parse(&self.text, self.format, &self.file, &overrides)
    }

    /// The error `e` (about a key path, as [`Scenario::build`] reports it) located in this
    /// source: the file, the line of the value (for TOML) and the override that set it, if
    /// one did.
    pub fn locate(&self, e: ScenarioError) -> ScenarioError {
        match e {
            ScenarioError::At { path, source } => {
                let mut message = source.to_string();
                if let Some(o) = self.overrides.iter().rev().find(|o| keypath::within(&path, &o.path)) {
                    message.push_str(&format!(" (set by the override `{o}`)"));
                }
                self.error(path, message)
            }
            other => other,
        }
    }

    /// An error at `path` with `message`, located in the text.
    fn error(&self, path: String, message: String) -> ScenarioError {
        let location = match self.format {
            Format::Toml => locate_toml(&self.text, &path),
            Format::Json => None,
        };
        ScenarioError::File {
            file: self.file.clone(),
            location,
            path: if path.is_empty() { ".".to_owned() } else { path },
            message,
        }
    }
}

/// A scenario read from a document, with where it came from.
#[derive(Debug, Clone)]
pub struct Document {
    /// The scenario.
    pub scenario: Scenario,
    /// Its source.
    pub source: Arc<Source>,
}

impl Document {
    /// Builds the scenario ([`Scenario::build`]), an error located in the source.
    ///
    /// # Errors
    /// [`ScenarioError::File`] naming the file, line and key path of the value that cannot be
    /// built.
    pub fn build(&self) -> Result<BuiltRun> {
        self.scenario.build().map_err(|e| self.source.locate(e))
    }
}

/// Line and column (1-based) of byte `offset` of `text`.
fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let mut offset = offset.min(text.len());
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

/// The value at `path` in a TOML document, or at its nearest ancestor that exists.
fn locate_toml(text: &str, path: &str) -> Option<(usize, usize)> {
    let root = toml::de::DeTable::parse(text).ok()?;
    let mut span = root.span();
    let mut value: Option<&toml::Spanned<toml::de::DeValue<'_>>> = None;
    for seg in segments(path).unwrap_or_default() {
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

/// The key `key` of the table at `table` (a key path, `""` for the document) in a TOML
/// document, if it is there.
fn locate_toml_key(text: &str, table: &str, key: &str) -> Option<(usize, usize)> {
    let root = toml::de::DeTable::parse(text).ok()?;
    let mut at = root.get_ref();
    if !table.is_empty() {
        let mut value: Option<&toml::Spanned<toml::de::DeValue<'_>>> = None;
        for seg in segments(table).ok()? {
            let next = match (seg, value) {
                (Segment::Key(k), None) => at.get(k.as_str()),
                (Segment::Key(k), Some(v)) => v.get_ref().get(k.as_str()),
                (Segment::Index(i), Some(v)) => v.get_ref().get(i),
                (Segment::Index(_), None) => None,
            }?;
            value = Some(next);
        }
        at = value?.get_ref().as_table()?;
    }
    let (k, _) = at.get_key_value(key)?;
    Some(line_column(text, k.span().start))
}

/// The key path of the key at byte `offset` of a TOML document whose syntax is otherwise
/// sound up to there (for parse errors such as a duplicated key): the table header above it
/// and the key itself.
fn key_path_at(text: &str, offset: usize) -> Option<String> {
    let mut table = String::new();
    let mut arrays: std::collections::BTreeMap<String, usize> = std::collections::BTreeMap::new();
    let mut line_start = 0;
    for line in text.split_inclusive('\n') {
        let end = line_start + line.len();
        let trimmed = line.trim();
        if offset >= end {
            if let Some(name) = trimmed.strip_prefix("[[").and_then(|r| r.split("]]").next()) {
                let name = name.trim().to_owned();
                let n = arrays.entry(name.clone()).or_insert(0);
                table = format!("{name}[{n}]");
                *n += 1;
            } else if let Some(name) = trimmed.strip_prefix('[').and_then(|r| r.split(']').next()) {
                table = name.trim().to_owned();
            }
            line_start = end;
            continue;
        }
        // A table header given twice names itself (not a key of the table above it).
        if let Some(name) = trimmed.strip_prefix('[').and_then(|r| r.split(']').next()) {
            return Some(name.trim_start_matches('[').trim().to_owned());
        }
        let at = offset - line_start;
        let key_end = line[at..]
            .find(|c: char| !(c.is_alphanumeric() || c == '_' || c == '-' || c == '.'))
            .map_or(line.len(), |e| at + e);
        let key = line.get(at..key_end)?.trim();
        if key.is_empty() {
            return None;
        }
        // Inside an inline table `outer = { …, key = … }`: the key is outer's.
        let outer = line[..at]
            .rfind('{')
            .and_then(|brace| line[..brace].split('=').next())
            .map(str::trim)
            .filter(|o| !o.is_empty() && !o.starts_with('['));
        let mut path = table;
        for part in outer.into_iter().chain([key]) {
            if !path.is_empty() {
                path.push('.');
            }
            path.push_str(part);
        }
        return Some(path);
    }
    None
}

/// The text of a document as a value tree (JSON's `null` is an absent value).
///
/// # Errors
/// [`ScenarioError::File`] for a syntax error (a duplicated key named by its key path).
pub fn table(text: &str, format: Format, file: &str) -> Result<toml::Table> {
    match format {
        Format::Toml => toml::from_str::<toml::Table>(text).map_err(|e| {
            let span = e.span();
            let path =
                span.clone().filter(|_| e.message().starts_with("duplicate")).and_then(|s| key_path_at(text, s.start));
            ScenarioError::File {
                file: file.to_owned(),
                location: span.map(|s| line_column(text, s.start)),
                message: match &path {
                    Some(p) => format!("the key `{}` is given twice", quoted(p)),
                    None => e.message().trim().to_owned(),
                },
                path: path.unwrap_or_else(|| ".".to_owned()),
            }
        }),
        Format::Json => {
            let value: serde_json::Value = serde_json::from_str(text).map_err(|e| ScenarioError::File {
                file: file.to_owned(),
                location: Some((e.line(), e.column())),
                path: ".".to_owned(),
                message: e.to_string().split(" at line ").next().unwrap_or("").to_owned(),
            })?;
            match json_to_toml(value, "") {
                Ok(toml::Value::Table(t)) => Ok(t),
                Ok(_) => Err(ScenarioError::File {
                    file: file.to_owned(),
                    location: None,
                    path: ".".to_owned(),
                    message: "a scenario document is an object".to_owned(),
                }),
                Err((path, message)) => {
                    Err(ScenarioError::File { file: file.to_owned(), location: None, path, message })
                }
            }
        }
    }
}

/// A JSON value as a TOML value (`null` entries of objects are dropped; integers beyond i64
/// are refused).
fn json_to_toml(v: serde_json::Value, path: &str) -> core::result::Result<toml::Value, (String, String)> {
    use serde_json::Value as J;
    Ok(match v {
        J::Null => return Err((path.to_owned(), "null where a value is needed".to_owned())),
        J::Bool(b) => toml::Value::Boolean(b),
        J::Number(n) => match (n.as_i64(), n.as_f64()) {
            (Some(i), _) => toml::Value::Integer(i),
            (None, Some(_)) if n.is_u64() => {
                return Err((
                    path.to_owned(),
                    format!("{n} is beyond the largest integer a scenario holds (2^63 − 1)"),
                ));
            }
            (None, Some(f)) => toml::Value::Float(f),
            (None, None) => return Err((path.to_owned(), format!("{n} is not a number"))),
        },
        J::String(s) => toml::Value::String(s),
        J::Array(a) => toml::Value::Array(
            a.into_iter()
                .enumerate()
                .map(|(i, x)| json_to_toml(x, &format!("{path}[{i}]")))
                .collect::<core::result::Result<_, _>>()?,
        ),
        J::Object(o) => {
            let mut t = toml::Table::new();
            for (k, x) in o {
                if x.is_null() {
                    continue;
                }
                let p = if path.is_empty() { k.clone() } else { format!("{path}.{k}") };
                t.insert(k, json_to_toml(x, &p)?);
            }
            toml::Value::Table(t)
        }
    })
}

/// Reads `T` from a value tree; the error with the failing key path (below `prefix`) and
/// what was expected. An unknown key or variant is named with its full key path.
pub(crate) fn from_tree<T: serde::de::DeserializeOwned>(
    tree: toml::Table,
    prefix: &str,
) -> core::result::Result<T, (String, String)> {
    let copy = tree.clone();
    serde_path_to_error::deserialize(toml::Value::Table(tree)).map_err(|e| {
        let inner = e.path().to_string();
        let path = if inner == "." { String::new() } else { inner };
        let message = e.into_inner().message().trim().to_owned();
        let path = refine(&copy, path, &message);
        let path = match (prefix.is_empty(), path.is_empty()) {
            (true, _) => path,
            (false, true) => prefix.to_owned(),
            (false, false) => format!("{prefix}.{path}"),
        };
        (path, message)
    })
}

/// The key path an error is about. serde reports errors inside an internally tagged table
/// (`controller`, `faults[0].effect`…) at the table, and an unknown key at its table; the
/// message quotes the unknown key or variant, so the key path is found in the tree below.
fn refine(tree: &toml::Table, path: String, message: &str) -> String {
    let quoted_name =
        |prefix: &str| message.strip_prefix(prefix).and_then(|rest| rest.split('`').next()).map(str::to_owned);
    let at = if path.is_empty() { Some(tree) } else { keypath::get(tree, &path).and_then(toml::Value::as_table) };
    let Some(at) = at else { return path };
    let join = |p: &str, k: &str| if p.is_empty() { k.to_owned() } else { format!("{p}.{k}") };
    if let Some(key) = quoted_name("unknown field `") {
        // The key directly in the table, else the first table below that has it.
        if at.contains_key(&key) {
            return join(&path, &key);
        }
        return find(at, &path, &|k, _| k == key).unwrap_or(path);
    }
    if let Some(variant) = quoted_name("unknown variant `") {
        let wanted = toml::Value::String(variant);
        return find(at, &path, &|_, v| *v == wanted).unwrap_or(path);
    }
    // `invalid type: string "abc", expected f64` (or an integer, float or boolean): the value
    // named, if it is found below.
    if let Some(wanted) = offending_value(message) {
        return find(at, &path, &|_, v| *v == wanted).unwrap_or(path);
    }
    path
}

/// The value an `invalid type` or `invalid value` message quotes, if it is a scalar.
fn offending_value(message: &str) -> Option<toml::Value> {
    let rest = message.strip_prefix("invalid type: ").or_else(|| message.strip_prefix("invalid value: "))?;
    let (what, tail) = rest.split_once(' ')?;
    let quoted_between = |open: char, close: char| {
        let start = tail.find(open)? + 1;
        let end = tail[start..].find(close)? + start;
        Some(tail[start..end].to_owned())
    };
    match what {
        "string" => quoted_between('"', '"').map(toml::Value::String),
        "integer" => quoted_between('`', '`')?.parse().ok().map(toml::Value::Integer),
        "floating" => quoted_between('`', '`')?.parse().ok().map(toml::Value::Float),
        "boolean" => quoted_between('`', '`')?.parse().ok().map(toml::Value::Boolean),
        _ => None,
    }
}

/// The key path (below `base`) of the first entry of `t`, depth first, for which `hit` holds.
fn find(t: &toml::Table, base: &str, hit: &dyn Fn(&str, &toml::Value) -> bool) -> Option<String> {
    fn walk(v: &toml::Value, path: String, hit: &dyn Fn(&str, &toml::Value) -> bool) -> Option<String> {
        match v {
            toml::Value::Table(t) => t.iter().find_map(|(k, x)| {
                let p = if path.is_empty() { k.clone() } else { format!("{path}.{k}") };
                if hit(k, x) { Some(p) } else { walk(x, p, hit) }
            }),
            toml::Value::Array(a) => a.iter().enumerate().find_map(|(i, x)| walk(x, format!("{path}[{i}]"), hit)),
            _ => None,
        }
    }
    walk(&toml::Value::Table(t.clone()), base.to_owned(), hit)
}

/// Reads a scenario from a document tree (its `[sweep]` table, if any, is the campaign's and
/// not read here).
fn scenario_from(mut tree: toml::Table, source: &Source) -> Result<Scenario> {
    tree.remove("sweep");
    from_tree::<Scenario>(tree, "").map_err(|(path, message)| {
        let mut message = message;
        if let Some(o) = source.overrides.iter().rev().find(|o| keypath::within(&path, &o.path)) {
            message.push_str(&format!(" (set by the override `{o}`)"));
        }
        let location = match source.format {
            Format::Toml => match path.rsplit_once('.') {
                Some((table, key)) if message.starts_with("unknown field") => locate_toml_key(&source.text, table, key),
                None if message.starts_with("unknown field") => locate_toml_key(&source.text, "", &path),
                _ => None,
            }
            .or_else(|| locate_toml(&source.text, &path)),
            Format::Json => None,
        };
        ScenarioError::File {
            file: source.file.clone(),
            location,
            path: if path.is_empty() { ".".to_owned() } else { path },
            message,
        }
    })
}

/// Reads a scenario from `text` in `format` (`file` names it in errors) with `overrides` set
/// on the document first. Nothing is built: [`Document::build`] builds and checks it.
///
/// # Errors
/// [`ScenarioError::File`] naming the file, line and column (where known), key path and
/// what was expected, for syntax errors, duplicated and unknown keys, wrong types, missing
/// fields and overrides that cannot be set.
pub fn parse(text: &str, format: Format, file: &str, overrides: &[Override]) -> Result<Document> {
    let source = Source::new(file, text, format, overrides);
    let mut tree = table(text, format, file)?;
    for o in overrides {
        keypath::set(&mut tree, &o.path, o.value.clone())?;
    }
    let scenario = scenario_from(tree, &source)?;
    Ok(Document { scenario, source: Arc::new(source) })
}

/// `scenario` with `overrides` set on its document tree, read as a file would be.
///
/// # Errors
/// As [`parse`] (the "file" is `<scenario>`).
pub fn with_overrides(scenario: &Scenario, overrides: &[Override]) -> Result<Scenario> {
    let mut tree = to_tree(scenario)?;
    for o in overrides {
        keypath::set(&mut tree, &o.path, o.value.clone())?;
    }
    scenario_from(tree, &Source::new("<scenario>", "", Format::Toml, overrides))
}

/// A scenario as a document tree.
///
/// # Errors
/// A value a document cannot hold (none in a scenario that was read from one).
pub fn to_tree(scenario: &Scenario) -> Result<toml::Table> {
    toml::Table::try_from(scenario)
        .map_err(|e| ScenarioError::Invalid(format!("the scenario cannot be written as a document: {e}")))
}

/// Reads `path` as text, refusing what is not a regular file or is larger than `limit` bytes
/// (a device, a FIFO, a file that does not end).
///
/// # Errors
/// [`ScenarioError::Io`] for a file that cannot be read, [`ScenarioError::TooLarge`] beyond
/// the limit, [`ScenarioError::Invalid`] for what is not a regular file or not UTF-8.
pub fn read_text(path: &Path, limit: u64) -> Result<String> {
    use std::io::Read;
    let meta = std::fs::metadata(path).map_err(io_error(path))?;
    if !meta.is_file() {
        return Err(ScenarioError::Invalid(format!(
            "{}: not a regular file (a directory, device or FIFO is not read)",
            path.display()
        )));
    }
    let file = std::fs::File::open(path).map_err(io_error(path))?;
    let mut bytes = Vec::new();
    file.take(limit + 1).read_to_end(&mut bytes).map_err(io_error(path))?;
    if bytes.len() as u64 > limit {
        return Err(ScenarioError::TooLarge {
            what: path.display().to_string(),
            size: u128::from(meta.len().max(limit + 1)),
            limit: u128::from(limit),
            reason: "bytes: more than a scenario, campaign, model or results document of this project holds",
        });
    }
    String::from_utf8(bytes).map_err(|e| ScenarioError::Invalid(format!("{}: not UTF-8 text ({e})", path.display())))
}

/// Reads the scenario file at `path` (TOML, or JSON for `.json`) with `overrides`; a
/// relative `model.urdf` is taken relative to the file's directory.
///
/// # Errors
/// As [`parse`]; [`ScenarioError::Io`] if the file cannot be read.
pub fn read(path: &Path, overrides: &[Override]) -> Result<Document> {
    let text = read_text(path, MAX_DOCUMENT_BYTES)?;
    let file = path.display().to_string();
    let format = Format::of(path);
    let mut overrides = overrides.to_vec();
    // A relative URDF path is relative to the file.
    let from_overrides = overrides.iter().rev().find(|o| o.path == "model.urdf").map(|o| o.value.clone());
    let urdf = from_overrides.or_else(|| {
        let tree = table(&text, format, &file).ok()?;
        keypath::get(&tree, "model.urdf").cloned()
    });
    if let Some(u) = urdf.as_ref().and_then(toml::Value::as_str).map(std::path::PathBuf::from)
        && u.is_relative()
    {
        let dir = path.parent().unwrap_or(Path::new("."));
        overrides.push(Override::set("model.urdf", dir.join(u).display().to_string()));
    }
    parse(&text, format, &file, &overrides)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_are_one_based() {
        let text = "a = 1\n[b]\nc = 2\n";
        assert_eq!(locate_toml(text, "b.c"), Some((3, 5)));
        assert_eq!(locate_toml(text, "b.zz"), Some((2, 1)));
        assert_eq!(locate_toml_key(text, "b", "c"), Some((3, 1)));
    }

    #[test]
    fn duplicated_keys_are_named_by_their_path() {
        for (text, want) in [
            ("a = 1\na = 2\n", "a"),
            ("[c]\nx = 1\nx = 3\n", "c.x"),
            ("[[f]]\nj = 1\n[[f]]\nj = 1\nj = 2\n", "f[1].j"),
            ("a = { b = 1, b = 2 }\n", "a.b"),
            ("[c]\nx = 1\n[d]\ny = 1\n[c]\nz = 1\n", "c"),
            ("[d]\ny = 1\n[ c.e ]\nx = 1\n[c.e]\n", "c.e"),
        ] {
            match table(text, Format::Toml, "t.toml") {
                Err(ScenarioError::File { path, message, .. }) => {
                    assert_eq!(path, want, "{text:?}: {message}");
                    assert!(message.contains("twice"), "{message}");
                }
                other => panic!("{text:?}: {other:?}"),
            }
        }
    }

    #[test]
    fn json_nulls_are_absent_values() {
        let t = table(r#"{"a": 1, "b": null, "c": {"d": [1.5, 2]}}"#, Format::Json, "t.json").unwrap();
        assert!(t.get("b").is_none());
        assert_eq!(keypath::get(&t, "c.d[0]"), Some(&toml::Value::Float(1.5)));
        assert!(table(r#"{"a": [null]}"#, Format::Json, "t.json").is_err());
    }
}

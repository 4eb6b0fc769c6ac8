//! Scenario files: TOML over the thesis's defaults, `[[variant]]` overrides and `--set`, with
//! errors that point at the file, line, column and field.
//!
//! How: the file, a TOML rendering of the defaults and each `--set` value are parsed into
//! span-keeping tables, each shifted into its own range of one virtual source; a run's table is
//! defaults <- file <- variant <- sets (tables merge key by key; a table with a `kind` replaces
//! the one below it, as kinds have different fields); it is then deserialized with
//! `deny_unknown_fields`, and validated. Any error's span (serde's or the validator's field,
//! looked up in the merged table) maps back to where the value was written.

// A scenario error is made once per process, on the way out: its size does not matter.
#![allow(clippy::result_large_err)]

use serde::{Deserialize, Serialize};
use std::fmt;
use std::ops::Range;
use std::path::{Path, PathBuf};
use toml::de::{DeTable, DeValue};
use toml::Spanned;
use wlv_sim::{SimConfig, SimError};

/// When the metrics are taken.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MetricsWindow {
    /// Start, s. Default: when the first wheel reaches the terrain feature; on flat ground,
    /// `settle_s`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub from_s: Option<f64>,
    /// End, s. Default: when the last wheel leaves the feature; else the end of the run.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub to_s: Option<f64>,
    /// Settling time skipped on flat ground, s. Default 1 (in `Default`, 0: see `settle`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub settle_s: Option<f64>,
}

impl MetricsWindow {
    /// The settling time, s.
    pub fn settle(&self) -> f64 {
        self.settle_s.unwrap_or(1.0)
    }
}

/// One run of a scenario.
#[derive(Clone, Debug)]
pub struct Run {
    /// The variant's name ("default" when the file has none).
    pub variant: String,
    /// The simulation.
    pub config: SimConfig,
    /// The metrics window.
    pub metrics: MetricsWindow,
}

/// A loaded scenario.
#[derive(Clone, Debug)]
pub struct Scenario {
    /// Its name (the `name` field, else the file stem).
    pub name: String,
    /// What it is for.
    pub description: String,
    /// The file's text, as read.
    pub text: String,
    /// One per variant.
    pub runs: Vec<Run>,
}

/// Where an error is.
#[derive(Clone, Debug, PartialEq)]
pub enum Location {
    /// In the file.
    File {
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// The line's text.
        text: String,
    },
    /// In a `--set` argument.
    Set(String),
    /// Nowhere written: a default value.
    Default,
}

/// A scenario that cannot be used.
#[derive(Debug)]
pub struct ScenarioError {
    /// The file.
    pub file: PathBuf,
    /// The variant, if the error is in one.
    pub variant: Option<String>,
    /// Where.
    pub location: Option<Location>,
    /// The field's path, when known.
    pub field: Option<String>,
    /// What is wrong, with the allowed range or choices.
    pub message: String,
}

impl fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file.display())?;
        if let Some(Location::File { line, column, .. }) = &self.location {
            write!(f, ":{line}:{column}")?;
        }
        write!(f, ": ")?;
        if let Some(v) = &self.variant {
            write!(f, "variant `{v}`: ")?;
        }
        if let Some(field) = &self.field {
            write!(f, "field `{field}`: ")?;
        }
        write!(f, "{}", self.message)?;
        match &self.location {
            Some(Location::File { line, column, text }) => {
                write!(f, "\n  {line:>4} | {text}\n       | {:>1$}", "^", column)?
            }
            Some(Location::Set(s)) => write!(f, " (from --set {s})")?,
            Some(Location::Default) => write!(f, " (a default value)")?,
            None => {}
        }
        Ok(())
    }
}

impl std::error::Error for ScenarioError {}

/// The keys of a scenario file that are not simulation fields.
const META_KEYS: [&str; 4] = ["name", "description", "metrics", "variant"];

/// Where each piece of the virtual source came from.
struct Sources<'a> {
    file: &'a str,
    defaults_at: usize,
    sets: Vec<(usize, &'a str)>,
}

impl Sources<'_> {
    fn locate(&self, span: &Range<usize>) -> Location {
        if span.start < self.defaults_at {
            let start = span.start.min(self.file.len());
            let line_start = self.file[..start].rfind('\n').map_or(0, |i| i + 1);
            let line = self.file[..start].matches('\n').count() + 1;
            let text = self.file[line_start..]
                .lines()
                .next()
                .unwrap_or("")
                .to_string();
            let column = self.file[line_start..start].chars().count() + 1;
            Location::File { line, column, text }
        } else {
            match self.sets.iter().rev().find(|(at, _)| span.start >= *at) {
                Some((_, s)) => Location::Set((*s).to_string()),
                None => Location::Default,
            }
        }
    }
}

type Table<'i> = DeTable<'i>;
type Value<'i> = Spanned<DeValue<'i>>;

fn shift_value(v: Value<'_>, by: usize) -> Value<'_> {
    let span = v.span();
    let inner = match v.into_inner() {
        DeValue::Table(t) => DeValue::Table(shift_table(t, by)),
        DeValue::Array(mut a) => {
            for item in a.iter_mut() {
                let taken = std::mem::replace(item, Spanned::new(0..0, DeValue::Boolean(false)));
                *item = shift_value(taken, by);
            }
            DeValue::Array(a)
        }
        other => other,
    };
    Spanned::new(span.start + by..span.end + by, inner)
}

fn shift_table(t: Table<'_>, by: usize) -> Table<'_> {
    let mut out = Table::new();
    for (k, v) in t {
        let ks = k.span();
        out.insert(
            Spanned::new(ks.start + by..ks.end + by, k.into_inner()),
            shift_value(v, by),
        );
    }
    out
}

/// `over` onto `base`: tables merge key by key, anything else replaces. A table that names its
/// `kind` replaces the table below it whole.
fn merge<'i>(base: &mut Table<'i>, over: Table<'i>) {
    for (k, v) in over {
        let replace_whole = v
            .get_ref()
            .as_table()
            .is_some_and(|t| t.contains_key("kind"));
        match (base.get_mut(k.get_ref().as_ref()), v) {
            (Some(b), v) if !replace_whole && b.get_ref().is_table() && v.get_ref().is_table() => {
                let span = v.span();
                if let (DeValue::Table(bt), DeValue::Table(vt)) = (b.get_mut(), v.into_inner()) {
                    merge(bt, vt);
                }
                // the merged table is located where it was last written
                let inner = std::mem::replace(b.get_mut(), DeValue::Boolean(false));
                *b = Spanned::new(span, inner);
            }
            (_, v) => {
                base.insert(k, v);
            }
        }
    }
}

/// Inserts `value` at the dotted `path`, creating tables on the way.
fn set_path<'i>(t: &mut Table<'i>, path: &[&'i str], value: Value<'i>) -> Result<(), String> {
    let Some((first, rest)) = path.split_first() else {
        return Err("empty key".into());
    };
    let span = value.span();
    if rest.is_empty() {
        let mut over = Table::new();
        over.insert(Spanned::new(span, (*first).into()), value);
        merge(t, over);
        return Ok(());
    }
    let entry = t
        .entry(Spanned::new(span.clone(), (*first).into()))
        .or_insert_with(|| Spanned::new(span.clone(), DeValue::Table(Table::new())));
    match entry.get_mut() {
        DeValue::Table(inner) => set_path(inner, rest, value),
        _ => Err(format!("`{first}` is not a table")),
    }
}

/// The span of the value at a validator's field path (`terrain.length_m`,
/// `setpoint.height_m[0]`), or of the nearest enclosing value that was written.
fn span_of(t: &Table<'_>, path: &str) -> Option<Range<usize>> {
    let mut found = None;
    let mut here: Option<&DeValue<'_>> = None;
    for part in path.split('.') {
        let (key, index) = match part.split_once('[') {
            Some((k, i)) => (k, i.trim_end_matches(']').parse::<usize>().ok()),
            None => (part, None),
        };
        let table = match here {
            None => t,
            Some(v) => v.as_table()?,
        };
        let v = table.get(key)?;
        found = Some(v.span());
        here = Some(v.get_ref());
        if let Some(i) = index {
            let item = v.get_ref().as_array().and_then(|a| a.get(i))?;
            found = Some(item.span());
            here = Some(item.get_ref());
        }
    }
    found
}

fn read_error(file: &Path, message: String) -> ScenarioError {
    ScenarioError {
        file: file.to_path_buf(),
        variant: None,
        location: None,
        field: None,
        message,
    }
}

/// The first name in backticks in a serde message ("unknown field `x`").
fn quoted(msg: &str) -> Option<&str> {
    let start = msg.find('`')? + 1;
    let end = start + msg[start..].find('`')?;
    Some(&msg[start..end])
}

/// The dotted path of the innermost value whose span holds `span` (a merged table's span is
/// only where it was last written, so every branch is searched).
fn path_of(t: &Table<'_>, span: &Range<usize>, prefix: &str) -> Option<String> {
    let mut best = None;
    for (k, v) in t.iter() {
        let here = if prefix.is_empty() {
            k.get_ref().to_string()
        } else {
            format!("{prefix}.{}", k.get_ref())
        };
        if let Some(inner) = v.get_ref().as_table() {
            if let Some(deeper) = path_of(inner, span, &here) {
                return Some(deeper);
            }
        }
        let vs = v.span();
        if (vs.start <= span.start && span.end <= vs.end) || k.span() == *span {
            best = Some(here);
        }
    }
    best
}

/// The field and the span to show for a deserialization error in `table`.
fn locate_de_error(
    table: &Table<'_>,
    e: &toml::de::Error,
    prefix: &str,
) -> (Option<String>, Option<Range<usize>>) {
    let Some(span) = e.span() else {
        return (None, None);
    };
    let path = path_of(table, &span, "");
    let msg = e.message();
    let join = |a: Option<&str>, b: &str| match a {
        Some(a) if !a.is_empty() => format!("{a}.{b}"),
        _ => b.to_string(),
    };
    if msg.starts_with("unknown field") || msg.starts_with("missing field") {
        if let Some(name) = quoted(msg) {
            // point at the unknown key itself when it is there
            let inner = match path.as_deref() {
                Some(p) => span_of(table, p)
                    .and_then(|_| table_at(table, p))
                    .and_then(|t| t.get_key_value(name).map(|(k, _)| k.span())),
                None => table.get_key_value(name).map(|(k, _)| k.span()),
            };
            let field = match path.as_deref() {
                Some(p) if p == name || p.ends_with(&format!(".{name}")) => p.to_string(),
                other => join(other, name),
            };
            return (Some(join(Some(prefix), &field)), inner.or(Some(span)));
        }
    }
    (path.map(|p| join(Some(prefix), &p)), Some(span))
}

/// The table at a dotted path.
fn table_at<'a, 'i>(t: &'a Table<'i>, path: &str) -> Option<&'a Table<'i>> {
    let mut here = t;
    for part in path.split('.') {
        here = here.get(part)?.get_ref().as_table()?;
    }
    Some(here)
}

/// A default `SimConfig` as TOML: what a scenario file writes over.
pub fn defaults_toml() -> String {
    toml::to_string(&SimConfig::default()).unwrap_or_default()
}

/// Loads a scenario: `sets` are `key=value` overrides (TOML values; a bare word is a
/// string), `only` keeps one variant.
pub fn load(path: &Path, sets: &[String], only: Option<&str>) -> Result<Scenario, ScenarioError> {
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) => {
            // a bare name of a bundled scenario
            let name = path.to_string_lossy();
            match crate::bundled::find(name.trim_end_matches(".toml")) {
                Some(t) if path.components().count() == 1 => t.to_string(),
                _ => {
                    return Err(read_error(
                        path,
                        format!(
                            "cannot read the scenario file: {e} (bundled scenarios: {})",
                            crate::bundled::BUNDLED
                                .iter()
                                .map(|(n, _)| *n)
                                .collect::<Vec<_>>()
                                .join(", ")
                        ),
                    ))
                }
            }
        }
    };
    from_text(path, text, sets, only)
}

/// [`load`] from text already read.
pub fn from_text(
    path: &Path,
    text: String,
    sets: &[String],
    only: Option<&str>,
) -> Result<Scenario, ScenarioError> {
    let defaults = defaults_toml();
    let mut set_values = Vec::new();
    for s in sets {
        let Some((k, v)) = s.split_once('=') else {
            return Err(read_error(
                path,
                format!("--set {s}: expected key=value, e.g. controller.vmc.kpz=6000"),
            ));
        };
        set_values.push((k.trim().to_string(), v.trim().to_string()));
    }
    // one virtual source: file, defaults, then each set value
    let defaults_at = text.len() + 1;
    let mut at = defaults_at + defaults.len() + 1;
    let mut set_spans = Vec::new();
    for (_, v) in &set_values {
        set_spans.push(at);
        at += v.len() + 1;
    }
    let sources = Sources {
        file: &text,
        defaults_at,
        sets: set_spans
            .iter()
            .copied()
            .zip(sets.iter().map(String::as_str))
            .collect(),
    };
    let fail = |variant: Option<&str>,
                span: Option<Range<usize>>,
                field: Option<String>,
                message: String| {
        ScenarioError {
            file: path.to_path_buf(),
            variant: variant.map(str::to_string),
            location: span.map(|s| sources.locate(&s)),
            field,
            message,
        }
    };

    let mut file = DeTable::parse(&text)
        .map_err(|e| fail(None, e.span(), None, e.message().to_string()))?
        .into_inner();
    let base_defaults = DeTable::parse(&defaults)
        .map_err(|e| fail(None, None, None, format!("internal: defaults: {e}")))?
        .into_inner();
    let mut base = shift_table(base_defaults, defaults_at);

    // the meta keys
    let take_str = |t: &mut Table<'_>, key: &str| -> Result<Option<String>, ScenarioError> {
        match t.remove(key) {
            None => Ok(None),
            Some(v) => match v.get_ref().as_str() {
                Some(s) => Ok(Some(s.to_string())),
                None => Err(fail(
                    None,
                    Some(v.span()),
                    Some(key.into()),
                    "expected a string".into(),
                )),
            },
        }
    };
    let name = take_str(&mut file, "name")?.unwrap_or_else(|| {
        path.file_stem()
            .map_or_else(|| "scenario".into(), |s| s.to_string_lossy().into_owned())
    });
    let description = take_str(&mut file, "description")?.unwrap_or_default();
    let metrics_value = file.remove("metrics");
    let variants: Vec<Value<'_>> = match file.remove("variant") {
        None => Vec::new(),
        Some(v) => {
            let span = v.span();
            match v.into_inner() {
                DeValue::Array(a) if a.is_empty() => {
                    return Err(fail(
                        None,
                        Some(span),
                        Some("variant".into()),
                        "the variant list is empty: remove it or add [[variant]] tables".into(),
                    ))
                }
                DeValue::Array(a) => a.iter().cloned().collect(),
                _ => {
                    return Err(fail(
                        None,
                        Some(span),
                        Some("variant".into()),
                        "expected [[variant]] tables".into(),
                    ))
                }
            }
        }
    };
    merge(&mut base, file);

    // the sets, parsed once
    let mut parsed_sets = Vec::new();
    for ((k, v), at) in set_values.iter().zip(&set_spans) {
        let value = match DeValue::parse(v) {
            Ok(val) => val,
            Err(_) => Spanned::new(0..v.len(), DeValue::String(v.as_str().into())),
        };
        parsed_sets.push((k.as_str(), shift_value(value, *at)));
    }

    let mut named: Vec<(String, Table<'_>, Option<Table<'_>>)> = Vec::new();
    let has_variants = !variants.is_empty();
    if variants.is_empty() {
        named.push(("default".into(), Table::new(), None));
    }
    for v in variants {
        let span = v.span();
        let DeValue::Table(mut t) = v.into_inner() else {
            return Err(fail(
                None,
                Some(span),
                Some("variant".into()),
                "expected a table".into(),
            ));
        };
        let vname = take_str(&mut t, "name")?.ok_or_else(|| {
            fail(
                None,
                Some(span.clone()),
                Some("variant.name".into()),
                "every [[variant]] needs a name".into(),
            )
        })?;
        if vname.is_empty() || named.iter().any(|(n, _, _)| *n == vname) {
            return Err(fail(
                None,
                Some(span),
                Some("variant.name".into()),
                format!("variant names must be non-empty and distinct (`{vname}`)"),
            ));
        }
        let metrics = match t.remove("metrics") {
            Some(m) => match m.into_inner() {
                DeValue::Table(mt) => Some(mt),
                _ => None,
            },
            None => None,
        };
        named.push((vname, t, metrics));
    }
    if let Some(want) = only {
        let names: Vec<String> = named.iter().map(|(n, _, _)| n.clone()).collect();
        named.retain(|(n, _, _)| n == want);
        if named.is_empty() {
            return Err(fail(
                None,
                None,
                Some("--variant".into()),
                format!(
                    "no variant `{want}`; the variants are: {}",
                    names.join(", ")
                ),
            ));
        }
    }

    let mut runs = Vec::new();
    for (vname, over, metrics_over) in named {
        let vn = has_variants.then_some(vname.as_str());
        let mut table = base.clone();
        merge(&mut table, over);
        for (k, v) in &parsed_sets {
            let path: Vec<&str> = k.split('.').collect();
            if path.first().is_some_and(|p| META_KEYS.contains(p)) {
                if *k == "metrics" || k.starts_with("metrics.") {
                    continue;
                }
                return Err(fail(
                    vn,
                    Some(v.span()),
                    Some((*k).into()),
                    "cannot be set from the command line".into(),
                ));
            }
            set_path(&mut table, &path, v.clone())
                .map_err(|m| fail(vn, Some(v.span()), Some((*k).into()), m))?;
        }
        let span = 0..text.len();
        let config: SimConfig = SimConfig::deserialize(toml::de::Deserializer::from(Spanned::new(
            span,
            table.clone(),
        )))
        .map_err(|e| {
            let (field, span) = locate_de_error(&table, &e, "");
            fail(vn, span, field, e.message().to_string())
        })?;
        let mut config = config;
        // the controller's model of the vehicle is the plant unless the file says otherwise
        // (so a sweep over leg lengths changes both)
        for key in ["geometry", "joint_motor", "wheel_motor"] {
            let written = span_of(&table, &format!("controller.{key}"))
                .map(|s| sources.locate(&s))
                .is_some_and(|l| l != Location::Default);
            if !written {
                follow_plant(&mut config, key);
            }
        }
        if let Err(e) = config.validate() {
            let (field, message) = match &e {
                SimError::Config {
                    field,
                    value,
                    allowed,
                } => (
                    Some(field.clone()),
                    format!("{value} is out of range: allowed {allowed}"),
                ),
                other => (None, other.to_string()),
            };
            let span = field.as_deref().and_then(|f| span_of(&table, f));
            return Err(fail(vn, span, field, message));
        }
        // metrics: file, then variant, then sets
        let mut mt = Table::new();
        if let Some(m) = &metrics_value {
            if let DeValue::Table(t) = m.get_ref() {
                mt = t.clone();
            }
        }
        if let Some(m) = metrics_over {
            merge(&mut mt, m);
        }
        for (k, v) in &parsed_sets {
            if let Some(rest) = k.strip_prefix("metrics.") {
                let path: Vec<&str> = rest.split('.').collect();
                set_path(&mut mt, &path, v.clone())
                    .map_err(|m| fail(vn, Some(v.span()), Some((*k).into()), m))?;
            }
        }
        let metrics: MetricsWindow = MetricsWindow::deserialize(toml::de::Deserializer::from(
            Spanned::new(0..0, mt.clone()),
        ))
        .map_err(|e| {
            let (field, span) = locate_de_error(&mt, &e, "metrics");
            fail(
                vn,
                span,
                field.or(Some("metrics".into())),
                e.message().to_string(),
            )
        })?;
        for (f, v) in [
            ("from_s", metrics.from_s),
            ("to_s", metrics.to_s),
            ("settle_s", metrics.settle_s),
        ] {
            if let Some(v) = v {
                if !(v.is_finite() && v >= 0.0 && v <= config.duration_s) {
                    return Err(fail(
                        vn,
                        None,
                        Some(format!("metrics.{f}")),
                        format!(
                            "{v} is out of range: allowed 0..duration_s ({} s)",
                            config.duration_s
                        ),
                    ));
                }
            }
        }
        runs.push(Run {
            variant: vname,
            config,
            metrics,
        });
    }
    Ok(Scenario {
        name,
        description,
        text,
        runs,
    })
}

/// Copies the plant's `key` (geometry or a motor) into the controller's f32 parameters.
fn follow_plant(config: &mut SimConfig, key: &str) {
    fn cast<A: Serialize, B: serde::de::DeserializeOwned>(a: &A) -> Option<B> {
        toml::Value::try_from(a).ok()?.try_into().ok()
    }
    let c = &mut config.controller;
    let p = &config.plant;
    match key {
        "geometry" => {
            if let Some(g) = cast(&p.geometry) {
                c.geometry = g;
            }
        }
        "joint_motor" => {
            if let Some(m) = cast(&p.joint_motor) {
                c.joint_motor = m;
            }
        }
        "wheel_motor" => {
            if let Some(m) = cast(&p.wheel_motor) {
                c.wheel_motor = m;
            }
        }
        _ => {}
    }
}

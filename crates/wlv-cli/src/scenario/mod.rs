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

pub mod bundled;
mod error;
mod table;

pub use error::{Location, ScenarioError};

use crate::record::MetricsWindow;
use error::{read_error, Sources};
use serde::{Deserialize, Serialize};
use std::ops::Range;
use std::path::Path;
use table::{
    locate_de_error, merge, number, set_path, shift_table, shift_value, span_of, take_path, Table,
    Value,
};
use toml::de::{DeTable, DeValue};
use toml::Spanned;
use wlv_sim::{SimConfig, SimError};

/// One run of a scenario.
#[derive(Clone, Debug)]
pub struct Run {
    /// The variant's name ("default" when the file has none).
    pub variant: String,
    /// The simulation.
    pub config: SimConfig,
    /// The metrics window.
    pub metrics: MetricsWindow,
    /// The leg suspensions given as a natural frequency and a damping ratio: their kpz and
    /// kdz in `config` follow from these.
    pub suspensions: Vec<Suspension>,
}

/// A leg suspension given as a natural frequency and a damping ratio: the block (`skyhook` or
/// `vmc`), Hz, the ratio.
pub type Suspension = (&'static str, f64, f64);

/// A loaded scenario.
#[derive(Clone, Debug)]
pub struct Scenario {
    /// Its name (the `name` field, else the file stem).
    pub name: String,
    /// What it is for.
    pub description: String,
    /// The file's text, as read.
    pub text: String,
    /// The `--set key=value` overrides it was loaded with, in order.
    pub overrides: Vec<String>,
    /// One per variant.
    pub runs: Vec<Run>,
}

/// The keys of a scenario file that are not simulation fields.
const META_KEYS: [&str; 4] = ["name", "description", "metrics", "variant"];

/// A default `SimConfig` as TOML: what a scenario file writes over.
pub fn defaults_toml() -> String {
    toml::to_string(&SimConfig::default()).unwrap_or_default()
}

/// Each terrain kind with the fields it must be given (example values: the thesis's where it
/// has them) and those it may leave out, which `TERRAIN_KINDS`' test checks against the
/// deserializer.
pub const TERRAIN_KINDS: [(&str, &str, &[&str]); 7] = [
    ("flat", "", &[]),
    (
        "sinewave",
        "wavelength_m = 0.4\namplitude_m = 0.04\nperiods = 5",
        &["start_x_m", "left_lead_periods"],
    ),
    (
        "obstacles",
        "count = 20\nheight_range_m = [0.02, 0.05]\nradius_range_m = [0.1, 0.2]\nlength_m = 3.0\nhalf_width_m = 0.4",
        &["seed", "start_x_m"],
    ),
    ("slope", "angle_deg = 10.0\nlength_m = 2.0", &["start_x_m"]),
    ("step", "x_m = 1.0\nheight_m = 0.05", &["edge_m"]),
    (
        "iso8608",
        "class = \"C\"\nlength_m = 6.0",
        &["seed", "start_x_m", "track_correlation", "components"],
    ),
    (
        "composite",
        "patch = [{ kind = \"slope\", angle_deg = 5.0, length_m = 2.0, width_m = 2.0 }]",
        &[],
    ),
];

/// The terrain kinds as commented TOML: each kind's fields, the optional ones marked with
/// their defaults (the values the deserializer fills in).
pub fn terrain_kinds_toml() -> String {
    let mut out = String::from(
        "\n# The terrain kinds (`[terrain]` replaces the table whole, `--set terrain.kind=...` too):\n\
         # each kind's fields; those marked `optional` may be left out and take the value shown.\n",
    );
    for (kind, required, optional) in TERRAIN_KINDS {
        let text = format!("kind = \"{kind}\"\n{required}");
        let full = toml::from_str::<wlv_sim::Terrain>(&text)
            .ok()
            .and_then(|t| toml::to_string(&t).ok())
            .unwrap_or(text);
        out += "#\n# [terrain]\n";
        for line in full.lines().filter(|l| !l.trim().is_empty()) {
            let line = if line.trim() == "[[patch]]" {
                "[[terrain.patch]]"
            } else {
                line
            };
            let key = line.split('=').next().unwrap_or("").trim();
            if optional.contains(&key) {
                out += &format!("# {line}    # optional\n");
            } else {
                out += &format!("# {line}\n");
            }
        }
    }
    out
}

/// The tables a scenario may add, absent by default (no supervisor, no course, no events), as
/// commented TOML with every field at its default: what `[supervisor]`, `[course]` and
/// `[[event]]` hold when a file names them.
pub fn optional_tables_toml() -> String {
    #[derive(serde::Serialize)]
    struct Optional {
        supervisor: wlv_sim::SupervisorConfig,
        course: wlv_sim::Course,
        event: [wlv_sim::Event; 1],
    }
    let tables = Optional {
        supervisor: wlv_sim::SupervisorConfig::default(),
        course: wlv_sim::Course::default(),
        event: [wlv_sim::Event::default()],
    };
    let mut out = String::from(
        "\n# The optional tables (none by default), each field at the value it takes when a file\n\
         # names the table but not the field: the supervisor (`requests = [[0.5, \"stand-up\"]]`),\n\
         # a course (`waypoints_m` or `circle_radius_m`), events (`kind` push | motor | imu |\n\
         # payload; `fault` limp | stuck | derate | encoder-loss | freeze | dropout | saturate).\n",
    );
    for line in toml::to_string(&tables).unwrap_or_default().lines() {
        out += &if line.is_empty() {
            "#\n".to_string()
        } else {
            format!("# {line}\n")
        };
    }
    out
}

/// Loads a scenario: `sets` are `key=value` overrides (TOML values; a bare word is a
/// string), `only` keeps one variant. `path` may also be the bare name of a bundled scenario.
pub fn load(path: &Path, sets: &[String], only: Option<&str>) -> Result<Scenario, ScenarioError> {
    let (path, text) = read_named(path)?;
    from_text(&path, text, sets, only)
}

/// A scenario file's text, or a bundled scenario's when `path` is its bare name.
pub fn read_named(path: &Path) -> Result<(std::path::PathBuf, String), ScenarioError> {
    match std::fs::read_to_string(path) {
        Ok(t) => Ok((path.to_path_buf(), t)),
        Err(e) => {
            // a bare name of a bundled scenario
            let name = path.to_string_lossy();
            match bundled::find(name.trim_end_matches(".toml")) {
                Some(t) if path.components().count() == 1 => {
                    Ok((path.to_path_buf(), t.to_string()))
                }
                _ => Err(read_error(
                    path,
                    format!(
                        "cannot read the scenario file: {e} (bundled scenarios: {})",
                        bundled::names().join(", ")
                    ),
                )),
            }
        }
    }
}

/// [`load`] keeping the named variants, in the order given (all of them when `names` is empty).
pub fn load_variants(
    path: &Path,
    sets: &[String],
    names: &[String],
) -> Result<Scenario, ScenarioError> {
    let Some((first, rest)) = names.split_first() else {
        return load(path, sets, None);
    };
    let mut s = load(path, sets, Some(first))?;
    for name in rest {
        if s.runs.iter().any(|r| &r.variant == name) {
            continue;
        }
        let more = load(path, sets, Some(name))?;
        s.runs.extend(more.runs);
    }
    Ok(s)
}

/// Builds errors that point into the virtual source.
struct Errors<'a> {
    path: &'a Path,
    sources: Sources<'a>,
}

impl Errors<'_> {
    fn at(
        &self,
        variant: Option<&str>,
        span: Option<Range<usize>>,
        field: Option<String>,
        message: String,
    ) -> ScenarioError {
        ScenarioError {
            file: self.path.to_path_buf(),
            variant: variant.map(str::to_string),
            location: span.map(|s| self.sources.locate(&s)),
            field,
            message,
        }
    }
}

/// What a scenario file holds besides the simulation fields.
struct FileParts<'i> {
    name: String,
    description: String,
    metrics: Option<Value<'i>>,
    variants: Vec<Value<'i>>,
}

/// A variant as written: its name, its overrides and its metrics window overrides.
struct Variant<'i> {
    name: String,
    table: Table<'i>,
    metrics: Option<Table<'i>>,
}

/// `key=value` pairs of the `--set` arguments.
fn split_sets(path: &Path, sets: &[String]) -> Result<Vec<(String, String)>, ScenarioError> {
    sets.iter()
        .map(|s| match s.split_once('=') {
            Some((k, v)) => Ok((k.trim().to_string(), v.trim().to_string())),
            None => Err(read_error(
                path,
                format!("--set {s}: expected key=value, e.g. controller.vmc.kpz=6000"),
            )),
        })
        .collect()
}

/// Removes a string-valued meta key.
fn take_str(
    t: &mut Table<'_>,
    key: &str,
    errors: &Errors<'_>,
) -> Result<Option<String>, ScenarioError> {
    match t.remove(key) {
        None => Ok(None),
        Some(v) => match v.get_ref().as_str() {
            Some(s) => Ok(Some(s.to_string())),
            None => Err(errors.at(
                None,
                Some(v.span()),
                Some(key.into()),
                "expected a string".into(),
            )),
        },
    }
}

/// Takes the meta keys out of the file's table.
fn take_meta<'i>(
    file: &mut Table<'i>,
    path: &Path,
    errors: &Errors<'_>,
) -> Result<FileParts<'i>, ScenarioError> {
    let name = take_str(file, "name", errors)?.unwrap_or_else(|| {
        path.file_stem()
            .map_or_else(|| "scenario".into(), |s| s.to_string_lossy().into_owned())
    });
    let description = take_str(file, "description", errors)?.unwrap_or_default();
    let metrics = file.remove("metrics");
    let variants = match file.remove("variant") {
        None => Vec::new(),
        Some(v) => {
            let span = v.span();
            match v.into_inner() {
                DeValue::Array(a) if a.is_empty() => {
                    return Err(errors.at(
                        None,
                        Some(span),
                        Some("variant".into()),
                        "the variant list is empty: remove it or add [[variant]] tables".into(),
                    ))
                }
                DeValue::Array(a) => a.iter().cloned().collect(),
                _ => {
                    return Err(errors.at(
                        None,
                        Some(span),
                        Some("variant".into()),
                        "expected [[variant]] tables".into(),
                    ))
                }
            }
        }
    };
    Ok(FileParts {
        name,
        description,
        metrics,
        variants,
    })
}

/// The `[[variant]]` tables by name (one "default" when there are none), filtered to `only`.
fn named_variants<'i>(
    variants: Vec<Value<'i>>,
    only: Option<&str>,
    errors: &Errors<'_>,
) -> Result<Vec<Variant<'i>>, ScenarioError> {
    let mut named: Vec<Variant<'i>> = Vec::new();
    if variants.is_empty() {
        named.push(Variant {
            name: "default".into(),
            table: Table::new(),
            metrics: None,
        });
    }
    for v in variants {
        let span = v.span();
        let DeValue::Table(mut t) = v.into_inner() else {
            return Err(errors.at(
                None,
                Some(span),
                Some("variant".into()),
                "expected a table".into(),
            ));
        };
        let vname = take_str(&mut t, "name", errors)?.ok_or_else(|| {
            errors.at(
                None,
                Some(span.clone()),
                Some("variant.name".into()),
                "every [[variant]] needs a name".into(),
            )
        })?;
        if vname.is_empty() || named.iter().any(|n| n.name == vname) {
            return Err(errors.at(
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
        named.push(Variant {
            name: vname,
            table: t,
            metrics,
        });
    }
    if let Some(want) = only {
        let names: Vec<String> = named.iter().map(|n| n.name.clone()).collect();
        named.retain(|n| n.name == want);
        if named.is_empty() {
            return Err(errors.at(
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
    Ok(named)
}

/// Which variant an error names: given a field, the variant's name when the variant sets it.
type InVariant<'f, 'v> = &'f dyn Fn(Option<&str>) -> Option<&'v str>;

/// One variant's simulation: defaults <- file <- variant <- sets, deserialized, the
/// controller's model following the plant where the file does not set it, validated.
fn resolve_config<'i>(
    base: &Table<'i>,
    over: Table<'i>,
    sets: &[(&str, Value<'i>)],
    vn: Option<&str>,
    errors: &Errors<'_>,
    source_len: usize,
) -> Result<(SimConfig, Vec<Suspension>), ScenarioError> {
    // an error names the variant only when the field is one the variant sets
    let in_variant = |field: Option<&str>| field.and_then(|f| span_of(&over, f)).and(vn);
    let mut table = base.clone();
    merge(&mut table, over.clone());
    apply_sets(&mut table, sets, errors)?;
    let suspensions = take_suspensions(&mut table, &in_variant, errors)?;
    let mut config = deserialize_config(&table, source_len, &in_variant, errors)?;
    follow_plant_where_unwritten(&mut config, &table, errors);
    set_suspension_gains(&mut config, suspensions.clone());
    read_policy_file(&mut config, &table, &in_variant, errors)?;
    if let Err(e) = config.validate() {
        return Err(validation_error(&e, &table, &in_variant, errors));
    }
    Ok((config, suspensions))
}

/// A policy file as `examples/python/train_ppo.py` writes it.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PolicyFile {
    format: String,
    version: u32,
    action: wlv_ctrl::policy::ActionKind,
    every: u32,
    activation: wlv_ctrl::policy::Activation,
    widths: Vec<usize>,
    params: Vec<f32>,
    #[serde(default)]
    scale: Option<wlv_ctrl::policy::ActionScale>,
    /// How it was trained (free-form, for reports).
    #[serde(default)]
    #[allow(dead_code)]
    trained: Option<serde_json::Value>,
}

/// Reads `[policy] file` (relative to the scenario file's directory) into the policy's fields,
/// unless its `params` are written inline (as a resolved configuration holds them).
fn read_policy_file(
    config: &mut SimConfig,
    table: &Table<'_>,
    in_variant: InVariant<'_, '_>,
    errors: &Errors<'_>,
) -> Result<(), ScenarioError> {
    let Some(policy) = &mut config.policy else {
        return Ok(());
    };
    let (Some(file), true) = (policy.file.clone(), policy.params.is_empty()) else {
        return Ok(());
    };
    let path = match errors.path.parent() {
        Some(dir) if file.is_relative() => dir.join(&file),
        _ => file,
    };
    let field = "policy.file";
    let err = |m: String| {
        errors.at(
            in_variant(Some(field)),
            span_of(table, field),
            Some(field.into()),
            m,
        )
    };
    // a bundled scenario (named bare) finds its bundled policy when there is no such file
    let is_bundled = errors.path.components().count() == 1
        && bundled::find(&errors.path.to_string_lossy().replace(".toml", "")).is_some();
    let text = match std::fs::read_to_string(&path) {
        Ok(t) => t,
        Err(e) => match bundled::policy(&path.to_string_lossy()) {
            Some(t) if is_bundled => t.to_string(),
            _ => return Err(err(format!("cannot read `{}`: {e}", path.display()))),
        },
    };
    let read = policy_from_text(&path, &text).map_err(err)?;
    *policy = wlv_sim::PolicyConfig {
        file: policy.file.clone(),
        ..read
    };
    Ok(())
}

/// A policy file's policy (its text `text`; `path` names it in errors), checked: the JSON of
/// `examples/python/train_ppo.py`'s export, its network the shape of its action kind.
pub fn policy_from_text(path: &Path, text: &str) -> Result<wlv_sim::PolicyConfig, String> {
    let doc: PolicyFile = serde_json::from_str(text).map_err(|e| {
        format!(
            "`{}` is not a wlv policy file (JSON: format, version, action, every, activation, \
             widths, params): {e}",
            path.display()
        )
    })?;
    if doc.format != "wlv-policy" || doc.version != 1 {
        return Err(format!(
            "`{}`: format `{}` version {}: allowed format `wlv-policy` version 1",
            path.display(),
            doc.format,
            doc.version
        ));
    }
    let policy = wlv_sim::PolicyConfig {
        file: Some(path.to_path_buf()),
        action: doc.action,
        every: doc.every,
        activation: doc.activation,
        widths: doc.widths,
        params: doc.params,
        scale: doc.scale.unwrap_or_default(),
    };
    policy
        .mlp()
        .map_err(|e| format!("`{}`: {e}", path.display()))?;
    Ok(policy)
}

/// The policy file at `path`, read and checked ([`policy_from_text`]).
pub fn read_policy(path: &Path) -> Result<wlv_sim::PolicyConfig, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("cannot read `{}`: {e}", path.display()))?;
    policy_from_text(path, &text)
}

/// Writes the `--set`s into the merged table (the metrics window's are left for
/// [`resolve_metrics`]; the other non-simulation keys cannot be set).
fn apply_sets<'i>(
    table: &mut Table<'i>,
    sets: &[(&'i str, Value<'i>)],
    errors: &Errors<'_>,
) -> Result<(), ScenarioError> {
    for (k, v) in sets {
        let path: Vec<&str> = k.split('.').collect();
        if path.first().is_some_and(|p| META_KEYS.contains(p)) {
            if *k == "metrics" || k.starts_with("metrics.") {
                continue;
            }
            return Err(errors.at(
                None,
                Some(v.span()),
                Some((*k).into()),
                "cannot be set from the command line".into(),
            ));
        }
        set_path(table, &path, v.clone())
            .map_err(|m| errors.at(None, Some(v.span()), Some((*k).into()), m))?;
    }
    Ok(())
}

/// Takes the leg suspensions given as a natural frequency and a damping ratio out of the
/// table: each block's name, frequency (Hz) and damping ratio.
fn take_suspensions(
    table: &mut Table<'_>,
    in_variant: InVariant<'_, '_>,
    errors: &Errors<'_>,
) -> Result<Vec<(&'static str, f64, f64)>, ScenarioError> {
    // a leg suspension given as a natural frequency and a damping ratio: its kpz and kdz
    // follow the mass each leg carries (set by `set_suspension_gains`, once the plant is known)
    let mut suspensions = Vec::new();
    for block in ["vmc", "skyhook"] {
        if let Some((f, z)) = take_suspension(table, block, in_variant, errors)? {
            suspensions.push((block, f, z));
        }
    }
    Ok(suspensions)
}

/// Takes one block's natural frequency and damping ratio out of the table, checked: both or
/// neither, each in its range, and neither gain it sets written as well.
fn take_suspension(
    table: &mut Table<'_>,
    block: &str,
    in_variant: InVariant<'_, '_>,
    errors: &Errors<'_>,
) -> Result<Option<(f64, f64)>, ScenarioError> {
    let fk = format!("controller.{block}.natural_frequency_hz");
    let zk = format!("controller.{block}.damping_ratio");
    let (f, z) = (take_path(table, &fk), take_path(table, &zk));
    let (f, z) = match (f, z) {
        (None, None) => return Ok(None),
        (Some(f), Some(z)) => (f, z),
        (Some(v), None) | (None, Some(v)) => {
            return Err(errors.at(
                in_variant(Some(&fk)).or(in_variant(Some(&zk))),
                Some(v.span()),
                Some(fk.clone()),
                format!("goes with controller.{block}.damping_ratio: give both (or kpz and kdz)"),
            ))
        }
    };
    for (key, v, lo, hi) in [(&fk, &f, 0.0, 30.0), (&zk, &z, 0.0, 5.0)] {
        if !number(v.get_ref()).is_some_and(|x| x > lo && x <= hi) {
            return Err(errors.at(
                in_variant(Some(key)),
                Some(v.span()),
                Some(key.clone()),
                format!("allowed a number in ({lo}, {hi}]"),
            ));
        }
    }
    for gain in ["kpz", "kdz"] {
        let written = table::leaves_under(table, &format!("controller.{block}"))
            .into_iter()
            .find(|(path, span)| path == gain && errors.sources.locate(span) != Location::Default);
        if let Some((_, span)) = written {
            let key = format!("controller.{block}.{gain}");
            return Err(errors.at(
                in_variant(Some(&key)),
                Some(span),
                Some(key),
                format!("given with controller.{block}.natural_frequency_hz, which sets it: give one or the other"),
            ));
        }
    }
    let (Some(f), Some(z)) = (number(f.get_ref()), number(z.get_ref())) else {
        return Ok(None); // checked above
    };
    Ok(Some((f, z)))
}

/// The merged table deserialized into a configuration (not yet validated).
fn deserialize_config(
    table: &Table<'_>,
    source_len: usize,
    in_variant: InVariant<'_, '_>,
    errors: &Errors<'_>,
) -> Result<SimConfig, ScenarioError> {
    SimConfig::deserialize(toml::de::Deserializer::from(Spanned::new(
        0..source_len,
        table.clone(),
    )))
    .map_err(|e| {
        let (field, span) = locate_de_error(table, &e, "");
        errors.at(
            in_variant(field.as_deref()),
            span,
            field.clone(),
            e.message().to_string(),
        )
    })
}

/// Whether a field under `prefix` accepted by `is_key` was written (not a default).
fn written_under(
    table: &Table<'_>,
    prefix: &str,
    errors: &Errors<'_>,
    is_key: impl Fn(&str) -> bool,
) -> bool {
    table::leaves_under(table, prefix)
        .into_iter()
        .any(|(path, span)| is_key(&path) && errors.sources.locate(&span) != Location::Default)
}

/// The controller's model, the skyhook's supported mass and the height set point follow the
/// plant where the file does not write them.
fn follow_plant_where_unwritten(config: &mut SimConfig, table: &Table<'_>, errors: &Errors<'_>) {
    // the controller's model of the vehicle is the plant unless the file says otherwise
    // (so a sweep over leg lengths changes both)
    // (field by field: writing one field of `controller.geometry` keeps the others the plant's)
    for key in ["geometry", "joint_motor", "wheel_motor"] {
        let written: Vec<String> = table::leaves_under(table, &format!("controller.{key}"))
            .into_iter()
            .filter(|(_, span)| errors.sources.locate(span) != Location::Default)
            .map(|(path, _)| path)
            .collect();
        follow_plant(config, key, &written);
    }
    // the skyhook's weight feed-forward holds up the plant's mass (body, payload, thighs and
    // calves) unless written: exactly the old default, 62.4 kg, for the thesis's vehicle; a
    // study of a load the controller is not told of writes it (and marks it deliberate)
    let mass_written = written_under(table, "controller.skyhook", errors, |path| {
        path == "supported_mass_kg"
    });
    if !mass_written {
        config.controller.skyhook.supported_mass_kg = config.plant_supported_mass_kg() as f32;
    }
    // the height set point is the plant's stand height unless written (above the ground:
    // hip to wheel centre; in the world: to the ground under the wheels)
    let height_written = written_under(table, "setpoint", errors, |path| {
        path == "height_m" || path.starts_with("height_m")
    });
    if !height_written {
        let g = &config.plant.geometry;
        let h = match config.setpoint.height_reference {
            wlv_ctrl::HeightReference::Ground => g.stand_height_m,
            wlv_ctrl::HeightReference::World => g.stand_height_m + g.wheel_radius_m,
        };
        config.setpoint.height_m = wlv_sim::Signal::constant(h);
    }
}

/// Sets each suspension's kpz and kdz from its natural frequency and damping ratio.
fn set_suspension_gains(config: &mut SimConfig, suspensions: Vec<(&str, f64, f64)>) {
    // kpz = m w^2, kdz = 2 zeta m w, m the mass a leg carries in the controller's model
    for (block, f, z) in suspensions {
        let w = 2.0 * std::f64::consts::PI * f;
        let m = if block == "skyhook" {
            f64::from(config.controller.skyhook.supported_mass_kg) / 4.0
        } else {
            config.plant_supported_mass_kg() / 4.0
        };
        let (kpz, kdz) = ((m * w * w) as f32, (2.0 * z * m * w) as f32);
        let c = &mut config.controller;
        if block == "skyhook" {
            (c.skyhook.kpz, c.skyhook.kdz) = (kpz, kdz);
        } else {
            (c.vmc.kpz, c.vmc.kdz) = (kpz, kdz);
        }
    }
}

/// The validator's error as a scenario error, pointing at the field where it was written.
fn validation_error(
    e: &SimError,
    table: &Table<'_>,
    in_variant: InVariant<'_, '_>,
    errors: &Errors<'_>,
) -> ScenarioError {
    let (field, message) = match e {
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
    let span = field.as_deref().and_then(|f| span_of(table, f));
    errors.at(in_variant(field.as_deref()), span, field, message)
}

/// One variant's metrics window: file, then variant, then sets; each bound within the run.
fn resolve_metrics<'i>(
    file: Option<&Value<'i>>,
    over: Option<Table<'i>>,
    sets: &[(&str, Value<'i>)],
    vn: Option<&str>,
    errors: &Errors<'_>,
    duration_s: f64,
) -> Result<MetricsWindow, ScenarioError> {
    let mut mt = Table::new();
    if let Some(m) = file {
        if let DeValue::Table(t) = m.get_ref() {
            mt = t.clone();
        }
    }
    if let Some(m) = over {
        merge(&mut mt, m);
    }
    for (k, v) in sets {
        if let Some(rest) = k.strip_prefix("metrics.") {
            let path: Vec<&str> = rest.split('.').collect();
            set_path(&mut mt, &path, v.clone())
                .map_err(|m| errors.at(vn, Some(v.span()), Some((*k).into()), m))?;
        }
    }
    let metrics: MetricsWindow =
        MetricsWindow::deserialize(toml::de::Deserializer::from(Spanned::new(0..0, mt.clone())))
            .map_err(|e| {
                let (field, span) = locate_de_error(&mt, &e, "metrics");
                errors.at(
                    vn,
                    span,
                    field.or(Some("metrics".into())),
                    e.message().to_string(),
                )
            })?;
    for (f, v, lo, hi) in metrics.health.ranges() {
        if let Some(v) = v {
            if !(v.is_finite() && v >= lo && v <= hi) {
                let allowed = if hi == f64::MAX {
                    format!("{lo} or more")
                } else {
                    format!("{lo}..{hi}")
                };
                return Err(errors.at(
                    vn,
                    None,
                    Some(format!("metrics.health.{f}")),
                    format!("{v} is out of range: allowed {allowed}"),
                ));
            }
        }
    }
    for (f, v) in [
        ("from_s", metrics.from_s),
        ("to_s", metrics.to_s),
        ("settle_s", metrics.settle_s),
    ] {
        if let Some(v) = v {
            if !(v.is_finite() && v >= 0.0 && v <= duration_s) {
                return Err(errors.at(
                    vn,
                    None,
                    Some(format!("metrics.{f}")),
                    format!("{v} is out of range: allowed 0..duration_s ({duration_s} s)"),
                ));
            }
        }
    }
    Ok(metrics)
}

/// [`load`] from text already read.
pub fn from_text(
    path: &Path,
    text: String,
    sets: &[String],
    only: Option<&str>,
) -> Result<Scenario, ScenarioError> {
    let defaults = defaults_toml();
    let set_values = split_sets(path, sets)?;
    // one virtual source: file, defaults, then each set value
    let defaults_at = text.len() + 1;
    let mut at = defaults_at + defaults.len() + 1;
    let mut set_spans = Vec::new();
    for (_, v) in &set_values {
        set_spans.push(at);
        at += v.len() + 1;
    }
    let errors = Errors {
        path,
        sources: Sources {
            file: &text,
            defaults_at,
            sets: set_spans
                .iter()
                .copied()
                .zip(sets.iter().map(String::as_str))
                .collect(),
        },
    };

    let mut file = DeTable::parse(&text)
        .map_err(|e| errors.at(None, e.span(), None, e.message().to_string()))?
        .into_inner();
    let base_defaults = DeTable::parse(&defaults)
        .map_err(|e| errors.at(None, None, None, format!("internal: defaults: {e}")))?
        .into_inner();
    let mut base = shift_table(base_defaults, defaults_at);
    let parts = take_meta(&mut file, path, &errors)?;
    merge(&mut base, file);

    // the sets, parsed once
    let parsed_sets: Vec<(&str, Value<'_>)> = set_values
        .iter()
        .zip(&set_spans)
        .map(|((k, v), at)| {
            let value = DeValue::parse(v)
                .unwrap_or_else(|_| Spanned::new(0..v.len(), DeValue::String(v.as_str().into())));
            (k.as_str(), shift_value(value, *at))
        })
        .collect();

    let has_variants = !parts.variants.is_empty();
    let mut runs = Vec::new();
    for variant in named_variants(parts.variants, only, &errors)? {
        let vn = has_variants.then_some(variant.name.as_str());
        let (config, suspensions) =
            resolve_config(&base, variant.table, &parsed_sets, vn, &errors, text.len())?;
        let metrics = resolve_metrics(
            parts.metrics.as_ref(),
            variant.metrics,
            &parsed_sets,
            vn,
            &errors,
            config.duration_s,
        )?;
        runs.push(Run {
            variant: variant.name,
            config,
            metrics,
            suspensions,
        });
    }
    Ok(Scenario {
        name: parts.name,
        description: parts.description,
        text,
        overrides: sets.to_vec(),
        runs,
    })
}

/// Copies the plant's `key` (geometry or a motor) into the controller's f32 parameters, but
/// for the fields in `written` (dotted paths below `key`), which keep the file's values.
fn follow_plant(config: &mut SimConfig, key: &str, written: &[String]) {
    fn cast<A: Serialize, B: serde::de::DeserializeOwned>(a: &A) -> Option<B> {
        toml::Value::try_from(a).ok()?.try_into().ok()
    }
    /// `plant` with the `written` leaves taken from `model`.
    fn merged<P: Serialize, M: Serialize>(
        plant: &P,
        model: &M,
        written: &[String],
    ) -> Option<toml::Value> {
        let mut out = toml::Value::try_from(plant).ok()?;
        let model = toml::Value::try_from(model).ok()?;
        for path in written {
            let parts: Vec<&str> = path.split('.').collect();
            let mut from = &model;
            for p in &parts {
                from = from.get(p)?;
            }
            let (last, init) = parts.split_last()?;
            let mut to = &mut out;
            for p in init {
                to = to.get_mut(p)?;
            }
            *to.as_table_mut()?.get_mut(*last)? = from.clone();
        }
        Some(out)
    }
    let c = &mut config.controller;
    let p = &config.plant;
    match key {
        "geometry" => {
            if let Some(g) = merged(&p.geometry, &c.geometry, written).and_then(|v| cast(&v)) {
                c.geometry = g;
            }
        }
        "joint_motor" => {
            if let Some(m) = merged(&p.joint_motor, &c.joint_motor, written).and_then(|v| cast(&v))
            {
                c.joint_motor = m;
            }
        }
        "wheel_motor" => {
            if let Some(m) = merged(&p.wheel_motor, &c.wheel_motor, written).and_then(|v| cast(&v))
            {
                c.wheel_motor = m;
            }
        }
        _ => {}
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `TERRAIN_KINDS` says what the deserializer does: each kind's required fields are enough,
    /// each one of them is needed, and the optional ones are filled in.
    #[test]
    fn the_terrain_kinds_listed_are_what_deserializes() {
        for (kind, required, optional) in TERRAIN_KINDS {
            let text = format!("kind = \"{kind}\"\n{required}");
            let t: wlv_sim::Terrain = toml::from_str(&text)
                .unwrap_or_else(|e| panic!("{kind}: its required fields do not parse: {e}"));
            let full = toml::to_string(&t).unwrap();
            for field in optional {
                assert!(
                    full.lines().any(|l| l.starts_with(&format!("{field} ="))),
                    "{kind}: optional `{field}` not filled in: {full}"
                );
            }
            for (i, _) in required.lines().enumerate() {
                let without: Vec<&str> = required
                    .lines()
                    .enumerate()
                    .filter(|(j, _)| *j != i)
                    .map(|(_, l)| l)
                    .collect();
                let text = format!("kind = \"{kind}\"\n{}", without.join("\n"));
                assert!(
                    toml::from_str::<wlv_sim::Terrain>(&text).is_err(),
                    "{kind}: `{}` is listed as required but is not",
                    required.lines().nth(i).unwrap_or("")
                );
            }
        }
        let listed = terrain_kinds_toml();
        assert!(
            listed.contains("# edge_m = 0.005    # optional"),
            "{listed}"
        );
        assert!(listed.contains("[[terrain.patch]]"), "{listed}");
    }

    #[test]
    fn the_optional_tables_listed_are_the_defaults_and_parse_as_a_scenario() {
        let listed = optional_tables_toml();
        // uncommented, the listing is a valid file (the course given a waypoint list)
        let text: String = listed
            .lines()
            .skip_while(|l| !l.starts_with("# ["))
            .filter_map(|l| l.strip_prefix("# "))
            .map(|l| format!("{l}\n"))
            .collect();
        let text = text.replace("waypoints_m = []", "waypoints_m = [[0.0, 0.0], [2.0, 0.0]]");
        let cfg: SimConfig = toml::from_str(&text).unwrap_or_else(|e| panic!("{e}\n{text}"));
        let sup = cfg.supervisor.expect("a supervisor table");
        assert_eq!(sup.params, wlv_ctrl::SupervisorParams::default());
        assert_eq!(cfg.course.map(|c| c.laps), Some(1));
        assert_eq!(cfg.event.len(), 1);
        assert_eq!(cfg.event[0], wlv_sim::Event::default());
        // every supervisor parameter is named
        for field in ["max_tilt_rad", "astray_m", "astray_s", "blend_s"] {
            assert!(listed.contains(field), "{field} missing:\n{listed}");
        }
    }

    #[test]
    fn the_terrain_kinds_listing_names_its_optional_fields() {
        let listed = terrain_kinds_toml();
        assert!(
            listed.contains("# edge_m = 0.005    # optional"),
            "{listed}"
        );
        assert!(listed.contains("[[terrain.patch]]"), "{listed}");
    }
}

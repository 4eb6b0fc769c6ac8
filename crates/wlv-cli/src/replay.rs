//! Replays: a log's recorded controller inputs through the current wlv-ctrl, compared word by
//! word with the recorded outputs; firmware traces exported from logs, and a firmware's outputs
//! checked against the host's on the same trace.

use crate::{output, scenario, Error};
use anyhow::{anyhow, bail, Context, Result};
use std::path::Path;
use wlv_ctrl::trace::{
    decode_input, encode_output, output_is_f32, trace_header, trace_params, trace_records,
    trace_supervisor, TraceController, TraceSupervisor, INPUT_WORDS, MAX_TRACE_REQUESTS,
    OUTPUT_NAMES, OUTPUT_WORDS,
};
use wlv_ctrl::Params;
use wlv_sim::SupervisorConfig;

/// Largest difference per output word.
#[derive(Default, Clone, Copy, Debug)]
pub struct Diff {
    /// Steps at which it differed.
    pub steps: usize,
    /// Largest absolute difference.
    pub max_abs: f64,
    /// Largest difference in units in the last place (f32 words).
    pub max_ulp: u64,
    /// The wanted and the computed value where the difference was largest (the first step
    /// of that size), as numbers.
    pub at_max: (f64, f64),
    /// The step of that largest difference (0 = the first compared).
    pub at_step: usize,
    /// For an integer or flag word: every bit that differed at some step.
    pub bits: u32,
}

/// Distance in units in the last place between two f32s (bits ordered by sign and magnitude).
pub fn ulps(a: u32, b: u32) -> u64 {
    let key = |x: u32| -> i64 {
        if x & 0x8000_0000 != 0 {
            -i64::from(x & 0x7fff_ffff)
        } else {
            i64::from(x)
        }
    };
    key(a).abs_diff(key(b))
}

/// How a controller's outputs compare with the wanted ones, word by word.
#[derive(Clone, Debug)]
pub struct Comparison {
    /// Per output word.
    pub diffs: [Diff; OUTPUT_WORDS],
    /// Steps compared.
    pub steps: usize,
}

impl Default for Comparison {
    fn default() -> Self {
        Self {
            diffs: [Diff::default(); OUTPUT_WORDS],
            steps: 0,
        }
    }
}

impl Comparison {
    /// Adds one step.
    pub fn add(&mut self, got: &[u32; OUTPUT_WORDS], want: &[u32]) {
        let step = self.steps;
        self.steps += 1;
        for (i, (d, (&g, &w))) in self.diffs.iter_mut().zip(got.iter().zip(want)).enumerate() {
            if g == w {
                continue;
            }
            d.steps += 1;
            let (a, b, abs) = if output_is_f32(i) {
                let (a, b) = (f64::from(f32::from_bits(g)), f64::from(f32::from_bits(w)));
                let abs = (a - b).abs();
                d.max_ulp = d.max_ulp.max(ulps(g, w));
                (a, b, if abs.is_nan() { f64::INFINITY } else { abs })
            } else {
                d.bits |= g ^ w;
                let (a, b) = (f64::from(g), f64::from(w));
                (a, b, (a - b).abs())
            };
            if abs > d.max_abs || d.steps == 1 {
                d.max_abs = abs;
                d.at_max = (b, a);
                d.at_step = step;
            }
        }
    }

    /// Whether every word was the same at every step.
    pub fn identical(&self) -> bool {
        self.diffs.iter().all(|d| d.steps == 0)
    }

    /// The report: how many outputs differ and, for each, by how much.
    pub fn table(&self, what: &str) -> String {
        let differing: Vec<(usize, &Diff)> = self
            .diffs
            .iter()
            .enumerate()
            .filter(|(_, d)| d.steps > 0)
            .collect();
        let mut s = format!(
            "{what}: {} steps x {OUTPUT_WORDS} outputs compared: {} output(s) differ\n",
            self.steps,
            differing.len()
        );
        if !differing.is_empty() {
            s += &format!(
                "  {:<18} {:>15} {:>12} {:>11}   {}\n",
                "output", "steps differing", "largest by", "max ulp", "at step: wanted -> got"
            );
            for (i, d) in differing {
                let unit = OUTPUT_NAMES[i].rsplit('_').next().map_or("", |u| match u {
                    "nm" => " N m",
                    "s" => " s",
                    _ => "",
                });
                let (by, ulp, values) = if output_is_f32(i) {
                    (
                        format!("{}{unit}", num(d.max_abs)),
                        d.max_ulp.to_string(),
                        format!("{}: {} -> {}", d.at_step, num(d.at_max.0), num(d.at_max.1)),
                    )
                } else {
                    (
                        format!("bits {:#x}", d.bits),
                        "-".into(),
                        format!(
                            "{}: {:#x} -> {:#x}",
                            d.at_step, d.at_max.0 as u32, d.at_max.1 as u32
                        ),
                    )
                };
                s += &format!(
                    "  {:<18} {:>15} {:>12} {:>11}   {}\n",
                    OUTPUT_NAMES[i],
                    format!("{} of {}", d.steps, self.steps),
                    by,
                    ulp,
                    values
                );
            }
            s += "  (ulp: units in the last place, how many f32 values lie between the two at the\n   \
                  step where they are farthest apart; 1 is the smallest step a float can take, a\n   \
                  few are rounding (another compiler or FPU), millions a different computation;\n   \
                  a sign flip near zero counts every value on both sides of it. Flag words show\n   \
                  the bits that differed at any step.)\n";
        }
        s
    }
}

/// A value for the table: plain decimals where they read well, else scientific.
fn num(x: f64) -> String {
    if x == 0.0 || (1e-3..1e6).contains(&x.abs()) {
        format!("{x:.4}")
    } else {
        format!("{x:.3e}")
    }
}

/// One recorded control step: log time (ns), input words, output words.
pub type IoRecord = (u64, [u32; INPUT_WORDS], Vec<u32>);

/// The controller I/O records of a log, and the run's configuration.
pub fn read_log(path: &Path) -> Result<(Vec<IoRecord>, String)> {
    let bytes = std::fs::read(path).with_context(|| format!("cannot read {}", path.display()))?;
    read_log_bytes(&bytes, path)
}

/// [`read_log`] of a log already in memory; `path` names it in the errors.
pub fn read_log_bytes(bytes: &[u8], path: &Path) -> Result<(Vec<IoRecord>, String)> {
    // before the mcap crate reads anything: it trusts the lengths a file states
    crate::mcap_bounds::check(bytes)
        .map_err(|e| anyhow!("{}: damaged MCAP: {e}", path.display()))?;
    let summary = mcap::read::Summary::read(bytes)
        .map_err(|e| {
            anyhow!(
                "{}: not a readable MCAP file ({e}); truncated?",
                path.display()
            )
        })?
        .ok_or_else(|| {
            anyhow!(
                "{}: the MCAP has no summary section (not finished?)",
                path.display()
            )
        })?;
    let mut config = None;
    for idx in &summary.metadata_indexes {
        let m = mcap::read::metadata(bytes, idx)
            .map_err(|e| anyhow!("{}: metadata: {e}", path.display()))?;
        if m.name == "wlv.run" {
            config = m.metadata.get("config_toml").cloned();
        }
    }
    let config = config.ok_or_else(|| {
        anyhow!(
            "{}: no `wlv.run` metadata with the run's configuration: not a wlv log",
            path.display()
        )
    })?;
    if !summary
        .channels
        .values()
        .any(|c| c.topic == "/controller/io")
    {
        bail!(
            "{}: no /controller/io channel: record the log with `wlv run --log-controller-io`",
            path.display()
        );
    }
    let mut records = Vec::new();
    for m in mcap::MessageStream::new(bytes).map_err(|e| anyhow!("{}: {e}", path.display()))? {
        let m = m.map_err(|e| anyhow!("{}: damaged message data: {e}", path.display()))?;
        if m.channel.topic != "/controller/io" {
            continue;
        }
        let v: serde_json::Value = serde_json::from_slice(&m.data)
            .with_context(|| format!("{}: a /controller/io message is not JSON", path.display()))?;
        let words = |key: &str| -> Result<Vec<u32>> {
            v[key]
                .as_array()
                .ok_or_else(|| anyhow!("{}: /controller/io without `{key}`", path.display()))?
                .iter()
                .map(|x| {
                    x.as_u64()
                        .and_then(|x| u32::try_from(x).ok())
                        .ok_or_else(|| anyhow!("{}: bad word in `{key}`", path.display()))
                })
                .collect()
        };
        let input: [u32; INPUT_WORDS] = words("input")?.try_into().map_err(|_| {
            anyhow!(
                "{}: /controller/io input is not {INPUT_WORDS} words",
                path.display()
            )
        })?;
        let output = words("output")?;
        if output.len() != OUTPUT_WORDS {
            bail!(
                "{}: /controller/io output is not {OUTPUT_WORDS} words",
                path.display()
            );
        }
        records.push((m.log_time, input, output));
    }
    Ok((records, config))
}

/// What a trace file holds: the controller's parameters, its supervisor if the run had one,
/// and the input records.
pub type Trace = (
    Params<f32>,
    Option<TraceSupervisor>,
    Vec<[u32; INPUT_WORDS]>,
);

/// A firmware trace file: the controller's parameters, the supervisor and the input records.
pub fn read_trace(trace: &Path) -> Result<Trace> {
    let bytes = std::fs::read(trace).with_context(|| format!("cannot read {}", trace.display()))?;
    let records: Option<Vec<[u32; INPUT_WORDS]>> = trace_records(&bytes).map(Iterator::collect);
    let not_a_trace = || {
        anyhow!(
            "{}: not a wlv trace of file version {} (magic, version or length wrong)",
            trace.display(),
            wlv_ctrl::trace::TRACE_FILE_VERSION
        )
    };
    let records = records.ok_or_else(not_a_trace)?;
    let params = trace_params(&bytes).ok_or_else(|| {
        anyhow!(
            "{}: the parameters' words hold an unknown mode, source or flag",
            trace.display()
        )
    })?;
    let supervisor = trace_supervisor(&bytes).ok_or_else(|| {
        anyhow!(
            "{}: the supervisor's words hold an unknown flag or request, or too many",
            trace.display()
        )
    })?;
    Ok((params, supervisor, records))
}

/// The controller of a trace's parameters, under its supervisor if it has one.
fn trace_controller(
    trace: &Path,
    params: Params<f32>,
    supervisor: Option<TraceSupervisor>,
) -> Result<TraceController> {
    TraceController::new(params, supervisor)
        .map_err(|e| anyhow!("{}: parameters: {e}", trace.display()))
}

/// The host's commands for a trace, in the firmware's `C <step> <words>` format.
pub fn host_commands(trace: &Path) -> Result<Vec<String>> {
    let (params, supervisor, records) = read_trace(trace)?;
    let mut c = trace_controller(trace, params, supervisor)?;
    let mut lines = Vec::new();
    for (i, rec) in records.iter().enumerate() {
        let (s, sp) = decode_input(rec);
        let words: Vec<String> = encode_output(&c.step(&s, &sp))
            .iter()
            .map(|w| format!("{w:08x}"))
            .collect();
        lines.push(format!("C {i} {}", words.join(" ")));
    }
    Ok(lines)
}

/// The host's controller (of the trace's parameters) on a trace against a firmware's output
/// (`C <step> <words>` lines).
pub fn parity(trace: &Path, fw: &Path) -> Result<Comparison> {
    let (params, supervisor, records) = read_trace(trace)?;
    let text =
        std::fs::read_to_string(fw).with_context(|| format!("cannot read {}", fw.display()))?;
    let mut fw_out = Vec::new();
    for line in text.lines().filter(|l| l.starts_with("C ")) {
        let words: Result<Vec<u32>, _> = line
            .split_whitespace()
            .skip(2)
            .map(|w| u32::from_str_radix(w, 16))
            .collect();
        let words = words.map_err(|e| anyhow!("{}: bad line `{line}`: {e}", fw.display()))?;
        if words.len() != OUTPUT_WORDS {
            bail!(
                "{}: a line has {} words, expected {OUTPUT_WORDS}",
                fw.display(),
                words.len()
            );
        }
        fw_out.push(words);
    }
    if fw_out.len() != records.len() {
        bail!(
            "{}: {} output lines for {} trace records (did the firmware finish?)",
            fw.display(),
            fw_out.len(),
            records.len()
        );
    }
    let mut c = trace_controller(trace, params, supervisor)?;
    let mut cmp = Comparison::default();
    for (rec, want) in records.iter().zip(&fw_out) {
        let (s, sp) = decode_input(rec);
        cmp.add(&encode_output(&c.step(&s, &sp)), want);
    }
    Ok(cmp)
}

/// Writes the inputs recorded between `from_s` and `to_s` as a firmware trace, with the run's
/// controller parameters; returns the steps and bytes written.
///
/// A supervised run's trace carries its supervisor and the operator's requests at the records
/// that took them; it must then start before the first request (the supervisor starts
/// passive, as the run did).
pub fn export_trace(
    records: &[IoRecord],
    params: &Params<f32>,
    supervisor: Option<&SupervisorConfig>,
    from_s: f64,
    to_s: f64,
    out: &Path,
) -> Result<(usize, usize), Error> {
    let inside = |t: u64| {
        let t = t as f64 * 1e-9;
        t >= from_s - 1e-9 && t <= to_s + 1e-9
    };
    let first = records.iter().position(|(t, _, _)| inside(*t));
    let picked: Vec<&[u32; INPUT_WORDS]> = records
        .iter()
        .filter(|(t, _, _)| inside(*t))
        .map(|(_, i, _)| i)
        .collect();
    let (Some(first), false) = (first, picked.is_empty()) else {
        return Err(Error::input(anyhow!(
            "no control steps between {from_s} s and {to_s} s"
        )));
    };
    let supervisor = match supervisor {
        Some(config) => Some(trace_requests(records, first, picked.len(), config)?),
        None => None,
    };
    let mut bytes = trace_header(picked.len() as u32, params, supervisor.as_ref()).to_vec();
    for rec in &picked {
        bytes.extend(rec.iter().flat_map(|w| w.to_le_bytes()));
    }
    output::write_atomic(out, &bytes).map_err(Error::run)?;
    Ok((picked.len(), bytes.len()))
}

/// The supervisor of a run as a trace carries it: its parameters, and each request at the
/// index (counted from record `first`, `count` records) of the record whose step took it,
/// found as the simulation's supervised controller does (a request at `t` goes to the first
/// step whose time, the sum of the steps' `dt` before it, reaches `t`).
pub fn trace_requests(
    records: &[IoRecord],
    first: usize,
    count: usize,
    config: &SupervisorConfig,
) -> Result<TraceSupervisor, Error> {
    let mut sup = TraceSupervisor::new(config.params);
    let (mut next, mut time_s) = (0, 0.0f64);
    for (k, (_, input, _)) in records.iter().enumerate().take(first + count) {
        let mut request = None;
        while let Some((t, r)) = config.requests.get(next) {
            if *t > time_s + 1e-9 {
                break;
            }
            request = Some((*t, *r));
            next += 1;
        }
        if let Some((t, r)) = request {
            if k < first {
                return Err(Error::input(anyhow!(
                    "the supervisor's request at {t} s comes before the trace's first step: \
                     start the trace at or before it (--from-s 0)"
                )));
            }
            let at = u32::try_from(k - first).unwrap_or(u32::MAX);
            if !sup.push(at, r) {
                return Err(Error::input(anyhow!(
                    "more than {MAX_TRACE_REQUESTS} supervisor requests in the trace's window"
                )));
            }
        }
        time_s += f64::from(decode_input(input).0.dt_s);
    }
    Ok(sup)
}

/// The controller parameters of a log's configuration `config`, with `sets` applied (`label`
/// names it in errors).
pub fn log_params(config: String, sets: &[String], label: &Path) -> Result<Params<f32>, Error> {
    Ok(log_controller(config, sets, label)?.0)
}

/// The controller parameters and the supervisor (if the run had one) of a log's configuration.
pub fn log_controller(
    config: String,
    sets: &[String],
    label: &Path,
) -> Result<(Params<f32>, Option<SupervisorConfig>), Error> {
    let s = scenario::from_text(label, config, sets, None).map_err(Error::input)?;
    s.runs
        .first()
        .map(|r| (r.config.controller, r.config.supervisor.clone()))
        .ok_or_else(|| Error::input(anyhow!("no run in the log's configuration")))
}

/// Feeds the recorded inputs through the run's controller (its configuration `config`, as the
/// log holds it, with `sets` applied; `label` names it in errors) and compares its outputs with
/// the recorded ones.
pub fn replay(
    records: &[IoRecord],
    config: String,
    sets: &[String],
    label: &Path,
) -> Result<Comparison, Error> {
    let (params, supervisor) = log_controller(config, sets, label)?;
    let supervisor = match &supervisor {
        Some(config) => Some(trace_requests(records, 0, records.len(), config)?),
        None => None,
    };
    let mut c =
        TraceController::new(params, supervisor).map_err(|e| Error::input(anyhow!("{e}")))?;
    let mut cmp = Comparison::default();
    for (_, input, want) in records {
        let (s, sp) = decode_input(input);
        cmp.add(&encode_output(&c.step(&s, &sp)), want);
    }
    Ok(cmp)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_says_what_differed_by_how_much_and_where() {
        let want = [0u32; OUTPUT_WORDS];
        let mut c = Comparison::default();
        c.add(&[0; OUTPUT_WORDS], &want);
        // step 1: fl_knee_nm 2.5 N m instead of 0; torque_limited with bit 2 set
        let mut got = [0u32; OUTPUT_WORDS];
        got[1] = 2.5f32.to_bits();
        got[12] = 0b100;
        c.add(&got, &want);
        // step 2: fl_knee_nm one float above 0
        got[1] = 1;
        got[12] = 0;
        c.add(&got, &want);
        assert!(!c.identical());
        let d = c.diffs[1];
        assert_eq!((d.steps, d.at_step, d.at_max), (2, 1, (0.0, 2.5)));
        assert_eq!(d.max_ulp, u64::from(2.5f32.to_bits()));
        assert_eq!(c.diffs[12].bits, 0b100);
        let t = c.table("test");
        assert!(
            t.contains("test: 3 steps x 30 outputs compared: 2 output(s) differ"),
            "{t}"
        );
        let knee = t
            .lines()
            .find(|l| l.trim_start().starts_with("fl_knee_nm"))
            .unwrap();
        assert!(
            knee.contains("2 of 3") && knee.contains("2.5000 N m"),
            "{knee}"
        );
        assert!(knee.contains("1: 0.0000 -> 2.5000"), "{knee}");
        let flags = t
            .lines()
            .find(|l| l.trim_start().starts_with("torque_limited"))
            .unwrap();
        assert!(
            flags.contains("bits 0x4") && flags.contains("1: 0x0 -> 0x4"),
            "{flags}"
        );
        assert!(t.contains("ulp: units in the last place"), "{t}");
    }

    #[test]
    fn the_largest_difference_is_kept_with_its_first_step() {
        let mut want = [0u32; OUTPUT_WORDS];
        want[0] = 1f32.to_bits();
        want[12] = 0b0110;
        want[18] = 0.5f32.to_bits();
        let mut c = Comparison::default();
        // fl_hip_nm wanted 1.0: got 1.5, 3.0, 1.25, 3.0 (the largest, 2.0, first at step 1);
        // torque_limited wanted 0b0110: got 0b0100 (bit 1 differs, by 2); fl_hip_over_s wanted
        // 0.5 s: got 0.75 at step 2
        for (step, hip) in [1.5f32, 3.0, 1.25, 3.0].into_iter().enumerate() {
            let mut got = want;
            got[0] = hip.to_bits();
            got[12] = 0b0100;
            if step == 2 {
                got[18] = 0.75f32.to_bits();
            }
            c.add(&got, &want);
        }
        let d = c.diffs[0];
        assert_eq!(
            (d.steps, d.max_abs, d.at_step, d.at_max),
            (4, 2.0, 1, (1.0, 3.0))
        );
        let flags = c.diffs[12];
        assert_eq!((flags.bits, flags.max_abs, flags.at_step), (0b0010, 2.0, 0));
        let t = c.table("test");
        let over = t
            .lines()
            .find(|l| l.trim_start().starts_with("fl_hip_over_s"))
            .unwrap();
        assert!(
            over.contains("0.2500 s") && over.contains("2: 0.5000 -> 0.7500"),
            "{over}"
        );
    }

    #[test]
    fn ulps_count_the_floats_between() {
        assert_eq!(ulps(1f32.to_bits(), 1f32.to_bits()), 0);
        assert_eq!(ulps(1f32.to_bits(), 1f32.to_bits() + 1), 1);
        // +0 and -0 are the same place; the smallest floats on either side are 2 apart
        assert_eq!(ulps(0, 0x8000_0000), 0);
        assert_eq!(ulps(1, 0x8000_0001), 2);
    }
}

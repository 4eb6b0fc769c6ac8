//! Replays: a log's recorded inputs through the current robot software (wlv-ctrl's
//! [`Robot`](wlv_ctrl::Robot)), compared word by word with the recorded outputs; firmware
//! traces exported from logs, and a firmware's outputs checked against the host's on the same
//! trace.

use crate::{output, scenario, Error};
use anyhow::{anyhow, bail, Context, Result};
use std::path::Path;
use wlv_ctrl::policy::Learned;
use wlv_ctrl::trace::{
    decode_input, decode_robot_input, encode_output, encode_robot_input, output_is_f32,
    trace_header, trace_records, trace_robot, trace_robot_with, PolicyHeader, INPUT_WORDS,
    OPERATOR_WORDS, OUTPUT_NAMES, OUTPUT_WORDS, POLICY_HEADER_WORDS, ROBOT_INPUT_WORDS,
    SENSOR_WORDS,
};
use wlv_ctrl::{OnBoard, Request, RobotInput};
use wlv_sim::{OperatorRequests, PolicyConfig, SimConfig};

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

/// One recorded control step.
#[derive(Clone, Debug, PartialEq)]
pub struct IoRecord {
    /// Log time, ns.
    pub t_ns: u64,
    /// The controller's input: the sensors and the set point it was given.
    pub input: [u32; INPUT_WORDS],
    /// What the operator gave the robot: its set point, the request, a pose fix (logs of
    /// record layout 3 on; older logs have none).
    pub operator: Option<[u32; OPERATOR_WORDS]>,
    /// The command.
    pub output: Vec<u32>,
}

/// The controller I/O records of a log, and the run's configuration.
pub fn read_log(path: &Path) -> Result<(Vec<IoRecord>, String)> {
    let bytes = std::fs::read(path).with_context(|| format!("cannot read {}", path.display()))?;
    read_log_bytes(&bytes, path)
}

/// [`read_log`] of a log already in memory; `path` names it in the errors.
pub fn read_log_bytes(bytes: &[u8], path: &Path) -> Result<(Vec<IoRecord>, String)> {
    let summary = read_summary(bytes, path)?;
    let config = run_config(bytes, &summary, path)?;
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
        records.push(io_record(&m.data, m.log_time, path)?);
    }
    Ok((records, config))
}

/// The MCAP's summary section, its stated lengths checked first.
fn read_summary(bytes: &[u8], path: &Path) -> Result<mcap::read::Summary> {
    // before the mcap crate reads anything: it trusts the lengths a file states
    crate::mcap_bounds::check(bytes)
        .map_err(|e| anyhow!("{}: damaged MCAP: {e}", path.display()))?;
    mcap::read::Summary::read(bytes)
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
        })
}

/// The run's configuration, from the log's `wlv.run` metadata.
fn run_config(bytes: &[u8], summary: &mcap::read::Summary, path: &Path) -> Result<String> {
    let mut config = None;
    for idx in &summary.metadata_indexes {
        let m = mcap::read::metadata(bytes, idx)
            .map_err(|e| anyhow!("{}: metadata: {e}", path.display()))?;
        if m.name == "wlv.run" {
            config = m.metadata.get("config_toml").cloned();
        }
    }
    config.ok_or_else(|| {
        anyhow!(
            "{}: no `wlv.run` metadata with the run's configuration: not a wlv log",
            path.display()
        )
    })
}

/// One `/controller/io` message (its JSON `data`, logged at `t_ns`) as a record, its word
/// counts checked.
fn io_record(data: &[u8], t_ns: u64, path: &Path) -> Result<IoRecord> {
    let v: serde_json::Value = serde_json::from_slice(data)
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
    let operator = match v.get("operator") {
        None => None,
        Some(_) => Some(words("operator")?.try_into().map_err(|_| {
            anyhow!(
                "{}: /controller/io operator is not {OPERATOR_WORDS} words",
                path.display()
            )
        })?),
    };
    Ok(IoRecord {
        t_ns,
        input,
        operator,
        output,
    })
}

/// The software of a firmware trace: its robot, with a learned policy on top.
type TraceSoftware = Box<dyn OnBoard<f32> + Send>;

/// A firmware trace file's software (at its start, with the policy of the policy file
/// `policy` on top if one is given) and its records.
pub fn read_trace(
    trace: &Path,
    policy: Option<&Path>,
) -> Result<(TraceSoftware, Vec<RobotInput<f32>>)> {
    let bytes = std::fs::read(trace).with_context(|| format!("cannot read {}", trace.display()))?;
    let in_trace = |e| anyhow!("{}: {e}", trace.display());
    let robot: TraceSoftware = match policy {
        Some(path) => {
            let p = read_policy_words(path)?;
            let mlp = p.mlp().map_err(|e| anyhow!("{}: {e}", path.display()))?;
            Box::new(
                trace_robot_with(&bytes, |c, v| {
                    Learned::new(c, mlp, p.action, p.scale, p.every, v)
                })
                .map_err(in_trace)?,
            )
        }
        None => Box::new(trace_robot(&bytes).map_err(in_trace)?),
    };
    let records = trace_records(&bytes).ok_or_else(|| {
        anyhow!(
            "{}: not a whole wlv trace (its length is not its header's record count)",
            trace.display()
        )
    })?;
    let mut inputs = Vec::new();
    for (i, words) in records.enumerate() {
        inputs.push(decode_robot_input(&words).ok_or_else(|| {
            anyhow!(
                "{}: record {i} holds an unknown request or pose-fix flag",
                trace.display()
            )
        })?);
    }
    Ok((robot, inputs))
}

/// A policy as the MCU reads it: the header's words ([`PolicyHeader`]), then the parameters'
/// f32 bits, little-endian.
pub fn policy_words(policy: &PolicyConfig) -> Result<Vec<u8>> {
    policy.mlp().map_err(|e| anyhow!("{e}"))?;
    let mut widths = [0; wlv_ctrl::policy::MAX_LAYERS + 1];
    widths[..policy.widths.len()].copy_from_slice(&policy.widths);
    let header = PolicyHeader {
        kind: policy.action,
        every: policy.every,
        activation: policy.activation,
        widths,
        width_count: policy.widths.len(),
        scale: policy.scale,
    };
    let words = header
        .encode()
        .into_iter()
        .chain(policy.params.iter().map(|p| p.to_bits()));
    Ok(words.flat_map(u32::to_le_bytes).collect())
}

/// A policy file of [`policy_words`]'s layout.
pub fn read_policy_words(path: &Path) -> Result<PolicyConfig> {
    let bytes = std::fs::read(path).with_context(|| format!("cannot read {}", path.display()))?;
    let word = |i: usize| {
        bytes
            .get(4 * i..4 * i + 4)
            .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    };
    let mut head = [0u32; POLICY_HEADER_WORDS];
    for (i, slot) in head.iter_mut().enumerate() {
        *slot = word(i).unwrap_or(0);
    }
    let not_one = || {
        anyhow!(
            "{}: not a wlv policy of layout version {} (its header or length is wrong)",
            path.display(),
            wlv_ctrl::trace::POLICY_VERSION
        )
    };
    let header = PolicyHeader::decode(&head).ok_or_else(not_one)?;
    if bytes.len() != 4 * (POLICY_HEADER_WORDS + header.params()) {
        return Err(not_one());
    }
    let params = (POLICY_HEADER_WORDS..POLICY_HEADER_WORDS + header.params())
        .map(|i| f32::from_bits(word(i).unwrap_or(0)))
        .collect();
    Ok(PolicyConfig {
        file: Some(path.to_path_buf()),
        action: header.kind,
        every: header.every,
        activation: header.activation,
        widths: header.widths().to_vec(),
        params,
        scale: header.scale,
    })
}

/// The host's commands for a trace (with the policy file `policy` on top), in the firmware's
/// `C <step> <words>` format.
pub fn host_commands(trace: &Path, policy: Option<&Path>) -> Result<Vec<String>> {
    let (mut robot, inputs) = read_trace(trace, policy)?;
    let mut lines = Vec::new();
    for (i, input) in inputs.iter().enumerate() {
        let words: Vec<String> = encode_output(&robot.step(input).command)
            .iter()
            .map(|w| format!("{w:08x}"))
            .collect();
        lines.push(format!("C {i} {}", words.join(" ")));
    }
    Ok(lines)
}

/// The host's software (of the trace's header, with the policy file `policy` on top) on a
/// trace against a firmware's output (`C <step> <words>` lines).
pub fn parity(trace: &Path, policy: Option<&Path>, fw: &Path) -> Result<Comparison> {
    let (mut robot, inputs) = read_trace(trace, policy)?;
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
    if fw_out.len() != inputs.len() {
        bail!(
            "{}: {} output lines for {} trace records (did the firmware finish?)",
            fw.display(),
            fw_out.len(),
            inputs.len()
        );
    }
    let mut cmp = Comparison::default();
    for (input, want) in inputs.iter().zip(&fw_out) {
        cmp.add(&encode_output(&robot.step(input).command), want);
    }
    Ok(cmp)
}

/// What the robot's software was given at each recorded step, and whether that is its whole
/// input: a log of record layout 3 on holds the operator's words (set point, request, pose
/// fix), so the whole software (guidance included) can be replayed; an older log holds only the
/// controller's input (the set point guidance gave it), so the software is replayed without its
/// course, with the supervisor's requests found from the run's configuration as the simulation
/// delivers them.
pub fn robot_inputs(records: &[IoRecord], config: &SimConfig) -> (Vec<RobotInput<f32>>, bool) {
    let whole = records.iter().all(|r| r.operator.is_some());
    let mut requests = OperatorRequests::new(config.supervisor.as_ref());
    let inputs = records
        .iter()
        .map(|r| {
            let (sensors, setpoint) = decode_input(&r.input);
            let by_time = requests.next(sensors.dt_s);
            let operator = r.operator.filter(|_| whole).and_then(|op| {
                let mut words = [0u32; ROBOT_INPUT_WORDS];
                words[..SENSOR_WORDS].copy_from_slice(&r.input[..SENSOR_WORDS]);
                words[SENSOR_WORDS..].copy_from_slice(&op);
                decode_robot_input(&words)
            });
            operator.unwrap_or(RobotInput {
                sensors,
                setpoint,
                request: by_time,
                pose_fix: None,
            })
        })
        .collect();
    (inputs, whole)
}

/// The run's software at its start: the thesis's controller of `config` (with its learned
/// policy on top if it has one), under its supervisor, and driving its course when `whole`
/// (see [`robot_inputs`]).
pub fn log_robot(config: &SimConfig, whole: bool) -> Result<Box<dyn OnBoard<f32> + Send>, Error> {
    let config = if whole {
        config.clone()
    } else {
        SimConfig {
            course: None,
            ..config.clone()
        }
    };
    wlv_sim::thesis_robot(&config).map_err(|e| Error::input(anyhow!("{e}")))
}

/// Writes the inputs recorded between `from_s` and `to_s` as a firmware trace, with the run's
/// software (its controller, supervisor and course); returns the steps and bytes written.
///
/// The software starts as the run's did (the supervisor passive, dead reckoning at the course's
/// start): a trace that begins after an operator's request is refused, and one of a course
/// run starts where the vehicle was, not where dead reckoning starts, unless it begins at 0.
pub fn export_trace(
    records: &[IoRecord],
    config: &SimConfig,
    from_s: f64,
    to_s: f64,
    out: &Path,
) -> Result<(usize, usize), Error> {
    let inside = |t: u64| {
        let t = t as f64 * 1e-9;
        t >= from_s - 1e-9 && t <= to_s + 1e-9
    };
    let first = records.iter().position(|r| inside(r.t_ns));
    let (inputs, whole) = robot_inputs(records, config);
    let picked: Vec<&RobotInput<f32>> = inputs
        .iter()
        .zip(records)
        .filter(|(_, r)| inside(r.t_ns))
        .map(|(i, _)| i)
        .collect();
    let (Some(first), false) = (first, picked.is_empty()) else {
        return Err(Error::input(anyhow!(
            "no control steps between {from_s} s and {to_s} s"
        )));
    };
    if let Some(k) = inputs[..first]
        .iter()
        .position(|i| i.request != Request::None)
    {
        let t = records[k].t_ns as f64 * 1e-9;
        return Err(Error::input(anyhow!(
            "the supervisor's request at {t} s comes before the trace's first step: start the \
             trace at or before it (--from-s 0)"
        )));
    }
    let supervisor = config.supervisor.as_ref().map(|s| s.params);
    let course = if whole {
        wlv_sim::course_plan(config).map_err(|e| Error::input(anyhow!("{e}")))?
    } else {
        None
    };
    let params = config.controller;
    let count = u32::try_from(picked.len()).unwrap_or(u32::MAX);
    let mut bytes = trace_header(count, &params, supervisor.as_ref(), course.as_ref()).to_vec();
    for input in &picked {
        bytes.extend(
            encode_robot_input(input)
                .iter()
                .flat_map(|w| w.to_le_bytes()),
        );
    }
    output::write_atomic(out, &bytes).map_err(Error::run)?;
    Ok((picked.len(), bytes.len()))
}

/// The run's configuration as a log holds it (`config`, the resolved TOML), with `sets`
/// applied (`label` names it in errors).
pub fn log_config(config: String, sets: &[String], label: &Path) -> Result<SimConfig, Error> {
    let s = scenario::from_text(label, config, sets, None).map_err(Error::input)?;
    s.runs
        .first()
        .map(|r| r.config.clone())
        .ok_or_else(|| Error::input(anyhow!("no run in the log's configuration")))
}

/// Feeds the recorded inputs through the run's software (its configuration `config`, as the
/// log holds it, with `sets` applied; `label` names it in errors) and compares its outputs with
/// the recorded ones.
pub fn replay(
    records: &[IoRecord],
    config: String,
    sets: &[String],
    label: &Path,
) -> Result<Comparison, Error> {
    let config = log_config(config, sets, label)?;
    let (inputs, whole) = robot_inputs(records, &config);
    let mut robot = log_robot(&config, whole)?;
    let mut cmp = Comparison::default();
    for (input, r) in inputs.iter().zip(records) {
        cmp.add(&encode_output(&robot.step(input).command), &r.output);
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

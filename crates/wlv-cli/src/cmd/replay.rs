//! `wlv replay`: feed a log's recorded controller inputs through the current wlv-ctrl and report
//! how its outputs differ from the recorded ones; export the inputs as a firmware trace; check a
//! firmware's outputs against the host's on the same trace.

use crate::{output, scenario, Failure};
use anyhow::{anyhow, bail, Context, Result};
use clap::Args;
use std::path::{Path, PathBuf};
use wlv_ctrl::trace::{
    decode_input, encode_output, output_is_f32, trace_header, trace_records, INPUT_WORDS,
    OUTPUT_NAMES, OUTPUT_WORDS,
};
use wlv_ctrl::{Controller, Params};

/// Arguments of `wlv replay`.
#[derive(Args, Debug)]
pub struct ReplayArgs {
    /// A log written with `wlv run --log-controller-io`.
    log: Option<PathBuf>,
    /// Change the controller before replaying, e.g. `--set controller.vmc.kpz=6000`.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    sets: Vec<String>,
    /// Write the recorded inputs as a firmware trace instead of replaying.
    #[arg(long, value_name = "FILE")]
    export_trace: Option<PathBuf>,
    /// With --export-trace: first instant to export, s.
    #[arg(long, default_value_t = 0.0)]
    from_s: f64,
    /// With --export-trace: last instant to export, s.
    #[arg(long, default_value_t = f64::INFINITY)]
    to_s: f64,
    /// Parity check: a trace file (run through the default controller on the host) ...
    #[arg(long, value_name = "FILE")]
    trace: Option<PathBuf>,
    /// With --trace: print the host's commands in the firmware's format instead of comparing.
    #[arg(long, requires = "trace")]
    print_commands: bool,
    /// ... against a firmware's output (`C <step> <30 hex words>` lines).
    #[arg(long, value_name = "FILE", requires = "trace")]
    compare: Option<PathBuf>,
}

/// Largest difference per output word.
#[derive(Default, Clone, Copy)]
struct Diff {
    steps: usize,
    max_abs: f64,
    max_ulp: u64,
}

/// Distance in units in the last place between two f32s (bits ordered by sign and magnitude).
fn ulps(a: u32, b: u32) -> u64 {
    let key = |x: u32| -> i64 {
        if x & 0x8000_0000 != 0 {
            -i64::from(x & 0x7fff_ffff)
        } else {
            i64::from(x)
        }
    };
    key(a).abs_diff(key(b))
}

fn compare_words(diffs: &mut [Diff; OUTPUT_WORDS], got: &[u32; OUTPUT_WORDS], want: &[u32]) {
    for (i, (d, (&g, &w))) in diffs.iter_mut().zip(got.iter().zip(want)).enumerate() {
        if g == w {
            continue;
        }
        d.steps += 1;
        if output_is_f32(i) {
            let (a, b) = (f64::from(f32::from_bits(g)), f64::from(f32::from_bits(w)));
            let abs = (a - b).abs();
            d.max_abs = d
                .max_abs
                .max(if abs.is_nan() { f64::INFINITY } else { abs });
            d.max_ulp = d.max_ulp.max(ulps(g, w));
        } else {
            d.max_abs = d.max_abs.max((f64::from(g) - f64::from(w)).abs());
        }
    }
}

fn report(diffs: &[Diff; OUTPUT_WORDS], steps: usize, what: &str) -> bool {
    let differing: Vec<(usize, &Diff)> = diffs
        .iter()
        .enumerate()
        .filter(|(_, d)| d.steps > 0)
        .collect();
    println!(
        "{what}: {steps} steps x {OUTPUT_WORDS} outputs compared: {} output(s) differ",
        differing.len()
    );
    if !differing.is_empty() {
        println!(
            "  {:<18} {:>8} {:>14} {:>12}",
            "output", "steps", "max |diff|", "max ulp"
        );
        for (i, d) in differing {
            println!(
                "  {:<18} {:>8} {:>14.6e} {:>12}",
                OUTPUT_NAMES[i], d.steps, d.max_abs, d.max_ulp
            );
        }
    }
    diffs.iter().all(|d| d.steps == 0)
}

/// One recorded control step: log time (ns), input words, output words.
type IoRecord = (u64, [u32; INPUT_WORDS], Vec<u32>);

/// The controller I/O records of a log, and the run's configuration.
fn read_log(path: &Path) -> Result<(Vec<IoRecord>, String)> {
    let bytes = std::fs::read(path).with_context(|| format!("cannot read {}", path.display()))?;
    let summary = mcap::read::Summary::read(&bytes)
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
        let m = mcap::read::metadata(&bytes, idx)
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
    for m in mcap::MessageStream::new(&bytes).map_err(|e| anyhow!("{}: {e}", path.display()))? {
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

fn read_trace(trace: &Path) -> Result<Vec<[u32; INPUT_WORDS]>> {
    let bytes = std::fs::read(trace).with_context(|| format!("cannot read {}", trace.display()))?;
    let records: Option<Vec<[u32; INPUT_WORDS]>> = trace_records(&bytes).map(Iterator::collect);
    records.ok_or_else(|| {
        anyhow!(
            "{}: not a wlv trace (magic, version or length wrong)",
            trace.display()
        )
    })
}

/// The host's commands for a trace, in the firmware's `C <step> <words>` format.
fn print_commands(trace: &Path) -> Result<()> {
    let mut c = Controller::new(Params::<f32>::default()).map_err(|e| anyhow!("{e}"))?;
    for (i, rec) in read_trace(trace)?.iter().enumerate() {
        let (s, sp) = decode_input(rec);
        let words: Vec<String> = encode_output(&c.step(&s, &sp))
            .iter()
            .map(|w| format!("{w:08x}"))
            .collect();
        println!("C {i} {}", words.join(" "));
    }
    Ok(())
}

fn parity(trace: &Path, fw: &Path) -> Result<bool> {
    let records = read_trace(trace)?;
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
    let mut c = Controller::new(Params::<f32>::default()).map_err(|e| anyhow!("{e}"))?;
    let mut diffs = [Diff::default(); OUTPUT_WORDS];
    for (rec, want) in records.iter().zip(&fw_out) {
        let (s, sp) = decode_input(rec);
        let got = encode_output(&c.step(&s, &sp));
        compare_words(&mut diffs, &got, want);
    }
    Ok(report(&diffs, records.len(), "host vs firmware"))
}

/// Runs `wlv replay`.
pub fn run(args: &ReplayArgs) -> Result<(), Failure> {
    if let (Some(trace), true) = (&args.trace, args.print_commands) {
        return print_commands(trace).map_err(Failure::input);
    }
    if let (Some(trace), None) = (&args.trace, &args.compare) {
        return Err(Failure::input(anyhow!(
            "--trace {}: give --compare FILE or --print-commands",
            trace.display()
        )));
    }
    if let (Some(trace), Some(fw)) = (&args.trace, &args.compare) {
        let same = parity(trace, fw).map_err(Failure::input)?;
        return if same {
            Ok(())
        } else {
            Err(Failure {
                code: 1,
                error: anyhow!("the firmware's outputs differ from the host's"),
            })
        };
    }
    let log = args
        .log
        .as_ref()
        .ok_or_else(|| Failure::input(anyhow!("give a log (or --trace with --compare)")))?;
    let (records, config) = read_log(log).map_err(Failure::input)?;
    if records.is_empty() {
        return Err(Failure::input(anyhow!(
            "{}: /controller/io has no messages",
            log.display()
        )));
    }
    if let Some(out) = &args.export_trace {
        let picked: Vec<&[u32; INPUT_WORDS]> = records
            .iter()
            .filter(|(t, _, _)| {
                let t = *t as f64 * 1e-9;
                t >= args.from_s - 1e-9 && t <= args.to_s + 1e-9
            })
            .map(|(_, i, _)| i)
            .collect();
        if picked.is_empty() {
            return Err(Failure::input(anyhow!(
                "no control steps between {} s and {} s",
                args.from_s,
                args.to_s
            )));
        }
        let mut bytes = trace_header(picked.len() as u32).to_vec();
        for rec in &picked {
            bytes.extend(rec.iter().flat_map(|w| w.to_le_bytes()));
        }
        output::write_atomic(out, &bytes).map_err(|e| Failure { code: 1, error: e })?;
        println!(
            "wrote {} control steps ({} bytes) to {}",
            picked.len(),
            bytes.len(),
            out.display()
        );
        return Ok(());
    }
    // the run's controller, as configured then, with any changes asked now
    let label = log.with_extension("config.toml");
    let s = scenario::from_text(&label, config, &args.sets, None).map_err(Failure::input)?;
    let params = s
        .runs
        .first()
        .map(|r| r.config.controller)
        .ok_or_else(|| Failure::input(anyhow!("no run in the log's configuration")))?;
    let mut c = Controller::new(params).map_err(|e| Failure::input(anyhow!("{e}")))?;
    let mut diffs = [Diff::default(); OUTPUT_WORDS];
    for (_, input, want) in &records {
        let (s, sp) = decode_input(input);
        let got = encode_output(&c.step(&s, &sp));
        compare_words(&mut diffs, &got, want);
    }
    if report(&diffs, records.len(), &format!("{}", log.display())) {
        Ok(())
    } else {
        Err(Failure {
            code: 1,
            error: anyhow!("the controller's outputs differ from the recorded ones"),
        })
    }
}

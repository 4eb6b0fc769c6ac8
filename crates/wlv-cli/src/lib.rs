//! # wlv-cli
//!
//! The library behind the `wlv` command: everything between a scenario file and the files a
//! run leaves behind, usable from a Rust program of your own.
//!
//! - [`scenario`]: TOML scenario files over the defaults, `[[variant]]`s and `--set`
//!   overrides, validated, with errors that point at file, line, column and field; the bundled
//!   scenarios.
//! - [`record`]: the recorders: the MCAP log for Foxglove, the CSV, the in-memory trace with
//!   its events and metrics, and the plots.
//! - [`experiment`]: one scenario run with every recorder, sweeps, the design study, the
//!   reproduction of the thesis, the benchmark.
//! - [`replay`]: recorded controller I/O fed through the current controller; firmware traces.
//! - [`pose`]: the posture calculator.
//! - [`urdf`]: the vehicle as URDF.
//!
//! Dependencies run one way: the binary's `cmd` modules -> [`experiment`] -> [`record`],
//! [`scenario`] -> `wlv-sim`.
//!
//! ## Run a bundled scenario from your own program
//!
//! Load a scenario by name, override a field as `--set` would, run one variant and read its
//! metrics:
//!
//! ```
//! use std::path::Path;
//! use wlv_cli::experiment::run::{run_variant, RunOptions};
//! use wlv_cli::scenario;
//!
//! let s = scenario::load(
//!     Path::new("terrain-2"),
//!     &["duration_s=1.0".to_string()],
//!     Some("attitude"),
//! )?;
//! let out = run_variant(&s, &s.runs[0], &RunOptions::default())?;
//! let m = &out.result.metrics;
//! assert_eq!(out.result.outcome, "completed");
//! // on flat ground before the waves the body stays level
//! assert!(m.max_abs_pitch_deg < 0.5, "pitch {}", m.max_abs_pitch_deg);
//! assert!(m.sim_time_s > 0.99);
//! # Ok::<(), anyhow::Error>(())
//! ```
//!
//! A controller of your own runs the same way through
//! [`experiment::run::run_variant_with`] and a [`wlv_sim::VehicleController`]; see
//! `examples/own_controller.rs`.
//!
//! ## Record an MCAP log from your own loop
//!
//! [`record::McapLog`] takes any [`wlv_sim::Sample`]; here a [`wlv_sim::Simulation`] stepped by
//! hand:
//!
//! ```
//! use wlv_cli::record::{McapLog, RunInfo, TerrainView};
//! use wlv_sim::{SimConfig, Simulation};
//!
//! let dir = std::env::temp_dir().join(format!("wlv-doc-{}", std::process::id()));
//! std::fs::create_dir_all(&dir)?;
//! let path = dir.join("own-loop.mcap");
//! let config = SimConfig::default();
//! let ground = config.validate()?;
//! let info = RunInfo {
//!     scenario: "own-loop",
//!     variant: "default",
//!     scenario_toml: "",
//!     config_toml: "",
//!     seeds: "none",
//! };
//! let mut log = McapLog::create(
//!     &path,
//!     &info,
//!     &config.plant,
//!     &ground,
//!     TerrainView::Along((-1.0, 1.0)),
//!     None, // or a LiveView, to watch it in Foxglove as it runs
//! )?;
//! let setpoint = config.setpoint.clone();
//! let mut sim = Simulation::new(config)?;
//! for step in 0..200 {
//!     sim.step();
//!     if step % 10 == 9 {
//!         let s = sim.sample();
//!         log.write_sample(&s, &setpoint.at(s.t_s))?;
//!     }
//! }
//! let written = log.finish()?;
//! // a finished MCAP: magic at both ends, and a summary the readers can index
//! let bytes = std::fs::read(&written)?;
//! assert_eq!(&bytes[..8], b"\x89MCAP0\r\n");
//! let summary = mcap::read::Summary::read(&bytes)?.expect("a summary");
//! let stats = summary.stats.expect("statistics");
//! // 20 samples on 8 per-tick topics (/tf, /body/pose, /attitude, /joints, /imu, /vmc,
//! // /wheels, /intent), plus /scene and /terrain once
//! assert_eq!(stats.message_count, 20 * 8 + 2);
//! # std::fs::remove_dir_all(&dir)?;
//! # Ok::<(), anyhow::Error>(())
//! ```

// Scenario errors are made once per process, on the way out: their size does not matter.
#![allow(clippy::result_large_err)]

mod error;
pub mod experiment;
mod mcap_bounds;
pub mod output;
pub mod pil;
pub mod pose;
pub mod record;
pub mod replay;
pub mod scenario;
pub mod urdf;

pub use error::{Error, ErrorKind};

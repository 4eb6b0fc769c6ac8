//! What a run leaves behind: the [`wlv_sim::Recorder`]s that write the MCAP log and the CSV,
//! the in-memory trace with its events and metrics, and the plots.
//!
//! Each piece works on its own: [`McapLog`] records any loop's samples (a doctest in the
//! crate's documentation drives one from a user's own loop), [`RunRecorder`] combines them all
//! for one scenario run, written by a thread of their own ([`RunLogs`]).

pub mod csv;
pub mod events;
pub mod health;
pub mod live;
pub mod mcap;
pub mod metrics;
pub mod plots;
mod run;
pub mod trace;

pub use self::csv::CsvLog;
pub use events::{Event, EventTracker, SupervisorChange};
pub use health::{Health, HealthLimits};
pub use live::LiveView;
pub use mcap::{McapLog, RunInfo, TerrainView};
pub use metrics::{Metrics, MetricsWindow};
pub use run::{RunLogs, RunRecorder};
pub use trace::TraceRow;

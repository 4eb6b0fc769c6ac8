//! Every recorder of one run at once: MCAP, CSV, the trace and its events.

use super::{CsvLog, Event, EventTracker, McapLog, TraceRow};
use anyhow::Result;
use indicatif::ProgressBar;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use wlv_sim::{Recorder, Sample, SetpointSchedule};

/// Hands each sample to the logs that are open and keeps the trace; the first write error
/// stops the run (what was written stays readable).
pub struct RunRecorder {
    setpoint: SetpointSchedule,
    /// The MCAP log, if one is written.
    pub mcap: Option<McapLog>,
    /// The CSV log, if one is written.
    pub csv: Option<CsvLog>,
    /// Every sample, reduced for plots and metrics.
    pub trace: Vec<TraceRow>,
    /// Lift-offs and saturations so far.
    pub tracker: EventTracker,
    /// The events so far.
    pub events: Vec<Event>,
    /// The first write error.
    pub error: Option<anyhow::Error>,
    interrupted: Arc<AtomicBool>,
    progress: ProgressBar,
    /// Time of the last sample, s.
    pub last_t: f64,
    controller_io: bool,
}

impl RunRecorder {
    /// A recorder for a run with this set-point schedule; `interrupted` stops the run when set
    /// (Ctrl-C); `controller_io` also logs every control step's I/O on `/controller/io`.
    pub fn new(
        setpoint: SetpointSchedule,
        mcap: Option<McapLog>,
        csv: Option<CsvLog>,
        interrupted: Arc<AtomicBool>,
        progress: ProgressBar,
        controller_io: bool,
    ) -> Self {
        Self {
            setpoint,
            mcap,
            csv,
            trace: Vec::new(),
            tracker: EventTracker::default(),
            events: Vec::new(),
            error: None,
            interrupted,
            progress,
            last_t: 0.0,
            controller_io,
        }
    }

    fn record_inner(&mut self, s: &Sample) -> Result<()> {
        let sp = self.setpoint.at(s.t_s);
        let dt = s.t_s - self.last_t;
        self.last_t = s.t_s;
        let new_events = self.tracker.update(s, dt);
        if let Some(log) = &mut self.mcap {
            log.write_sample(s, &sp)?;
            for e in &new_events {
                log.write_event(e)?;
            }
        }
        self.events.extend(new_events);
        if let Some(w) = &mut self.csv {
            w.write(s, &sp)?;
        }
        self.trace.push(TraceRow::of(s, &sp));
        self.progress.set_position((s.t_s * 1000.0) as u64);
        Ok(())
    }
}

impl Recorder for RunRecorder {
    fn record(&mut self, sample: &Sample) {
        if self.error.is_none() {
            if let Err(e) = self.record_inner(sample) {
                self.error = Some(e);
            }
        }
    }

    fn wants_control_steps(&self) -> bool {
        self.controller_io && self.mcap.is_some()
    }

    fn record_control(
        &mut self,
        t_s: f64,
        sensors: &wlv_ctrl::Sensors<f32>,
        setpoint: &wlv_ctrl::Setpoint<f32>,
        command: &wlv_ctrl::Command<f32>,
    ) {
        if self.error.is_some() {
            return;
        }
        let input = wlv_ctrl::trace::encode_input(sensors, setpoint);
        let output = wlv_ctrl::trace::encode_output(command);
        if let Some(log) = &mut self.mcap {
            if let Err(e) = log.write_control(t_s, &input, &output) {
                self.error = Some(e);
            }
        }
    }

    fn stop_requested(&self) -> Option<String> {
        if self.interrupted.load(Ordering::Relaxed) {
            Some("interrupted (Ctrl-C)".into())
        } else {
            self.error
                .as_ref()
                .map(|e| format!("writing the logs failed: {e:#}"))
        }
    }
}

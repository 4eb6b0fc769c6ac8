//! Every recorder of one run at once: MCAP, CSV, the trace and its events, written by a thread
//! of their own so that the simulation's thread only copies each sample into a bounded queue.

use super::trace::Trace;
use super::{CsvLog, Event, EventTracker, McapLog, TraceRow};
use anyhow::{anyhow, Result};
use indicatif::ProgressBar;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{sync_channel, Receiver, SyncSender};
use std::sync::{Arc, OnceLock};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};
use wlv_ctrl::trace::{INPUT_WORDS, OPERATOR_WORDS, OUTPUT_WORDS};
use wlv_sim::{Recorder, Sample, SetpointSchedule};

/// Samples (and control steps) the queue holds before the simulation waits for the writer:
/// about a second of a run at the default 100 Hz log rate and 1 kHz control rate.
const QUEUE: usize = 1024;

/// The logs of one run and what is kept for its metrics and plots.
pub struct RunLogs {
    setpoint: SetpointSchedule,
    /// The MCAP log, if one is written.
    pub mcap: Option<McapLog>,
    /// The CSV log, if one is written.
    pub csv: Option<CsvLog>,
    /// Every sample, reduced for plots and metrics (in bounded memory: a long run's trace
    /// spills to a temporary file).
    pub trace: Trace,
    /// Lift-offs and saturations so far.
    pub tracker: EventTracker,
    /// The events so far.
    pub events: Vec<Event>,
    /// The first write error.
    pub error: Option<anyhow::Error>,
    progress: ProgressBar,
    /// Time of the last sample, s.
    pub last_t: f64,
}

impl RunLogs {
    /// The logs of a run with this set-point schedule (`None`: not written); `progress` follows
    /// the samples as they are written.
    pub fn new(
        setpoint: SetpointSchedule,
        mcap: Option<McapLog>,
        csv: Option<CsvLog>,
        progress: ProgressBar,
    ) -> Self {
        Self {
            setpoint,
            mcap,
            csv,
            trace: Trace::new(),
            tracker: EventTracker::default(),
            events: Vec::new(),
            error: None,
            progress,
            last_t: 0.0,
        }
    }

    fn record(&mut self, s: &Sample) -> Result<()> {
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
        self.trace
            .push(TraceRow::of(s, &sp))
            .map_err(|e| anyhow!("cannot write the run's trace to a temporary file: {e}"))?;
        self.progress.set_position((s.t_s * 1000.0) as u64);
        Ok(())
    }

    /// Writes every message until the queue closes; the first error stops the writing (what
    /// was written stays readable) and is published in `failed` for the simulation to stop.
    fn drain(mut self, rx: Receiver<Message>, failed: &OnceLock<String>) -> Self {
        for m in rx {
            if self.error.is_some() {
                continue; // keep receiving: the simulation stops at its next check
            }
            let r = match m {
                Message::Sample(s) => self.record(&s),
                Message::Control(c) => match &mut self.mcap {
                    Some(log) => log.write_control(c.t_s, &c.input, &c.operator, &c.output),
                    None => Ok(()),
                },
            };
            if let Err(e) = r {
                let _ = failed.set(format!("{e:#}"));
                self.error = Some(e);
            }
        }
        self
    }
}

enum Message {
    Sample(Box<Sample>),
    Control(Box<ControlStep>),
}

/// One control step's I/O as the trace encodes it.
struct ControlStep {
    t_s: f64,
    input: [u32; INPUT_WORDS],
    operator: [u32; OPERATOR_WORDS],
    output: [u32; OUTPUT_WORDS],
}

/// Hands each sample to a writer thread that owns the [`RunLogs`]; the first write error
/// stops the run. [`RunRecorder::finish`] waits for the writer and gives the logs back.
pub struct RunRecorder {
    queue: Option<SyncSender<Message>>,
    writer: Option<JoinHandle<RunLogs>>,
    failed: Arc<OnceLock<String>>,
    interrupted: Arc<AtomicBool>,
    control_io: bool,
    /// With real-time pacing: the wall-clock instant of simulated time 0.
    pace: Option<Option<Instant>>,
    /// Set by the robot's software when it can go on no more (a processor in the loop gone).
    software_failed: Option<Arc<OnceLock<String>>>,
}

impl RunRecorder {
    /// Starts the writer of `logs`; `interrupted` stops the run when set (Ctrl-C);
    /// `controller_io` also logs every control step's I/O on `/controller/io`.
    pub fn new(logs: RunLogs, interrupted: Arc<AtomicBool>, controller_io: bool) -> Result<Self> {
        let control_io = controller_io && logs.mcap.is_some();
        let (queue, rx) = sync_channel(QUEUE);
        let failed = Arc::new(OnceLock::new());
        let published = failed.clone();
        let writer = std::thread::Builder::new()
            .name("wlv-log-writer".into())
            .spawn(move || logs.drain(rx, &published))
            .map_err(|e| anyhow!("cannot start the log writer thread: {e}"))?;
        Ok(Self {
            queue: Some(queue),
            writer: Some(writer),
            failed,
            interrupted,
            control_io,
            pace: None,
            software_failed: None,
        })
    }

    /// Stops the run when `failed` is set, with its reason.
    pub fn stopped_by(mut self, failed: Arc<OnceLock<String>>) -> Self {
        self.software_failed = Some(failed);
        self
    }

    /// Paces the run to real time when `real_time`: each sample waits until as much wall
    /// time has passed since the first as simulated time (a run slower than real time is not
    /// slowed further).
    pub fn paced(mut self, real_time: bool) -> Self {
        self.pace = real_time.then_some(None);
        self
    }

    fn wait_for_wall_clock(&mut self, t_s: f64) {
        let Some(start) = &mut self.pace else {
            return;
        };
        let now = Instant::now();
        // (an instant before the clock's own start cannot be formed: then from now)
        let t0 = *start.get_or_insert_with(|| {
            now.checked_sub(Duration::from_secs_f64(t_s.max(0.0)))
                .unwrap_or(now)
        });
        let due = t0 + Duration::from_secs_f64(t_s.max(0.0));
        if due > now {
            std::thread::sleep(due - now);
        }
    }

    fn send(&mut self, m: Message) {
        let gone = self.queue.as_ref().is_some_and(|q| q.send(m).is_err());
        if gone {
            // the writer ended early (it panicked): `finish` reports it
            self.queue = None;
            let _ = self.failed.set("the log writer thread stopped".into());
        }
    }

    /// Closes the queue, waits until everything sent is written and returns the logs.
    pub fn finish(mut self) -> Result<RunLogs> {
        self.queue = None;
        match self.writer.take().map(JoinHandle::join) {
            Some(Ok(logs)) => Ok(logs),
            _ => Err(anyhow!(
                "the log writer thread panicked: the logs of this run are incomplete"
            )),
        }
    }
}

impl Drop for RunRecorder {
    fn drop(&mut self) {
        self.queue = None;
        if let Some(w) = self.writer.take() {
            let _ = w.join();
        }
    }
}

impl Recorder for RunRecorder {
    fn record(&mut self, sample: &Sample) {
        self.wait_for_wall_clock(sample.t_s);
        self.send(Message::Sample(Box::new(sample.clone())));
    }

    fn wants_control_steps(&self) -> bool {
        self.control_io
    }

    fn record_control(&mut self, step: &wlv_sim::ControlStep<'_>) {
        let input = wlv_ctrl::trace::encode_input(&step.input.sensors, step.setpoint);
        let operator = wlv_ctrl::trace::encode_operator(step.input);
        let output = wlv_ctrl::trace::encode_output(step.command);
        self.send(Message::Control(Box::new(ControlStep {
            t_s: step.t_s,
            input,
            operator,
            output,
        })));
    }

    fn stop_requested(&self) -> Option<String> {
        if let Some(why) = self.software_failed.as_ref().and_then(|f| f.get()) {
            return Some(format!("processor in the loop: {why}"));
        }
        if self.interrupted.load(Ordering::Relaxed) {
            Some("interrupted (Ctrl-C)".into())
        } else {
            self.failed
                .get()
                .map(|e| format!("writing the logs failed: {e}"))
        }
    }
}

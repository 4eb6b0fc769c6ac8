//! The run loop: step, check for failure, hand samples to a recorder at the log rate.

use crate::{
    ControlStep, IntoValidConfig, OnBoard, Sample, SimConfig, SimError, Simulation,
    VehicleController,
};
use std::time::Instant;
use wlv_kin::Vec3;

/// Where samples go (files live in the CLI; tests keep them in memory).
pub trait Recorder {
    /// One sample, at the log rate.
    fn record(&mut self, sample: &Sample);

    /// Whether the run should stop now (e.g. on Ctrl-C, or when writing failed); it then ends
    /// as `Failed` with the reason, and what was recorded is kept.
    fn stop_requested(&self) -> Option<String> {
        None
    }

    /// Whether [`Recorder::record_control`] should be called at every control step.
    fn wants_control_steps(&self) -> bool {
        false
    }

    /// One control step: the robot's exact input and output (when
    /// [`Recorder::wants_control_steps`]).
    fn record_control(&mut self, _step: &ControlStep<'_>) {}
}

/// Keeps every sample in memory.
#[derive(Default, Debug)]
pub struct VecRecorder {
    /// The samples, in time order.
    pub samples: Vec<Sample>,
}

impl Recorder for VecRecorder {
    fn record(&mut self, sample: &Sample) {
        self.samples.push(sample.clone());
    }
}

/// How a run ended.
#[derive(Clone, Debug, PartialEq)]
pub enum Outcome {
    /// It ran for its whole duration.
    Completed,
    /// It stopped early.
    Failed {
        /// Why, in words.
        reason: String,
        /// When, s.
        time_s: f64,
    },
}

/// What a run did.
#[derive(Clone, Debug, PartialEq)]
pub struct RunSummary {
    /// How it ended.
    pub outcome: Outcome,
    /// Simulated time, s.
    pub sim_time_s: f64,
    /// Wall-clock time, s.
    pub wall_time_s: f64,
    /// Simulated over wall-clock time.
    pub real_time_factor: f64,
    /// Physics steps taken.
    pub steps: u64,
}

/// The run loop's failure rules, checked between steps: the body tipped over (beyond
/// `max_tilt_deg`), on the ground while the legs carry it, or making no progress while the
/// wheels are told to turn (for `stall_time_s`). Environments and loops of one's own end a run
/// on the same rules with it.
#[derive(Clone, Debug)]
pub struct FailureCheck {
    /// Since when, and from where, the body has not moved.
    stall: (f64, f64, f64),
}

impl FailureCheck {
    /// The check at the start of `sim`'s run.
    pub fn new(sim: &Simulation) -> Self {
        let origin = sim.config().start_pose();
        Self {
            stall: (sim.time_s(), origin.x_m, origin.y_m),
        }
    }

    /// Why the state `s` of `sim` is a failure, if it is.
    pub fn check(&mut self, sim: &Simulation, s: &Sample) -> Option<String> {
        failure(sim, s, &mut self.stall)
    }
}

/// Why the state is a failure, if it is.
fn failure(sim: &Simulation, s: &Sample, stall: &mut (f64, f64, f64)) -> Option<String> {
    let cfg = sim.config();
    let (roll, pitch) = (
        s.attitude.roll_rad.to_degrees(),
        s.attitude.pitch_rad.to_degrees(),
    );
    if roll.abs() > cfg.max_tilt_deg || pitch.abs() > cfg.max_tilt_deg {
        return Some(format!(
            "tipped over: roll {roll:.1} deg, pitch {pitch:.1} deg (limit {} deg)",
            cfg.max_tilt_deg
        ));
    }
    // Under a supervisor that no longer carries the body (passive, damping, a fault), the body
    // may rest on the ground (its collider holds it) and stand still.
    let carrying = s.supervisor.is_none_or(|r| {
        matches!(
            r.state,
            wlv_ctrl::SupervisorState::Drive | wlv_ctrl::SupervisorState::StandUp
        )
    });
    if !carrying {
        *stall = (s.t_s, s.position_m.x, s.position_m.y);
        return None;
    }
    // the body's bottom corners against the ground
    let r = s.attitude.world_from_body();
    let [bx, by, bz] = cfg.plant.body_size_m;
    for (sx, sy) in [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)] {
        let c = s.position_m + r * Vec3::new(sx * bx / 2.0, sy * by / 2.0, -bz / 2.0);
        if c.z < sim.ground().height_at(c.x, c.y) {
            return Some(format!("the body touched the ground at x = {:.3} m", c.x));
        }
    }
    // progress: the body must move while the wheels are told to turn
    let asked =
        cfg.setpoint.wheel_speed_deg_s.at(s.t_s).abs() > 1.0 || s.setpoint.speed_m_s.abs() > 0.02;
    let moved = (s.position_m.x - stall.1).hypot(s.position_m.y - stall.2);
    if !asked || moved > 0.005 {
        *stall = (s.t_s, s.position_m.x, s.position_m.y);
    } else if s.t_s - stall.0 > cfg.stall_time_s {
        return Some(format!(
            "no progress: the body moved less than 5 mm in {} s",
            cfg.stall_time_s
        ));
    }
    None
}

/// Runs a configuration, with the thesis's controller of `config.controller`, to its end or its
/// failure. What was recorded up to a failure is kept.
pub fn run(
    config: impl IntoValidConfig,
    recorder: &mut dyn Recorder,
) -> Result<RunSummary, SimError> {
    run_loop(Simulation::new(config)?, recorder)
}

/// [`run`] with an attitude controller of the caller's in the thesis's controller's place
/// ([`Simulation::with_controller`]): it then runs with every terrain, sensor model, recorder
/// and metric unchanged.
///
/// ```
/// use wlv_ctrl::{Command, Sensors, Setpoint};
/// use wlv_sim::{SimConfig, VecRecorder, VehicleController};
///
/// /// Holds every motor unpowered.
/// struct Limp;
/// impl VehicleController<f32> for Limp {
///     fn step(&mut self, _: &Sensors<f32>, _: &Setpoint<f32>) -> Command<f32> {
///         Command::default()
///     }
/// }
///
/// let config = SimConfig { duration_s: 0.2, ..SimConfig::default() };
/// let mut samples = VecRecorder::default();
/// let summary = wlv_sim::run_with(config, Box::new(Limp), &mut samples)?;
/// // unpowered, the legs fold: the body sinks from its 0.435 m stand
/// let z = |i: usize| samples.samples[i].position_m.z;
/// assert!(z(samples.samples.len() - 1) < z(0) - 0.01);
/// # let _ = summary;
/// # Ok::<(), wlv_sim::SimError>(())
/// ```
pub fn run_with(
    config: impl IntoValidConfig,
    controller: Box<dyn VehicleController<f32> + Send>,
    recorder: &mut dyn Recorder,
) -> Result<RunSummary, SimError> {
    run_loop(Simulation::with_controller(config, controller)?, recorder)
}

/// [`run`] with the caller's whole robot software ([`Simulation::with_software`]).
pub fn run_with_software(
    config: impl IntoValidConfig,
    software: Box<dyn OnBoard<f32> + Send>,
    recorder: &mut dyn Recorder,
) -> Result<RunSummary, SimError> {
    run_loop(Simulation::with_software(config, software)?, recorder)
}

/// What the run loop watches between steps: when to log, the stall timer, when guidance
/// finished the course, where the run ends past the terrain.
struct Watch {
    log_every: u64,
    failure: FailureCheck,
    course_done_s: Option<f64>,
    end_x: Option<f64>,
}

/// What a check of the run finds: it goes on, it has reached its end, or it fails (why).
enum Next {
    Go,
    End,
    Fail(String),
}

impl Watch {
    /// The run's watch at its start.
    fn new(sim: &Simulation, cfg: &SimConfig, log_every: u64) -> Self {
        let end_x = match (cfg.end_past_terrain_m > 0.0, sim.ground().feature_x_range()) {
            (true, Some((_, hi))) => Some(hi + cfg.end_past_terrain_m),
            _ => None,
        };
        Self {
            log_every,
            failure: FailureCheck::new(sim),
            course_done_s: None,
            end_x,
        }
    }

    /// After step `steps`: records the sample when a log step is due, and checks it for a
    /// stop asked for, a failure, and the run's end.
    fn check(&mut self, sim: &Simulation, recorder: &mut dyn Recorder, steps: u64) -> Next {
        // a course run ends this long after guidance has finished the course
        const AFTER_COURSE_S: f64 = 1.0;
        let sample = sim.sample();
        if steps % self.log_every == 0 {
            recorder.record(&sample);
            if let Some(reason) = recorder.stop_requested() {
                return Next::Fail(reason);
            }
        }
        if let Some(reason) = self.failure.check(sim, &sample) {
            return Next::Fail(reason);
        }
        if self.course_done_s.is_none() && sample.guidance.is_some_and(|g| g.done) {
            self.course_done_s = Some(sample.t_s);
        }
        let course_over = self
            .course_done_s
            .is_some_and(|t| sample.t_s >= t + AFTER_COURSE_S);
        let past_end = self
            .end_x
            .is_some_and(|x| sample.wheel_centre_m.iter().all(|w| w.x > x));
        if course_over || past_end {
            if steps % self.log_every != 0 {
                recorder.record(&sample);
            }
            return Next::End;
        }
        Next::Go
    }
}

fn run_loop(mut sim: Simulation, recorder: &mut dyn Recorder) -> Result<RunSummary, SimError> {
    let cfg = sim.config().clone();
    let log_every = ((1.0 / cfg.log_rate_hz) / cfg.physics_dt_s)
        .round()
        .max(1.0) as u64;
    let total = (cfg.duration_s / cfg.physics_dt_s).round() as u64;
    let start = Instant::now();
    let mut watch = Watch::new(&sim, &cfg, log_every);
    let mut outcome = Outcome::Completed;
    let mut steps = 0;
    let control_log = recorder.wants_control_steps();
    recorder.record(&sim.sample());
    while steps < total {
        let finite = sim.step();
        steps += 1;
        if control_log {
            if let Some(step) = sim.control_step() {
                recorder.record_control(&step);
            }
        }
        if !finite {
            outcome = Outcome::Failed {
                reason: "the simulation diverged: the state is no longer finite".into(),
                time_s: sim.time_s(),
            };
            break;
        }
        let check = steps % 10 == 0 || steps % log_every == 0;
        if check {
            match watch.check(&sim, recorder, steps) {
                Next::Go => {}
                Next::End => break,
                Next::Fail(reason) => {
                    outcome = Outcome::Failed {
                        reason,
                        time_s: sim.time_s(),
                    };
                    break;
                }
            }
        }
    }
    let wall_time_s = start.elapsed().as_secs_f64();
    let sim_time_s = sim.time_s();
    Ok(RunSummary {
        outcome,
        sim_time_s,
        wall_time_s,
        real_time_factor: if wall_time_s > 0.0 {
            sim_time_s / wall_time_s
        } else {
            f64::INFINITY
        },
        steps,
    })
}

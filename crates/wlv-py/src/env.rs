//! The learning environments' core, in Rust (no Python here): a scenario's simulation with a
//! [`Learned`] controller whose action comes from outside, stepped a policy period at a time,
//! with its reward and its end. The Python classes (`wlv.envs`) and the vector env wrap it.

use std::sync::{Arc, Mutex};
use wlv_cli::scenario::Scenario;
use wlv_ctrl::guidance::Path;
use wlv_ctrl::policy::{ActionKind, ActionScale, Learned, Policy, MAX_ACTIONS, MAX_OBSERVATIONS};
use wlv_ctrl::{
    Command, Controller, Diagnostics, LegKinematics, Sensors, Setpoint, VehicleController,
};
use wlv_sim::{FailureCheck, Sample, SimConfig, Simulation, SplitMix64, Terrain};

/// What the environment rewards.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Task {
    /// Keep the body level: `1 - 0.25 (roll^2 + pitch^2) [deg] - 0.02 |w_xy|^2 [rad/s]
    /// - 0.05 mean(a^2)` a policy period.
    Level,
    /// Follow the course: `min(v / v_set, 1.2) - 4 e^2 [m] - 0.25 (roll^2 + pitch^2) [deg]
    /// - 0.05 mean(a^2)`, `e` the true distance from the path.
    Course,
}

impl Task {
    /// The task of a name.
    pub fn parse(name: &str) -> Result<Self, String> {
        match name {
            "level" => Ok(Task::Level),
            "course" => Ok(Task::Course),
            _ => Err(format!("task `{name}`: allowed `level`, `course`")),
        }
    }
}

/// How each reset draws its terrain.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TerrainDraw {
    /// The scenario's, every episode.
    Fixed,
    /// A new one from the reset's seed: a sinewave's wavelength (0.3-0.8 m), amplitude (10-40
    /// mm) and the left track's lead (0-0.5 periods); an ISO 8608 road's or an obstacle
    /// field's seed.
    Random,
}

/// Everything that stays the same from episode to episode.
#[derive(Clone, Debug)]
pub struct EnvSpec {
    /// The simulation, as the scenario's variant sets it.
    pub config: SimConfig,
    /// The reward.
    pub task: Task,
    /// What the action drives.
    pub kind: ActionKind,
    /// What an action of 1 means.
    pub scale: ActionScale,
    /// Control periods a policy period (the action is held over them).
    pub every: u32,
    /// The terrain of each episode.
    pub terrain: TerrainDraw,
    /// Append the true state to the observation (roll, pitch, the body's velocity and angular
    /// velocity in the world, its height: 8 entries). Off: only what the robot measures.
    pub truth: bool,
}

/// Entries [`EnvSpec::truth`] appends.
pub const TRUTH_OBSERVATIONS: usize = 8;

impl EnvSpec {
    /// The spec of variant `variant` (or the first) of `scenario`.
    pub fn new(
        scenario: &Scenario,
        variant: Option<&str>,
        task: Task,
        kind: ActionKind,
        every: u32,
        terrain: TerrainDraw,
        truth: bool,
    ) -> Result<Self, String> {
        let run = match variant {
            Some(v) => scenario
                .runs
                .iter()
                .find(|r| r.variant == v)
                .ok_or_else(|| {
                    let names: Vec<&str> =
                        scenario.runs.iter().map(|r| r.variant.as_str()).collect();
                    format!(
                        "scenario `{}` has no variant `{v}`: it has {}",
                        scenario.name,
                        names.join(", ")
                    )
                })?,
            None => scenario
                .runs
                .first()
                .ok_or_else(|| format!("scenario `{}` has no run", scenario.name))?,
        };
        let config = run.config.clone();
        if config.supervisor.is_some() {
            return Err(format!(
                "scenario `{}`: an environment runs the controller every period; remove \
                 `[supervisor]` (the supervisor holds it while the robot stands up)",
                scenario.name
            ));
        }
        if config.policy.is_some() {
            return Err(format!(
                "scenario `{}`: an environment's policy is the learner; remove `[policy]` (a \
                 trained one runs with `wlv.run` or `wlv run`)",
                scenario.name
            ));
        }
        if task == Task::Course && config.course.is_none() {
            return Err(format!(
                "scenario `{}`: the course task needs a `[course]`",
                scenario.name
            ));
        }
        if !(1..=1000).contains(&every) {
            return Err(format!("every = {every}: allowed 1..=1000 control periods"));
        }
        if terrain == TerrainDraw::Random
            && !matches!(
                config.terrain,
                Terrain::Sinewave { .. } | Terrain::Iso8608 { .. } | Terrain::Obstacles { .. }
            )
        {
            return Err(format!(
                "terrain = \"random\" draws a sinewave, an ISO 8608 road or an obstacle field; \
                 scenario `{}` has a `{}` terrain",
                scenario.name,
                config.terrain.kind_name()
            ));
        }
        // the configuration is checked once here, so that resets only fail on what they draw
        config.clone().check().map_err(|e| e.to_string())?;
        Ok(Self {
            config,
            task,
            kind,
            scale: ActionScale::default(),
            every,
            terrain,
            truth,
        })
    }

    /// Entries of an observation.
    pub fn observations(&self) -> usize {
        self.kind.observations() + if self.truth { TRUTH_OBSERVATIONS } else { 0 }
    }

    /// Entries of an action.
    pub fn actions(&self) -> usize {
        self.kind.actions()
    }

    /// Seconds a policy period.
    pub fn period_s(&self) -> f64 {
        self.config.control_dt_s * f64::from(self.every)
    }

    /// The configuration of the episode of `seed`: the sensors' noise and (when drawn) the
    /// terrain from it.
    pub fn episode_config(&self, seed: u64) -> SimConfig {
        let mut c = self.config.clone();
        let mut rng = SplitMix64::new(seed ^ 0x5EED_0F7E_44A1_A5C3);
        c.sensors.seed = rng.next_u64();
        if self.terrain == TerrainDraw::Random {
            match &mut c.terrain {
                Terrain::Sinewave {
                    wavelength_m,
                    amplitude_m,
                    periods,
                    left_lead_periods,
                    ..
                } => {
                    let length = f64::from(*periods) * *wavelength_m;
                    *wavelength_m = rng.uniform(0.3, 0.8);
                    *amplitude_m = rng.uniform(0.01, 0.04);
                    *left_lead_periods = rng.uniform(0.0, 0.5);
                    *periods = ((length / *wavelength_m).round() as u32).max(1);
                }
                Terrain::Iso8608 { seed, .. } | Terrain::Obstacles { seed, .. } => {
                    *seed = rng.next_u64();
                }
                _ => {}
            }
        }
        c
    }
}

/// What the environment and the controller inside the simulation exchange.
#[derive(Debug)]
struct Exchange {
    action: [f32; MAX_ACTIONS],
    observation: [f32; MAX_OBSERVATIONS],
    /// The controller's step count when `observation` was written.
    observed_at: u32,
}

/// The policy the environment plays: the action set from outside.
struct Outside(Arc<Mutex<Exchange>>);

impl Policy for Outside {
    fn act(&mut self, _observation: &[f32], action: &mut [f32]) {
        if let Ok(x) = self.0.lock() {
            for (a, &v) in action.iter_mut().zip(&x.action) {
                *a = v;
            }
        }
    }
}

/// The [`Learned`] controller, handing its observation out when the policy's turn is next.
struct EnvController {
    inner: Learned<Controller<f32>, Outside>,
    exchange: Arc<Mutex<Exchange>>,
}

impl VehicleController<f32> for EnvController {
    fn step(&mut self, sensors: &Sensors<f32>, setpoint: &Setpoint<f32>) -> Command<f32> {
        let mut out = Command::default();
        self.step_into(sensors, setpoint, None, &mut out);
        out
    }

    fn step_into(
        &mut self,
        sensors: &Sensors<f32>,
        setpoint: &Setpoint<f32>,
        _legs: Option<&LegKinematics<f32>>,
        command: &mut Command<f32>,
    ) {
        self.inner.step_into(sensors, setpoint, command);
        if self.inner.policy_due() {
            if let Ok(mut x) = self.exchange.lock() {
                let obs = self.inner.observation();
                x.observation[..obs.len()].copy_from_slice(obs);
                x.observed_at = self.inner.steps();
            }
        }
    }

    fn diagnostics(&self) -> Option<&Diagnostics<f32>> {
        VehicleController::diagnostics(&self.inner)
    }

    fn reset(&mut self) {
        VehicleController::reset(&mut self.inner);
    }
}

/// One policy period's result.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepResult {
    /// The reward.
    pub reward: f64,
    /// The run failed (the run loop's rules, or a diverged state).
    pub terminated: bool,
    /// The episode's time is up, or the vehicle is past the terrain's end.
    pub truncated: bool,
    /// The reward's terms: tilt, rate, action, progress, path (each as it entered the sum).
    pub terms: [f64; 5],
}

/// The names of [`StepResult::terms`].
pub const TERM_NAMES: [&str; 5] = ["tilt", "rate", "action", "progress", "path"];

/// One environment: an episode of the spec's scenario at a time.
pub struct Env {
    spec: Arc<EnvSpec>,
    sim: Option<Simulation>,
    exchange: Arc<Mutex<Exchange>>,
    failure: Option<FailureCheck>,
    path: Option<Path<f64>>,
    end_x: Option<f64>,
    physics_per_period: u64,
    action: [f32; MAX_ACTIONS],
    /// Why the episode ended in failure, and when.
    pub failure_reason: Option<(String, f64)>,
    /// The largest |pitch| and |roll| of the episode so far, deg (true, at the end of each
    /// policy period).
    pub max_tilt_deg: (f64, f64),
}

impl Env {
    /// An environment of `spec`, not yet reset.
    pub fn new(spec: Arc<EnvSpec>) -> Result<Self, String> {
        let path = match &spec.config.course {
            Some(c) => Some(c.path().map_err(|e| e.to_string())?),
            None => None,
        };
        let physics_per_period = spec.config.control_every() * u64::from(spec.every);
        Ok(Self {
            spec,
            sim: None,
            exchange: Arc::new(Mutex::new(Exchange {
                action: [0.0; MAX_ACTIONS],
                observation: [0.0; MAX_OBSERVATIONS],
                observed_at: 0,
            })),
            failure: None,
            path,
            end_x: None,
            physics_per_period,
            action: [0.0; MAX_ACTIONS],
            failure_reason: None,
            max_tilt_deg: (0.0, 0.0),
        })
    }

    /// The spec.
    pub fn spec(&self) -> &EnvSpec {
        &self.spec
    }

    /// The simulation of the episode, once reset.
    pub fn simulation(&self) -> Option<&Simulation> {
        self.sim.as_ref()
    }

    /// A new episode from `seed`: the simulation built, the first policy period run with a
    /// zero action; its observation written into `obs`.
    pub fn reset(&mut self, seed: u64, obs: &mut [f32]) -> Result<(), String> {
        let spec = &self.spec;
        let config = spec.episode_config(seed);
        let base = Controller::new(config.controller).map_err(|e| e.to_string())?;
        if let Ok(mut x) = self.exchange.lock() {
            x.action = [0.0; MAX_ACTIONS];
            x.observation = [0.0; MAX_OBSERVATIONS];
            x.observed_at = 0;
        }
        let inner = Learned::new(
            base,
            Outside(self.exchange.clone()),
            spec.kind,
            spec.scale,
            spec.every,
            config.controller.vehicle(),
        );
        let controller = EnvController {
            inner,
            exchange: self.exchange.clone(),
        };
        let sim =
            Simulation::with_controller(config, Box::new(controller)).map_err(|e| e.to_string())?;
        self.end_x = match (
            sim.config().end_past_terrain_m > 0.0,
            sim.ground().feature_x_range(),
        ) {
            (true, Some((_, hi))) => Some(hi + sim.config().end_past_terrain_m),
            _ => None,
        };
        self.failure = Some(FailureCheck::new(&sim));
        self.sim = Some(sim);
        self.action = [0.0; MAX_ACTIONS];
        self.failure_reason = None;
        self.max_tilt_deg = (0.0, 0.0);
        let (first, sample) = self.advance();
        if first.terminated {
            let why = self.failure_reason.as_ref().map_or("", |f| f.0.as_str());
            return Err(format!("the episode failed in its first period: {why}"));
        }
        self.observe(obs, sample.as_ref());
        Ok(())
    }

    /// One policy period with `action` (each entry clipped to -1..1, NaN as 0); the next
    /// observation into `obs`.
    pub fn step(&mut self, action: &[f32], obs: &mut [f32]) -> Result<StepResult, String> {
        if self.sim.is_none() {
            return Err("step before reset: call reset() first".into());
        }
        let n = self.spec.actions();
        if action.len() != n {
            return Err(format!(
                "the action has {} entries; this environment's has {n}",
                action.len()
            ));
        }
        for (a, &v) in self.action.iter_mut().zip(action) {
            *a = if v.is_nan() { 0.0 } else { v.clamp(-1.0, 1.0) };
        }
        if let Ok(mut x) = self.exchange.lock() {
            x.action = self.action;
        }
        let (mut r, sample) = self.advance();
        self.observe(obs, sample.as_ref());
        if let (false, Some(s)) = (r.terminated, &sample) {
            r.terms = self.reward_terms(s);
            r.reward = 1.0 + r.terms.iter().sum::<f64>();
        }
        Ok(r)
    }

    /// The physics steps of one policy period, watching for the run's end; the state at its
    /// end (none if it diverged).
    fn advance(&mut self) -> (StepResult, Option<Sample>) {
        let mut out = StepResult::default();
        let Some(sim) = self.sim.as_mut() else {
            out.terminated = true;
            return (out, None);
        };
        let duration = sim.config().duration_s;
        for _ in 0..self.physics_per_period {
            if !sim.step() {
                out.terminated = true;
                self.failure_reason = Some((
                    "the simulation diverged: the state is no longer finite".into(),
                    sim.time_s(),
                ));
                return (out, None);
            }
        }
        let s = sim.sample();
        let (roll, pitch) = (
            s.attitude.roll_rad.to_degrees().abs(),
            s.attitude.pitch_rad.to_degrees().abs(),
        );
        self.max_tilt_deg = (
            self.max_tilt_deg.0.max(pitch),
            self.max_tilt_deg.1.max(roll),
        );
        if let Some(why) = self.failure.as_mut().and_then(|f| f.check(sim, &s)) {
            out.terminated = true;
            self.failure_reason = Some((why, s.t_s));
            return (out, Some(s));
        }
        let past_end = self
            .end_x
            .is_some_and(|x| s.wheel_centre_m.iter().all(|w| w.x > x));
        let course_done = s.guidance.is_some_and(|g| g.done);
        out.truncated = sim.time_s() >= duration - 1e-9 || past_end || course_done;
        (out, Some(s))
    }

    /// The reward's terms of the state `s` after a period (all but the constant 1).
    fn reward_terms(&self, s: &Sample) -> [f64; 5] {
        let (roll, pitch) = (
            s.attitude.roll_rad.to_degrees(),
            s.attitude.pitch_rad.to_degrees(),
        );
        let tilt = -0.25 * (roll * roll + pitch * pitch);
        let w = s.angular_velocity_rad_s;
        let rate = -0.02 * (w.x * w.x + w.y * w.y);
        let n = self.spec.actions();
        let action = -0.05
            * self.action[..n]
                .iter()
                .map(|&a| f64::from(a) * f64::from(a))
                .sum::<f64>()
            / n as f64;
        let (mut progress, mut path) = (0.0, 0.0);
        if self.spec.task == Task::Course {
            let set = self
                .sim
                .as_ref()
                .and_then(|sim| sim.config().course.as_ref())
                .map_or(1.0, |c| c.speed_m_s.max(0.1));
            let v = s.velocity_m_s.x.hypot(s.velocity_m_s.y);
            progress = (v / set).min(1.2) - 1.0;
            if let Some(p) = &self.path {
                let e =
                    p.cross_track_m(wlv_ctrl::wlv_kin::Vec2::new(s.position_m.x, s.position_m.y));
                path = -4.0 * e * e;
            }
        }
        [tilt, rate, action, progress, path]
    }

    /// The observation now into `obs`: the controller's (of the period before the policy's
    /// turn), the truth appended when the spec asks for it.
    fn observe(&self, obs: &mut [f32], state: Option<&Sample>) {
        let n = self.spec.kind.observations();
        if let Ok(x) = self.exchange.lock() {
            for (o, &v) in obs.iter_mut().zip(&x.observation[..n]) {
                *o = v;
            }
        }
        if self.spec.truth {
            if let (Some(s), Some(rest)) = (state, obs.get_mut(n..)) {
                let v = [
                    s.attitude.roll_rad,
                    s.attitude.pitch_rad,
                    s.velocity_m_s.x,
                    s.velocity_m_s.y,
                    s.velocity_m_s.z,
                    s.angular_velocity_rad_s.x,
                    s.angular_velocity_rad_s.y,
                    s.position_m.z,
                ];
                for (o, x) in rest.iter_mut().zip(v) {
                    *o = x as f32;
                }
            }
        }
    }
}

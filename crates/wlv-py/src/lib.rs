//! # wlv-py
//!
//! wlv from Python: the extension module `wlv._wlv` behind the `wlv` package (its Python
//! side, the Gymnasium environments and the type stubs, is in `python/wlv`). Scenarios load
//! and run as with the `wlv` command (the same errors, as Python exceptions), a simulation
//! steps by hand, and the learning environments ([`env`]) step one or many simulations in
//! Rust, with the GIL released for every long call.

mod env;
mod robot;
mod vector;

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1};
use pyo3::create_exception;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use wlv_cli::experiment::run::{run_variant, RunOptions};
use wlv_cli::record::trace::TraceRow;
use wlv_ctrl::policy::ActionKind;
use wlv_sim::IntoValidConfig;

create_exception!(
    _wlv,
    ScenarioError,
    PyValueError,
    "A scenario that cannot be used: the file, the field and the allowed range, as the `wlv` \
     command prints them."
);
create_exception!(
    _wlv,
    SimulationError,
    PyRuntimeError,
    "A run or an environment that cannot go on (a diverged state, files that cannot be \
     written)."
);

fn scenario_error(e: impl std::fmt::Display) -> PyErr {
    ScenarioError::new_err(e.to_string())
}

fn simulation_error(e: impl std::fmt::Display) -> PyErr {
    SimulationError::new_err(e.to_string())
}

/// A Python object from a value that serializes to JSON.
fn to_python<'py>(py: Python<'py>, value: &impl serde::Serialize) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(value).map_err(simulation_error)?;
    py.import("json")?.call_method1("loads", (text,))
}

/// The bundled scenarios' names (`wlv scenarios`).
#[pyfunction]
fn scenarios() -> Vec<&'static str> {
    wlv_cli::scenario::bundled::names()
}

/// A loaded scenario: a file, or a bundled one by name, with `--set` style overrides.
#[pyclass(module = "wlv._wlv", frozen)]
struct Scenario {
    inner: wlv_cli::scenario::Scenario,
}

#[pymethods]
impl Scenario {
    /// Loads `path` (a file, or a bundled scenario's name) with overrides `set` (each
    /// `"key=value"`, the value in TOML) and, if given, only variant `variant`.
    #[staticmethod]
    #[pyo3(signature = (path, set = Vec::new(), variant = None))]
    fn load(path: &str, set: Vec<String>, variant: Option<&str>) -> PyResult<Self> {
        let inner =
            wlv_cli::scenario::load(Path::new(path), &set, variant).map_err(scenario_error)?;
        Ok(Self { inner })
    }

    /// Its name.
    #[getter]
    fn name(&self) -> &str {
        &self.inner.name
    }

    /// What it is for.
    #[getter]
    fn description(&self) -> &str {
        &self.inner.description
    }

    /// Its variants' names, in order.
    #[getter]
    fn variants(&self) -> Vec<String> {
        self.inner.runs.iter().map(|r| r.variant.clone()).collect()
    }

    /// The overrides it was loaded with.
    #[getter]
    fn overrides(&self) -> Vec<String> {
        self.inner.overrides.clone()
    }

    /// The file's text.
    #[getter]
    fn text(&self) -> &str {
        &self.inner.text
    }

    /// The whole simulation configuration of a variant (default: the first), as TOML.
    #[pyo3(signature = (variant = None))]
    fn config_toml(&self, variant: Option<&str>) -> PyResult<String> {
        let run = find_run(&self.inner, variant)?;
        toml_of(&run.config)
    }

    /// Runs a variant (default: the first) to its end or its failure, with the GIL released:
    /// a dict with `outcome`, `failure`, `health`, `metrics` (as summary.json has them),
    /// `files` (with `out_dir`: the MCAP, the CSV, the plot) and `series` (NumPy arrays of the
    /// logged samples: `t_s`, `pitch_deg`, ..., `torque_nm` of shape (n, 12)).
    #[pyo3(signature = (variant = None, out_dir = None))]
    fn run<'py>(
        &self,
        py: Python<'py>,
        variant: Option<&str>,
        out_dir: Option<PathBuf>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let run = find_run(&self.inner, variant)?;
        let opts = match &out_dir {
            Some(dir) => {
                std::fs::create_dir_all(dir).map_err(|e| {
                    simulation_error(format!("cannot create {}: {e}", dir.display()))
                })?;
                RunOptions::into_dir(dir)
            }
            None => RunOptions::default(),
        };
        let scenario = &self.inner;
        let out = py
            .detach(|| run_variant(scenario, run, &opts))
            .map_err(|e| simulation_error(format!("{e:#}")))?;
        let result = to_python(py, &out.result)?;
        let dict = result.cast_into::<PyDict>()?;
        dict.set_item("series", series(py, &out.trace)?)?;
        if let Some(dir) = &out_dir {
            let mcap = dir.join(format!("{}.mcap", out.result.variant));
            dict.set_item("mcap", mcap.exists().then(|| mcap.display().to_string()))?;
        } else {
            dict.set_item("mcap", py.None())?;
        }
        Ok(dict)
    }

    /// The vehicle of a variant (default: the first) as URDF (`wlv urdf`): links, masses,
    /// inertias, joints with their limits, box and cylinder geometry.
    #[pyo3(signature = (variant = None))]
    fn urdf(&self, variant: Option<&str>) -> PyResult<String> {
        let run = find_run(&self.inner, variant)?;
        Ok(wlv_cli::urdf::urdf(&run.config.plant, "wlv"))
    }

    /// The ground's exact height (m) at the points `x[i]`, `y[i]` (m: two 1-D float64 NumPy
    /// arrays of one length) of a variant's terrain (default: the first): the surface wlv
    /// meshes for its plant.
    #[pyo3(signature = (x, y, variant = None))]
    fn ground_height<'py>(
        &self,
        py: Python<'py>,
        x: PyReadonlyArray1<'py, f64>,
        y: PyReadonlyArray1<'py, f64>,
        variant: Option<&str>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let run = find_run(&self.inner, variant)?;
        let (x, y) = (x.as_slice()?, y.as_slice()?);
        if x.len() != y.len() {
            return Err(PyValueError::new_err(format!(
                "x has {} points and y {}: they must have as many",
                x.len(),
                y.len()
            )));
        }
        let config = run.config.clone().into_valid().map_err(scenario_error)?;
        let ground = config.ground();
        let h: Vec<f64> = x
            .iter()
            .zip(y)
            .map(|(&x, &y)| ground.height_at(x, y))
            .collect();
        Ok(h.into_pyarray(py))
    }

    fn __repr__(&self) -> String {
        format!(
            "Scenario(name={:?}, variants={:?})",
            self.inner.name,
            self.variants()
        )
    }
}

fn find_run<'a>(
    s: &'a wlv_cli::scenario::Scenario,
    variant: Option<&str>,
) -> PyResult<&'a wlv_cli::scenario::Run> {
    match variant {
        None => s.runs.first(),
        Some(v) => s.runs.iter().find(|r| r.variant == v),
    }
    .ok_or_else(|| {
        let names: Vec<&str> = s.runs.iter().map(|r| r.variant.as_str()).collect();
        scenario_error(format!(
            "scenario `{}` has no variant `{}`: it has {}",
            s.name,
            variant.unwrap_or(""),
            names.join(", ")
        ))
    })
}

fn toml_of(config: &wlv_sim::SimConfig) -> PyResult<String> {
    toml::to_string(config).map_err(simulation_error)
}

/// The trace's columns as NumPy arrays.
fn series<'py>(py: Python<'py>, rows: &[TraceRow]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let column = |f: fn(&TraceRow) -> f64| -> Vec<f64> { rows.iter().map(f).collect() };
    type Column = (&'static str, fn(&TraceRow) -> f64);
    let scalars: [Column; 13] = [
        ("t_s", |r| r.t_s),
        ("x_m", |r| r.x_m),
        ("y_m", |r| r.y_m),
        ("z_m", |r| r.z_m),
        ("roll_deg", |r| r.roll_deg),
        ("pitch_deg", |r| r.pitch_deg),
        ("yaw_deg", |r| r.yaw_deg),
        ("desired_roll_deg", |r| r.desired_roll_deg),
        ("desired_pitch_deg", |r| r.desired_pitch_deg),
        ("stand_height_m", |r| r.stand_height_m),
        ("desired_height_m", |r| r.desired_height_m),
        ("horizontal_speed_m_s", |r| r.horizontal_speed_m_s),
        ("yaw_rate_deg_s", |r| r.yaw_rate_deg_s),
    ];
    for (name, f) in scalars {
        d.set_item(name, column(f).into_pyarray(py))?;
    }
    let n = rows.len();
    let matrix = |f: fn(&TraceRow) -> &[f64]| -> PyResult<Bound<'py, PyArray2<f64>>> {
        let width = rows.first().map_or(0, |r| f(r).len());
        let flat: Vec<f64> = rows.iter().flat_map(|r| f(r).iter().copied()).collect();
        let a = Array2::from_shape_vec((n, width), flat).map_err(simulation_error)?;
        Ok(a.into_pyarray(py))
    };
    d.set_item("torque_nm", matrix(|r| &r.torque_nm)?)?;
    d.set_item("commanded_nm", matrix(|r| &r.commanded_nm)?)?;
    d.set_item("speed_rad_s", matrix(|r| &r.speed_rad_s)?)?;
    d.set_item("angle_deg", matrix(|r| &r.angle_deg)?)?;
    d.set_item("wheel_x_m", matrix(|r| &r.wheel_x_m)?)?;
    d.set_item("wheel_z_m", matrix(|r| &r.wheel_z_m)?)?;
    Ok(d)
}

/// A simulation of a scenario's variant, stepped by hand with the thesis's controller (the
/// variant's) in the robot's software.
#[pyclass(module = "wlv._wlv", frozen)]
struct Simulation {
    inner: Mutex<wlv_sim::Simulation>,
}

fn locked<T>(m: &Mutex<T>) -> PyResult<std::sync::MutexGuard<'_, T>> {
    m.lock()
        .map_err(|_| simulation_error("a previous call panicked; make a new one"))
}

#[pymethods]
impl Simulation {
    /// The simulation of `scenario`'s variant `variant` (default: the first).
    #[new]
    #[pyo3(signature = (scenario, variant = None))]
    fn new(scenario: &Scenario, variant: Option<&str>) -> PyResult<Self> {
        let run = find_run(&scenario.inner, variant)?;
        let sim = wlv_sim::Simulation::new(run.config.clone()).map_err(scenario_error)?;
        Ok(Self {
            inner: Mutex::new(sim),
        })
    }

    /// `n` physics steps, with the GIL released. Returns False once the state is no longer
    /// finite (then it stops there).
    #[pyo3(signature = (n = 1))]
    fn step(&self, py: Python<'_>, n: u64) -> PyResult<bool> {
        let mut guard = locked(&self.inner)?;
        let sim = &mut *guard;
        Ok(py.detach(|| (0..n).all(|_| sim.step())))
    }

    /// Simulated time, s.
    #[getter]
    fn time_s(&self) -> PyResult<f64> {
        Ok(locked(&self.inner)?.time_s())
    }

    /// The physics step, s.
    #[getter]
    fn physics_dt_s(&self) -> PyResult<f64> {
        Ok(locked(&self.inner)?.config().physics_dt_s)
    }

    /// Pushes the body's centre of mass with `force_n` (world frame, N) until changed.
    fn set_external_force(&self, force_n: [f64; 3]) -> PyResult<()> {
        let [x, y, z] = force_n;
        locked(&self.inner)?.set_external_force(wlv_ctrl::wlv_kin::Vec3::new(x, y, z));
        Ok(())
    }

    /// The state now, as a dict: the truth (`position_m`, `orientation_xyzw`, `attitude_rad`
    /// roll/pitch/yaw, `velocity_m_s`, `angular_velocity_rad_s`, `joint_angle_rad`,
    /// `joint_speed_rad_s`, `joint_torque_nm` (12 each, `motor_index` order),
    /// `contact_force_n` (4 x 3)), what the robot measured (`sensors`) and was asked
    /// (`setpoint`), its `command`.
    fn sample<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = locked(&self.inner)?.sample();
        let d = PyDict::new(py);
        let v3 = |v: wlv_ctrl::wlv_kin::Vec3<f64>| [v.x, v.y, v.z];
        d.set_item("t_s", s.t_s)?;
        d.set_item("position_m", PyArray1::from_slice(py, &v3(s.position_m)))?;
        d.set_item(
            "orientation_xyzw",
            PyArray1::from_slice(py, &s.orientation_xyzw),
        )?;
        let a = s.attitude;
        d.set_item(
            "attitude_rad",
            PyArray1::from_slice(py, &[a.roll_rad, a.pitch_rad, a.yaw_rad]),
        )?;
        d.set_item(
            "velocity_m_s",
            PyArray1::from_slice(py, &v3(s.velocity_m_s)),
        )?;
        d.set_item(
            "angular_velocity_rad_s",
            PyArray1::from_slice(py, &v3(s.angular_velocity_rad_s)),
        )?;
        let joints =
            |f: fn(&wlv_sim::JointSample) -> f64| -> Vec<f64> { s.joints.iter().map(f).collect() };
        d.set_item("joint_angle_rad", joints(|j| j.angle_rad).into_pyarray(py))?;
        d.set_item(
            "joint_speed_rad_s",
            joints(|j| j.speed_rad_s).into_pyarray(py),
        )?;
        d.set_item("joint_torque_nm", joints(|j| j.applied_nm).into_pyarray(py))?;
        let forces: Vec<f64> = s.contact_force_n.iter().flat_map(|f| v3(*f)).collect();
        let forces = Array2::from_shape_vec((4, 3), forces).map_err(simulation_error)?;
        d.set_item("contact_force_n", forces.into_pyarray(py))?;
        d.set_item("sensors", to_python(py, &s.sensors)?)?;
        d.set_item("setpoint", to_python(py, &s.setpoint)?)?;
        d.set_item("command", to_python(py, &s.command)?)?;
        Ok(d)
    }
}

/// The parts of an environment's spec as the Python side gives them.
#[allow(clippy::too_many_arguments)]
fn spec_of(
    scenario: &Scenario,
    variant: Option<&str>,
    task: &str,
    action: &str,
    every: u32,
    terrain: &str,
    truth: bool,
) -> PyResult<env::EnvSpec> {
    let task = env::Task::parse(task).map_err(scenario_error)?;
    let kind = match action {
        "posture" => ActionKind::Posture,
        "leg-torques" => ActionKind::LegTorques,
        "torques" => ActionKind::Torques,
        _ => {
            return Err(scenario_error(format!(
                "action `{action}`: allowed `posture`, `leg-torques`, `torques`"
            )))
        }
    };
    let terrain = match terrain {
        "fixed" => env::TerrainDraw::Fixed,
        "random" => env::TerrainDraw::Random,
        _ => {
            return Err(scenario_error(format!(
                "terrain `{terrain}`: allowed `fixed`, `random`"
            )))
        }
    };
    env::EnvSpec::new(&scenario.inner, variant, task, kind, every, terrain, truth)
        .map_err(scenario_error)
}

/// One learning environment's core (`wlv.envs` wraps it in Gymnasium's API).
#[pyclass(module = "wlv._wlv", frozen)]
struct Env {
    inner: Mutex<env::Env>,
    observations: usize,
    actions: usize,
    period_s: f64,
}

#[pymethods]
impl Env {
    #[new]
    #[pyo3(signature = (scenario, variant = None, task = "level", action = "posture", every = 10, terrain = "fixed", truth = false))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        scenario: &Scenario,
        variant: Option<&str>,
        task: &str,
        action: &str,
        every: u32,
        terrain: &str,
        truth: bool,
    ) -> PyResult<Self> {
        let spec = spec_of(scenario, variant, task, action, every, terrain, truth)?;
        let (observations, actions, period_s) =
            (spec.observations(), spec.actions(), spec.period_s());
        let inner = env::Env::new(Arc::new(spec)).map_err(scenario_error)?;
        Ok(Self {
            inner: Mutex::new(inner),
            observations,
            actions,
            period_s,
        })
    }

    /// Entries of an observation.
    #[getter]
    fn observations(&self) -> usize {
        self.observations
    }

    /// Entries of an action.
    #[getter]
    fn actions(&self) -> usize {
        self.actions
    }

    /// Seconds a step.
    #[getter]
    fn period_s(&self) -> f64 {
        self.period_s
    }

    /// A new episode from `seed`; its first observation.
    fn reset<'py>(&self, py: Python<'py>, seed: u64) -> PyResult<Bound<'py, PyArray1<f32>>> {
        let mut guard = locked(&self.inner)?;
        let env = &mut *guard;
        let mut obs = vec![0.0f32; self.observations];
        py.detach(|| env.reset(seed, &mut obs))
            .map_err(simulation_error)?;
        Ok(obs.into_pyarray(py))
    }

    /// One step: (observation, reward, terminated, truncated, info).
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &self,
        py: Python<'py>,
        action: PyReadonlyArray1<'py, f32>,
    ) -> PyResult<(
        Bound<'py, PyArray1<f32>>,
        f64,
        bool,
        bool,
        Bound<'py, PyDict>,
    )> {
        let a = action.as_slice().map_err(simulation_error)?.to_vec();
        let mut guard = locked(&self.inner)?;
        let env = &mut *guard;
        let mut obs = vec![0.0f32; self.observations];
        let r = py
            .detach(|| env.step(&a, &mut obs))
            .map_err(simulation_error)?;
        let info = PyDict::new(py);
        let terms = PyDict::new(py);
        for (name, v) in env::TERM_NAMES.iter().zip(r.terms) {
            terms.set_item(name, v)?;
        }
        info.set_item("reward_terms", terms)?;
        info.set_item("t_s", env.simulation().map_or(0.0, |s| s.time_s()))?;
        info.set_item("max_abs_pitch_deg", env.max_tilt_deg.0)?;
        info.set_item("max_abs_roll_deg", env.max_tilt_deg.1)?;
        if let Some((why, t)) = &env.failure_reason {
            info.set_item("failure", why)?;
            info.set_item("failure_time_s", t)?;
        }
        Ok((
            obs.into_pyarray(py),
            r.reward,
            r.terminated,
            r.truncated,
            info,
        ))
    }

    /// The simulation's whole configuration of the episode of `seed`, as TOML (what a reset
    /// with that seed runs).
    fn episode_toml(&self, seed: u64) -> PyResult<String> {
        let env = locked(&self.inner)?;
        toml_of(&env.spec().episode_config(seed))
    }
}

/// A policy file (`[policy] file`), as wlv runs it: wlv-ctrl's `Mlp` (f32), for checking an
/// export against the network it came from.
#[pyclass(module = "wlv._wlv", frozen)]
struct Policy {
    mlp: wlv_ctrl::policy::Mlp<Vec<f32>>,
    action: String,
    every: u32,
}

#[pymethods]
impl Policy {
    /// The policy file at `path`, read and checked as a scenario's `policy.file` is.
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<Self> {
        let p = wlv_cli::scenario::read_policy(&path).map_err(scenario_error)?;
        let mlp = p.mlp().map_err(scenario_error)?;
        Ok(Self {
            mlp,
            action: p.action.name().to_string(),
            every: p.every,
        })
    }

    /// The network's output for each row of `observations` (n x inputs): the action before
    /// wlv clamps it to -1..1.
    fn forward<'py>(
        &self,
        py: Python<'py>,
        observations: numpy::PyReadonlyArray2<'py, f32>,
    ) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let obs = observations.as_array();
        let (n, inputs) = obs.dim();
        if inputs != self.mlp.inputs() {
            return Err(PyValueError::new_err(format!(
                "observations have {inputs} columns: the policy takes {}",
                self.mlp.inputs()
            )));
        }
        let outputs = self.mlp.outputs();
        let mut out = Array2::<f32>::zeros((n, outputs));
        let mut row = vec![0.0f32; inputs];
        for (i, o) in obs.outer_iter().enumerate() {
            for (slot, x) in row.iter_mut().zip(o.iter()) {
                *slot = *x;
            }
            let mut a = vec![0.0f32; outputs];
            self.mlp.forward(&row, &mut a);
            for (j, v) in a.into_iter().enumerate() {
                out[[i, j]] = v;
            }
        }
        Ok(out.into_pyarray(py))
    }

    /// Its action kind (`posture`, `leg-torques`, `torques`).
    #[getter]
    fn action(&self) -> &str {
        &self.action
    }

    /// Control periods a policy step.
    #[getter]
    fn every(&self) -> u32 {
        self.every
    }

    /// Entries of an observation.
    #[getter]
    fn inputs(&self) -> usize {
        self.mlp.inputs()
    }

    /// Entries of an action.
    #[getter]
    fn outputs(&self) -> usize {
        self.mlp.outputs()
    }
}

/// The extension module.
#[pymodule]
fn _wlv(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("ScenarioError", m.py().get_type::<ScenarioError>())?;
    m.add("SimulationError", m.py().get_type::<SimulationError>())?;
    m.add_function(wrap_pyfunction!(scenarios, m)?)?;
    m.add_class::<Scenario>()?;
    m.add_class::<Simulation>()?;
    m.add_class::<robot::Robot>()?;
    m.add_class::<Env>()?;
    m.add_class::<vector::VecEnv>()?;
    m.add_class::<Policy>()?;
    let names = PyList::new(m.py(), env::TERM_NAMES)?;
    m.add("REWARD_TERMS", names)?;
    Ok(())
}

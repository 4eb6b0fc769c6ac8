//! The native vector environment: N environments stepped in Rust in parallel (rayon) with the
//! GIL released; each one resets itself when its episode ends, at the next step or the same
//! one (Gymnasium's `NEXT_STEP` and `SAME_STEP` autoreset modes).

use crate::env::{Env, EnvSpec};
use crate::{locked, scenario_error, simulation_error, spec_of, Scenario};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::prelude::*;
use std::sync::{Arc, Mutex};

/// The seed of environment `i`'s episode `k` after a reset with `base`: episodes differ, and
/// the same reset gives the same sequence.
fn episode_seed(base: u64, k: u64) -> u64 {
    base.wrapping_add(k.wrapping_mul(0x9E37_79B9_7F4A_7C15))
}

/// One environment of the batch and its episode's bookkeeping.
struct Slot {
    env: Env,
    base_seed: u64,
    episode: u64,
    needs_reset: bool,
}

/// What one slot's step gives.
#[derive(Default, Clone, Copy)]
struct Outcome {
    reward: f64,
    terminated: bool,
    truncated: bool,
    /// The episode ended here and the slot was reset in the same step.
    reset_now: bool,
    max_abs_pitch_deg: f64,
}

struct Batch {
    slots: Vec<Slot>,
    pool: rayon::ThreadPool,
    same_step: bool,
}

/// N environments of one spec, stepped together.
#[pyclass(module = "wlv._wlv", frozen)]
pub struct VecEnv {
    inner: Mutex<Batch>,
    n: usize,
    observations: usize,
    actions: usize,
    period_s: f64,
}

#[pymethods]
impl VecEnv {
    #[new]
    #[pyo3(signature = (scenario, num_envs, variant = None, task = "level", action = "posture", every = 10, terrain = "fixed", truth = false, autoreset = "next-step", threads = 0))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        scenario: &Scenario,
        num_envs: usize,
        variant: Option<&str>,
        task: &str,
        action: &str,
        every: u32,
        terrain: &str,
        truth: bool,
        autoreset: &str,
        threads: usize,
    ) -> PyResult<Self> {
        if !(1..=4096).contains(&num_envs) {
            return Err(scenario_error(format!(
                "num_envs = {num_envs}: allowed 1..=4096"
            )));
        }
        let same_step = match autoreset {
            "next-step" => false,
            "same-step" => true,
            _ => {
                return Err(scenario_error(format!(
                    "autoreset `{autoreset}`: allowed `next-step`, `same-step`"
                )))
            }
        };
        let spec: Arc<EnvSpec> = Arc::new(spec_of(
            scenario, variant, task, action, every, terrain, truth,
        )?);
        let slots = (0..num_envs)
            .map(|_| {
                Ok(Slot {
                    env: Env::new(spec.clone())?,
                    base_seed: 0,
                    episode: 0,
                    needs_reset: true,
                })
            })
            .collect::<Result<Vec<_>, String>>()
            .map_err(scenario_error)?;
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(simulation_error)?;
        Ok(Self {
            inner: Mutex::new(Batch {
                slots,
                pool,
                same_step,
            }),
            n: num_envs,
            observations: spec.observations(),
            actions: spec.actions(),
            period_s: spec.period_s(),
        })
    }

    /// Environments.
    #[getter]
    fn num_envs(&self) -> usize {
        self.n
    }

    /// Entries of one observation.
    #[getter]
    fn observations(&self) -> usize {
        self.observations
    }

    /// Entries of one action.
    #[getter]
    fn actions(&self) -> usize {
        self.actions
    }

    /// Seconds a step.
    #[getter]
    fn period_s(&self) -> f64 {
        self.period_s
    }

    /// Threads stepping the environments.
    #[getter]
    fn threads(&self) -> PyResult<usize> {
        Ok(locked(&self.inner)?.pool.current_num_threads())
    }

    /// New episodes of every environment, environment `i` from `seeds[i]` (its later episodes
    /// from seeds that follow from it); the observations, shape (num_envs, observations).
    fn reset<'py>(&self, py: Python<'py>, seeds: Vec<u64>) -> PyResult<Bound<'py, PyArray2<f32>>> {
        if seeds.len() != self.n {
            return Err(scenario_error(format!(
                "{} seeds for {} environments",
                seeds.len(),
                self.n
            )));
        }
        let mut batch = locked(&self.inner)?;
        let m = self.observations;
        let mut obs = vec![0.0f32; self.n * m];
        let batch = &mut *batch;
        py.detach(|| {
            batch.pool.install(|| {
                batch
                    .slots
                    .par_iter_mut()
                    .zip(obs.par_chunks_mut(m))
                    .zip(seeds.par_iter())
                    .map(|((slot, o), &seed)| {
                        slot.base_seed = seed;
                        slot.episode = 0;
                        slot.needs_reset = false;
                        slot.env.reset(seed, o)
                    })
                    .collect::<Result<(), String>>()
            })
        })
        .map_err(simulation_error)?;
        array2(py, obs, self.n, m)
    }

    /// One step of every environment with `actions` (shape (num_envs, actions)): the
    /// observations, rewards, terminated, truncated and an info dict (`final_obs` and its mask
    /// `_final_obs` in the same-step mode; `episode_max_abs_pitch_deg`).
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &self,
        py: Python<'py>,
        actions: PyReadonlyArray2<'py, f32>,
    ) -> PyResult<(
        Bound<'py, PyArray2<f32>>,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<bool>>,
        Bound<'py, PyArray1<bool>>,
        Bound<'py, PyDict>,
    )> {
        let shape = actions.shape();
        if shape != [self.n, self.actions] {
            return Err(scenario_error(format!(
                "actions of shape {shape:?}; this vector env's are ({}, {})",
                self.n, self.actions
            )));
        }
        let a = actions.as_slice().map_err(simulation_error)?.to_vec();
        let mut batch = locked(&self.inner)?;
        let (m, k) = (self.observations, self.actions);
        let mut obs = vec![0.0f32; self.n * m];
        let mut finals = vec![0.0f32; self.n * m];
        let batch = &mut *batch;
        let same_step = batch.same_step;
        let outcomes = py
            .detach(|| {
                batch.pool.install(|| {
                    batch
                        .slots
                        .par_iter_mut()
                        .zip(obs.par_chunks_mut(m))
                        .zip(finals.par_chunks_mut(m))
                        .zip(a.par_chunks(k))
                        .map(|(((slot, o), f), act)| step_slot(slot, act, o, f, same_step))
                        .collect::<Result<Vec<Outcome>, String>>()
                })
            })
            .map_err(simulation_error)?;
        let rewards: Vec<f64> = outcomes.iter().map(|o| o.reward).collect();
        let terminated: Vec<bool> = outcomes.iter().map(|o| o.terminated).collect();
        let truncated: Vec<bool> = outcomes.iter().map(|o| o.truncated).collect();
        let info = PyDict::new(py);
        let pitch: Vec<f64> = outcomes.iter().map(|o| o.max_abs_pitch_deg).collect();
        info.set_item("episode_max_abs_pitch_deg", pitch.into_pyarray(py))?;
        if same_step {
            let mask: Vec<bool> = outcomes.iter().map(|o| o.reset_now).collect();
            info.set_item("final_obs", array2(py, finals, self.n, m)?)?;
            info.set_item("_final_obs", mask.into_pyarray(py))?;
        }
        Ok((
            array2(py, obs, self.n, m)?,
            rewards.into_pyarray(py),
            terminated.into_pyarray(py),
            truncated.into_pyarray(py),
            info,
        ))
    }
}

/// One environment's step, with its autoreset.
fn step_slot(
    slot: &mut Slot,
    action: &[f32],
    obs: &mut [f32],
    final_obs: &mut [f32],
    same_step: bool,
) -> Result<Outcome, String> {
    if slot.needs_reset {
        // the next-step mode: this step resets, its action unused
        slot.episode += 1;
        slot.needs_reset = false;
        slot.env
            .reset(episode_seed(slot.base_seed, slot.episode), obs)?;
        return Ok(Outcome::default());
    }
    let r = slot.env.step(action, obs)?;
    let mut out = Outcome {
        reward: r.reward,
        terminated: r.terminated,
        truncated: r.truncated,
        reset_now: false,
        max_abs_pitch_deg: slot.env.max_tilt_deg.0,
    };
    if r.terminated || r.truncated {
        if same_step {
            final_obs.copy_from_slice(obs);
            slot.episode += 1;
            slot.env
                .reset(episode_seed(slot.base_seed, slot.episode), obs)?;
            out.reset_now = true;
        } else {
            slot.needs_reset = true;
        }
    }
    Ok(out)
}

fn array2(py: Python<'_>, v: Vec<f32>, n: usize, m: usize) -> PyResult<Bound<'_, PyArray2<f32>>> {
    let a = Array2::from_shape_vec((n, m), v).map_err(simulation_error)?;
    Ok(a.into_pyarray(py))
}

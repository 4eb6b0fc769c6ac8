//! The controller's side of the plant's boundary: what the simulation drives.

use wlv_ctrl::{Command, Controller, Diagnostics, Sensors, Setpoint};

/// A controller as the robot runs it: sensor readings and a set point in, the motors' command
/// out, once a control period. The simulation calls nothing else, so any controller that
/// implements this runs with every terrain, sensor model, recorder and metric unchanged.
///
/// The thesis's controller ([`wlv_ctrl::Controller`]) implements it; so can a user's:
///
/// ```
/// use wlv_ctrl::{Command, Sensors, Setpoint};
/// use wlv_sim::{SimConfig, VecRecorder, VehicleController};
///
/// /// Holds every motor unpowered.
/// struct Limp;
/// impl VehicleController for Limp {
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
pub trait VehicleController {
    /// One control step. `sensors.dt_s` is the control period.
    fn step(&mut self, sensors: &Sensors<f32>, setpoint: &Setpoint<f32>) -> Command<f32>;

    /// The controller's internals after its last step, for the logs (leg targets, virtual
    /// forces, loop terms). `None` (the default) logs zeros there.
    fn diagnostics(&self) -> Option<&Diagnostics<f32>> {
        None
    }

    /// The supervisor's report after the last step, if the controller has one.
    fn supervisor(&self) -> Option<wlv_ctrl::SupervisorReport<f32>> {
        None
    }
}

impl VehicleController for Controller<f32> {
    fn step(&mut self, sensors: &Sensors<f32>, setpoint: &Setpoint<f32>) -> Command<f32> {
        Controller::step(self, sensors, setpoint)
    }

    fn diagnostics(&self) -> Option<&Diagnostics<f32>> {
        Some(Controller::diagnostics(self))
    }
}

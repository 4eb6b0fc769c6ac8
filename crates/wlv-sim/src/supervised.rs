//! The thesis's controller under the supervisor (wlv-ctrl's), with the operator's requests
//! from the scenario (`[supervisor] requests = [[t_s, "stand-up"], ...]`).

use crate::{SimError, VehicleController};
use wlv_ctrl::{
    Command, Controller, Diagnostics, Request, Sensors, Setpoint, Supervisor, SupervisorParams,
    SupervisorReport,
};

/// The supervisor's part of a scenario.
#[derive(Clone, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct SupervisorConfig {
    /// The operator's requests: (time s, `stand-up` | `sit-down` | `stop` | `reset`), in time
    /// order. The supervisor starts passive.
    pub requests: Vec<(f64, Request)>,
    /// Its limits and timings.
    pub params: SupervisorParams<f32>,
}

impl SupervisorConfig {
    /// Checks the requests' order and the parameters.
    pub fn validate(&self) -> Result<(), SimError> {
        let mut last = 0.0;
        for (i, (t, _)) in self.requests.iter().enumerate() {
            if !(t.is_finite() && *t >= last) {
                return Err(SimError::invalid(
                    format!("supervisor.requests[{i}]"),
                    t,
                    "times >= 0 s, in order",
                ));
            }
            last = *t;
        }
        // the supervisor's own field names are already the scenario's paths
        // (`supervisor.params.*`), not under `controller`
        self.params.validate().map_err(|e| match e {
            wlv_ctrl::ParamError::Invalid {
                field,
                value,
                allowed,
            } => SimError::invalid(field.to_string(), f64::from(value), allowed),
            other => SimError::controller(other),
        })
    }
}

/// A controller under its supervisor.
pub struct Supervised {
    controller: Controller<f32>,
    supervisor: Supervisor<f32>,
    requests: Vec<(f64, Request)>,
    next: usize,
    time_s: f64,
    report: SupervisorReport<f32>,
}

impl Supervised {
    /// The controller, supervised as `config` says.
    pub fn new(controller: Controller<f32>, config: &SupervisorConfig) -> Self {
        Self {
            controller,
            supervisor: Supervisor::new(config.params),
            requests: config.requests.clone(),
            next: 0,
            time_s: 0.0,
            report: SupervisorReport::default(),
        }
    }
}

impl VehicleController for Supervised {
    fn step(&mut self, sensors: &Sensors<f32>, setpoint: &Setpoint<f32>) -> Command<f32> {
        let mut request = Request::None;
        while let Some((t, r)) = self.requests.get(self.next) {
            if *t > self.time_s + 1e-9 {
                break;
            }
            request = *r;
            self.next += 1;
        }
        let (cmd, report) = self
            .supervisor
            .step(&mut self.controller, sensors, setpoint, request);
        self.report = report;
        self.time_s += f64::from(sensors.dt_s);
        cmd
    }

    fn diagnostics(&self) -> Option<&Diagnostics<f32>> {
        Some(self.controller.diagnostics())
    }

    fn supervisor(&self) -> Option<SupervisorReport<f32>> {
        Some(self.report)
    }
}

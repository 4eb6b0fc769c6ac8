//! The operator of a scenario: the set point over time, the requests to the supervisor
//! (`[supervisor] requests = [[t_s, "stand-up"], ...]`), and, where the scenario asks for it,
//! the true pose handed to the robot as an outside fix. The robot's software receives them
//! through [`wlv_ctrl::RobotInput`], as it would from a radio and a motion-capture system.

use crate::SimError;
use wlv_ctrl::{Request, SupervisorParams};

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

/// The operator's requests as the scenario times them, delivered one control period at a
/// time.
#[derive(Clone, Debug, Default)]
pub struct Requests {
    requests: Vec<(f64, Request)>,
    next: usize,
    /// Time of the next control period, s: the sum of the periods so far (each the sensors'
    /// `dt_s`), as the robot would count it.
    time_s: f64,
}

impl Requests {
    /// The requests of `config`, if it has a supervisor.
    pub fn new(config: Option<&SupervisorConfig>) -> Self {
        Self {
            requests: config.map(|c| c.requests.clone()).unwrap_or_default(),
            next: 0,
            time_s: 0.0,
        }
    }

    /// The request of the period now starting, `dt_s` long: the last of those due by its
    /// start (none most periods).
    pub fn next(&mut self, dt_s: f32) -> Request {
        let mut request = Request::None;
        while let Some((t, r)) = self.requests.get(self.next) {
            if *t > self.time_s + 1e-9 {
                break;
            }
            request = *r;
            self.next += 1;
        }
        self.time_s += f64::from(dt_s);
        request
    }
}

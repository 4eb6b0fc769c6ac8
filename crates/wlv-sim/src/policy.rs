//! A learned policy in a scenario (`[policy]`): wlv-ctrl's [`Learned`] with an [`Mlp`] on top of
//! the scenario's controller, as the robot would run it.

use crate::SimError;
use std::path::PathBuf;
use wlv_ctrl::policy::{ActionKind, ActionScale, Activation, Learned, Mlp};
use wlv_ctrl::{Vehicle, VehicleController};

/// The policy's network and how it acts. A scenario names its file (`file`, the JSON that
/// `examples/python/train_ppo.py` exports: `widths`, `params`, `action`, `every`,
/// `activation`); the scenario loader reads it into the other fields, which a resolved
/// configuration (`wlv check --print-resolved`, a log's `config`) then holds inline.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct PolicyConfig {
    /// The policy file, relative to the scenario's; read when `params` is empty.
    pub file: Option<PathBuf>,
    /// What the action drives.
    pub action: ActionKind,
    /// Control periods a policy step (the action is held in between), 1..=1000.
    pub every: u32,
    /// The hidden layers' activation.
    pub activation: Activation,
    /// Layer widths, input first: the input the observation's
    /// ([`ActionKind::observations`]), the output the action's.
    pub widths: Vec<usize>,
    /// Per layer its weights (outputs x inputs, row-major) then its biases.
    pub params: Vec<f32>,
    /// What an action of 1 means.
    pub scale: ActionScale,
}

impl Default for PolicyConfig {
    fn default() -> Self {
        Self {
            file: None,
            action: ActionKind::default(),
            every: 10,
            activation: Activation::default(),
            widths: Vec::new(),
            params: Vec::new(),
            scale: ActionScale::default(),
        }
    }
}

impl PolicyConfig {
    /// The network, checked against the action kind.
    pub fn mlp(&self) -> Result<Mlp<Vec<f32>>, SimError> {
        if !(1..=1000).contains(&self.every) {
            return Err(SimError::invalid(
                "policy.every",
                self.every,
                "1..=1000 control periods",
            ));
        }
        if self.params.is_empty() {
            return Err(SimError::invalid(
                "policy.params",
                "[]",
                "the network's weights: give `policy.file` (a scenario file's) or the params",
            ));
        }
        let widths = format!("{:?}", self.widths);
        let mlp = Mlp::new(&self.widths, self.activation, self.params.clone()).map_err(|e| {
            let field = match e {
                wlv_ctrl::policy::PolicyError::Shape => "policy.widths",
                _ => "policy.params",
            };
            SimError::invalid(field, &widths, e.to_string())
        })?;
        let (obs, act) = (self.action.observations(), self.action.actions());
        if mlp.inputs() != obs || mlp.outputs() != act {
            return Err(SimError::invalid(
                "policy.widths",
                widths,
                format!(
                    "input {obs} and output {act} for action `{}`",
                    self.action.name()
                ),
            ));
        }
        let s = &self.scale;
        for (field, v) in [
            ("policy.scale.tilt_rad", s.tilt_rad),
            ("policy.scale.height_m", s.height_m),
            ("policy.scale.residual_nm", s.residual_nm),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(SimError::invalid(field, v, "finite, >= 0"));
            }
        }
        Ok(mlp)
    }

    /// The policy on top of `base` on `vehicle`.
    pub fn on<C: VehicleController<f32>>(
        &self,
        base: C,
        vehicle: Vehicle<f32>,
    ) -> Result<Learned<C, Mlp<Vec<f32>>>, SimError> {
        Ok(Learned::new(
            base,
            self.mlp()?,
            self.action,
            self.scale,
            self.every,
            vehicle,
        ))
    }
}

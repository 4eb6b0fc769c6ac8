//! A PID controller for the attitude loop: derivative on the measurement through a first-order
//! low-pass filter, integrator with anti-windup, output limits, bumpless start.
//!
//! Configuration ([`PidConfig`]) is immutable; the integrator and filter live in [`PidState`].

use wlv_kin::Real;

/// Gains and limits of one PID loop. Units are the loop's own (the attitude loops work in
/// degrees, as in the thesis's Table 6-1; the height loop in metres).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct PidConfig<T> {
    /// Proportional gain (output per unit error).
    pub kp: T,
    /// Integral gain (output per unit error per second).
    pub ki: T,
    /// Derivative gain (output per unit error rate, unit x s).
    pub kd: T,
    /// Corner frequency of the derivative's low-pass filter, Hz (> 0).
    pub d_filter_hz: T,
    /// Output limit: the output is held in `[-output_limit, output_limit]`.
    pub output_limit: T,
}

/// The mutable state of one PID loop.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PidState<T> {
    /// The integral term's current contribution to the output (already times `ki`).
    pub integral: T,
    /// The filtered rate of the measurement, unit/s.
    pub rate_filtered: T,
    /// The previous measurement.
    pub previous_measurement: T,
    /// False until the first update (bumpless start: no derivative kick).
    pub started: bool,
}

/// One update's result, term by term.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PidTerms<T> {
    /// Proportional term.
    pub p: T,
    /// Integral term.
    pub i: T,
    /// Derivative term.
    pub d: T,
    /// `p + i + d`, limited to the output limit.
    pub output: T,
}

impl<T: Real> PidConfig<T> {
    /// One step: `error = setpoint - measurement`; the derivative acts on `-measurement` (no
    /// kick on setpoint steps), filtered with `alpha = dt / (dt + 1 / (2 pi f))`; the integral
    /// is held whenever the output is saturated in the direction the error pushes
    /// (conditional integration) and never exceeds the output limit on its own.
    ///
    /// ```
    /// use wlv_ctrl::{PidConfig, PidState};
    /// let pid = PidConfig { kp: 8.0_f64, ki: 10.0, kd: 10.0, d_filter_hz: 4.0, output_limit: 20.0 };
    /// let mut s = PidState::default();
    /// let t = pid.update(&mut s, 1.0, 0.0, 0.001);
    /// // First step: P = 8, I = 10 * 1 * 0.001, no derivative kick.
    /// assert_eq!((t.p, t.d), (8.0, 0.0));
    /// assert!((t.i - 0.01).abs() < 1e-12 && (t.output - 8.01).abs() < 1e-12);
    /// ```
    pub fn update(
        &self,
        state: &mut PidState<T>,
        setpoint: T,
        measurement: T,
        dt_s: T,
    ) -> PidTerms<T> {
        let error = setpoint - measurement;
        if !state.started {
            state.previous_measurement = measurement;
            state.rate_filtered = T::ZERO;
            state.started = true;
        }
        let raw_rate = (measurement - state.previous_measurement) / dt_s;
        state.previous_measurement = measurement;
        let tau = T::ONE / (T::TWO * T::PI * self.d_filter_hz);
        let alpha = dt_s / (dt_s + tau);
        state.rate_filtered += alpha * (raw_rate - state.rate_filtered);

        let p = self.kp * error;
        let d = -self.kd * state.rate_filtered;
        let lim = self.output_limit;
        let unsaturated = p + state.integral + d;
        let pushing_up = error > T::ZERO;
        let saturated_same_way =
            (unsaturated >= lim && pushing_up) || (unsaturated <= -lim && !pushing_up);
        if !saturated_same_way {
            state.integral = (state.integral + self.ki * error * dt_s).clamp_to(-lim, lim);
        }
        let output = (p + state.integral + d).clamp_to(-lim, lim);
        PidTerms {
            p,
            i: state.integral,
            d,
            output,
        }
    }
}
